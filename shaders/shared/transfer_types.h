// shaders/shared/transfer_types.h: the records the shadowed-transfer bake reads and writes, on the GPU
// (compute/transfer_batch.comp) and in the CPU reference (src/transfer/transfer_cpu.cpp), and the estimator
// they share. Conventions:
//  - Transfer of vertex p with unit normal N: T_i = (1/pi) * integral of max(N.s, 0) V(s) Y_i(s) ds, V(s) = 1
//    when the ray from p toward s escapes the scene (every object, its own included). Unoccluded under
//    constant radiance 1 (L_0 = 2 sqrt(pi)), sum L_i T_i = 1.
//  - T lives in the object's frame: world directions turned by the inverse of the rotation part of
//    worldFromObject (for rigid transforms: object space). Lighting is rotated into that frame to shade.
//  - Estimator: N directions s_j = Q_v b_j, b_j a fixed progressive low-discrepancy sphere set (every prefix
//    well spread), Q_v a uniformly random rotation (seeded), so each s_j is uniform on the sphere and the
//    estimate T_i = (4/N) sum_j max(N.s_j, 0) V(s_j) Y_i(s_j) is unbiased for any prefix of the set.
//    Q_v is shared by TRANSFER_ROTATION_CHUNK consecutive vertices of an object (transfer::vertexRotation):
//    each vertex's estimate keeps its distribution (unbiased, the same variance), but neighbours trace the
//    same directions from nearby origins, so the lanes of a subgroup walk mostly the same BVH nodes. On
//    lavapipe, whose 8 lanes run in lockstep, that traces 1.4x the rays per second of one rotation per vertex.
//    Neighbours' errors are then alike: the noise of a coarse estimate comes in chunks, not speckles.
//    Directions below the horizon count as samples but are not traced.
//  - The direction set (transfer::baseDirections): the N-point spherical Fibonacci set in a greedy-energy order,
//    so that the whole set has a Fibonacci set's noise and every prefix is well spread. After k < N samples the
//    estimate is (4/k) times the sum over the first k of the N-point set (which is not the k-point set).
//  - Ray origin: the vertex's world position moved along its world normal by a scene-relative epsilon
//    (Inputs::epsilon = 1e-4 of the scene's world-space diagonal); t from 0 to infinity, with a contact band
//    of 2 epsilon in which front faces block and back faces block only an origin that lies behind their plane
//    (inside a solid) by more than 1/20 epsilon (rayHitsTriangle, ray_intersect.h): surfaces that touch the
//    vertex, such as the floor under a wall's bottom row, block only what lies behind them, and an edge vertex
//    set into another part does not see out through that part.
#ifndef PRT_TRANSFER_TYPES_H
#define PRT_TRANSFER_TYPES_H
#include "shared/prelude.h"
#include "shared/ray_intersect.h"

#define TRANSFER_THREADS 64      // invocations per workgroup of transfer_batch.comp: one vertex each
#define TRANSFER_ROTATION_CHUNK 8 // consecutive vertices of an object that share their random rotation; jobs
                                  // start at multiples of it (a subgroup then covers whole chunks)
#define TRANSFER_RAY_COUNTERS 64 // 32-bit traced-ray counters, summed on the host (64 x 2^32 rays)
#define TRANSFER_BUDGET_FLAG TRANSFER_RAY_COUNTERS // counter slot set to 1 when an invocation ran out of loop budget

PRT_NAMESPACE_BEGIN

struct TransferVertex {
    vec4 origin;   // xyz: ray origin in world space (already offset); w: the object index (uint bits)
    vec4 normal;   // xyz: unit normal in the object's frame; w: unused
    vec4 rotation; // the vertex's random rotation Q_v as a unit quaternion (x, y, z, w)
};

struct TransferObject {
    vec4 worldFromFrame0; // rows of the rotation taking frame directions to world directions (w unused)
    vec4 worldFromFrame1;
    vec4 worldFromFrame2;
    uvec4 info;           // x: first global vertex, y: vertex count, z, w: unused
};

// Which rays a job traces. Every vertex keeps, per sample, whether its ray was blocked and whether its own
// object blocked it (TransferPass's bit buffer); an update retraces only the rays whose answer may have
// changed and takes the others from the bits, so that its estimate equals a full recompute's exactly:
//  - TRANSFER_TRACE_ALL: every ray (a bake, a deformed object, bits not to be trusted);
//  - TRANSFER_TRACE_BOX: of the rays that were blocked, those that enter the job's old box (around where
//    everything that moved since the bits were written was, when they were written: a blocked ray that misses
//    it was blocked by something that has not moved); of those that escaped, those that enter its new box
//    (around where the moved things are now: an escaped ray that misses it still escapes);
//  - TRANSFER_TRACE_UNLESS_SELF: every ray but those its own object blocked (an object that moved rigidly
//    still shadows itself alike, in its own frame; rays it does not block are traced again).
// ALL restarts the vertex's sums at sample 0 and adds every unblocked sample. The other two modes keep the
// sums of all the samples (those of the configuration the bits describe) and add only the changes: a
// retraced sample whose answer flipped adds or removes its term, the rest cost no SH evaluation at all.
// Their estimate after k of N samples is S + (N/k) D, D the change over the k samples so far: unbiased, and
// after the last sample exactly the sums a full bake adds up (to float rounding).
#define TRANSFER_TRACE_ALL 0u
#define TRANSFER_TRACE_BOX 1u
#define TRANSFER_TRACE_UNLESS_SELF 2u

// One workgroup's work: up to TRANSFER_THREADS consecutive global vertices, samples [firstSample, sampleEnd).
// A dispatch takes a list of them (any mix of vertex and sample ranges and modes), so that one frame's
// batches, however scattered, run as one dispatch.
struct TransferJob {
    uint firstVertex;
    uint vertexCount;   // 1 .. TRANSFER_THREADS
    uint firstSample;   // 0 restarts the vertex's running sums
    uint sampleEnd;     // one past the last sample; the estimate written uses sampleEnd samples
    uint mode;          // TRANSFER_TRACE_*
    uint pad0, pad1, pad2;
    vec4 oldMin;        // TRANSFER_TRACE_BOX: the world boxes (xyz), old and new; empty: bvh.h's absent box
    vec4 oldMax;
    vec4 newMin;
    vec4 newMax;
};

struct TransferParams {
    uint jobBase;         // the dispatch's jobs are jobs[jobBase + workgroup]
    uint outputBase;      // the estimates go to output record outputBase + vertex
    uint firstSample;     // with sampleEnd != 0: every job's sample range instead of its own
    uint sampleEnd;
    uint bands;           // SH bands (bands^2 coefficients per vertex)
    uint objectCount;
    uint visibilityWords; // uints per object in the visibility bitset: ceil(objectCount / 32)
    uint tlasRoot;
    uint sentinel;        // always 2: the trip count of the loop that detects lavapipe's loop budget running out
    float contact;        // rayHitsTriangle's contact band: 2 epsilon
    uint bitWords;        // uints per vertex and kind in the bit buffer: ceil(samples / 32); 0: none kept
                          // (an offline bake's pass: TRANSFER_TRACE_ALL jobs only)
    uint samples;         // the full count per vertex
    uint instanceTexel;   // where the instances begin in the BVH array (bvh_types.h), in texels
    uint triangleTexel;   // where the triangles begin
    uint pad0, pad1;
};

// q v q^-1 for a unit quaternion, by multiplications and additions only (precise in GLSL).
PRT_FN vec3 rotateByQuaternion(vec4 q, vec3 v) {
    PRT_PRECISE vec3 t = vec3(2.0f * (q.y * v.z - q.z * v.y), 2.0f * (q.z * v.x - q.x * v.z),
                              2.0f * (q.x * v.y - q.y * v.x));
    PRT_PRECISE vec3 r = vec3(v.x + q.w * t.x + (q.y * t.z - q.z * t.y), v.y + q.w * t.y + (q.z * t.x - q.x * t.z),
                              v.z + q.w * t.z + (q.x * t.y - q.y * t.x));
    return r;
}

PRT_FN vec3 rotateByRows(vec4 r0, vec4 r1, vec4 r2, vec3 v) {
    PRT_PRECISE vec3 r = vec3(r0.x * v.x + r0.y * v.y + r0.z * v.z, r1.x * v.x + r1.y * v.y + r1.z * v.z,
                              r2.x * v.x + r2.y * v.y + r2.z * v.z);
    return r;
}

PRT_FN float preciseDot(vec3 a, vec3 b) {
    PRT_PRECISE float r = a.x * b.x + a.y * b.y + a.z * b.z;
    return r;
}

// Sample j of a vertex's estimator, from the base direction b_j: the direction s = Q_v b_j in the object's frame,
// c = N.s (above the horizon, c > 0, the sample adds c Y_i(s) when its ray escapes; below it adds nothing and is
// not traced) and the ray's direction d in world space. The one definition: the CPU reference
// (src/transfer/transfer_cpu.cpp) and compute/transfer_batch.comp both take their samples from it.
struct TransferSample {
    vec3 s;
    float c;
    vec3 d;
};
PRT_FN TransferSample transferSample(TransferVertex tv, TransferObject to, vec3 b) {
    TransferSample r;
    r.s = rotateByQuaternion(tv.rotation, b);
    r.c = preciseDot(vec3(tv.normal), r.s);
    r.d = rotateByRows(to.worldFromFrame0, to.worldFromFrame1, to.worldFromFrame2, r.s);
    return r;
}

// The weight of each sample in the estimate after k of them: T_i = (4/k) sum of c Y_i(s) over the escaping rays
// above the horizon (the uniform sphere density 1/(4 pi), times the transfer integral's 1/pi).
PRT_FN float transferWeight(uint k) { return 4.0f / float(k); }

PRT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(vkprt::gpu::TransferVertex) == 48);
static_assert(sizeof(vkprt::gpu::TransferObject) == 64);
static_assert(sizeof(vkprt::gpu::TransferParams) == 64);
static_assert(sizeof(vkprt::gpu::TransferJob) == 96);
#endif
#endif
