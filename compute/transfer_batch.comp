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
#include "shared/alpha_mask.h"
#include "shared/bvh_types.h"
#include "shared/sh_basis.h"
#include "shared/transfer_types.h"

layout(local_size_x = TRANSFER_THREADS) in;
layout(constant_id = 0) const int BANDS = 5;
layout(constant_id = 1) const bool HALF_OUTPUT = false;
layout(constant_id = 2) const bool ALPHA_MASK = false; // some object has a cut-out: the alpha test is compiled in
const int COEFFS = BANDS * BANDS;
const int STRIDE = (COEFFS + 3) / 4 * 4; // coefficients per vertex in the shown-transfer buffer

// Storage texel buffers read with imageLoad: lavapipe inlines their loads, while a uniform texel buffer's
// texelFetch is a call, around which every live vector is spilled and reloaded (in the traversal loop: four
// calls a pass). Measured against texelFetch (BVH) and a storage buffer (directions): see the README.
layout(set = 0, binding = 0, rgba32f) uniform readonly restrict imageBuffer bvh; // nodes of both levels, instances,
                                                                                // triangles (bvh_types.h)
layout(set = 0, binding = 1, std430) readonly buffer AlphaWords { uint alphaWords[]; }; // shared/alpha_mask.h
layout(set = 0, binding = 4, rgba32f) uniform readonly restrict imageBuffer directionSet; // the base directions b_j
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

// The traversal (in main: any hit in the whole scene, `hit` naming the object whose triangle stopped the ray).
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

// rayBoxEntry (ray_intersect.h) with tMax = +inf, its min and max as selects: GLSL's min and max follow NaN
// rules that cost lavapipe three instructions each, and no NaN arises here (invD is finite and non-zero, box
// coordinates finite or the absent box's infinities), so the result is the same bit for bit.
float fmin2(float a, float b) { return a < b ? a : b; }
float fmax2(float a, float b) { return a > b ? a : b; }
float boxEntry(vec3 o, vec3 invD, vec3 bMin, vec3 bMax, float tMin) {
    vec3 t0 = (bMin - o) * invD;
    vec3 t1 = (bMax - o) * invD;
    float enter = fmax2(fmax2(fmin2(t0.x, t1.x), fmin2(t0.y, t1.y)), fmax2(fmin2(t0.z, t1.z), tMin));
    float leave = fmin2(fmin2(fmax2(t0.x, t1.x), fmax2(t0.y, t1.y)), fmax2(t0.z, t1.z));
    return enter <= leave ? enter : kInf;
}

// rayHitsTriangle's depth test for a back face met at 0 < t' within the band (t' scaled by |det|).
bool behindPlane(float t, vec3 d, vec3 e1, vec3 e2, float tContact) {
    precise vec3 n = vec3(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
    precise float depth = CONTACT_INSIDE_DEPTH * tContact;
    precise float limit = depth * depth * (d.x * d.x + d.y * d.y + d.z * d.z) * (n.x * n.x + n.y * n.y + n.z * n.z);
    return t * t > limit;
}

// rayHitsTriangle (ray_intersect.h) as one expression: the same precise arithmetic and the same comparisons
// (negated where it returns early, so that NaN takes the same way), so the same answer bit for bit.
bool hitsTriangle(vec3 o, vec3 d, vec3 v0, vec3 e1, vec3 e2, float tContact) {
    precise vec3 p = vec3(d.y * e2.z - d.z * e2.y, d.z * e2.x - d.x * e2.z, d.x * e2.y - d.y * e2.x);
    precise float det = e1.x * p.x + e1.y * p.y + e1.z * p.z;
    precise float sign = det < 0.0 ? -1.0 : 1.0;
    precise float absDet = det * sign;
    precise vec3 s = o - v0;
    precise float u = (s.x * p.x + s.y * p.y + s.z * p.z) * sign;
    precise vec3 q = vec3(s.y * e1.z - s.z * e1.y, s.z * e1.x - s.x * e1.z, s.x * e1.y - s.y * e1.x);
    precise float v = (d.x * q.x + d.y * q.y + d.z * q.z) * sign;
    precise float t = (e2.x * q.x + e2.y * q.y + e2.z * q.z) * sign;
    precise float band = tContact * absDet;
    const bool inside = !(det == 0.0) && !(u < 0.0 || u > absDet) && !(v < 0.0 || u + v > absDet) && t < kInf * absDet;
    if (inside && (t > band || (det > 0.0 && t >= -band))) return true;
    // Rare (a back face met within the band): only then the depth test's cross product.
    return inside && det < 0.0 && t > 0.0 && behindPlane(t, d, e1, e2, tContact);
}

// The alpha test of a hit on triangle (v0, e1, e2) of a cut-out with record `record` (shared/alpha_mask.h): true
// where the texel is opaque. v0.w is the triangle's index in its mesh.
bool alphaOpaque(uint record, vec4 v0, vec3 e1, vec3 e2, vec3 o, vec3 d) {
    uint width = alphaWords[record], height = alphaWords[record + 1u], wrap = alphaWords[record + 2u];
    uint at = alphaWords[record + 4u] + floatBitsToUint(v0.w) * ALPHA_TRIANGLE_WORDS;
    vec2 uv0 = uintBitsToFloat(uvec2(alphaWords[at], alphaWords[at + 1u]));
    vec2 du1 = uintBitsToFloat(uvec2(alphaWords[at + 2u], alphaWords[at + 3u]));
    vec2 du2 = uintBitsToFloat(uvec2(alphaWords[at + 4u], alphaWords[at + 5u]));
    vec3 b = rayTriangleBarycentrics(o, d, v0.xyz, e1, e2);
    uint texel = alphaTexel(uv0, du1, du2, b, width, height, wrap);
    if (((alphaWords[alphaWords[record + 3u] + texel / 32u] >> (texel % 32u)) & 1u) == 0u) return false;
    uint vertexAt = alphaWords[record + 5u];
    if (vertexAt == ALPHA_NONE) return true;
    vertexAt += floatBitsToUint(v0.w) * ALPHA_VERTEX_WORDS;
    return alphaVertexOpaque(uintBitsToFloat(alphaWords[alphaWords[record + 6u] + texel]), b,
                             uintBitsToFloat(alphaWords[vertexAt]), uintBitsToFloat(alphaWords[vertexAt + 1u]),
                             uintBitsToFloat(alphaWords[vertexAt + 2u]), uintBitsToFloat(alphaWords[record + 7u]));
}

vec3 baseDirection(uint j) { return imageLoad(directionSet, int(j)).xyz; }

uint childEntry(vec4 lo, vec4 hi) {
    uint ref = floatBitsToUint(lo.w), count = floatBitsToUint(hi.w);
    return count == 0u ? ref : LEAF_BIT | (count << 28) | ref;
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
    const bool keepBits = params.bitWords != 0u; // 0: an offline bake's pass, TRANSFER_TRACE_ALL only (no bits)
#define SH_ADD_WEIGHTED(i, value) acc[i] += c * (value);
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
    const uint tlasRoot = params.tlasRoot, instanceTexel = params.instanceTexel; // read once, not every pass
    const uint triangleTexel = params.triangleTexel;
    const float contact = params.contact;
    const vec3 oWorld = tv.origin.xyz;
    uint stack[2 * BVH_MAX_STACK + 1]; // both levels (+1: every pass writes the slot above the top); a fixed
                                       // size: lavapipe handles arrays sized by specialization constants far
                                       // more slowly (measured 2x)
    vec3 dWorld = vec3(0.0), invDWorld = vec3(0.0);
    vec3 oLocal = vec3(0.0), dLocal = vec3(0.0), invDLocal = vec3(0.0); // the ray in the current instance's space
    int sp = 0, blasBase = -1; // blasBase >= 0 while inside an instance
    uint cur = 0u;             // in hand: an inner node, or a leaf entry (the primitives not yet tested)
    uint hit = 0u;             // the object whose triangle stopped the ray
    uint alphaRecord = NONE;   // ALPHA_MASK: the current instance's cut-out record, NONE when it has none
    // The samples go in words of 32, those of one bit word: first which of them need a ray (a short pass per
    // sample: the horizon, the update modes' tests), then those rays, one per lane at a time, then the SH terms
    // the answers add (or, in the update modes, remove), in sample order, so the sums are the CPU reference's.
    // The SH evaluation and the search for the next sample to trace thus leave the pass that starts each ray:
    // lavapipe runs both for every lane, whatever it does, so each ray's start cost a sample search and an SH
    // evaluation for the whole subgroup. Measured against the per-ray loop, with the inlined loads above and
    // the helpers' selects: 0.75x the CPU time per ray on the default scene, 0.77x on the chess set.
    // (Lanes taking their next ray as soon as theirs ends, a subgroup ballot deciding when enough lanes wait,
    // keep the lanes busier, 86% of the lane passes against 68%, but lavapipe's ballot is a loop over the lanes
    // in every pass and each refill costs about a pass: 0.9x the time per ray on the chess set, 1.3x on the
    // default scene's short rays.)
    for (uint word = job.firstSample / 32u; word * 32u < job.sampleEnd; ++word) {
        uint lo = max(job.firstSample, word * 32u), hi = min(job.sampleEnd, word * 32u + 32u);
        uint blockedBits = keepBits ? bits[bitBase + word] : 0u;
        uint selfBits = keepBits ? bits[bitBase + params.bitWords + word] : 0u;
        const uint oldBlocked = blockedBits;
        // The word's samples to trace. On the way, directions below the horizon (samples, not rays) and, in the
        // update modes, those whose answer the bits keep.
        uint todo = 0u;
        for (uint j = lo; j < hi; ++j) {
            vec3 b = baseDirection(j);
            // outside both cones (two dot products): no box can be entered, the bits keep the answer; this skips
            // the sample's rotation for most samples of a vertex far from the boxes (the test below repeats it)
            if (dot(b, coneOld) < cosOld && dot(b, coneNew) < cosNew) continue;
            TransferSample ts = transferSample(tv, to, b);
            float c = ts.c;
            vec3 d = ts.d;
            uint bit = 1u << (j % 32u);
            bool wasBlocked = (blockedBits & bit) != 0u;
            bool found = !(dot(b, coneOld) < cosOld && dot(b, coneNew) < cosNew) && c > 0.0 && // reaches a box
                         (job.mode == TRANSFER_TRACE_ALL ||
                          (job.mode == TRANSFER_TRACE_UNLESS_SELF && (selfBits & bit) == 0u) ||
                          (job.mode == TRANSFER_TRACE_BOX &&
                           rayBoxEntry(oWorld, safeInverse(d), wasBlocked ? job.oldMin.xyz : job.newMin.xyz,
                                       wasBlocked ? job.oldMax.xyz : job.newMax.xyz, -contact, kInf) < kInf));
            todo |= found ? bit : 0u;
        }
        const uint tracedBits = todo;
        // Their rays, in sample order: each pass of this loop starts one ray per lane (the previous one's answer
        // recorded first), the loop inside walks it to its end.
        bool answered = false, blocked = false;
        uint bit = 0u;
        while (true) {
            if (answered) {
                blockedBits = blocked ? blockedBits | bit : blockedBits & ~bit;
                selfBits = blocked && hit == object ? selfBits | bit : selfBits & ~bit;
                if (blocked && hit != lastHit) { // consecutive hits are mostly the same object: one atomic for the run
                    atomicOr(visibility[object * params.visibilityWords + hit / 32u], 1u << (hit % 32u));
                    lastHit = hit;
                }
            }
            if (todo == 0u) break;
            uint k = uint(findLSB(todo));
            todo &= todo - 1u;
            bit = 1u << k;
            dWorld = transferSample(tv, to, baseDirection(word * 32u + k)).d;
            invDWorld = safeInverse(dWorld);
            sp = 0;
            blasBase = -1;
            cur = tlasRoot;
            hit = 0u;
            answered = true;
            ++traced;
            while (true) {
                bool inBlas = blasBase >= 0, leaf = (cur & LEAF_BIT) != 0u;
                uint first = cur & 0x0FFFFFFFu, count = (cur >> 28) & 7u;
                uint at = !leaf ? cur * BVH_NODE_TEXELS
                        : inBlas ? triangleTexel + first * BVH_TRIANGLE_TEXELS
                                 : instanceTexel + first * BVH_INSTANCE_TEXELS;
                vec4 t0 = imageLoad(bvh, int(at)), t1 = imageLoad(bvh, int(at + 1u));
                vec4 t2 = imageLoad(bvh, int(at + 2u)), t3 = imageLoad(bvh, int(at + 3u));
                vec3 o = inBlas ? oLocal : oWorld, d = inBlas ? dLocal : dWorld, invD = inBlas ? invDLocal : invDWorld;
                // A triangle.
                bool hitTriangle = leaf && inBlas && hitsTriangle(o, d, t0.xyz, t1.xyz, t2.xyz, contact);
                // A cut-out's transparent texel lets the ray on (the traversal goes on as after a miss).
                if (ALPHA_MASK && hitTriangle && alphaRecord != NONE)
                    hitTriangle = alphaOpaque(alphaRecord, t0, t1.xyz, t2.xyz, o, d);
                uint rest = count > 1u ? LEAF_BIT | ((count - 1u) << 28) | (first + 1u) : NONE;
                // An instance: the ray goes into its object space, the rest of its leaf waits.
                uvec4 info = floatBitsToUint(t3);
                bool enter = leaf && !inBlas && !(info.y == object && (info.w & BVH_INSTANCE_CONVEX) != 0u);
                if (enter) {
                    oLocal = transformPoint3x4(t0, t1, t2, oWorld);
                    dLocal = transformVector3x4(t0, t1, t2, dWorld);
                    invDLocal = safeInverse(dLocal);
                    hit = info.y;
                    if (ALPHA_MASK) alphaRecord = (info.w & BVH_INSTANCE_ALPHA_MASK) != 0u ? info.z : NONE;
                }
                // A node: both children's boxes, the nearer hit one next, the other on the stack.
                float tA = boxEntry(o, invD, t0.xyz, t1.xyz, -contact);
                float tB = boxEntry(o, invD, t2.xyz, t3.xyz, -contact);
                bool aFirst = tA <= tB;
                uint near = childEntry(aFirst ? t0 : t2, aFirst ? t1 : t3), far = childEntry(aFirst ? t2 : t0, aFirst ? t3 : t1);
                bool both = tA < kInf && tB < kInf;
                // What goes on the stack (a node's farther hit child, or the rest of the leaf of an instance
                // entered) and what is next. Every variable is written once per pass: lavapipe pays for each
                // assignment in every branch.
                stack[sp] = leaf ? rest : far;
                sp += leaf ? (enter && rest != NONE ? 1 : 0) : (both ? 1 : 0);
                blasBase = enter ? sp : blasBase;
                uint next = leaf ? (enter ? info.x : rest) : (min(tA, tB) < kInf ? near : NONE);
                // Nothing in hand: the next stack entry, leaving the instance first when its bottom level is done.
                bool pop = next == NONE;
                blasBase = pop && sp == blasBase ? -1 : blasBase;
                uint popped = stack[max(sp - 1, 0)];
                bool done = hitTriangle || (pop && sp == 0);
                sp = pop ? sp - 1 : sp;
                cur = pop ? popped : next;
                blocked = hitTriangle;
                if (done) break;
            }
        }
        // The SH terms that come (or, in the update modes, go) with the word's answers, in sample order.
        uint terms = delta ? tracedBits & (oldBlocked ^ blockedBits) : tracedBits & ~blockedBits;
        while (terms != 0u) {
            uint k = uint(findLSB(terms));
            terms &= terms - 1u;
            TransferSample ts = transferSample(tv, to, baseDirection(word * 32u + k));
            vec3 s = ts.s;
            float c = (blockedBits & (1u << k)) != 0u ? -ts.c : ts.c;
            SH_BASIS_BODY(s, BANDS, SH_ADD_WEIGHTED)
        }
        if (keepBits) {
            bits[bitBase + word] = blockedBits;
            bits[bitBase + params.bitWords + word] = selfBits;
        }
    }
    uint sumBase = v * 2u * uint(COEFFS);
    bool firstBatch = job.firstSample == 0u;
    if (delta) {
        float scale = transferWeight(params.samples);
        float extrapolate = float(params.samples) / float(job.sampleEnd) - 1.0; // S + (N/k) D = (S + D) + (N/k - 1) D
        PRT_UNROLL for (int i = 0; i < COEFFS; ++i) {
            float total = sums[sumBase + uint(i)] + acc[i];
            float change = firstBatch ? acc[i] : sums[sumBase + uint(COEFFS + i)] + acc[i];
            sums[sumBase + uint(i)] = total;
            sums[sumBase + uint(COEFFS + i)] = change;
            acc[i] = job.sampleEnd >= params.samples ? total * scale : (total + extrapolate * change) * scale;
        }
    } else {
        float scale = transferWeight(job.sampleEnd);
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
