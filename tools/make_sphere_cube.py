#!/usr/bin/env python3
"""Generate the default scene: scenes/sphere_cube.gltf + scenes/sphere_cube.bin.

The scene reproduces the seed thesis's "Sphere and cube" test scene: a red
sphere and a blue cube standing on a floor in the corner of two walls.  The
tessellations are chosen so the vertex counts equal the thesis's published
figures, which the tests check:

    Wall1   1520 = 40 x 38 grid   (back wall; shares mesh "Wall" with Wall2)
    Wall2   1520 = 40 x 38 grid   (left wall)
    Floor   4784 = 92 x 52 grid
    Sphere  1090 = 2 poles + 34 rings x 32 vertices (no seam duplication)
    Cube    1536 = 6 faces x 16 x 16 grid (flat face normals)
    total  10450

Conventions: glTF 2.0, right-handed, +Y up, metres; triangles are
counter-clockwise seen from the side their normal points to.  Every mesh has
float VEC3 POSITION and NORMAL and unsigned-short indices.  The output is
byte-identical on every run.

Usage: python3 tools/make_sphere_cube.py [--out-dir DIR]
(DIR defaults to the repository's scenes/ folder.)
"""

import argparse
import json
import math
import os
import struct

FLOAT = 5126
UNSIGNED_SHORT = 5123
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963
TRIANGLES = 4


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def scale(a, s):
    return tuple(x * s for x in a)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def normalize(a):
    length = math.sqrt(sum(x * x for x in a))
    return scale(a, 1.0 / length)


def grid_plane(origin, u, nu, v, nv):
    """A flat nu x nv vertex grid spanning origin + [0,1]*u + [0,1]*v.

    The normal is normalize(u x v); each grid quad becomes two triangles,
    counter-clockwise seen from the normal side.
    """
    normal = normalize(cross(u, v))
    positions, normals, indices = [], [], []
    for j in range(nv):
        for i in range(nu):
            p = add(origin, add(scale(u, i / (nu - 1)), scale(v, j / (nv - 1))))
            positions.append(p)
            normals.append(normal)
    for j in range(nv - 1):
        for i in range(nu - 1):
            a = j * nu + i      # (i,   j)
            b = a + 1           # (i+1, j)
            c = b + nu          # (i+1, j+1)
            d = a + nu          # (i,   j+1)
            indices += [a, b, c, a, c, d]
    return positions, normals, indices


def uv_sphere(radius, rings, segments):
    """A UV sphere centred at the origin with poles on +y and -y.

    Vertex 0 is the north pole, then `rings` latitude rings of `segments`
    vertices each (evenly spaced in polar angle, poles excluded, no seam
    duplication), then the south pole.  Normals are the normalized positions.
    """
    positions = [(0.0, radius, 0.0)]
    for k in range(1, rings + 1):
        theta = math.pi * k / (rings + 1)
        for j in range(segments):
            phi = 2.0 * math.pi * j / segments
            positions.append((radius * math.sin(theta) * math.sin(phi),
                              radius * math.cos(theta),
                              radius * math.sin(theta) * math.cos(phi)))
    positions.append((0.0, -radius, 0.0))
    normals = [normalize(p) for p in positions]

    def ring(k, j):  # k in [0, rings), j wraps around in longitude
        return 1 + k * segments + j % segments

    south = len(positions) - 1
    indices = []
    for j in range(segments):
        indices += [0, ring(0, j), ring(0, j + 1)]
    for k in range(rings - 1):
        for j in range(segments):
            a, b = ring(k, j), ring(k + 1, j)
            c, d = ring(k + 1, j + 1), ring(k, j + 1)
            indices += [a, b, c, a, c, d]
    for j in range(segments):
        indices += [ring(rings - 1, j), south, ring(rings - 1, j + 1)]
    return positions, normals, indices


def cube(half, n):
    """An axis-aligned cube [-half, half]^3; each face its own n x n grid."""
    axes = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
    positions, normals, indices = [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            # (u, v) cyclic after the face axis, swapped on the negative face,
            # so that u x v points outwards.
            u = scale(axes[(axis + 1) % 3], 2.0 * half)
            v = scale(axes[(axis + 2) % 3], 2.0 * half)
            if sign < 0:
                u, v = v, u
            centre = scale(axes[axis], sign * half)
            origin = add(centre, scale(add(u, v), -0.5))
            p, nrm, idx = grid_plane(origin, u, n, v, n)
            base = len(positions)
            positions += p
            normals += nrm
            indices += [base + i for i in idx]
    return positions, normals, indices


def f32(x):
    """x rounded to the nearest float32 (as a Python float)."""
    return struct.unpack('<f', struct.pack('<f', x))[0]


def f32_text(x):
    """Shortest decimal text that reads back as the float32 value x."""
    for digits in range(1, 10):
        text = '%.*g' % (digits, x)
        if f32(float(text)) == x:
            return float(text)
    raise AssertionError(x)


def quat_y(degrees):
    """Rotation about +y as a glTF [x, y, z, w] quaternion."""
    half = math.radians(degrees) / 2.0
    return [0.0, math.sin(half), 0.0, math.cos(half)]


class GltfBuilder:
    """Accumulates the binary buffer and the JSON arrays that index it."""

    def __init__(self):
        self.data = bytearray()
        self.buffer_views = []
        self.accessors = []
        self.materials = []
        self.meshes = []
        self.nodes = []

    def _view(self, payload, target):
        self.data += b'\0' * (-len(self.data) % 4)
        self.buffer_views.append({'buffer': 0, 'byteOffset': len(self.data),
                                  'byteLength': len(payload), 'target': target})
        self.data += payload
        return len(self.buffer_views) - 1

    def _vec3_accessor(self, vectors, with_bounds):
        flat = [f32(x) for vec in vectors for x in vec]
        view = self._view(struct.pack('<%df' % len(flat), *flat), ARRAY_BUFFER)
        accessor = {'bufferView': view, 'componentType': FLOAT,
                    'count': len(vectors), 'type': 'VEC3'}
        if with_bounds:
            accessor['min'] = [f32_text(min(flat[c::3])) for c in range(3)]
            accessor['max'] = [f32_text(max(flat[c::3])) for c in range(3)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def _index_accessor(self, indices):
        view = self._view(struct.pack('<%dH' % len(indices), *indices),
                          ELEMENT_ARRAY_BUFFER)
        self.accessors.append({'bufferView': view,
                               'componentType': UNSIGNED_SHORT,
                               'count': len(indices), 'type': 'SCALAR'})
        return len(self.accessors) - 1

    def add_mesh(self, name, geometry, material_name, base_color):
        positions, normals, indices = geometry
        assert len(positions) <= 65536 and max(indices) < len(positions)
        self.materials.append({
            'name': material_name,
            'pbrMetallicRoughness': {'baseColorFactor': base_color,
                                     'metallicFactor': 0.0,
                                     'roughnessFactor': 1.0}})
        primitive = {
            'attributes': {'POSITION': self._vec3_accessor(positions, True),
                           'NORMAL': self._vec3_accessor(normals, False)},
            'indices': self._index_accessor(indices),
            'material': len(self.materials) - 1,
            'mode': TRIANGLES}
        self.meshes.append({'name': name, 'primitives': [primitive]})
        return len(self.meshes) - 1

    def add_node(self, name, mesh, translation=None, rotation=None):
        node = {'name': name, 'mesh': mesh}
        if rotation is not None:
            node['rotation'] = rotation
        if translation is not None:
            node['translation'] = translation
        self.nodes.append(node)

    def write(self, out_dir, stem):
        self.data += b'\0' * (-len(self.data) % 4)
        gltf = {
            'asset': {'version': '2.0',
                      'generator': 'vkprt tools/make_sphere_cube.py'},
            'scene': 0,
            'scenes': [{'name': 'SphereCube',
                        'nodes': list(range(len(self.nodes)))}],
            'nodes': self.nodes,
            'meshes': self.meshes,
            'materials': self.materials,
            'accessors': self.accessors,
            'bufferViews': self.buffer_views,
            'buffers': [{'uri': stem + '.bin', 'byteLength': len(self.data)}],
        }
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, stem + '.bin'), 'wb') as f:
            f.write(self.data)
        with open(os.path.join(out_dir, stem + '.gltf'), 'w',
                  encoding='utf-8', newline='\n') as f:
            f.write(json.dumps(gltf, indent=2) + '\n')


def build():
    b = GltfBuilder()
    wall = b.add_mesh('Wall',
                      grid_plane((-2.0, 0.0, 0.0), (4.0, 0.0, 0.0), 40,
                                 (0.0, 2.0, 0.0), 38),
                      'WallMaterial', [0.75, 0.72, 0.65, 1.0])
    floor = b.add_mesh('Floor',
                       grid_plane((-3.5, 0.0, 2.0), (7.0, 0.0, 0.0), 92,
                                  (0.0, 0.0, -4.0), 52),
                       'FloorMaterial', [0.8, 0.8, 0.8, 1.0])
    sphere = b.add_mesh('Sphere', uv_sphere(0.6, 34, 32),
                        'SphereMaterial', [0.8, 0.25, 0.2, 1.0])
    box = b.add_mesh('Cube', cube(0.4, 16),
                     'CubeMaterial', [0.2, 0.4, 0.8, 1.0])

    b.add_node('Wall1', wall, translation=[-1.5, 0.0, -2.0])
    b.add_node('Wall2', wall, translation=[-3.5, 0.0, 0.0], rotation=quat_y(90))
    b.add_node('Floor', floor)
    b.add_node('Sphere', sphere, translation=[0.6, 0.6, 0.2])
    b.add_node('Cube', box, translation=[-2.7, 0.4, -1.2], rotation=quat_y(25))
    return b


def main():
    repo_scenes = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                               os.pardir, 'scenes')
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out-dir', default=os.path.normpath(repo_scenes),
                        help='output folder (default: the repo scenes/)')
    args = parser.parse_args()
    build().write(args.out_dir, 'sphere_cube')


if __name__ == '__main__':
    main()
