// src/bvh/traverse_cpu.cpp: the CPU traversal of the two-level BVH, the reference for the GPU's: the same box and
// triangle tests and the same world-to-object ray transform (shaders/shared/ray_intersect.h), the same visit
// order, the same alpha test on cut-outs (shared/alpha_mask.h). Any-hit (occluded) for shadow rays, closest hit for
// picking.
#include <algorithm>
#include <cmath>
#include <utility>

#include "bvh/bvh.h"
#include "core/check.h"
#include "shared/ray_intersect.h"

namespace vkprt::bvh {
namespace {

struct Ray {
    glm::vec3 o, d, invD;
    float tMin;
};

Ray makeRay(glm::vec3 o, glm::vec3 d, float tMin) { return {o, d, gpu::safeInverse(d), tMin}; }

// The instance's object-space ray; t keeps its meaning because d is not renormalised.
Ray toObject(const gpu::BvhInstance& instance, const Ray& world) {
    glm::vec3 o = gpu::transformPoint3x4(instance.objectFromWorld0, instance.objectFromWorld1,
                                         instance.objectFromWorld2, world.o);
    glm::vec3 d = gpu::transformVector3x4(instance.objectFromWorld0, instance.objectFromWorld1,
                                          instance.objectFromWorld2, world.d);
    return makeRay(o, d, world.tMin);
}

uint32_t bitsOf(float f) { return std::bit_cast<uint32_t>(f); }

// Walks one level from `root`. Each visit tests both children's boxes; a hit leaf goes to leaf(ref, count, tMax)
// at once (nearer child first), hit inner children go on the stack, the nearer one on top. The stack never holds
// more than the level's depth (one pending far child per level plus the near one), at most BVH_MAX_STACK.
// `leaf` returns true to stop (any hit) and may lower tMax (closest hit).
template <class LeafFn>
bool walk(const gpu::BvhNode* nodes, uint32_t root, const Ray& ray, float& tMax, LeafFn&& leaf) {
    uint32_t stack[BVH_MAX_STACK];
    uint32_t size = 0;
    stack[size++] = root;
    while (size > 0) {
        const gpu::BvhNode& node = nodes[stack[--size]];
        ChildSlot near = childA(node), far = childB(node);
        float nearT = gpu::rayBoxEntry(ray.o, ray.invD, near.lo, near.hi, -ray.tMin, tMax);
        float farT = gpu::rayBoxEntry(ray.o, ray.invD, far.lo, far.hi, -ray.tMin, tMax);
        if (farT < nearT) {
            std::swap(near, far);
            std::swap(nearT, farT);
        }
        if (!(nearT < tMax)) continue; // farT >= nearT: neither child is hit
        if (near.count && leaf(near.ref, near.count, tMax)) return true;
        if (farT < tMax) {             // tMax may have just dropped
            if (far.count) {
                if (leaf(far.ref, far.count, tMax)) return true;
            } else {
                stack[size++] = far.ref;
            }
        }
        if (!near.count) stack[size++] = near.ref;
    }
    return false;
}

// The instance's cut-out record, or kNoAlphaMask.
uint32_t alphaRecordOf(const gpu::BvhInstance& instance) {
    return bitsOf(instance.info.w) & BVH_INSTANCE_ALPHA_MASK ? bitsOf(instance.info.z) : kNoAlphaMask;
}

// Whether `t` blocks the ray: rayHitsTriangle, then on a cut-out the alpha test (a transparent texel lets it on).
bool blocks(const BvhScene& bvh, const gpu::BvhTriangle& t, const Ray& r, float tMax, uint32_t alphaRecord) {
    if (!gpu::rayHitsTriangle(r.o, r.d, glm::vec3(t.v0), glm::vec3(t.e1), glm::vec3(t.e2), r.tMin, tMax)) return false;
    return alphaRecord == kNoAlphaMask || alphaOpaque(bvh, alphaRecord, t, r.o, r.d);
}

bool anyTriangle(const BvhScene& bvh, uint32_t first, uint32_t count, const Ray& r, float tMax, uint32_t alphaRecord) {
    for (uint32_t i = first; i < first + count; ++i)
        if (blocks(bvh, bvh.triangles[i], r, tMax, alphaRecord)) return true;
    return false;
}

// The hit distance by division, in double (rayHitsTriangle has already said that the ray hits).
double exactDistance(const Ray& r, const gpu::BvhTriangle& t) {
    glm::dvec3 d(r.d), e1(t.e1), e2(t.e2), s = glm::dvec3(r.o) - glm::dvec3(t.v0);
    glm::dvec3 p = glm::cross(d, e2), q = glm::cross(s, e1);
    return glm::dot(e2, q) / glm::dot(e1, p);
}

struct Closest {
    double t = 0.0;
    RayHit hit;
    bool found = false;
};

// Tests a leaf's triangles against the ray's own (tMin, tMax), exactly as occluded() decides hits, and keeps the
// nearest by exact distance. Only the box culling distance `tCull` follows the nearest hit (rounded up): the
// division-free t can differ from the exact one by more than an ulp on grazing rays, so it must not decide order.
void nearestTriangle(const BvhScene& bvh, uint32_t first, uint32_t count, const Ray& r, float tMax, float& tCull,
                     uint32_t object, uint32_t alphaRecord, Closest& best) {
    for (uint32_t i = first; i < first + count; ++i) {
        const gpu::BvhTriangle& t = bvh.triangles[i];
        if (!blocks(bvh, t, r, tMax, alphaRecord)) continue;
        double exact = exactDistance(r, t);
        if (best.found && !(exact < best.t)) continue;
        best.t = exact;
        best.hit = {static_cast<float>(exact), object, bitsOf(t.v0.w)};
        best.found = true;
        tCull = std::min(tCull, std::nextafter(std::max(static_cast<float>(exact), 0.0f), kInf));
    }
}

} // namespace

bool occluded(const BvhScene& bvh, glm::vec3 originWorld, glm::vec3 directionWorld, float tMin, float tMax,
              uint32_t* hitObject, uint32_t selfObject) {
    PRT_ASSERT(tMin >= 0.0f, "tMin is the contact band, not negative (rayHitsTriangle)");
    if (bvh.tlasNodes.empty()) return false;
    Ray ray = makeRay(originWorld, directionWorld, tMin);
    float tLimit = tMax; // any-hit never lowers it
    return walk(bvh.tlasNodes.data(), 0, ray, tLimit, [&](uint32_t first, uint32_t count, float& t) {
        for (uint32_t i = first; i < first + count; ++i) {
            const gpu::BvhInstance& instance = bvh.instances[i];
            if (bitsOf(instance.info.y) == selfObject && (bitsOf(instance.info.w) & BVH_INSTANCE_CONVEX)) continue;
            Ray local = toObject(instance, ray);
            float tLocal = t;
            bool hit = walk(bvh.blasNodes.data(), bitsOf(instance.info.x), local, tLocal,
                            [&](uint32_t f, uint32_t c, float& tt) {
                                return anyTriangle(bvh, f, c, local, tt, alphaRecordOf(instance));
                            });
            if (hit) {
                if (hitObject) *hitObject = bitsOf(instance.info.y);
                return true;
            }
        }
        return false;
    });
}

std::optional<RayHit> closestHit(const BvhScene& bvh, glm::vec3 originWorld, glm::vec3 directionWorld, float tMin,
                                 float tMax) {
    PRT_ASSERT(tMin >= 0.0f, "tMin is the contact band, not negative (rayHitsTriangle)");
    if (bvh.tlasNodes.empty()) return std::nullopt;
    Ray ray = makeRay(originWorld, directionWorld, tMin);
    Closest best;
    float tCull = tMax; // boxes entered beyond the nearest exact hit so far are skipped
    walk(bvh.tlasNodes.data(), 0, ray, tCull, [&](uint32_t first, uint32_t count, float& t) {
        for (uint32_t i = first; i < first + count; ++i) {
            const gpu::BvhInstance& instance = bvh.instances[i];
            Ray local = toObject(instance, ray);
            uint32_t object = bitsOf(instance.info.y);
            walk(bvh.blasNodes.data(), bitsOf(instance.info.x), local, t, [&](uint32_t f, uint32_t c, float& tt) {
                nearestTriangle(bvh, f, c, local, tMax, tt, object, alphaRecordOf(instance), best);
                return false;
            });
        }
        return false;
    });
    if (!best.found) return std::nullopt;
    return best.hit;
}

} // namespace vkprt::bvh
