#version 460
// sh_project_rows.comp: first pass of the separable lat-long SH projection (shaders/shared/sh_project_types.h).
// One workgroup per probe row: F_k(row) = sum over columns of cos/sin(m f) * L(column, row) for the 2B-1
// azimuthal terms k, f the column's centre azimuth. cos/sin(m f) come from (cos f, sin f) by angle addition.
// When the width is a multiple of 16, the four columns at f, -f, f - pi and pi - f are taken together: their
// cos/sin(m f) agree up to signs that depend on the parity of m, so one set of terms serves four texels, and
// each invocation reads four neighbouring columns at a time as vec4s. The band count is a specialization
// constant so that the term loops unroll.
#extension GL_GOOGLE_include_directive : require
#include "shared/sh_project_types.h"

layout(local_size_x = SH_PROJECT_ROW_THREADS) in;
layout(constant_id = 0) const int BANDS = 8;
const int TERMS = 2 * BANDS - 1;

layout(set = 0, binding = 0) uniform samplerBuffer probe;                            // RGBA32F, row 0 = top
layout(set = 0, binding = 1, std430) writeonly buffer RowTerms { vec4 rowTerms[]; }; // [row * terms + term]
layout(push_constant) uniform Push { ShProjectParams params; };

shared vec3 partial[SH_PROJECT_ROW_THREADS * TERMS];

vec3 cosSum[BANDS];
vec3 sinSum[BANDS];


// Adds the terms of one column at azimuth f; `even` and `odd` weigh the even and odd m (cos), `evenS` and
// `oddS` the even and odd m (sin).
void addColumn(float f, vec3 evenC, vec3 oddC, vec3 evenS, vec3 oddS) {
    vec2 cs = vec2(cos(f), sin(f));
    vec2 cm = cs; // (cos m f, sin m f)
    cosSum[0] += evenC;
    for (int m = 1; m < BANDS; ++m) {
        bool odd = (m & 1) == 1;
        cosSum[m] += cm.x * (odd ? oddC : evenC);
        sinSum[m] += cm.y * (odd ? oddS : evenS);
        cm = vec2(cm.x * cs.x - cm.y * cs.y, cm.x * cs.y + cm.y * cs.x);
    }
}

vec3 texel(uint i) { return texelFetch(probe, int(i)).rgb; }

void main() {
    uint row = gl_WorkGroupID.x;
    uint t = gl_LocalInvocationID.x;
    for (int m = 0; m < BANDS; ++m) {
        cosSum[m] = vec3(0.0);
        sinSum[m] = vec3(0.0);
    }
    uint w = params.width, base = row * w;
    if (w % 4u == 0u) {
        // Column x in [0, w/4) with its partners x + w/2 (f - pi), w-1-x (-f) and w/2-1-x (pi - f).
        for (uint x = t; x < w / 4u; x += SH_PROJECT_ROW_THREADS) {
            vec3 la = texel(base + x), lb = texel(base + x + w / 2u);
            vec3 lc = texel(base + w - 1u - x), ld = texel(base + w / 2u - 1u - x);
            addColumn(shLatLongColumnAzimuth(x, w), la + lb + lc + ld, la - lb + lc - ld, la + lb - lc - ld,
                      la - lb - lc + ld);
        }
    } else {
        for (uint x = t; x < w; x += SH_PROJECT_ROW_THREADS) {
            vec3 l = texel(base + x);
            addColumn(shLatLongColumnAzimuth(x, w), l, l, l, l);
        }
    }
    for (int m = 0; m < BANDS; ++m) {
        partial[uint(shAzimuthTerm(m, BANDS)) * SH_PROJECT_ROW_THREADS + t] = cosSum[m];
        if (m > 0) partial[uint(shAzimuthTerm(-m, BANDS)) * SH_PROJECT_ROW_THREADS + t] = sinSum[m];
    }
    barrier();
    // One invocation per term adds the workgroup's partial sums up.
    for (uint k = t; k < uint(TERMS); k += SH_PROJECT_ROW_THREADS) {
        vec3 sum = vec3(0.0);
        for (uint j = 0u; j < SH_PROJECT_ROW_THREADS; ++j) sum += partial[k * SH_PROJECT_ROW_THREADS + j];
        rowTerms[row * uint(TERMS) + k] = vec4(sum, 0.0);
    }
}
