#!/usr/bin/env python3
"""Makes scenes/chess_set/ from Poly Haven's chess_set_1k glTF (CC0; ../shared/data/scenes/chess_set, see
scenes/chess_set/LICENSE.md): the .bin and the three base-colour JPEGs are copied unchanged; the .gltf keeps
every node, mesh and accessor and each material's baseColorTexture, and drops the normal and
metallic-roughness maps (vkprt's diffuse PRT does not use them) with their images. Deterministic output.

    python3 tools/make_chess_set.py [SOURCE_DIR] [OUT_DIR]
"""
import json
import os
import shutil
import sys

src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../shared/data/scenes/chess_set")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "../scenes/chess_set")
g = json.load(open(os.path.join(src, "chess_set_1k.gltf")))

keep_textures = []  # old texture index, in first-use order
for m in g["materials"]:
    m.pop("normalTexture", None)
    m.pop("occlusionTexture", None)
    pbr = m["pbrMetallicRoughness"]
    pbr.pop("metallicRoughnessTexture", None)
    t = pbr["baseColorTexture"]["index"]
    if t not in keep_textures:
        keep_textures.append(t)
    pbr["baseColorTexture"]["index"] = keep_textures.index(t)
images = []
textures = []
for t in keep_textures:
    tex = dict(g["textures"][t])
    image = g["images"][tex["source"]]
    tex["source"] = len(images)
    images.append(image)
    textures.append(tex)
g["textures"] = textures
g["images"] = images
g["asset"]["extras"] = {"vkprt": "made by tools/make_chess_set.py: base-colour textures only"}

os.makedirs(os.path.join(out, "textures"), exist_ok=True)
tmp = os.path.join(out, "chess_set.gltf.tmp")
with open(tmp, "w") as f:
    json.dump(g, f, indent=1, sort_keys=True)
    f.write("\n")
os.replace(tmp, os.path.join(out, "chess_set.gltf"))
shutil.copyfile(os.path.join(src, "chess_set.bin"), os.path.join(out, "chess_set.bin"))
for image in images:
    shutil.copyfile(os.path.join(src, image["uri"]), os.path.join(out, image["uri"]))
print("wrote", out, "with", len(images), "base-colour textures")
