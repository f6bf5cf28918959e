// tests/reference/hard_scenes.h: small scenes built for the hard cases of the transfer bake, shared by the tests
// that compare the device bake with the reference tracer. Each one puts surfaces in contact, where the ray
// origin's offset and the contact policy decide what a vertex sees:
//  - boxOnFloor: a cube resting on a floor (the floor's vertices along its base, the cube's bottom row);
//  - wallOnFloor: a thin wall standing on a floor (light must not leak through the wall at its foot);
//  - roomWithWindow: a closed room, normals inward, lit only through a window in one wall, a cube inside;
//  - panelAndMirror: a thin double-sided panel (two sheets 2 mm apart facing away from each other) turned about
//    a tilted axis above a floor, and a cube whose transform mirrors it (negative determinant), resting on the
//    floor;
//  - shelfInOpenRoom: an open-topped room (a floor and four walls, normals in, no ceiling) with a side panel
//    standing in it and a shelf board whose end is flush with the panel's face, the board's top vertices along
//    that end carrying a normal that leans toward the end face, as authored meshes with smoothed
//    edges do: offset along it, their ray origins lie inside the panel (shelfJunction finds them).
// Grids put vertices exactly on the lines where the surfaces meet. Axes: glTF's (+y up), metres.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/scene.h"

namespace vkprt::test {

// A grid of nu x nv quads spanning corner + [0,1] u + [0,1] v, facing u x v (counter-clockwise seen from
// there); `keep(i, j)` leaves out the quads it returns false for.
inline void appendGrid(Mesh& m, glm::vec3 corner, glm::vec3 u, glm::vec3 v, int nu, int nv,
                       const std::function<bool(int, int)>& keep = {}) {
    const glm::vec3 n = glm::normalize(glm::cross(u, v));
    const uint32_t base = uint32_t(m.positions.size());
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            m.positions.push_back(corner + u * (float(i) / nu) + v * (float(j) / nv));
            m.normals.push_back(n);
        }
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            if (keep && !keep(i, j)) continue;
            uint32_t a = base + j * (nu + 1) + i, b = a + 1, c = a + (nu + 1), d = c + 1;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
}

// An axis-aligned box [lo, hi], n x n quads a face, flat normals out (or in, for a room).
inline void appendBox(Mesh& m, glm::vec3 lo, glm::vec3 hi, int n, bool inward = false,
                      const std::function<bool(int face, int, int)>& keep = {}) {
    const glm::vec3 e = hi - lo;
    struct Face {
        glm::vec3 corner, u, v;
    };
    const Face faces[6] = {
        {{hi.x, lo.y, hi.z}, {0, 0, -e.z}, {0, e.y, 0}}, // +x
        {{lo.x, lo.y, lo.z}, {0, 0, e.z}, {0, e.y, 0}},  // -x
        {{lo.x, hi.y, hi.z}, {e.x, 0, 0}, {0, 0, -e.z}}, // +y
        {{lo.x, lo.y, lo.z}, {e.x, 0, 0}, {0, 0, e.z}},  // -y
        {{lo.x, lo.y, hi.z}, {e.x, 0, 0}, {0, e.y, 0}},  // +z
        {{hi.x, lo.y, lo.z}, {-e.x, 0, 0}, {0, e.y, 0}}, // -z
    };
    for (int f = 0; f < 6; ++f) {
        Face face = faces[f];
        if (inward) std::swap(face.u, face.v); // the same rectangle, facing in, wound the other way
        std::function<bool(int, int)> k;
        if (keep) k = [&keep, f](int i, int j) { return keep(f, i, j); };
        appendGrid(m, face.corner, face.u, face.v, n, n, k);
    }
}

inline Mesh finish(Mesh m, const std::string& name) {
    m.name = name;
    computeBounds(m);
    return m;
}

inline void addObject(Scene& s, Mesh mesh, const glm::mat4& worldFromObject = glm::mat4(1.0f)) {
    Object o;
    o.name = mesh.name;
    o.nodeName = mesh.name;
    o.mesh = uint32_t(s.meshes.size());
    o.node = o.mesh;
    o.worldFromObject = worldFromObject;
    s.meshes.push_back(std::move(mesh));
    s.objects.push_back(std::move(o));
}

// A 2 m floor at y = 0, 20 x 20 quads (a vertex every 0.1 m).
inline Mesh floorMesh() {
    Mesh m;
    appendGrid(m, {-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 20, 20);
    return finish(std::move(m), "floor");
}

inline Scene boxOnFloor() {
    Scene s;
    addObject(s, floorMesh());
    Mesh box;
    appendBox(box, {-0.3f, -0.3f, -0.3f}, {0.3f, 0.3f, 0.3f}, 6);
    addObject(s, finish(std::move(box), "box"), glm::translate(glm::mat4(1), {0.0f, 0.3f, 0.0f}));
    return s;
}

inline Scene wallOnFloor() {
    Scene s;
    addObject(s, floorMesh());
    Mesh wall;
    appendBox(wall, {-0.6f, 0.0f, -0.1f}, {0.6f, 1.0f, 0.1f}, 6);
    addObject(s, finish(std::move(wall), "wall"));
    return s;
}

inline Scene roomWithWindow() {
    Scene s;
    Mesh room;
    // The +x wall (face 0) has a window: its middle quads left out.
    appendBox(room, {-1, 0, -1}, {1, 2, 1}, 8, true,
              [](int face, int i, int j) { return !(face == 0 && i >= 3 && i <= 4 && j >= 3 && j <= 5); });
    addObject(s, finish(std::move(room), "room"));
    Mesh box;
    appendBox(box, {-0.25f, 0.0f, -0.25f}, {0.25f, 0.5f, 0.25f}, 4);
    addObject(s, finish(std::move(box), "cube"), glm::translate(glm::mat4(1), {-0.3f, 0.0f, 0.2f}));
    return s;
}

inline Scene panelAndMirror() {
    Scene s;
    addObject(s, floorMesh());
    Mesh panel;
    appendGrid(panel, {-0.4f, 0.001f, 0.3f}, {0.8f, 0, 0}, {0, 0, -0.6f}, 8, 6);  // up
    appendGrid(panel, {-0.4f, -0.001f, 0.3f}, {0, 0, -0.6f}, {0.8f, 0, 0}, 6, 8); // down, 2 mm below
    const glm::mat4 tilt = glm::translate(glm::mat4(1), {0.35f, 0.65f, -0.3f}) *
                           glm::rotate(glm::mat4(1), 0.6f, glm::normalize(glm::vec3(1.0f, 2.0f, 0.5f)));
    addObject(s, finish(std::move(panel), "panel"), tilt);
    Mesh box;
    appendBox(box, {-0.2f, 0.0f, -0.2f}, {0.2f, 0.3f, 0.2f}, 4);
    const glm::mat4 mirror = glm::translate(glm::mat4(1), {-0.5f, 0.0f, 0.4f}) *
                             glm::rotate(glm::mat4(1), 0.4f, glm::vec3(0, 1, 0)) *
                             glm::scale(glm::mat4(1), {-1.0f, 1.0f, 1.0f});
    addObject(s, finish(std::move(box), "mirrored"), mirror);
    return s;
}

// The shelf board's end is at x = kShelfEnd, flush with the panel's -x face.
inline constexpr float kShelfEnd = 0.5f;

inline Scene shelfInOpenRoom() {
    Scene s;
    Mesh room;
    // Face 2 (+y) of the inward box is the ceiling: left out.
    appendBox(room, {-1, 0, -1}, {1, 1.5f, 1}, 8, true, [](int face, int, int) { return face != 2; });
    addObject(s, finish(std::move(room), "room"));
    Mesh panel;
    appendBox(panel, {kShelfEnd, 0.0f, -0.4f}, {kShelfEnd + 0.05f, 1.0f, 0.4f}, 6);
    addObject(s, finish(std::move(panel), "panel"));
    Mesh board;
    appendBox(board, {-0.3f, 0.5f, -0.3f}, {kShelfEnd, 0.53f, 0.3f}, 6);
    for (size_t i = 0; i < board.positions.size(); ++i) // the top face's vertices at the end: the edge's normal
        if (std::abs(board.positions[i].x - kShelfEnd) < 1e-6f && std::abs(board.positions[i].y - 0.53f) < 1e-6f &&
            board.normals[i].y > 0.5f)
            board.normals[i] = glm::normalize(glm::vec3(0.25f, 1.0f, 0.0f)); // leaning 14 degrees into the panel
    addObject(s, finish(std::move(board), "board"));
    return s;
}

// The board's top vertices along its end (their global numbers in shelfInOpenRoom()).
inline std::vector<uint32_t> shelfJunction(const Scene& s) {
    std::vector<uint32_t> out;
    uint32_t first = 0;
    for (const Object& o : s.objects) {
        const Mesh& m = s.meshes[o.mesh];
        if (o.name == "board")
            for (uint32_t v = 0; v < m.positions.size(); ++v)
                if (std::abs(m.positions[v].x - kShelfEnd) < 1e-6f && std::abs(m.positions[v].y - 0.53f) < 1e-6f &&
                    m.normals[v].x > 0.1f && m.normals[v].y > 0.5f)
                    out.push_back(first + v);
        first += uint32_t(m.positions.size());
    }
    return out;
}

} // namespace vkprt::test
