// src/bvh/tlas_build.cpp: the top level: one world-space box per Scene::Object (its BLAS bounds' eight corners
// under worldFromObject), a binned-SAH tree over them (buildNodes in blas_build.cpp) and the BvhInstance records
// in leaf order. Cheap enough to run every frame that objects move: bottom levels are left alone.
#include <bit>
#include <chrono>
#include <cmath>

#include "bvh/bvh.h"
#include "core/check.h"

namespace vkprt::bvh {
namespace {

bool isFinite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The world box of `object`: its BLAS bounds under worldFromObject, in double, as centre +- |M| halfExtent (the
// box of the eight transformed corners; Arvo, Graphics Gems 1990). An object whose mesh has no triangles gets the
// point at its origin (its BLAS root has two absent children, so it is never hit).
BuildPrimitive instancePrimitive(const Object& object, const BlasInfo& blas, uint32_t index) {
    const glm::mat4& m = object.worldFromObject;
    Bounds b = blas.bounds.empty() ? Bounds{glm::vec3(0.0f), glm::vec3(0.0f)} : blas.bounds;
    glm::dvec3 center = 0.5 * (glm::dvec3(b.min) + glm::dvec3(b.max));
    glm::dvec3 half = 0.5 * (glm::dvec3(b.max) - glm::dvec3(b.min));
    glm::dvec3 worldCenter(m[3]), worldHalf(0.0);
    for (int c = 0; c < 3; ++c) { // column c of the 3x3 part
        glm::dvec3 column(m[c]);
        worldCenter += column * center[c];
        worldHalf += glm::abs(column) * half[c];
    }
    glm::vec3 lo(worldCenter - worldHalf), hi(worldCenter + worldHalf);
    PRT_ASSERT(isFinite(lo) && isFinite(hi), "non-finite world bounds for object " + object.name);
    return {glm::vec4(lo, 0.0f), glm::vec4(hi, 0.0f), 0.5f * (lo + hi), index};
}

gpu::BvhInstance makeInstance(const Object& object, const BlasInfo& blas, uint32_t objectIndex, uint32_t alphaRecord) {
    std::array<glm::vec4, 3> rows = objectFromWorldRows(object.worldFromObject);
    gpu::BvhInstance instance;
    instance.objectFromWorld0 = rows[0];
    instance.objectFromWorld1 = rows[1];
    instance.objectFromWorld2 = rows[2];
    const bool masked = alphaRecord != kNoAlphaMask;
    const uint32_t flags = (blas.convex ? BVH_INSTANCE_CONVEX : 0u) | (masked ? BVH_INSTANCE_ALPHA_MASK : 0u);
    instance.info = glm::vec4(std::bit_cast<float>(blas.rootNode), std::bit_cast<float>(objectIndex),
                              std::bit_cast<float>(masked ? alphaRecord : 0u), std::bit_cast<float>(flags));
    return instance;
}

float maxAbsCoordinate(glm::vec3 lo, glm::vec3 hi) {
    glm::vec3 m = glm::max(glm::abs(lo), glm::abs(hi));
    return std::max(m.x, std::max(m.y, m.z));
}

} // namespace

std::array<glm::vec4, 3> objectFromWorldRows(const glm::mat4& worldFromObject) {
    // Affine inverse: [A t]^-1 = [A^-1, -A^-1 t], with A^-1's rows the cross products of A's columns over det A.
    const glm::mat4& m = worldFromObject; // m[column][row]
    double a[3][3], t[3], inv[3][3];
    for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) a[c][r] = m[c][r];
        t[c] = m[3][c];
    }
    for (int i = 0; i < 3; ++i) { // row i of the adjugate = column (i + 1) x column (i + 2)
        const double *u = a[(i + 1) % 3], *v = a[(i + 2) % 3];
        inv[i][0] = u[1] * v[2] - u[2] * v[1];
        inv[i][1] = u[2] * v[0] - u[0] * v[2];
        inv[i][2] = u[0] * v[1] - u[1] * v[0];
    }
    double det = a[0][0] * inv[0][0] + a[0][1] * inv[0][1] + a[0][2] * inv[0][2];
    std::array<glm::vec4, 3> rows{glm::vec4(0.0f), glm::vec4(0.0f), glm::vec4(0.0f)};
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return rows;
    for (int r = 0; r < 3; ++r) {
        double x = inv[r][0] / det, y = inv[r][1] / det, z = inv[r][2] / det;
        rows[r] = glm::vec4(float(x), float(y), float(z), float(-(x * t[0] + y * t[1] + z * t[2])));
    }
    return rows;
}

void rebuildTopLevel(BvhScene& bvh, const Scene& scene) {
    using Clock = std::chrono::steady_clock;
    auto start = Clock::now();
    PRT_ASSERT(bvh.blases.size() == scene.meshes.size(), "rebuildTopLevel: the scene's meshes changed");
    uint32_t n = static_cast<uint32_t>(scene.objects.size());
    std::vector<BuildPrimitive> prims(n);
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (uint32_t i = 0; i < n; ++i) {
        const Object& object = scene.objects[i];
        PRT_ASSERT(object.mesh < bvh.blases.size(), "object " + object.name + " names a mesh that does not exist");
        prims[i] = instancePrimitive(object, bvh.blases[object.mesh], i);
        lo = glm::min(lo, glm::vec3(prims[i].lo));
        hi = glm::max(hi, glm::vec3(prims[i].hi));
    }
    // The same formula as boxPadding(scene), on the instance boxes just computed.
    bvh.padding = n ? kBoxPaddingRelative * std::max(glm::length(hi - lo), maxAbsCoordinate(lo, hi)) : 0.0f;
    const BuildOptions& o = bvh.options;
    SahParams params{o.tlasBins, o.maxLeafInstances, o.maxDepth, o.tlasBinAllAxes, o.traversalCost, o.instanceCost};
    bvh.tlasNodes.clear();
    TreeInfo tree = buildNodes(prims, params, bvh.padding, 0, bvh.tlasNodes);
    bvh.instances.resize(n);
    for (uint32_t k = 0; k < n; ++k) {
        const Object& object = scene.objects[prims[k].index];
        const uint32_t i = prims[k].index;
        const uint32_t record = i < bvh.alphaRecords.size() ? bvh.alphaRecords[i] : kNoAlphaMask;
        bvh.instances[k] = makeInstance(object, bvh.blases[object.mesh], prims[k].index, record);
    }
    bvh.tlasDepth = tree.depth;
    bvh.stats.tlasNodeCount = tree.nodeCount;
    bvh.stats.tlasLeafCount = tree.leafCount;
    bvh.stats.tlasSahCost = tree.sahCost;
    bvh.stats.tlasForcedMedianSplits = tree.forcedMedianSplits;
    bvh.stats.tlasSeconds = std::chrono::duration<double>(Clock::now() - start).count();
}

} // namespace vkprt::bvh
