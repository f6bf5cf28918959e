#version 460
// transfer_batch.comp: one batch of the shadowed-transfer bake (estimator: shaders/shared/transfer_types.h).
// One workgroup per job (TransferJob: up to 64 consecutive vertices and a sample range), one invocation per
// vertex, samples [firstSample, sampleEnd) of its direction sequence: occlusion rays through the two-level BVH
// (shaders/shared/bvh_types.h) with any-hit early exit, SH accumulation of the unoccluded ones. Adds to the
// running sums and writes the estimate after sampleEnd samples into the output records, so that jobs over
// successive sample ranges refine the transfer progressively (the host copies outputs to the shown transfer).
// lavapipe (llvmpipe) lets one shader invocation take only 65535 loop back-edges in all, then silently
// leaves every loop: the sentinel loop at the end detects that (it cannot run twice once the budget is
// spent) and raises TRANSFER_BUDGET_FLAG, and the host re-runs with fewer samples per dispatch.
#extension GL_GOOGLE_include_directive : require
#include "shared/bvh_types.h"
#include "shared/sh_basis.h"
#include "shared/transfer_types.h"

layout(local_size_x = TRANSFER_THREADS) in;
layout(constant_id = 0) const int BANDS = 5;
layout(constant_id = 1) const bool HALF_OUTPUT = false;
const int COEFFS = BANDS * BANDS;
const int STRIDE = (COEFFS + 3) / 4 * 4; // coefficients per vertex in the shown-transfer buffer

layout(set = 0, binding = 0) uniform samplerBuffer bvh; // nodes of both levels, instances, triangles (bvh_types.h)
layout(set = 0, binding = 4, std430) readonly buffer Directions { vec4 directions[]; }; // plain loads: cheaper than
                                                                                        // texel fetches per sample
layout(set = 0, binding = 5, std430) readonly buffer Vertices { TransferVertex vertices[]; };
layout(set = 0, binding = 6, std430) readonly buffer Objects { TransferObject objects[]; };
// [vertex * 2 COEFFS + i]: the running sums; + COEFFS: the change since sample 0 (update modes)
layout(set = 0, binding = 7, std430) buffer Sums { float sums[]; };
layout(set = 0, binding = 8, std430) writeonly buffer Output { float outputs[]; }; // [record * STRIDE + i]
layout(set = 0, binding = 9, std430) writeonly buffer OutputHalf { uint outputsHalf[]; }; // fp16 pairs
layout(set = 0, binding = 10, std430) buffer Visibility { uint visibility[]; };
layout(set = 0, binding = 11, std430) buffer Counters { uint counters[TRANSFER_RAY_COUNTERS + 1]; };
layout(set = 0, binding = 12, std430) readonly buffer Jobs { TransferJob jobs[]; };
// Per vertex: bitWords words of "blocked" bits, then bitWords of "blocked by its own object", bit j % 32 of
// word j / 32 for sample j (see TRANSFER_TRACE_* in transfer_types.h).
layout(set = 0, binding = 13, std430) buffer Bits { uint bits[]; };
layout(set = 0, binding = 14, std430) buffer JobRays { uint jobRays[]; }; // [jobBase + workgroup]: rays traced
layout(push_constant) uniform Push { TransferParams params; };

const float kInf = 1.0 / 0.0; // +inf (glslang folds it)

// Any hit in the whole scene; `hitObject` names the object whose triangle stopped the ray.
// One loop walks both levels. lavapipe (gallivm) runs every branch of the loop body for every lane, taken or
// not, and pays for every assignment in every branch, so each pass is one straight run: it fetches
// BVH_FETCH_TEXELS texels from one address, does each kind's step on them (test one triangle, enter one
// instance, visit one node: both children's boxes), keeps what the kind in hand asks for with selects, writes
// every variable once, and pops the stack in the same pass when nothing is left in hand (leaving an instance on
// the way), so that every pass does a step. Measured on the default scene against one fetch per kind and a pass
// for each pop: 2x the rays per second (with the shared rotations of transfer_types.h). Stack entries and `cur`
// are inner nodes or leaves (LEAF_BIT, count in bits 28-30, first primitive below); entering an instance
// remembers the stack depth at which its bottom level ends. The order of the visits (nearer child first, a
// leaf's primitives in order) is the CPU traversal's, so both name the same blocker (src/bvh/traverse_cpu.cpp).
// (A 4-wide BVH with quantised boxes, fetched in the same 4 texels, halves the visits but was no faster: its
// four-box step costs every pass what the halved visits save.)
const uint NONE = 0xFFFFFFFFu;
const uint LEAF_BIT = 0x80000000u;

uint childEntry(vec4 lo, vec4 hi) {
    uint ref = floatBitsToUint(lo.w), count = floatBitsToUint(hi.w);
    return count == 0u ? ref : LEAF_BIT | (count << 28) | ref;
}

bool occluded(vec3 oWorld, vec3 dWorld, uint selfObject, out uint hitObject) {
    hitObject = 0u;
    vec3 invDWorld = safeInverse(dWorld);
    vec3 oLocal = oWorld, dLocal = dWorld, invDLocal = invDWorld; // the ray in the current instance's space
    uint stack[2 * BVH_MAX_STACK + 1]; // both levels (+1: every pass writes the slot above the top); a fixed
                                       // size: lavapipe handles arrays sized by specialization constants far
                                       // more slowly (measured 2x)
    int sp = 0, blasBase = -1; // blasBase >= 0 while inside an instance
    uint cur = params.tlasRoot; // in hand: an inner node, or a leaf entry (the primitives not yet tested)
    while (true) {
        bool inBlas = blasBase >= 0, leaf = (cur & LEAF_BIT) != 0u;
        uint first = cur & 0x0FFFFFFFu, count = (cur >> 28) & 7u;
        uint at = !leaf ? cur * BVH_NODE_TEXELS
                : inBlas ? params.triangleTexel + first * BVH_TRIANGLE_TEXELS
                         : params.instanceTexel + first * BVH_INSTANCE_TEXELS;
        vec4 t0 = texelFetch(bvh, int(at)), t1 = texelFetch(bvh, int(at + 1u));
        vec4 t2 = texelFetch(bvh, int(at + 2u)), t3 = texelFetch(bvh, int(at + 3u));
        vec3 o = inBlas ? oLocal : oWorld, d = inBlas ? dLocal : dWorld, invD = inBlas ? invDLocal : invDWorld;
        // A triangle.
        if (leaf && inBlas && rayHitsTriangle(o, d, t0.xyz, t1.xyz, t2.xyz, params.contact, kInf)) return true;
        uint rest = count > 1u ? LEAF_BIT | ((count - 1u) << 28) | (first + 1u) : NONE;
        // An instance: the ray goes into its object space, the rest of its leaf waits.
        uvec4 info = floatBitsToUint(t3);
        bool enter = leaf && !inBlas && !(info.y == selfObject && (info.w & BVH_INSTANCE_CONVEX) != 0u);
        if (enter) {
            oLocal = transformPoint3x4(t0, t1, t2, oWorld);
            dLocal = transformVector3x4(t0, t1, t2, dWorld);
            invDLocal = safeInverse(dLocal);
            hitObject = info.y;
        }
        // A node: both children's boxes, the nearer hit one next, the other on the stack.
        float tA = rayBoxEntry(o, invD, t0.xyz, t1.xyz, -params.contact, kInf);
        float tB = rayBoxEntry(o, invD, t2.xyz, t3.xyz, -params.contact, kInf);
        bool aFirst = tA <= tB;
        uint near = childEntry(aFirst ? t0 : t2, aFirst ? t1 : t3), far = childEntry(aFirst ? t2 : t0, aFirst ? t3 : t1);
        bool both = tA < kInf && tB < kInf;
        // What goes on the stack (a node's farther hit child, or the rest of the leaf of an instance entered) and
        // what is next. Every variable is written once per pass: lavapipe pays for each assignment in every branch.
        stack[sp] = leaf ? rest : far;
        sp += leaf ? (enter && rest != NONE ? 1 : 0) : (both ? 1 : 0);
        blasBase = enter ? sp : blasBase;
        uint next = leaf ? (enter ? info.x : rest) : (min(tA, tB) < kInf ? near : NONE);
        // Nothing in hand: the next stack entry, leaving the instance first when its bottom level is done.
        bool pop = next == NONE;
        blasBase = pop && sp == blasBase ? -1 : blasBase;
        if (pop && sp == 0) return false;
        uint popped = stack[max(sp - 1, 0)];
        sp = pop ? sp - 1 : sp;
        cur = pop ? popped : next;
    }
}

// The cone of directions from the vertex's origin that can enter the box [lo, hi] (with rayBoxEntry's
// -contact start), as an axis in the frame of the unrotated sample directions (b with s = Q_v b, world
// d = worldFromFrame s) and the cosine of its half-angle, loosened for rounding. The box's bounding sphere,
// grown by the contact band, gives it: a ray that enters the box from t >= -contact passes within that radius
// of its centre at some t >= 0, or starts within it (then every direction is a candidate: cosine -2). The
// absent box (lo.x > hi.x) gives the empty cone (cosine 2).
vec3 sampleCone(TransferVertex tv, TransferObject to, vec3 lo, vec3 hi, out float cosLimit) {
    if (lo.x > hi.x) {
        cosLimit = 2.0;
        return vec3(0.0);
    }
    vec3 toCentre = 0.5 * (lo + hi) - tv.origin.xyz;
    float radius = 0.5 * length(hi - lo) * 1.0001 + 2.0 * params.contact;
    float dist = length(toCentre);
    if (dist <= radius * 1.0001) {
        cosLimit = -2.0;
        return vec3(0.0);
    }
    float sinHalf = radius / dist;
    cosLimit = sqrt(max(1.0 - sinHalf * sinHalf, 0.0)) - 1e-4;
    vec3 a = toCentre / dist; // world -> frame (the transpose of worldFromFrame) -> unrotated (Q_v^-1)
    vec3 f = a.x * to.worldFromFrame0.xyz + a.y * to.worldFromFrame1.xyz + a.z * to.worldFromFrame2.xyz;
    return rotateByQuaternion(vec4(-tv.rotation.xyz, tv.rotation.w), f);
}

void main() {
    TransferJob job = jobs[params.jobBase + gl_WorkGroupID.x];
    if (params.sampleEnd != 0u) {
        job.firstSample = params.firstSample;
        job.sampleEnd = params.sampleEnd;
    }
    uint local = gl_LocalInvocationID.x;
    if (local >= job.vertexCount) return;
    uint v = job.firstVertex + local;
    TransferVertex tv = vertices[v];
    uint object = floatBitsToUint(tv.origin.w);
    TransferObject to = objects[object];
    float acc[SH_MAX_COEFFS]; // only COEFFS are used; a fixed size lets the unrolled code index it freely
    PRT_UNROLL for (int i = 0; i < COEFFS; ++i) acc[i] = 0.0;
    uint traced = 0u, lastHit = 0xFFFFFFFFu;
    const uint bitBase = v * 2u * params.bitWords;
    uint word = 0xFFFFFFFFu, blockedBits = 0u, selfBits = 0u; // the bit words of the samples in hand
#define SH_ADD_WEIGHTED(i, value) acc[i] += c * (value);
    // Each pass of the outer loop traces one ray per lane. On the way to its next ray a lane handles, on its
    // own, the samples that need none: directions below its horizon (samples, not rays) and, in the update
    // modes, those whose answer the bits keep. So lanes do not sit masked off while others trace, and a
    // subgroup pays for a traversal only when every lane has one to do.
    const bool delta = job.mode != TRANSFER_TRACE_ALL; // sums of every sample kept, changes added
    // TRANSFER_TRACE_BOX: a cone per box around the directions from the origin that can reach it, turned
    // into the sample directions' own frame, so that the many samples outside both cones cost one fetch
    // and two dot products. Conservative: the samples inside go through the exact box test below.
    vec3 coneOld = vec3(0.0), coneNew = vec3(0.0);
    float cosOld = -2.0, cosNew = -2.0; // -2: every sample is a candidate
    if (job.mode == TRANSFER_TRACE_BOX) {
        coneOld = sampleCone(tv, to, job.oldMin.xyz, job.oldMax.xyz, cosOld);
        coneNew = sampleCone(tv, to, job.newMin.xyz, job.newMax.xyz, cosNew);
    }
    uint j = job.firstSample;
    while (true) {
        vec3 s = vec3(0.0), d = vec3(0.0);
        float c = 0.0;
        uint bit = 0u;
        bool found = false;
        for (; j < job.sampleEnd; ++j) {
            vec3 b = directions[j].xyz;
            if (dot(b, coneOld) < cosOld && dot(b, coneNew) < cosNew) continue; // reaches neither box
            s = rotateByQuaternion(tv.rotation, b);
            c = preciseDot(tv.normal.xyz, s);
            if (c <= 0.0) continue;
            if (j / 32u != word) {
                if (word != 0xFFFFFFFFu) {
                    bits[bitBase + word] = blockedBits;
                    bits[bitBase + params.bitWords + word] = selfBits;
                }
                word = j / 32u;
                blockedBits = bits[bitBase + word];
                selfBits = bits[bitBase + params.bitWords + word];
            }
            bit = 1u << (j % 32u);
            d = rotateByRows(to.worldFromFrame0, to.worldFromFrame1, to.worldFromFrame2, s);
            bool wasBlocked = (blockedBits & bit) != 0u;
            found = job.mode == TRANSFER_TRACE_ALL ||
                    (job.mode == TRANSFER_TRACE_UNLESS_SELF && (selfBits & bit) == 0u) ||
                    (job.mode == TRANSFER_TRACE_BOX &&
                     rayBoxEntry(tv.origin.xyz, safeInverse(d), wasBlocked ? job.oldMin.xyz : job.newMin.xyz,
                                 wasBlocked ? job.oldMax.xyz : job.newMax.xyz, -params.contact, kInf) < kInf);
            if (found) break;
            if (!wasBlocked && !delta) {
                SH_BASIS_BODY(s, BANDS, SH_ADD_WEIGHTED)
            }
        }
        if (!found) break;
        ++j;
        ++traced;
        uint hit;
        bool blocked = occluded(tv.origin.xyz, d, object, hit);
        bool wasBlockedTraced = (blockedBits & bit) != 0u;
        blockedBits = blocked ? blockedBits | bit : blockedBits & ~bit;
        selfBits = blocked && hit == object ? selfBits | bit : selfBits & ~bit;
        if (blocked) {
            if (hit != lastHit) { // consecutive hits are mostly the same object: one atomic for the run
                atomicOr(visibility[object * params.visibilityWords + hit / 32u], 1u << (hit % 32u));
                lastHit = hit;
            }
        }
        if (delta) {
            if (blocked == wasBlockedTraced) continue; // the same answer: no change to the sums
            c = blocked ? -c : c;                      // the term goes, or comes
        } else if (blocked) {
            continue;
        }
        SH_BASIS_BODY(s, BANDS, SH_ADD_WEIGHTED)
    }
    if (word != 0xFFFFFFFFu) {
        bits[bitBase + word] = blockedBits;
        bits[bitBase + params.bitWords + word] = selfBits;
    }
    uint sumBase = v * 2u * uint(COEFFS);
    bool firstBatch = job.firstSample == 0u;
    if (delta) {
        float scale = 4.0 / float(params.samples);
        float extrapolate = float(params.samples) / float(job.sampleEnd) - 1.0; // S + (N/k) D = (S + D) + (N/k - 1) D
        PRT_UNROLL for (int i = 0; i < COEFFS; ++i) {
            float total = sums[sumBase + uint(i)] + acc[i];
            float change = firstBatch ? acc[i] : sums[sumBase + uint(COEFFS + i)] + acc[i];
            sums[sumBase + uint(i)] = total;
            sums[sumBase + uint(COEFFS + i)] = change;
            acc[i] = job.sampleEnd >= params.samples ? total * scale : (total + extrapolate * change) * scale;
        }
    } else {
        float scale = 4.0 / float(job.sampleEnd);
        PRT_UNROLL for (int i = 0; i < COEFFS; ++i) {
            float total = firstBatch ? acc[i] : sums[sumBase + uint(i)] + acc[i];
            sums[sumBase + uint(i)] = total;
            acc[i] = total * scale;
        }
    }
    uint record = params.outputBase + v;
    if (HALF_OUTPUT) {
        PRT_UNROLL for (int i = 0; i < STRIDE; i += 2) {
            float a = i < COEFFS ? acc[i] : 0.0, b = i + 1 < COEFFS ? acc[i + 1] : 0.0;
            outputsHalf[(record * uint(STRIDE) + uint(i)) / 2u] = packHalf2x16(vec2(a, b));
        }
    } else {
        PRT_UNROLL for (int i = 0; i < STRIDE; ++i) outputs[record * uint(STRIDE) + uint(i)] = i < COEFFS ? acc[i] : 0.0;
    }
    atomicAdd(counters[gl_WorkGroupID.x % TRANSFER_RAY_COUNTERS], traced); // spread: 32 bits each
    atomicAdd(jobRays[params.jobBase + gl_WorkGroupID.x], traced);        // what the job cost, for the planner
    uint runs = 0u;
    for (uint k = 0u; k < params.sentinel; ++k) ++runs;
    if (runs != params.sentinel) counters[TRANSFER_BUDGET_FLAG] = 1u;
}
