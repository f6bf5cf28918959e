// src/scene/neighbours.cpp: welded surface points, their edge graph and its rings.
#include "scene/neighbours.h"

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace vkprt {

namespace {
struct PositionKey {
    uint32_t bits[3];
    bool operator==(const PositionKey& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
};
struct PositionHash {
    size_t operator()(const PositionKey& k) const {
        uint64_t h = 1469598103934665603ull;
        for (uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
        return size_t(h ^ (h >> 29));
    }
};
PositionKey keyOf(const glm::vec3& p) {
    PositionKey k;
    for (int i = 0; i < 3; ++i) {
        float f = p[i] + 0.0f; // -0 and +0 weld
        std::memcpy(&k.bits[i], &f, 4);
    }
    return k;
}
} // namespace

Neighbourhoods meshNeighbourhoods(const Mesh& mesh, uint32_t rings) {
    const uint32_t n = uint32_t(mesh.positions.size());
    // Welded points, numbered in order of first appearance; each point's vertices in a CSR list.
    std::vector<uint32_t> point(n);
    std::unordered_map<PositionKey, uint32_t, PositionHash> ids;
    ids.reserve(n);
    for (uint32_t v = 0; v < n; ++v) point[v] = ids.emplace(keyOf(mesh.positions[v]), uint32_t(ids.size())).first->second;
    const uint32_t points = uint32_t(ids.size());
    std::vector<uint32_t> pointStart(points + 1, 0), pointVertices(n);
    for (uint32_t v = 0; v < n; ++v) ++pointStart[point[v] + 1];
    for (uint32_t p = 0; p < points; ++p) pointStart[p + 1] += pointStart[p];
    {
        std::vector<uint32_t> fill(pointStart.begin(), pointStart.end() - 1);
        for (uint32_t v = 0; v < n; ++v) pointVertices[fill[point[v]]++] = v;
    }
    // The edge graph between points, deduplicated.
    std::vector<std::vector<uint32_t>> adjacent(points);
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = mesh.indices[t + e], b = mesh.indices[t + (e + 1) % 3];
            if (a >= n || b >= n || point[a] == point[b]) continue;
            adjacent[point[a]].push_back(point[b]);
            adjacent[point[b]].push_back(point[a]);
        }
    for (std::vector<uint32_t>& list : adjacent) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    // Per point, the points within `rings` edges (breadth first, with a visit stamp), then their vertices.
    Neighbourhoods out;
    out.offsets.assign(n + 1, 0);
    std::vector<std::vector<uint32_t>> near(points);
    std::vector<uint32_t> stamp(points, ~0u), frontier, next;
    for (uint32_t p = 0; p < points; ++p) {
        std::vector<uint32_t>& reached = near[p];
        reached.push_back(p);
        stamp[p] = p;
        frontier.assign(1, p);
        for (uint32_t r = 0; r < rings && !frontier.empty(); ++r) {
            next.clear();
            for (uint32_t q : frontier)
                for (uint32_t s : adjacent[q])
                    if (stamp[s] != p) {
                        stamp[s] = p;
                        next.push_back(s);
                        reached.push_back(s);
                    }
            frontier.swap(next);
        }
    }
    for (uint32_t v = 0; v < n; ++v) {
        uint32_t c = 0;
        for (uint32_t q : near[point[v]]) c += pointStart[q + 1] - pointStart[q];
        out.offsets[v + 1] = out.offsets[v] + c - 1; // not v itself
    }
    out.indices.resize(out.offsets[n]);
    for (uint32_t v = 0; v < n; ++v) {
        uint32_t* at = out.indices.data() + out.offsets[v];
        uint32_t* begin = at;
        for (uint32_t q : near[point[v]])
            for (uint32_t k = pointStart[q]; k < pointStart[q + 1]; ++k)
                if (pointVertices[k] != v) *at++ = pointVertices[k];
        std::sort(begin, at);
    }
    return out;
}

float normalWeight(const glm::vec3& a, const glm::vec3& b) {
    float d = std::max(glm::dot(a, b), 0.0f);
    d *= d;
    d *= d;
    return d * d;
}

} // namespace vkprt
