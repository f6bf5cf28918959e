"""tests/cli/image_check.py: what the CLI tests read their images with: Pillow and numpy (Debian's python3-pil and
python3-numpy; tests/cli/python.sh picks a python3 that imports them).

read_rgb(path): the image as a numpy array of shape (h, w, 3), uint8, rows top to bottom (alpha dropped).
project(p, eye, target, fov, w, h): a world point's pixel position (x, y, floats), as src/render/camera.cpp
computes it: glm::lookAt with +y up, a perspective of `fov` degrees vertically, Vulkan's y down.
"""
import math

import numpy as np
from PIL import Image


def read_rgb(path):
    with Image.open(path) as img:
        assert img.format == "PNG", "%s is %s, not a PNG" % (path, img.format)
        return np.asarray(img.convert("RGB"))


def project(p, eye, target, fov, w, h):
    sub = lambda a, b: [a[i] - b[i] for i in range(3)]
    dot = lambda a, b: sum(a[i] * b[i] for i in range(3))
    cross = lambda a, b: [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    norm = lambda a: [x / math.sqrt(dot(a, a)) for x in a]
    f = norm(sub(target, eye)); s = norm(cross(f, [0, 1, 0])); u = cross(s, f)
    d = sub(p, eye)
    x, y, z = dot(d, s), dot(d, u), dot(d, f)  # z: the clip w, the distance along the view direction
    t = 1 / math.tan(math.radians(fov) / 2)
    return (x * t / (w / h) / z + 1) / 2 * w, (-y * t / z + 1) / 2 * h
