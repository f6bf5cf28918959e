// src/math/sh.cpp: CPU spherical harmonics (basis in shaders/shared/sh_basis.h).
#include "math/sh.h"

#include <cmath>
#include <algorithm>
#include <limits>
#include <numbers>

#include "core/check.h"

namespace vkprt::sh {

void evaluate(glm::vec3 d, int bands, float* out) {
    PRT_ASSERT(bands >= 1 && bands <= kMaxBands, "SH band count out of range");
    gpu::ShBasis b = gpu::shEvaluate(d, bands);
    for (int i = 0; i < bands * bands; ++i) out[i] = b.v[i];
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

void unoccludedTransfer(glm::vec3 n, int bands, float* out) {
    evaluate(n, bands, out);
    for (int l = 0; l < bands; ++l) {
        float a = static_cast<float>(clampedCosineBand(l) / std::numbers::pi);
        for (int m = -l; m <= l; ++m) out[index(l, m)] *= a;
    }
}

glm::vec3 reconstruct(const ShRgb& coefficients, glm::vec3 d) {
    float y[SH_MAX_COEFFS];
    evaluate(d, coefficients.bands, y);
    glm::vec3 sum(0.0f);
    for (int i = 0; i < coefficients.bands * coefficients.bands; ++i) sum += coefficients.c[i] * y[i];
    return sum;
}

} // namespace vkprt::sh

namespace vkprt::sh {

namespace {
constexpr double kPi = std::numbers::pi;

// Legendre polynomials P_0..P_maxL at x by Bonnet's recurrence.
std::vector<double> legendre(int maxL, double x) {
    std::vector<double> p(maxL + 1, 1.0);
    if (maxL >= 1) p[1] = x;
    for (int l = 2; l <= maxL; ++l) p[l] = ((2 * l - 1) * x * p[l - 1] - (l - 1) * p[l - 2]) / l;
    return p;
}
} // namespace

double capZonal(int l, double angularRadius) {
    double x = std::cos(angularRadius);
    std::vector<double> p = legendre(l + 1, x);
    // integral_x^1 P_l = (P_(l-1)(x) - P_(l+1)(x)) / (2l + 1) for l >= 1, 1 - x for l = 0.
    double integral = l == 0 ? 1.0 - x : (p[l - 1] - p[l + 1]) / (2.0 * l + 1.0);
    return 2.0 * kPi * std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * integral;
}

ShRgb rotateZonal(const std::vector<double>& zonal, glm::vec3 axis, glm::vec3 scale, int bands) {
    PRT_ASSERT(static_cast<int>(zonal.size()) >= bands, "one zonal coefficient per band");
    float y[SH_MAX_COEFFS];
    evaluate(glm::normalize(axis), bands, y);
    ShRgb out(bands);
    for (int l = 0; l < bands; ++l) {
        double k = std::sqrt(4.0 * kPi / (2.0 * l + 1.0)) * zonal[l];
        for (int m = -l; m <= l; ++m) out.c[index(l, m)] = scale * static_cast<float>(k * y[index(l, m)]);
    }
    return out;
}

ShRgb projectDirectional(const DirectionalLight& light, int bands) {
    std::vector<double> zonal(bands);
    if (light.angularRadius <= 0.0f) {
        // A delta of unit weight: its Y_l0 coefficient is Y_l0(+z) = N_l.
        for (int l = 0; l < bands; ++l) zonal[l] = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi));
        return rotateZonal(zonal, light.direction, light.irradiance, bands);
    }
    double s = std::sin(double(light.angularRadius));
    double radiancePerIrradiance = 1.0 / (kPi * s * s);
    for (int l = 0; l < bands; ++l) zonal[l] = capZonal(l, light.angularRadius) * radiancePerIrradiance;
    return rotateZonal(zonal, light.direction, light.irradiance, bands);
}

ShRgb projectConstant(glm::vec3 radiance, int bands) {
    ShRgb out(bands);
    out.c[0] = radiance * static_cast<float>(2.0 * std::sqrt(kPi));
    return out;
}

ShRgb projectHemisphereSky(glm::vec3 radiance, int bands) {
    std::vector<double> zonal(bands);
    for (int l = 0; l < bands; ++l) zonal[l] = capZonal(l, kPi / 2.0);
    return rotateZonal(zonal, glm::vec3(0.0f, 1.0f, 0.0f), radiance, bands);
}

ShRgb projectSunSky(const DirectionalLight& sun, glm::vec3 skyRadiance, int bands) {
    return projectDirectional(sun, bands) + projectConstant(skyRadiance, bands);
}

ShRgb operator+(const ShRgb& a, const ShRgb& b) {
    PRT_ASSERT(a.bands == b.bands, "adding SH sets of different band counts");
    ShRgb out(a.bands);
    for (size_t i = 0; i < out.c.size(); ++i) out.c[i] = a.c[i] + b.c[i];
    return out;
}

ShRgb operator*(const ShRgb& a, float s) {
    ShRgb out(a.bands);
    for (size_t i = 0; i < out.c.size(); ++i) out.c[i] = a.c[i] * s;
    return out;
}

double windowWeight(Window window, double strength, int l, int bands) {
    if (window == Window::None || l == 0 || strength <= 0.0) return 1.0;
    double t = strength * l / bands;
    if (t >= 1.0) return 0.0;
    if (window == Window::Hanning) return 0.5 * (1.0 + std::cos(kPi * t));
    return std::sin(kPi * t) / (kPi * t);
}

ShRgb applyWindow(const ShRgb& coefficients, Window window, double strength) {
    ShRgb out = coefficients;
    for (int l = 1; l < out.bands; ++l) {
        float w = static_cast<float>(windowWeight(window, strength, l, out.bands));
        for (int m = -l; m <= l; ++m) out.c[index(l, m)] *= w;
    }
    return out;
}

RingingReport ringing(const ShRgb& radiance) {
    // A Fibonacci spiral: nearly uniform, deterministic, 16384 directions (spacing about 1.6 degrees).
    constexpr int kDirections = 16384;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    ShRgb e = irradiance(radiance);
    RingingReport r;
    r.minLighting = std::numeric_limits<float>::max();
    r.minIrradiance = std::numeric_limits<float>::max();
    for (int k = 0; k < kDirections; ++k) {
        double z = 1.0 - (2.0 * k + 1.0) / kDirections, s = std::sqrt(1.0 - z * z), phi = golden * k;
        glm::vec3 d(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z));
        glm::vec3 l = reconstruct(radiance, d), irr = reconstruct(e, d);
        float lmin = std::min({l.r, l.g, l.b});
        if (lmin < r.minLighting) {
            r.minLighting = lmin;
            r.minLightingDirection = d;
        }
        r.minIrradiance = std::min({r.minIrradiance, irr.r, irr.g, irr.b});
    }
    return r;
}

} // namespace vkprt::sh
