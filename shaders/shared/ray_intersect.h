// shaders/shared/ray_intersect.h: ray-box and ray-triangle tests shared by the GPU traversal and the CPU one.
// The triangle test decides hits with multiplications, additions and comparisons only, each declared
// `precise` in GLSL (no fused multiply-add) and compiled without contraction in C++: IEEE rounds these
// identically everywhere, so the CPU reference and any Vulkan device agree on every hit, bit for bit. The slab
// test uses a reciprocal (not correctly rounded on GPUs); padded boxes absorb that (bvh_types.h).
#ifndef PRT_RAY_INTERSECT_H
#define PRT_RAY_INTERSECT_H
#include "shared/prelude.h"

#ifdef __cplusplus
#define PRT_PRECISE
#else
#define PRT_PRECISE precise
#endif

PRT_NAMESPACE_BEGIN

// Component-wise reciprocal with zero components replaced by a tiny value of the same sign, so that the slab
// test never computes 0 * inf.
PRT_FN vec3 safeInverse(vec3 d) {
    float tiny = 1e-30f;
    vec3 s = vec3(abs(d.x) < tiny ? (d.x < 0.0f ? -tiny : tiny) : d.x,
                  abs(d.y) < tiny ? (d.y < 0.0f ? -tiny : tiny) : d.y,
                  abs(d.z) < tiny ? (d.z < 0.0f ? -tiny : tiny) : d.z);
    return vec3(1.0f / s.x, 1.0f / s.y, 1.0f / s.z);
}

// Entry distance of the ray o + t d, t in [tMin, tMax], into the box, or a value > tMax when it misses.
// tMin may be negative: rays look a contact band behind their origin (see rayHitsTriangle).
PRT_FN float rayBoxEntry(vec3 o, vec3 invD, vec3 bMin, vec3 bMax, float tMin, float tMax) {
    vec3 t0 = (bMin - o) * invD;
    vec3 t1 = (bMax - o) * invD;
    vec3 tNear = min(t0, t1), tFar = max(t0, t1);
    float enter = max(max(tNear.x, tNear.y), max(tNear.z, tMin));
    float leave = min(min(tFar.x, tFar.y), min(tFar.z, tMax));
    return enter <= leave ? enter : tMax + 1.0f;
}

// The depth, as a fraction of the contact band, by which a ray's origin must lie behind a face's plane for that
// face to block from behind within the band (rayHitsTriangle): 1/20 of the origin offset (the band is twice it).
// Far above float rounding (an origin on the plane lies within about 1e-3 of the offset of it), far below any
// surface's thickness.
#define CONTACT_INSIDE_DEPTH 0.025f

// Moeller-Trumbore without division: true when o + t d hits the triangle (v0, v0 + e1, v0 + e2)
//  - at tContact < t < tMax, from either side (surfaces are thin two-sided occluders), or
//  - at -tContact <= t <= tContact through its front (counter-clockwise) face: a surface that touches the
//    ray's origin blocks what lies behind it. Where a wall stands on a floor, the floor's vertices along the wall
//    then see the room but not through the wall, and the wall's vertices along the floor do not see through the
//    floor (without it, rays that start on the other surface's plane meet it at t = 0 and slip through, and the
//    crease shows as a bright line), or
//  - at 0 < t <= tContact through its back face when the origin lies behind the face's plane by more than
//    CONTACT_INSIDE_DEPTH tContact (t times the cosine between d and the face's normal, for a unit d; in an
//    instance's object space t |d| cos over |d|, which is the world depth for rigid and uniformly scaled
//    instances): the origin is inside a solid, as at a shelf's edge vertex whose averaged normal leans into the
//    side panel it is set in, and its rays out through the panel's faces are blocked. An origin on the plane
//    (the floor's along the wall, leaving toward the room) is not behind it, and its rays go on.
// Scaled by det instead of divided: u' = u det, v' = v det, t' = t det. det > 0 when d enters the front face;
// then |det| = |d| |e1 x e2| cos, so the depth test is t'^2 > (CONTACT_INSIDE_DEPTH tContact)^2 |d|^2 |e1 x e2|^2.
PRT_FN bool rayHitsTriangle(vec3 o, vec3 d, vec3 v0, vec3 e1, vec3 e2, float tContact, float tMax) {
    PRT_PRECISE vec3 p = vec3(d.y * e2.z - d.z * e2.y, d.z * e2.x - d.x * e2.z, d.x * e2.y - d.y * e2.x);
    PRT_PRECISE float det = e1.x * p.x + e1.y * p.y + e1.z * p.z;
    if (det == 0.0f) return false; // parallel
    PRT_PRECISE float sign = det < 0.0f ? -1.0f : 1.0f;
    PRT_PRECISE float absDet = det * sign;
    PRT_PRECISE vec3 s = o - v0;
    PRT_PRECISE float u = (s.x * p.x + s.y * p.y + s.z * p.z) * sign;
    if (u < 0.0f || u > absDet) return false;
    PRT_PRECISE vec3 q = vec3(s.y * e1.z - s.z * e1.y, s.z * e1.x - s.x * e1.z, s.x * e1.y - s.y * e1.x);
    PRT_PRECISE float v = (d.x * q.x + d.y * q.y + d.z * q.z) * sign;
    if (v < 0.0f || u + v > absDet) return false;
    PRT_PRECISE float t = (e2.x * q.x + e2.y * q.y + e2.z * q.z) * sign;
    PRT_PRECISE float band = tContact * absDet;
    if (!(t < tMax * absDet)) return false;
    if (t > band || (det > 0.0f && t >= -band)) return true;
    if (!(det < 0.0f && t > 0.0f)) return false;
    PRT_PRECISE vec3 n = vec3(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
    PRT_PRECISE float depth = CONTACT_INSIDE_DEPTH * tContact;
    PRT_PRECISE float limit = depth * depth * (d.x * d.x + d.y * d.y + d.z * d.z) * (n.x * n.x + n.y * n.y + n.z * n.z);
    return t * t > limit;
}

// World space -> an instance's object space: p' = M p (+ translation) for the 3x4 matrix with rows r0, r1, r2
// (BvhInstance::objectFromWorld*). The multiply-adds run left to right, ((x + y) + z) + w, each `precise`, so the
// CPU traversal and every Vulkan device compute the same object-space ray bit for bit and so agree on every hit.
// Directions are transformed without renormalising: t means the same point in both spaces.
PRT_FN vec3 transformPoint3x4(vec4 r0, vec4 r1, vec4 r2, vec3 p) {
    PRT_PRECISE float x = r0.x * p.x + r0.y * p.y + r0.z * p.z + r0.w;
    PRT_PRECISE float y = r1.x * p.x + r1.y * p.y + r1.z * p.z + r1.w;
    PRT_PRECISE float z = r2.x * p.x + r2.y * p.y + r2.z * p.z + r2.w;
    return vec3(x, y, z);
}

PRT_FN vec3 transformVector3x4(vec4 r0, vec4 r1, vec4 r2, vec3 v) {
    PRT_PRECISE float x = r0.x * v.x + r0.y * v.y + r0.z * v.z;
    PRT_PRECISE float y = r1.x * v.x + r1.y * v.y + r1.z * v.z;
    PRT_PRECISE float z = r2.x * v.x + r2.y * v.y + r2.z * v.z;
    return vec3(x, y, z);
}

PRT_NAMESPACE_END
#endif
