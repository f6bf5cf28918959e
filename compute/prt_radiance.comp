#version 460
// prt_radiance.comp: precomputed radiance transfer shading, once per vertex per frame: radiance =
// albedo (the base colour times the vertex colour) * (max(sum_i L_i T_i, 0) + ambient * max(sum_i L_i U_i, 0)), T the vertex's shown transfer
// (shaders/shared/transfer_types.h, global vertex order), L the lighting rotated into its object's frame, and
// U the unshadowed transfer of the vertex's normal (first 3 bands: U_lm = A_l / pi Y_lm(n), A_l the clamped
// cosine's zonal coefficients pi, 2pi/3, pi/4), for the optional ambient fill. The draw then only fetches a position and this
// radiance per vertex: on lavapipe, whose vertex stage runs on one thread, that is most of a frame's cost.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"
#include "shared/sh_basis.h"

layout(local_size_x = 64) in;
// What changes per frame is a push constant; what picks code is a specialization constant, one pipeline each:
// lavapipe runs both sides of every branch, taken or not.
layout(constant_id = 0) const int BANDS = 5;
layout(constant_id = 1) const bool HALF_TRANSFER = false;
layout(constant_id = 2) const uint MODE = DISPLAY_MODE_DIFFUSE; // DISPLAY_MODE_* but UNSHADOWED (textured:
                                                                // baseColorFactor here, the texture in
                                                                // prt_textured.frag)
layout(constant_id = 3) const bool AMBIENT = false;   // the ambient fill is on (push: its weight)
layout(constant_id = 4) const bool VISUALIZE = false; // highlights are on (push: which DISPLAY_FLAG_*)
// The transfer and the lighting through storage texel views read with imageLoad (bindings 6 or 8, and 7), which
// lavapipe inlines, while its storage-buffer loads loop over the lanes with bounds checks and a uniform texel
// view's texelFetch is an out-of-line call (measured: 0.9x the pass's time of texelFetch); or, where they exceed
// the device's maxTexelBufferElements, from the storage buffers (bindings 0, 3, 1).
layout(constant_id = 5) const bool TEXELS = true;
const int COEFFS = BANDS * BANDS;
const int STRIDE = (COEFFS + 3) / 4 * 4;

layout(set = 0, binding = 0, std430) readonly buffer Transfer { float transfer[]; };      // [v * STRIDE + i]
layout(set = 0, binding = 3, std430) readonly buffer TransferHalf { uint transferHalf[]; }; // the same, fp16 pairs
layout(set = 0, binding = 1, std430) readonly buffer Lighting { vec4 lighting[]; };       // [object * COEFFS + i]
layout(set = 0, binding = 2, std430) writeonly buffer Radiance { vec4 radiance[]; };      // [v]
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_OBJECTS, std430) readonly buffer Objects { ObjectData objects[]; };
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_VERTEX_OBJECTS, std430) readonly buffer VertexObjects {
    uint vertexObjects[];
};
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_NORMALS, std430) readonly buffer Normals { float normals[]; };
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_COLORS, std430) readonly buffer Colors { uint colors[]; };
layout(set = 0, binding = 6, rgba32f) uniform readonly restrict imageBuffer transferTexels; // [v * STRIDE / 4 + k]
layout(set = 0, binding = 8, rgba16f) uniform readonly restrict imageBuffer transferHalfTexels; // HALF_TRANSFER
layout(set = 0, binding = 7, rgba32f) uniform readonly restrict imageBuffer lightingTexels; // [object * COEFFS + i]
layout(set = 0, binding = 4, std430) readonly buffer Groups { uint vertexGroup[]; };  // [v]
layout(set = 0, binding = 5, std430) readonly buffer GroupFlags { uint groupFlags[]; }; // DISPLAY_FLAG_*
layout(set = 0, binding = 9, std430) readonly buffer Ranges { uvec2 ranges[]; }; // push.ranged: (first, count)
layout(push_constant) uniform Push { RadiancePush push; };

// The rotation from an object's frame to world: transfer::frameRotation (src/transfer/transfer.cpp), the
// same Gram-Schmidt steps.
mat3 frameRotation(mat4 m) {
    vec3 x = normalize(m[0].xyz);
    vec3 y = normalize(m[1].xyz - dot(m[1].xyz, x) * x);
    vec3 z = cross(x, y);
    if (dot(z, m[2].xyz) < 0.0) {
        x = -x;
        y = -y;
        z = cross(x, y);
    }
    return mat3(x, y, z);
}

vec3 light(uint index) { return TEXELS ? imageLoad(lightingTexels, int(index)).rgb : lighting[index].rgb; }

float coefficient(uint v, int i) {
    if (HALF_TRANSFER) {
        vec2 pair = unpackHalf2x16(transferHalf[(v * uint(STRIDE) + uint(i)) / 2u]);
        return (i & 1) == 0 ? pair.x : pair.y;
    }
    return transfer[v * uint(STRIDE) + uint(i)];
}

void main() {
    uint v;
    if (push.ranged != 0u) {
        uvec2 range = ranges[gl_WorkGroupID.x];
        if (gl_LocalInvocationID.x >= range.y) return;
        v = range.x + gl_LocalInvocationID.x;
    } else {
        if (gl_GlobalInvocationID.x >= push.vertexCount) return;
        v = push.firstVertex + gl_GlobalInvocationID.x;
    }
    uint object = vertexObjects[v];
    uint base = object * uint(COEFFS);
    vec3 r = vec3(0.0);
    if (TEXELS) {
        PRT_UNROLL for (int k = 0; k < STRIDE / 4; ++k) {
            const int at = int(v) * (STRIDE / 4) + k;
            vec4 t = HALF_TRANSFER ? imageLoad(transferHalfTexels, at) : imageLoad(transferTexels, at);
            PRT_UNROLL for (int j = 0; j < 4; ++j)
                if (4 * k + j < COEFFS) r += light(base + uint(4 * k + j)) * t[j];
        }
    } else {
        PRT_UNROLL for (int i = 0; i < COEFFS; ++i) r += light(base + uint(i)) * coefficient(v, i);
    }
    vec3 albedo = MODE == DISPLAY_MODE_TRANSFER   ? vec3(1.0)
                : MODE == DISPLAY_MODE_TEXTURED ? objects[object].baseColorFactor.rgb
                                                : objects[object].baseColor.rgb;
    // the vertex colour (COLOR_0) multiplies the base colour; its alpha goes out in the radiance's alpha, for
    // cut-outs (prt_textured.frag; 1 without one)
    const uint first = objects[object].colorFirstVertex, stride = objects[object].colorStride;
    const uint colorAt = first + stride * (v - objects[object].objectFirstVertex);
    if (MODE != DISPLAY_MODE_TRANSFER) albedo *= unpackVertexColor(colors[colorAt]);
    const float alpha = stride == 2u ? uintBitsToFloat(colors[colorAt + 1u]) : 1.0;
    vec3 c = max(r, vec3(0.0));
    if (AMBIENT) {
        ObjectData od = objects[object];
        uint m = (od.meshFirstVertex + (v - od.objectFirstVertex)) * 3u;
        vec3 n = normalize(mat3(od.normalWorldFromObject) * vec3(normals[m], normals[m + 1u], normals[m + 2u]));
        n = transpose(frameRotation(od.worldFromObject)) * n; // world -> the object's frame, where L is
        const int UB = min(BANDS, 3);
        ShBasis y = shEvaluate(n, UB);
        vec3 u = vec3(0.0);
        PRT_UNROLL for (int i = 0; i < UB * UB; ++i) {
            float zonal = i == 0 ? 1.0 : i < 4 ? 2.0 / 3.0 : 0.25;
            u += light(base + uint(i)) * (zonal * y.v[i]);
        }
        c += push.ambient * max(u, vec3(0.0));
    }
    c *= albedo;
    if (VISUALIZE) {
        uint flags = groupFlags[vertexGroup[v]] & push.visualize;
        float level = max(dot(c, vec3(0.2126, 0.7152, 0.0722)), 0.05);
        if ((flags & DISPLAY_FLAG_QUEUED) != 0u) c = mix(c, vec3(1.0, 0.1, 0.05) * max(2.5 * level, 0.25), 0.75);
        else if ((flags & DISPLAY_FLAG_AFFECTED) != 0u) c = mix(c, vec3(1.0, 0.7, 0.1) * max(1.5 * level, 0.15), 0.35);
    }
    radiance[v] = vec4(c, alpha);
}
