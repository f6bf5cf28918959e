#version 460
// sh_project_texels.comp: SH projection of an angular-map probe, texel by texel (lat-long probes use the
// separable sh_project_rows/combine pair instead). Each workgroup integrates params.texelsPerGroup texels with
// the 2x2 Jacobian-weighted Gauss points of shaders/shared/probe_quadrature.h and writes its partial sums;
// sh_project_reduce.comp adds the partials up.
#extension GL_GOOGLE_include_directive : require
#include "shared/probe_quadrature.h"
#include "shared/sh_project_types.h"

layout(local_size_x = SH_PROJECT_TEXEL_THREADS) in;
layout(set = 0, binding = 0) uniform samplerBuffer probe;                            // RGBA32F, row 0 = top
layout(set = 0, binding = 1, std430) writeonly buffer Partials { vec4 partials[]; };  // [group * n + i]
layout(push_constant) uniform Push { ShProjectParams params; };

shared vec3 partial[SH_PROJECT_TEXEL_THREADS];

void main() {
    int bands = int(params.bands);
    int n = bands * bands;
    uint t = gl_LocalInvocationID.x;
    uint total = params.width * params.height;
    uint first = gl_WorkGroupID.x * params.texelsPerGroup;
    uint last = min(first + params.texelsPerGroup, total);
    vec3 acc[SH_MAX_COEFFS];
    for (int i = 0; i < n; ++i) acc[i] = vec3(0.0);
    for (uint texel = first + t; texel < last; texel += SH_PROJECT_TEXEL_THREADS) {
        uint x = texel % params.width, y = texel / params.width;
        float solidAngle = angularTexelSolidAngle(x, y, params.width, params.height);
        if (solidAngle <= 0.0) continue;
        vec3 radiance = texelFetch(probe, int(texel)).rgb;
        vec4 points[4];
        float sum = 0.0;
        for (int k = 0; k < 4; ++k) {
            points[k] = angularTexelGaussPoint(x, y, params.width, params.height, k);
            sum += points[k].w;
        }
        if (sum <= 0.0) { // every Gauss point outside the disc: the centre carries the texel
            points[0] = vec4(directionFromAngularUv(vec2((float(x) + 0.5) / float(params.width),
                                                         (float(y) + 0.5) / float(params.height))), 1.0);
            points[1].w = points[2].w = points[3].w = 0.0;
            sum = 1.0;
        }
        for (int k = 0; k < 4; ++k) {
            if (points[k].w <= 0.0) continue;
            ShBasis b = shEvaluate(points[k].xyz, bands);
            vec3 weighted = radiance * (points[k].w * solidAngle / sum);
            for (int i = 0; i < n; ++i) acc[i] += weighted * b.v[i];
        }
    }
    for (int i = 0; i < n; ++i) {
        partial[t] = acc[i];
        barrier();
        for (uint stride = SH_PROJECT_TEXEL_THREADS / 2; stride > 0u; stride >>= 1) {
            if (t < stride) partial[t] += partial[t + stride];
            barrier();
        }
        if (t == 0u) partials[gl_WorkGroupID.x * uint(n) + uint(i)] = vec4(partial[0], 0.0);
        barrier();
    }
}
