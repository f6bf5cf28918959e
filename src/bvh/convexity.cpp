// src/bvh/convexity.cpp: whether a mesh can shadow itself. A ray that leaves a vertex above its tangent plane
// (the horizon of the transfer integral) can never come back to the mesh when the mesh is planar, or is the
// closed, connected, locally convex surface of a convex solid: then the bake skips the ray's own object.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

#include "bvh/bvh.h"

namespace vkprt::bvh {

namespace {
// Vertices that share a position are one vertex here: meshes often duplicate them along creases (a cube with
// flat faces) or seams.
std::vector<uint32_t> weldByPosition(const Mesh& mesh) {
    struct Key {
        float x, y, z;
        bool operator<(const Key& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
    };
    std::map<Key, uint32_t> first;
    std::vector<uint32_t> id(mesh.positions.size());
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::vec3& p = mesh.positions[v];
        id[v] = first.emplace(Key{p.x, p.y, p.z}, v).first->second;
    }
    return id;
}

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
}

bool isPlanar(const Mesh& mesh, float tolerance) {
    glm::vec3 n(0.0f);
    glm::vec3 origin = mesh.positions.empty() ? glm::vec3(0.0f) : mesh.positions[mesh.indices[0]];
    for (size_t t = 0; t + 2 < mesh.indices.size() && glm::length(n) == 0.0f; t += 3) {
        glm::vec3 a = mesh.positions[mesh.indices[t]];
        glm::vec3 c = glm::cross(mesh.positions[mesh.indices[t + 1]] - a, mesh.positions[mesh.indices[t + 2]] - a);
        if (glm::length(c) > 0.0f) n = glm::normalize(c), origin = a;
    }
    if (glm::length(n) == 0.0f) return true; // nothing but degenerate triangles: nothing to hit
    for (uint32_t i : mesh.indices)
        if (std::abs(glm::dot(mesh.positions[i] - origin, n)) > tolerance) return false;
    return true;
}
} // namespace

bool cannotShadowItself(const Mesh& mesh) {
    if (mesh.indices.empty()) return true;
    const float tolerance = 1e-5f * std::max(glm::length(mesh.bounds.extent()), 1e-30f);
    if (isPlanar(mesh, tolerance)) return true;
    std::vector<uint32_t> id = weldByPosition(mesh);
    // Every edge must be shared by exactly two triangles (closed), and bend outward (locally convex): each
    // triangle's far vertex across an edge lies on or behind the other triangle's plane.
    std::unordered_map<uint64_t, std::vector<uint32_t>> edges; // welded (min, max) -> triangles
    const uint32_t triangles = mesh.triangleCount();
    for (uint32_t t = 0; t < triangles; ++t)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = id[mesh.indices[3 * t + k]], b = id[mesh.indices[3 * t + (k + 1) % 3]];
            if (a == b) continue;
            edges[uint64_t(std::min(a, b)) << 32 | std::max(a, b)].push_back(t);
        }
    std::vector<uint32_t> parent(mesh.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto plane = [&](uint32_t t, glm::vec3& n) {
        glm::vec3 a = mesh.positions[mesh.indices[3 * t]];
        n = glm::cross(mesh.positions[mesh.indices[3 * t + 1]] - a, mesh.positions[mesh.indices[3 * t + 2]] - a);
        float len = glm::length(n);
        n = len > 0.0f ? n / len : glm::vec3(0.0f);
        return a;
    };
    for (const auto& [key, tris] : edges) {
        if (tris.size() != 2) return false; // open or non-manifold
        parent[findRoot(parent, uint32_t(key >> 32))] = findRoot(parent, uint32_t(key & 0xFFFFFFFFu));
        for (int side = 0; side < 2; ++side) {
            glm::vec3 n;
            glm::vec3 a = plane(tris[side], n);
            for (int k = 0; k < 3; ++k)
                if (glm::dot(mesh.positions[mesh.indices[3 * tris[1 - side] + k]] - a, n) > tolerance) return false;
        }
    }
    // Connected: one surface (two separate spheres shadow each other).
    uint32_t root = findRoot(parent, id[mesh.indices[0]]);
    for (uint32_t i : mesh.indices)
        if (findRoot(parent, id[i]) != root) return false;
    return true;
}

} // namespace vkprt::bvh
