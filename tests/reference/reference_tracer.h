// tests/reference/reference_tracer.h: an independent reference for the shadowed-transfer bake, for tests and
// benchmarks only (never linked into vkprt). It traces the project's estimator (shaders/shared/transfer_types.h)
// with Embree's own ray-triangle intersection and BVH, over world-space triangles it builds itself, and shares
// none of the product's ray, box, traversal, frame, quaternion or SH code. What it does share is what defines
// the estimator's random numbers: the direction set b_j (transfer::baseDirections) and the per-vertex rotations
// Q_v (transfer::vertexRotation), so that it traces the same rays and its answers can be compared vertex by
// vertex, within the rays whose answer depends on rounding (grazing rays, triangle edges).
//
// Written from the documented definitions:
//  - vertex v of object o (global numbering: objects in Scene order, each object's mesh vertices in order):
//    world position p = M x, world normal n = normalize(M^-T n_object), ray origin p + epsilon n;
//  - the object's frame F (transfer::frameRotation's definition: M's columns normalised and orthogonalised in
//    x, y order, z = x cross y, both x and y negated when M mirrors); frame normal F^T n;
//  - sample j: s_j = Q_v b_j (frame), cosine c = (F^T n) . s_j, traced only when c > 0, world direction F s_j;
//  - the estimate after k samples: T_i = (4/k) sum_j<k [c > 0] c V_j Y_i(s_j), Y the real SH basis of
//    shaders/shared/sh_basis.h (Condon-Shortley phase, polar axis +z), evaluated here by its own recurrence in
//    double precision;
//  - the contact policy, contactPolicyBlocks() below;
//  - cut-outs (alphaMode MASK): a hit that blocks under the policy blocks only where the base colour's alpha
//    (texture alpha / 255 x baseColorFactor alpha) is at least the cutoff, at the nearest texel of mip 0 to the hit's
//    texture coordinates (interpolated in double from the hit point; the sampler's wrap modes), an Embree filter
//    written apart from the product's shaders/shared/alpha_mask.h. Loose and Tight count a hit within 1e-4 texel of
//    another texel as opaque when either (all) of them is.
// Rays whose answer depends on rounding: a vertex that lies exactly on the line where two surfaces meet sends
// rays that touch a triangle's edge at t = 0, and there the answer depends on how an intersection test rounds
// (and on whether it counts edges in). The reference marks such rays ambiguous: it traces each ray three times,
// against the triangles as they are, grown and shrunk by `kEdgeTolerance` of the scene's size, with the policy's
// limits (band, front face) loosened or tightened alike. A ray blocked by the tight version is blocked for
// certain, one the loose version lets through is free for certain, the rest are ambiguous, and comparisons allow
// for them term by term (Sums::slack).
// Front faces are counter-clockwise in object space; for an object whose transform mirrors (det M < 0) the
// world-space triangles are wound the other way round, as glTF says, so that the front face stays the one its
// normals face.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace vkprt::reference {

// The contact policy (its definition in shaders/shared/ray_intersect.h, rayHitsTriangle): a surface met at
// distance t along a ray that starts at the (offset) origin blocks it
//  - when t > band, from either side;
//  - within the contact band, -band <= t <= band, when the ray goes in through its front face (a surface that
//    touches the origin blocks what lies behind it);
//  - at 0 < t <= band through its back face when the origin lies behind the face's plane by more than
//    kContactInsideDepth band (the origin is inside a solid): `depthBehind` is t times the cosine between the unit
//    ray direction and the face's normal.
// band = 2 epsilon.
inline constexpr double kContactInsideDepth = 0.025; // 1/20 of the origin offset
inline bool contactPolicyBlocks(double t, bool entersFrontFace, double band, double depthBehind) {
    if (t > band) return true;
    if (entersFrontFace) return t >= -band;
    return t > 0.0 && depthBehind > kContactInsideDepth * band;
}
// The rule before the depth test (front faces only within the band): for measuring what the test changes.
inline bool frontOnlyPolicyBlocks(double t, bool entersFrontFace, double band) {
    if (t > band) return true;
    return t >= -band && entersFrontFace;
}

// The relative size (of the scene's bounding-box diagonal) by which Tolerance::Loose grows triangles and
// Tolerance::Tight shrinks them, and by which both move the band's limits.
inline constexpr double kEdgeTolerance = 1e-5;

// Real SH basis, flat index l(l+1)+m, Condon-Shortley phase, polar axis +z, phi from +x toward +y, orthonormal on
// the sphere: by the associated Legendre recurrence in double, for bands <= 8 (independent of sh_basis.h).
void shBasis(const glm::dvec3& direction, int bands, double* out);

// The object frame F of a world-from-object transform (see above).
glm::dmat3 frameOf(const glm::mat4& worldFromObject);

enum class Tolerance { Exact, Loose, Tight };

// Which hits block a ray (the filter applied to every hit Embree finds; t from the offset origin):
//  - Contact: the product's contact policy, contactPolicyBlocks;
//  - FrontOnly: the rule before its depth test, frontOnlyPolicyBlocks;
//  - Free: every hit at t > 0 blocks, from either side: no contact rule at all (what a plain tracer gives from
//    the offset origin, leaks at creases included): the measure of a rule's bias on authored meshes.
enum class Policy { Contact, FrontOnly, Free };

class Tracer {
public:
    explicit Tracer(const Scene& scene, Tolerance tolerance = Tolerance::Exact, Policy policy = Policy::Contact);
    ~Tracer();
    Tracer(const Tracer&) = delete;
    Tracer& operator=(const Tracer&) = delete;

    // Whether the ray origin + t direction, t >= -band, is blocked under contactPolicyBlocks; `hitObject`
    // (when blocked) the index of the object whose triangle blocked it. `direction` need not be unit length:
    // t is in its units. With `blockers`, the whole ray is traced and every object that blocks it is listed.
    // Thread-safe.
    bool occluded(const glm::dvec3& origin, const glm::dvec3& direction, double band, uint32_t* hitObject,
                  std::vector<uint32_t>* blockers = nullptr) const;

    // The nearest surface along origin + t direction, t > tMin >= -2 band (for analysis: no policy and no cut-out
    // applies): whether
    // there is one, its t, the cosine between the ray and the face's front normal (< 0: the ray enters the front
    // face), and its object and triangle.
    struct Hit {
        double t = 0.0, facing = 0.0;
        uint32_t object = 0, triangle = 0;
    };
    bool nearest(const glm::dvec3& origin, const glm::dvec3& direction, double band, Hit& hit, double tMin) const;

private:
    struct State;
    std::unique_ptr<State> s_;
};

struct Estimator {
    uint32_t samples = 256; // the length of the direction set (the bake's N)
    int bands = 3;
    uint32_t seed = 1;
    float epsilon = 0.0f;   // the ray-origin offset (transfer::Inputs::epsilon)
    bool ambiguity = true;  // also trace the loose and tight versions (3x the rays) and fill Sums::slack
    bool worldSpace = false; // SH of the world direction F s instead of s: transfer in world space, as the
                             // world-space export (transfer::exportNpy) should hold it
    unsigned threads = 2;    // 0: every core
    Policy policy = Policy::Contact;
};

// Per vertex and sample range: the unnormalised sums S_i = sum over samples [first, end) of [c > 0] c V Y_i(s)
// (frame-space SH), the samples' answers and the objects their rays hit.
struct Sums {
    int bands = 0;
    uint32_t first = 0, end = 0, vertexCount = 0;
    std::vector<double> sums;           // [vertex * bands^2 + i]
    std::vector<uint8_t> blocked;       // [vertex * (end - first) + (j - first)]: 1 traced and blocked, 0 not
    std::vector<uint8_t> traced;        // same layout: 1 when c > 0 (a ray was traced)
    std::vector<uint8_t> ambiguous;     // same layout: 1 when the ray's answer depends on rounding (see above)
    std::vector<double> slack;          // [vertex * bands^2 + i]: sum over the ambiguous samples of |c Y_i(s)|
    // [object][other]: the object's rays must have found the other (a ray surely blocked, by it alone; with
    // ambiguity off: any ray Embree found blocked by it), and: some ray of the object may be blocked by it.
    std::vector<std::vector<uint8_t>> sees;
    std::vector<std::vector<uint8_t>> mayHit;
    uint64_t rays = 0, ambiguousRays = 0;
    double seconds = 0.0; // tracing and summing, without building Embree's BVH (the benchmarks' yardstick)

    const double* vertex(uint32_t v) const { return &sums[size_t(v) * bands * bands]; }
    // The estimate after `k` samples from sums over [0, k): (4 / k) S; and its allowance for ambiguous rays.
    std::vector<double> estimate(uint32_t k) const;
    std::vector<double> allowance(uint32_t k) const;
};

// Traces samples [first, end) of every vertex of `scene` (on Estimator::threads threads).
Sums trace(const Scene& scene, const Estimator& estimator, uint32_t first, uint32_t end);

} // namespace vkprt::reference
