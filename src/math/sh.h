// src/math/sh.h: spherical harmonics on the CPU: basis evaluation, the clamped-cosine (irradiance)
// convolution, reconstruction, analytic lights and deringing. Probe projection: sh_projection.h; rotation:
// sh_rotation.h.
// Convention (defined once, in shaders/shared/sh_basis.h, which the shaders include too): real orthonormal
// SH, flat index i = l*(l+1)+m, Condon-Shortley phase included, polar axis +z, phi from +x toward +y,
// directions in the scene's glTF axes (+y up). Radiance coefficients L_i = integral of L(s) Y_i(s) ds.
#pragma once

#include <array>
#include <vector>


#include <glm/glm.hpp>

#include "shared/sh_basis.h"

namespace vkprt::sh {

constexpr int kMaxBands = SH_MAX_BANDS;
constexpr int coeffCount(int bands) { return bands * bands; }
constexpr int index(int l, int m) { return l * (l + 1) + m; }

// Writes the bands*bands basis values at unit direction `d` into out[0 .. bands*bands).
void evaluate(glm::vec3 d, int bands, float* out);

// RGB coefficients of one function on the sphere (radiance, irradiance, ...).
struct ShRgb {
    int bands = 0;
    std::vector<glm::vec3> c; // bands*bands entries in index order
    explicit ShRgb(int b = 3) : bands(b), c(static_cast<size_t>(b) * b, glm::vec3(0.0f)) {}
};

// Zonal coefficients of the clamped cosine max(cos theta, 0) convolution: E_lm = A_l L_lm, with A_0 = pi,
// A_1 = 2 pi / 3, A_2 = pi / 4, zero for odd l > 1 (Ramamoorthi and Hanrahan 2001).
double clampedCosineBand(int l);

// Irradiance E(n) = integral of L(s) max(n.s, 0) ds, as SH coefficients of the same band count.
ShRgb irradiance(const ShRgb& radiance);

// The transfer vector of an unoccluded point with unit normal n: T_i = (1/pi) integral of max(n.s, 0) Y_i(s)
// ds = (A_l / pi) Y_i(n). Under constant radiance 1 (L_0 = 2 sqrt(pi)), sum L_i T_i = 1.
void unoccludedTransfer(glm::vec3 n, int bands, float* out);

// Sum of c_i Y_i(d).
glm::vec3 reconstruct(const ShRgb& coefficients, glm::vec3 d);

// ---- analytic lights (exact: zonal harmonics rotated to the light's direction) ------------------------
// Radiometry: `irradiance` is what a surface facing the light receives (W/m^2-like units, RGB); a disc of
// angular radius a has uniform radiance irradiance / (pi sin^2 a), so its irradiance at normal incidence
// is the same as the delta light's. Directions point from the scene toward the light, in scene axes.

// Coefficient of Y_l0 of the indicator of a cap of half-angle `angularRadius` around +z:
// 2 pi N_l * integral_{cos a}^{1} P_l(t) dt, with N_l = sqrt((2l+1)/(4 pi)).
double capZonal(int l, double angularRadius);

// f_lm = sqrt(4 pi / (2l+1)) z_l Y_lm(axis): the zonal function with coefficients z_l turned to `axis`.
ShRgb rotateZonal(const std::vector<double>& zonal, glm::vec3 axis, glm::vec3 scale, int bands);

struct DirectionalLight {
    glm::vec3 direction{0.0f, 1.0f, 0.0f}; // toward the light
    glm::vec3 irradiance{1.0f};            // received by a surface facing it
    float angularRadius = 0.0f;            // radians; 0 is a delta (the sun is about 0.0047)
};
ShRgb projectDirectional(const DirectionalLight& light, int bands);
// Constant radiance from every direction: only L_00 = 2 sqrt(pi) L is non-zero.
ShRgb projectConstant(glm::vec3 radiance, int bands);
// Constant radiance from the upper hemisphere (s.y > 0) only: a 90-degree cap around +y.
ShRgb projectHemisphereSky(glm::vec3 radiance, int bands);
// A sun (delta or disc) plus a constant sky.
ShRgb projectSunSky(const DirectionalLight& sun, glm::vec3 skyRadiance, int bands);

ShRgb operator+(const ShRgb& a, const ShRgb& b);
ShRgb operator*(const ShRgb& a, float s);

// ---- deringing (Sloan, "Stupid Spherical Harmonics (SH) Tricks", GDC 2008, section on windowing) -------
// Band l of an n-band set is multiplied by w_l, with t = strength * l / n:
//   Hanning  w_l = (1 + cos(pi t)) / 2      Lanczos  w_l = sin(pi t) / (pi t)      (w_l = 0 once t >= 1)
// strength 0 changes nothing; strength 1 puts the window's zero at band n, the first band not kept, so
// every kept band survives, attenuated; larger strengths cut harder. Band 0 is never changed.
enum class Window { None, Hanning, Lanczos };
double windowWeight(Window window, double strength, int l, int bands);
ShRgb applyWindow(const ShRgb& coefficients, Window window, double strength);

// The ringing diagnostic: the most negative values, over a dense set of directions and over the three
// channels, of the reconstructed radiance and of the irradiance E(n) (the shading of a white diffuse
// surface is E/pi). Negative values are light that does not exist.
struct RingingReport {
    float minLighting = 0.0f;
    float minIrradiance = 0.0f;
    glm::vec3 minLightingDirection{0.0f};
};
RingingReport ringing(const ShRgb& radiance);

} // namespace vkprt::sh
