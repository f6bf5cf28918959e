"""tests/cli/image_check.py: what the CLI tests read their captures with (Python's standard library only).

read_png(path): an 8-bit RGB or RGBA, non-interlaced PNG (what vkprt writes), decoded with every filter type.
project(p, eye, target, fov, w, h): a world point's pixel position (x, y, floats), as src/render/camera.cpp
computes it: glm::lookAt with +y up, a perspective of `fov` degrees vertically, Vulkan's y down.
"""
import math
import struct
import zlib


class Png:
    def __init__(self, w, h, bpp, rows):
        self.w, self.h, self.bpp, self.rows = w, h, bpp, rows

    def rgb(self, x, y):
        return tuple(self.rows[y][x * self.bpp:x * self.bpp + 3])


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG: " + path
    pos, idat, w, h, bpp = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, "unexpected PNG format"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, rows, prev, stride = zlib.decompress(idat), [], bytearray(w * bpp), w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return Png(w, h, bpp, rows)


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
