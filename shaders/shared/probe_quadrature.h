// shaders/shared/probe_quadrature.h: solid angles and integration points of angular-map texels, for the CPU
// (src/scene/probe.cpp) and the GPU projection (compute/sh_project_texels.comp) alike.
// Disc coordinates (a, b) = (2u - 1, 1 - 2v); the angle from -z is pi * r, so the solid angle per unit of
// (a, b) area is pi sin(pi r) / r (and 4x that per unit of (u, v) area).
//  - Texels entirely inside the disc: 4x4 Gauss-Legendre of the Jacobian (relative error far below 1e-4).
//  - Rim texels whose centre is inside the disc: the covered part only, by 32x32 midpoint sub-sampling.
//  - Texels whose centre lies outside the disc: 0 (their value is mostly the black surround, not sky).
// The Jacobian vanishes at the rim, so the slivers left out are tiny: the sum is within 4e-4 of 4 pi from
// 16x16 up (7e-5 at 64x64, 7e-6 at 256x256).
#ifndef PRT_PROBE_QUADRATURE_H
#define PRT_PROBE_QUADRATURE_H
#include "shared/probe_mapping.h"

PRT_NAMESPACE_BEGIN

PRT_FLOATS(PROBE_GAUSS4_NODE, 4)
    -0.8611363115940526f, -0.3399810435848563f, 0.3399810435848563f, 0.8611363115940526f
PRT_END_FLOATS;
PRT_FLOATS(PROBE_GAUSS4_WEIGHT, 4)
    0.3478548451374538f, 0.6521451548625461f, 0.6521451548625461f, 0.3478548451374538f
PRT_END_FLOATS;

PRT_FN float angularJacobian(float a, float b) {
    float r = sqrt(a * a + b * b);
    return r > 1e-6f ? PRT_PI * sin(PRT_PI * r) / r : PRT_PI * PRT_PI;
}

PRT_FN float angularGaussRect(float a0, float a1, float b0, float b1) {
    float ha = 0.5f * (a1 - a0), hb = 0.5f * (b1 - b0);
    float ca = 0.5f * (a0 + a1), cb = 0.5f * (b0 + b1);
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            sum += PROBE_GAUSS4_WEIGHT[i] * PROBE_GAUSS4_WEIGHT[j] *
                   angularJacobian(ca + ha * PROBE_GAUSS4_NODE[i], cb + hb * PROBE_GAUSS4_NODE[j]);
    return sum * ha * hb;
}

PRT_FN float angularCoveredRect(float a0, float a1, float b0, float b1) {
    float da = (a1 - a0) / 32.0f, db = (b1 - b0) / 32.0f;
    float sum = 0.0f;
    for (int i = 0; i < 32; ++i)
        for (int j = 0; j < 32; ++j) {
            float a = a0 + (float(i) + 0.5f) * da, b = b0 + (float(j) + 0.5f) * db;
            if (a * a + b * b <= 1.0f) sum += angularJacobian(a, b);
        }
    return sum * da * db;
}

PRT_FN float angularTexelSolidAngle(uint x, uint y, uint width, uint height) {
    float a0 = 2.0f * float(x) / float(width) - 1.0f, a1 = 2.0f * float(x + 1u) / float(width) - 1.0f;
    float b0 = 1.0f - 2.0f * float(y + 1u) / float(height), b1 = 1.0f - 2.0f * float(y) / float(height);
    float ac = 0.5f * (a0 + a1), bc = 0.5f * (b0 + b1);
    if (ac * ac + bc * bc > 1.0f) return 0.0f;
    float farA = max(abs(a0), abs(a1)), farB = max(abs(b0), abs(b1));
    if (farA * farA + farB * farB <= 1.0f) return angularGaussRect(a0, a1, b0, b1);
    return angularCoveredRect(a0, a1, b0, b1);
}

// Gauss point i (0..3, 2x2 rule) of texel (x, y): xyz = direction, w = the Jacobian there (0 outside the
// disc). Scale the four w to sum to angularTexelSolidAngle; if all four are 0, use the texel centre alone.
PRT_FN vec4 angularTexelGaussPoint(uint x, uint y, uint width, uint height, int i) {
    float offset = 0.28867513459481288f; // half of 1/sqrt(3): the 2-point rule on a unit interval
    float u = (float(x) + 0.5f + ((i & 1) != 0 ? offset : -offset)) / float(width);
    float v = (float(y) + 0.5f + ((i & 2) != 0 ? offset : -offset)) / float(height);
    float a = 2.0f * u - 1.0f, b = 1.0f - 2.0f * v;
    float w = a * a + b * b <= 1.0f ? angularJacobian(a, b) : 0.0f;
    return vec4(directionFromAngularUv(vec2(u, v)), w);
}

PRT_NAMESPACE_END
#endif
