// src/math/sh.h: spherical harmonics on the CPU: basis evaluation, projection of light probes, the clamped-
// cosine (irradiance) convolution and reconstruction.
// Convention (defined once, in shaders/shared/sh_basis.h, which the shaders include too): real orthonormal
// SH, flat index i = l*(l+1)+m, Condon-Shortley phase included, polar axis +z, phi from +x toward +y,
// directions in the scene's glTF axes (+y up). Radiance coefficients L_i = integral of L(s) Y_i(s) ds.
#pragma once

#include <array>
#include <vector>

#include <glm/glm.hpp>

#include "shared/sh_basis.h"

namespace vkprt {
struct Probe;
}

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

// Projection of a probe, each texel a constant over its true solid angle, integrated by probeTexelQuadrature.
ShRgb projectProbe(const Probe& probe, int bands);

// Zonal coefficients of the clamped cosine max(cos theta, 0) convolution: E_lm = A_l L_lm, with A_0 = pi,
// A_1 = 2 pi / 3, A_2 = pi / 4, zero for odd l > 1 (Ramamoorthi and Hanrahan 2001).
double clampedCosineBand(int l);

// Irradiance E(n) = integral of L(s) max(n.s, 0) ds, as SH coefficients of the same band count.
ShRgb irradiance(const ShRgb& radiance);

// Sum of c_i Y_i(d).
glm::vec3 reconstruct(const ShRgb& coefficients, glm::vec3 d);

} // namespace vkprt::sh
