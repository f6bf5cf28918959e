// src/math/sh.cpp: CPU spherical harmonics (basis in shaders/shared/sh_basis.h).
#include "math/sh.h"

#include <cmath>
#include <numbers>

#include "core/check.h"
#include "scene/probe.h"

namespace vkprt::sh {

void evaluate(glm::vec3 d, int bands, float* out) {
    PRT_ASSERT(bands >= 1 && bands <= kMaxBands, "SH band count out of range");
    gpu::ShBasis b = gpu::shEvaluate(d, bands);
    for (int i = 0; i < bands * bands; ++i) out[i] = b.v[i];
}

ShRgb projectProbe(const Probe& probe, int bands) {
    PRT_ASSERT(bands >= 1 && bands <= kMaxBands, "SH band count out of range");
    const int n = bands * bands;
    std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
    float y[SH_MAX_COEFFS];
    for (uint32_t py = 0; py < probe.height; ++py) {
        for (uint32_t px = 0; px < probe.width; ++px) {
            glm::dvec3 radiance(probe.texel(px, py));
            for (const TexelPoint& p : probeTexelQuadrature(probe, px, py)) {
                if (p.weight <= 0.0) continue;
                evaluate(p.direction, bands, y);
                glm::dvec3 weighted = radiance * p.weight;
                for (int i = 0; i < n; ++i) sum[i] += weighted * double(y[i]);
            }
        }
    }
    ShRgb out(bands);
    for (int i = 0; i < n; ++i) out.c[i] = glm::vec3(sum[i]);
    return out;
}

double clampedCosineBand(int l) {
    constexpr double pi = std::numbers::pi;
    if (l == 0) return pi;
    if (l == 1) return 2.0 * pi / 3.0;
    if (l % 2 == 1) return 0.0;
    // 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2)
    double ratio = 1.0; // l! / (2^l ((l/2)!)^2), built up as a product to stay exact in double
    for (int k = 1; k <= l / 2; ++k) ratio *= double(2 * k - 1) / double(2 * k);
    double sign = ((l / 2 - 1) % 2 == 0) ? 1.0 : -1.0;
    return 2.0 * pi * sign / double((l + 2) * (l - 1)) * ratio;
}

ShRgb irradiance(const ShRgb& radiance) {
    ShRgb out(radiance.bands);
    for (int l = 0; l < radiance.bands; ++l) {
        float a = static_cast<float>(clampedCosineBand(l));
        for (int m = -l; m <= l; ++m) out.c[index(l, m)] = a * radiance.c[index(l, m)];
    }
    return out;
}

glm::vec3 reconstruct(const ShRgb& coefficients, glm::vec3 d) {
    float y[SH_MAX_COEFFS];
    evaluate(d, coefficients.bands, y);
    glm::vec3 sum(0.0f);
    for (int i = 0; i < coefficients.bands * coefficients.bands; ++i) sum += coefficients.c[i] * y[i];
    return sum;
}

} // namespace vkprt::sh
