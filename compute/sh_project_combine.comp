#version 460
// sh_project_combine.comp: second pass of the separable lat-long projection. One workgroup per coefficient
// (l, m) of the probe frame: L'_lm = sum over rows of R_l|m|(row) * F_k(m)(row).
#extension GL_GOOGLE_include_directive : require
#include "shared/sh_project_types.h"

layout(local_size_x = SH_PROJECT_COMBINE_THREADS) in;
layout(set = 0, binding = 0, std430) readonly buffer RowTerms { vec4 rowTerms[]; }; // [row * terms + term]
layout(set = 0, binding = 1, std430) readonly buffer Rows { float rows[]; };         // [row * n + l(l+1)+|m|]
layout(set = 0, binding = 2, std430) writeonly buffer Coefficients { vec4 coefficients[]; };
layout(push_constant) uniform Push { ShProjectParams params; };

shared vec3 partial[SH_PROJECT_COMBINE_THREADS];

void main() {
    int i = int(gl_WorkGroupID.x); // flat SH index l(l+1)+m
    int l = int(floor(sqrt(float(i))));
    int m = i - l * (l + 1);
    int bands = int(params.bands);
    uint n = uint(bands * bands);
    uint terms = uint(2 * bands - 1);
    uint polar = uint(l * (l + 1) + abs(m));
    uint k = uint(shAzimuthTerm(m, bands));
    uint t = gl_LocalInvocationID.x;
    vec3 acc = vec3(0.0);
    for (uint row = t; row < params.height; row += SH_PROJECT_COMBINE_THREADS)
        acc += rows[row * n + polar] * rowTerms[row * terms + k].rgb;
    partial[t] = acc;
    barrier();
    for (uint stride = SH_PROJECT_COMBINE_THREADS / 2; stride > 0u; stride >>= 1) {
        if (t < stride) partial[t] += partial[t + stride];
        barrier();
    }
    if (t == 0u) coefficients[i] = vec4(partial[0], 0.0);
}
