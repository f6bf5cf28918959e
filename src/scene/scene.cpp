// src/scene/scene.cpp: bounds, normals and lookups on the plain scene data.
#include "scene/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <type_traits>
#include <unordered_map>

namespace vkprt {

size_t weldVertices(Mesh& mesh, float maxDegrees) {
    const float cosLimit = std::cos(glm::radians(std::min(std::max(maxDegrees, 0.0f), 180.0f)));
    const bool textured = !mesh.uvs.empty(), colored = !mesh.colors.empty();
    // The bits of a vertex's position, texture coordinate and colour: equal keys, the same point of the same texel
    // in the same colour.
    using Key = std::array<uint32_t, 9>;
    struct KeyHash {
        size_t operator()(const Key& k) const {
            uint64_t h = 1469598103934665603ull;
            for (uint32_t v : k) h = (h ^ v) * 1099511628211ull;
            return size_t(h);
        }
    };
    std::unordered_map<Key, std::vector<uint32_t>, KeyHash> groups; // key -> the new vertices at it
    std::vector<uint32_t> remap(mesh.positions.size());
    std::vector<glm::vec3> positions, normalSums, firstNormals;
    std::vector<glm::vec2> uvs;
    std::vector<glm::vec4> colors;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        Key key{};
        std::memcpy(key.data(), &mesh.positions[v], 12);
        if (textured) std::memcpy(key.data() + 3, &mesh.uvs[v], 8);
        if (colored) std::memcpy(key.data() + 5, &mesh.colors[v], 16);
        const glm::vec3 n = mesh.normals[v];
        std::vector<uint32_t>& group = groups[key];
        uint32_t target = UINT32_MAX;
        for (uint32_t g : group)
            if (glm::dot(firstNormals[g], n) >= cosLimit) {
                target = g;
                break;
            }
        if (target == UINT32_MAX) {
            target = uint32_t(positions.size());
            group.push_back(target);
            positions.push_back(mesh.positions[v]);
            normalSums.push_back(glm::vec3(0.0f));
            firstNormals.push_back(n);
            if (textured) uvs.push_back(mesh.uvs[v]);
            if (colored) colors.push_back(mesh.colors[v]);
        }
        normalSums[target] += n;
        remap[v] = target;
    }
    const size_t removed = mesh.positions.size() - positions.size();
    std::vector<uint32_t> indices;
    indices.reserve(mesh.indices.size());
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t a = remap[mesh.indices[t]], b = remap[mesh.indices[t + 1]], c = remap[mesh.indices[t + 2]];
        if (a == b || b == c || c == a) continue;
        indices.insert(indices.end(), {a, b, c});
    }
    mesh.positions = std::move(positions);
    mesh.normals.resize(normalSums.size());
    for (size_t i = 0; i < normalSums.size(); ++i) {
        const float len = glm::length(normalSums[i]);
        mesh.normals[i] = len > 1e-12f ? normalSums[i] / len : firstNormals[i];
    }
    mesh.uvs = std::move(uvs);
    mesh.colors = std::move(colors);
    mesh.indices = std::move(indices);
    return removed;
}

size_t refineMesh(Mesh& mesh, float maxLength) {
    if (!(maxLength > 0.0f)) return 0;
    const size_t before = mesh.positions.size();
    const bool textured = !mesh.uvs.empty(), colored = !mesh.colors.empty();
    const float limit2 = maxLength * maxLength;
    for (int pass = 0; pass < 64; ++pass) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints; // marked edge (lower, higher index) -> vertex
        auto edgeKey = [](uint32_t a, uint32_t b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
            for (int k = 0; k < 3; ++k) {
                const uint32_t a = mesh.indices[t + k], b = mesh.indices[t + (k + 1) % 3];
                const glm::vec3 e = mesh.positions[a] - mesh.positions[b];
                if (glm::dot(e, e) > limit2) midpoints.emplace(edgeKey(a, b), UINT32_MAX);
            }
        if (midpoints.empty()) break;
        for (auto& [edge, vertex] : midpoints) {
            const auto [a, b] = edge;
            vertex = uint32_t(mesh.positions.size());
            mesh.positions.push_back((mesh.positions[a] + mesh.positions[b]) * 0.5f);
            const glm::vec3 n = mesh.normals[a] + mesh.normals[b];
            mesh.normals.push_back(glm::dot(n, n) > 1e-20f ? glm::normalize(n) : mesh.normals[a]);
            if (textured) mesh.uvs.push_back((mesh.uvs[a] + mesh.uvs[b]) * 0.5f);
            if (colored) mesh.colors.push_back((mesh.colors[a] + mesh.colors[b]) * 0.5f);
        }
        std::vector<uint32_t> out;
        out.reserve(mesh.indices.size() * 2);
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            const uint32_t v[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
            uint32_t m[3]; // midpoint of edge k (v[k], v[k+1]), or UINT32_MAX
            int marked = 0;
            for (int k = 0; k < 3; ++k) {
                auto it = midpoints.find(edgeKey(v[k], v[(k + 1) % 3]));
                m[k] = it == midpoints.end() ? UINT32_MAX : it->second;
                marked += m[k] != UINT32_MAX;
            }
            if (marked == 0) {
                out.insert(out.end(), {v[0], v[1], v[2]});
            } else if (marked == 3) {
                out.insert(out.end(), {v[0], m[0], m[2], m[0], v[1], m[1], m[2], m[1], v[2], m[0], m[1], m[2]});
            } else if (marked == 1) {
                const int k = m[0] != UINT32_MAX ? 0 : m[1] != UINT32_MAX ? 1 : 2;
                const uint32_t a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3], mid = m[k];
                out.insert(out.end(), {a, mid, c, mid, b, c});
            } else { // two: the unmarked edge k; the corner across from it is c = v[k + 2]
                const int k = m[0] == UINT32_MAX ? 0 : m[1] == UINT32_MAX ? 1 : 2;
                const uint32_t a = v[k], b = v[(k + 1) % 3], c = v[(k + 2) % 3];
                const uint32_t mbc = m[(k + 1) % 3], mca = m[(k + 2) % 3];
                // the corner triangle at c, then the quad a b mbc mca split along its shorter diagonal
                out.insert(out.end(), {mca, mbc, c});
                const glm::vec3 d1 = mesh.positions[a] - mesh.positions[mbc], d2 = mesh.positions[b] - mesh.positions[mca];
                if (glm::dot(d1, d1) <= glm::dot(d2, d2))
                    out.insert(out.end(), {a, b, mbc, a, mbc, mca});
                else
                    out.insert(out.end(), {a, b, mca, b, mbc, mca});
            }
        }
        mesh.indices = std::move(out);
    }
    return mesh.positions.size() - before;
}

namespace {
uint32_t spreadBits(uint32_t x) { // the 10 bits of x, two zero bits after each
    x &= 0x3FFu;
    x = (x | (x << 16)) & 0x030000FFu;
    x = (x | (x << 8)) & 0x0300F00Fu;
    x = (x | (x << 4)) & 0x030C30C3u;
    return (x | (x << 2)) & 0x09249249u;
}
} // namespace

void orderVerticesLocally(Mesh& mesh) {
    const size_t n = mesh.positions.size();
    if (n == 0) return;
    glm::vec3 lo = mesh.positions[0], hi = mesh.positions[0];
    for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const glm::vec3 size = glm::max(hi - lo, glm::vec3(1e-12f));
    std::vector<std::pair<uint32_t, uint32_t>> keyed(n); // (Morton code, old index)
    for (size_t i = 0; i < n; ++i) {
        const glm::vec3 q = glm::min((mesh.positions[i] - lo) / size * 1024.0f, glm::vec3(1023.0f));
        keyed[i] = {spreadBits(uint32_t(q.x)) | spreadBits(uint32_t(q.y)) << 1 | spreadBits(uint32_t(q.z)) << 2,
                    uint32_t(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<uint32_t> newIndex(n);
    for (size_t k = 0; k < n; ++k) newIndex[keyed[k].second] = uint32_t(k);
    auto permute = [&](auto& values) {
        if (values.size() != n) return;
        std::remove_reference_t<decltype(values)> out(n);
        for (size_t k = 0; k < n; ++k) out[k] = values[keyed[k].second];
        values = std::move(out);
    };
    permute(mesh.positions);
    permute(mesh.normals);
    permute(mesh.uvs);
    permute(mesh.colors);
    std::vector<std::array<uint32_t, 3>> triangles(mesh.indices.size() / 3);
    for (size_t t = 0; t < triangles.size(); ++t)
        triangles[t] = {newIndex[mesh.indices[3 * t]], newIndex[mesh.indices[3 * t + 1]], newIndex[mesh.indices[3 * t + 2]]};
    std::stable_sort(triangles.begin(), triangles.end(), [](const auto& a, const auto& b) {
        return std::min({a[0], a[1], a[2]}) < std::min({b[0], b[1], b[2]});
    });
    for (size_t t = 0; t < triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) mesh.indices[3 * t + k] = triangles[t][k];
}

size_t splitDoubleSided(Mesh& mesh, float offset) {
    const size_t n = mesh.positions.size(), triangles = mesh.indices.size() / 3;
    for (size_t v = 0; v < n; ++v) {
        mesh.positions.push_back(mesh.positions[v] - offset * mesh.normals[v]);
        mesh.normals.push_back(-mesh.normals[v]);
    }
    if (!mesh.uvs.empty()) mesh.uvs.insert(mesh.uvs.end(), mesh.uvs.begin(), mesh.uvs.begin() + std::ptrdiff_t(n));
    if (!mesh.colors.empty())
        mesh.colors.insert(mesh.colors.end(), mesh.colors.begin(), mesh.colors.begin() + std::ptrdiff_t(n));
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
        mesh.indices.insert(mesh.indices.end(), {uint32_t(a + n), uint32_t(c + n), uint32_t(b + n)});
    }
    mesh.backSheet = true;
    return n;
}

Bounds Bounds::transformed(const glm::mat4& m) const {
    Bounds out;
    if (empty()) return out;
    for (int i = 0; i < 8; ++i) {
        glm::vec3 corner((i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z);
        out.extend(glm::vec3(m * glm::vec4(corner, 1.0f)));
    }
    return out;
}

bool isOutwardClosedSurface(const Mesh& mesh) {
    if (mesh.indices.empty()) return false;
    // Weld by exact position: glTF splits vertices at hard edges and seams, at the same coordinates.
    auto key = [](const glm::vec3& p) { return std::array<float, 3>{p.x, p.y, p.z}; };
    std::map<std::array<float, 3>, uint32_t> ids;
    std::vector<uint32_t> welded(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i)
        welded[i] = ids.emplace(key(mesh.positions[i]), uint32_t(ids.size())).first->second;
    // Each directed edge once, and its reverse once: the count of (a, b) must equal that of (b, a), and be 1.
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    double volume6 = 0.0; // six times the signed volume: the sum of det(a, b, c) over the triangles
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t v[3] = {welded[mesh.indices[t]], welded[mesh.indices[t + 1]], welded[mesh.indices[t + 2]]};
        if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) return false; // a degenerate triangle: not a clean solid
        for (int k = 0; k < 3; ++k)
            if (++edges[{v[k], v[(k + 1) % 3]}] > 1) return false;
        const glm::dvec3 a(mesh.positions[mesh.indices[t]]), b(mesh.positions[mesh.indices[t + 1]]),
            c(mesh.positions[mesh.indices[t + 2]]);
        volume6 += glm::dot(a, glm::cross(b, c));
    }
    for (const auto& [edge, count] : edges)
        if (!edges.count({edge.second, edge.first})) return false;
    return volume6 > 0.0;
}

void computeNormals(Mesh& mesh) {
    std::vector<glm::vec3> sum(mesh.positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        // The cross product's length is twice the triangle's area: summing it weights by area.
        glm::vec3 n = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
        sum[a] += n;
        sum[b] += n;
        sum[c] += n;
    }
    mesh.normals.resize(mesh.positions.size());
    for (size_t i = 0; i < sum.size(); ++i) {
        float len = glm::length(sum[i]);
        mesh.normals[i] = len > 0.0f ? sum[i] / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    mesh.normalsComputed = true;
}

glm::mat3 normalWorldFromObject(const glm::mat4& worldFromObject) {
    return glm::transpose(glm::inverse(glm::mat3(worldFromObject)));
}

void computeBounds(Mesh& mesh) {
    mesh.bounds = Bounds{};
    for (const glm::vec3& p : mesh.positions) mesh.bounds.extend(p);
}

const Object* Scene::findObject(std::string_view name) const {
    for (const Object& o : objects)
        if (o.name == name) return &o;
    return nullptr;
}

Bounds Scene::worldBounds() const {
    Bounds b;
    for (const Object& o : objects) b.extend(meshes[o.mesh].bounds.transformed(o.worldFromObject));
    return b;
}

size_t Scene::vertexCount() const {
    size_t n = 0;
    for (const Object& o : objects) n += meshes[o.mesh].positions.size();
    return n;
}

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const Object& o : objects) n += meshes[o.mesh].triangleCount();
    return n;
}

} // namespace vkprt
