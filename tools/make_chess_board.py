#!/usr/bin/env python3
"""Makes scenes/chess/ from the bundled chess set (scenes/chess_set/, CC0, see its LICENSE.md): the thesis's
chessboard scene, whose board has vertices enough to receive the pieces' shadows (the thesis: 146,540 vertices).

The board's mesh is re-tessellated: every edge longer than MAX_EDGE metres is split at its midpoint until none is,
red-green style, as vkprt's `--max-edge` does (src/scene/scene.cpp, refineMesh): each pass marks the long edges,
and a triangle with one, two or three marked edges becomes two, three or four with its winding, a marked edge's
one midpoint shared by both its triangles (no cracks); midpoints take the mean position and texture coordinate
and the normalized mean normal. The board's vertices are then renumbered along a Morton curve (local_order). The pieces keep their meshes (2,000-2,700 vertices each, fine enough). Everything
else of the file is kept; the pieces' data and the textures are read from ../chess_set/ (its .bin and JPEGs), the
new board from chess_board.bin. Deterministic output.

    python3 tools/make_chess_board.py [MAX_EDGE] [SOURCE_DIR] [OUT_DIR]    (MAX_EDGE default 0.0062 m)
"""
import json
import math
import os
import struct
import sys

here = os.path.dirname(os.path.abspath(__file__))
max_edge = float(sys.argv[1]) if len(sys.argv) > 1 else 0.0062
src = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "../scenes/chess_set")
out = sys.argv[3] if len(sys.argv) > 3 else os.path.join(here, "../scenes/chess")
g = json.load(open(os.path.join(src, "chess_set.gltf")))
binary = open(os.path.join(src, g["buffers"][0]["uri"]), "rb").read()

SIZES = {5126: ("f", 4), 5125: ("I", 4), 5123: ("H", 2), 5121: ("B", 1)}
COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def read(accessor_index):
    a = g["accessors"][accessor_index]
    view = g["bufferViews"][a["bufferView"]]
    fmt, size = SIZES[a["componentType"]]
    n = COMPONENTS[a["type"]]
    stride = view.get("byteStride", size * n)
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    rows = []
    for i in range(a["count"]):
        rows.append(struct.unpack_from("<%d%s" % (n, fmt), binary, start + i * stride))
    return [r[0] for r in rows] if n == 1 else [list(r) for r in rows]


board_node = next(n for n in g["nodes"] if n.get("name") == "board")
prim = g["meshes"][board_node["mesh"]]["primitives"][0]
pos = read(prim["attributes"]["POSITION"])
nor = read(prim["attributes"]["NORMAL"])
uv = read(prim["attributes"]["TEXCOORD_0"])
idx = read(prim["indices"])
assert all(abs(s - 1.0) < 1e-9 for s in board_node.get("scale", [1, 1, 1])), "the board is not scaled"


def refine(pos, nor, uv, idx, limit):
    limit2 = limit * limit
    for _ in range(64):
        marked = {}
        for t in range(0, len(idx), 3):
            for k in range(3):
                a, b = idx[t + k], idx[t + (k + 1) % 3]
                d = [pos[a][c] - pos[b][c] for c in range(3)]
                if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > limit2:
                    marked[(min(a, b), max(a, b))] = None
        if not marked:
            return
        for edge in sorted(marked):
            a, b = edge
            marked[edge] = len(pos)
            pos.append([(pos[a][c] + pos[b][c]) * 0.5 for c in range(3)])
            n = [nor[a][c] + nor[b][c] for c in range(3)]
            length = math.sqrt(sum(x * x for x in n))
            nor.append([x / length for x in n] if length > 1e-10 else list(nor[a]))
            uv.append([(uv[a][c] + uv[b][c]) * 0.5 for c in range(2)])
        new = []
        for t in range(0, len(idx), 3):
            v = idx[t:t + 3]
            m = [marked.get((min(v[k], v[(k + 1) % 3]), max(v[k], v[(k + 1) % 3]))) for k in range(3)]
            count = sum(x is not None for x in m)
            if count == 0:
                new += v
            elif count == 3:
                new += [v[0], m[0], m[2], m[0], v[1], m[1], m[2], m[1], v[2], m[0], m[1], m[2]]
            elif count == 1:
                k = next(k for k in range(3) if m[k] is not None)
                a, b, c = v[k], v[(k + 1) % 3], v[(k + 2) % 3]
                new += [a, m[k], c, m[k], b, c]
            else:
                k = next(k for k in range(3) if m[k] is None)
                a, b, c = v[k], v[(k + 1) % 3], v[(k + 2) % 3]
                mbc, mca = m[(k + 1) % 3], m[(k + 2) % 3]
                new += [mca, mbc, c]
                d1 = sum((pos[a][i] - pos[mbc][i]) ** 2 for i in range(3))
                d2 = sum((pos[b][i] - pos[mca][i]) ** 2 for i in range(3))
                new += [a, b, mbc, a, mbc, mca] if d1 <= d2 else [a, b, mca, b, mbc, mca]
        idx[:] = new
    raise RuntimeError("refinement did not converge")


refine(pos, nor, uv, idx, max_edge)


def spread(x):  # the 10 bits of x, two zero bits after each
    x &= 0x3FF
    x = (x | (x << 16)) & 0x030000FF
    x = (x | (x << 8)) & 0x0300F00F
    x = (x | (x << 4)) & 0x030C30C3
    return (x | (x << 2)) & 0x09249249


def local_order(pos, nor, uv, idx):
    """Renumbers the vertices along a Morton curve of their positions and sorts the triangles by their first new
    vertex: consecutive vertices then lie together, so that each 64-vertex chunk of vkprt's updates (and of its
    convergence filter's neighbourhoods) covers one patch of the board, not a scatter of the refinement's passes."""
    lo = [min(p[c] for p in pos) for c in range(3)]
    size = [max(max(p[c] for p in pos) - lo[c], 1e-12) for c in range(3)]
    def code(i):
        q = [min(1023, int((pos[i][c] - lo[c]) / size[c] * 1024)) for c in range(3)]
        return spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2
    order = sorted(range(len(pos)), key=lambda i: (code(i), i))
    new_index = [0] * len(pos)
    for n, i in enumerate(order):
        new_index[i] = n
    pos[:] = [pos[i] for i in order]
    nor[:] = [nor[i] for i in order]
    uv[:] = [uv[i] for i in order]
    tris = [[new_index[v] for v in idx[t:t + 3]] for t in range(0, len(idx), 3)]
    tris.sort(key=lambda t: (min(t), t))
    idx[:] = [v for t in tris for v in t]


local_order(pos, nor, uv, idx)

# The new board's data: positions, normals, uvs (float) and 32-bit indices, one bufferView each.
blob = bytearray()
views = []
for data, fmt, n in ((pos, "f", 3), (nor, "f", 3), (uv, "f", 2), (idx, "I", 1)):
    while len(blob) % 4:
        blob.append(0)
    offset = len(blob)
    for row in data:
        blob += struct.pack("<%d%s" % (n, fmt), *(row if n > 1 else [row]))
    views.append({"buffer": 1, "byteOffset": offset, "byteLength": len(blob) - offset})
first_view = len(g["bufferViews"])
g["bufferViews"] += views
lo = [min(p[c] for p in pos) for c in range(3)]
hi = [max(p[c] for p in pos) for c in range(3)]
first = len(g["accessors"])
g["accessors"] += [
    {"bufferView": first_view, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
    {"bufferView": first_view + 1, "componentType": 5126, "count": len(nor), "type": "VEC3"},
    {"bufferView": first_view + 2, "componentType": 5126, "count": len(uv), "type": "VEC2"},
    {"bufferView": first_view + 3, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
]
prim["attributes"] = {"POSITION": first, "NORMAL": first + 1, "TEXCOORD_0": first + 2}
prim["indices"] = first + 3
g["buffers"][0]["uri"] = "../chess_set/" + g["buffers"][0]["uri"]
g["buffers"].append({"byteLength": len(blob), "uri": "chess_board.bin"})
for image in g["images"]:
    image["uri"] = "../chess_set/" + image["uri"]
g["asset"]["extras"] = {"vkprt": "made by tools/make_chess_board.py %g: the board re-tessellated" % max_edge}

os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "chess_board.bin"), "wb") as f:
    f.write(blob)
with open(os.path.join(out, "chess.gltf"), "w") as f:
    json.dump(g, f, indent=1, sort_keys=True)
    f.write("\n")
total = sum(g["accessors"][p["attributes"]["POSITION"]]["count"]
            for n in g["nodes"] if "mesh" in n for p in g["meshes"][n["mesh"]]["primitives"])
print("%s: board %d vertices, %d triangles; %d vertices in all" %
      (os.path.join(out, "chess.gltf"), len(pos), len(idx) // 3, total))
