#version 460
// converge_filter.comp: the shown transfer of a converging update, its change averaged over mesh
// neighbourhoods (src/render/converge_filter.h has the formula and the conventions). One invocation per
// vertex, one workgroup per range of up to 64 consecutive global vertices. Two phases (a specialization
// constant): CHANGE writes D_v = T_v - B_v for the vertices just shown; FILTER writes the shown value F_v.
#extension GL_GOOGLE_include_directive : require
#include "shared/converge_filter_types.h"

layout(local_size_x = 64) in;
layout(constant_id = 0) const int BANDS = 5;
layout(constant_id = 1) const bool HALF_TRANSFER = false; // fp16 records (transfer::Settings::halfPrecision)
layout(constant_id = 2) const bool FILTER = true;         // false: the CHANGE phase
const int COEFFS = BANDS * BANDS;
const int TEXELS = (COEFFS + 3) / 4; // RGBA texels per vertex record (transfer::coefficientStride / 4)
const uint WORDS = HALF_TRANSFER ? 2u : 4u; // uints per texel

layout(set = 0, binding = 0) uniform samplerBuffer shown;  // T: [v * TEXELS + k]
layout(set = 0, binding = 1) uniform samplerBuffer base;   // B: the last converged value
layout(set = 0, binding = 2) uniform samplerBuffer change; // D = T - B, as of each vertex's last show
layout(set = 0, binding = 3, std430) writeonly buffer Out { uint outWords[]; }; // F (FILTER) or D (CHANGE)
layout(set = 0, binding = 4, std430) readonly buffer ShownBits { uint shownBits[]; }; // binding 0's bytes
// The per-vertex and per-neighbour lists through texel views too: lavapipe fetches texels without the per-lane
// loop and bounds check of its storage-buffer loads (this pass took 8x the radiance pass's time per vertex
// with storage buffers).
layout(set = 0, binding = 5) uniform usamplerBuffer counts;  // R32UI [v]: samples shown
layout(set = 0, binding = 6) uniform usamplerBuffer offsets; // R32UI [v], [v + 1]: CSR
layout(set = 0, binding = 7) uniform usamplerBuffer edges;   // RG32UI [e]: neighbour, normalWeight's float bits
layout(set = 0, binding = 8, std430) readonly buffer Ranges { uvec2 ranges[]; };     // (first vertex, count)
layout(push_constant) uniform Push { FilterPush push; };

void store(uint v, int k, vec4 f) {
    uint at = (v * uint(TEXELS) + uint(k)) * WORDS;
    if (HALF_TRANSFER) {
        outWords[at] = packHalf2x16(f.xy);
        outWords[at + 1u] = packHalf2x16(f.zw);
    } else {
        PRT_UNROLL for (int j = 0; j < 4; ++j) outWords[at + uint(j)] = floatBitsToUint(f[j]);
    }
}

void main() {
    uvec2 range = ranges[push.rangeBase + gl_WorkGroupID.x];
    if (gl_LocalInvocationID.x >= range.y) return;
    uint v = range.x + gl_LocalInvocationID.x;
    if (!FILTER) {
        PRT_UNROLL for (int k = 0; k < TEXELS; ++k)
            store(v, k, texelFetch(shown, int(v) * TEXELS + k) - texelFetch(base, int(v) * TEXELS + k));
        return;
    }
    uint count = texelFetch(counts, int(v)).x;
    float own = float(count);
    // complete, or not shown yet in this update: its own record (its estimate, or its old shading), no neighbour
    bool complete = count >= push.samples || count == 0u;
    float fade = pow(1.0 - own / float(push.samples), 4.0);
    vec4 sum[TEXELS];
    PRT_UNROLL for (int k = 0; k < TEXELS; ++k) sum[k] = own * texelFetch(change, int(v) * TEXELS + k);
    float total = own;
    // A complete vertex or one not shown yet reads no neighbour (on lavapipe, whose lanes run in lockstep, a
    // range of them then skips the loop).
    uint first = texelFetch(offsets, int(v)).x;
    uint end = complete ? first : texelFetch(offsets, int(v) + 1).x;
    for (uint e = first; e < end; ++e) {
        uvec2 edge = texelFetch(edges, int(e)).xy;
        uint u = edge.x;
        float w = float(texelFetch(counts, int(u)).x) * uintBitsToFloat(edge.y) * fade;
        PRT_UNROLL for (int k = 0; k < TEXELS; ++k) sum[k] += w * texelFetch(change, int(u) * TEXELS + k);
        total += w;
    }
    // A complete vertex, or one not shown yet, shows its record's bits, copied: a conversion to float and back
    // might flush fp16 denormals.
    bool copy = complete || total <= 0.0;
    PRT_UNROLL for (int k = 0; k < TEXELS; ++k) {
        uint at = (v * uint(TEXELS) + uint(k)) * WORDS;
        vec4 f = texelFetch(base, int(v) * TEXELS + k) + sum[k] / max(total, 1e-30);
        if (copy) {
            PRT_UNROLL for (uint j = 0u; j < WORDS; ++j) outWords[at + j] = shownBits[at + j];
        } else {
            store(v, k, f);
        }
    }
}
