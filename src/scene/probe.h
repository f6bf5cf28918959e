// src/scene/probe.h: HDR light probes (environment maps) loaded from .exr or .hdr files, with the texel
// solid angles that SH projection needs. The direction <-> image mapping itself lives in
// shaders/shared/probe_mapping.h so that the shaders sample exactly where the CPU does.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/error.h"

namespace vkprt {

// Numerically equal to PROBE_LAYOUT_* in probe_mapping.h, so a layout can be handed to a shader as is.
enum class ProbeLayout : uint32_t { LatLong = 0, Angular = 1 };

// Auto: a square image is an angular map, a 2:1 image a lat-long map, anything else an error.
enum class ProbeLayoutRequest { Auto, LatLong, Angular };

// Radiance in linear RGB, finite and non-negative (the loader replaces NaN/Inf with 0 and clamps negatives).
struct Probe {
    std::string path; // file it came from, or a description for synthetic probes
    ProbeLayout layout = ProbeLayout::LatLong;
    uint32_t width = 0, height = 0;
    std::vector<float> rgb; // width*height*3 floats, row 0 = top row of the image file

    glm::vec3 texel(uint32_t x, uint32_t y) const;
    // The texel whose area contains probeUvFromDirection(normalize(direction)); lat-long wraps around in u,
    // everything else clamps to the image. `direction` need not be unit length but must not be zero.
    glm::vec3 sampleNearest(glm::vec3 direction) const;
};

// Reads .exr (OpenEXR: half or float, scanline or tiled, channels R,G,B[,A], Y, or Y,RY,BY) or .hdr/.pic
// (Radiance RGBE). The image is the file's data window; alpha is dropped. Every problem with the file is an
// Error whose one-line message starts with the path.
Result<Probe> loadProbe(const std::string& path, ProbeLayoutRequest layout = ProbeLayoutRequest::Auto);

// A lat-long probe with the same radiance in every texel (tests, and the default environment).
Probe makeConstantProbe(glm::vec3 radiance, uint32_t width = 64, uint32_t height = 32);

// A lat-long probe of a disc light (a sun of angular radius `angularRadius` radians toward `direction`, with
// uniform radiance irradiance / (pi sin^2 a), as sh::DirectionalLight) over a constant sky. Texels whose centre
// lies in the disc take its radiance; a disc narrower than a texel marks the texel its centre falls in with
// the same flux (so that it shows). For the background: the SH of such a light is exact from
// sh::projectSunSky, not from these texels.
Probe makeSunSkyProbe(glm::vec3 direction, float angularRadius, glm::vec3 irradiance, glm::vec3 sky,
                      uint32_t width = 512, uint32_t height = 256);

// Solid angle in steradians covered by texel (x, y); the sum over all texels is 4 pi.
//  - Lat-long: exact, (2 pi / W) * (cos theta0 - cos theta1) for the texel's polar band [theta0, theta1].
//  - Angular: the mapping's Jacobian, 4 pi sin(pi r) / r per unit of uv area, integrated numerically.
//    Texels entirely inside the disc use a 4x4 Gauss-Legendre rule (relative error far below 1e-4).
//    Rim texels whose centre is inside the disc get the solid angle of their covered part only, from a
//    32x32 midpoint sub-sampling; texels whose centre lies outside the disc get 0, because their value is
//    mostly the black surround of the disc, not sky. The Jacobian vanishes at the rim, so the slivers left
//    out are tiny: the sum is within 4e-4 of 4 pi from 16x16 up (7e-5 at 64x64, 7e-6 at 256x256).
double probeTexelSolidAngle(const Probe& probe, uint32_t x, uint32_t y);

// Four directions and weights over texel (x, y) for integrating a smooth function f against the probe:
// sum(weight * f(direction)) approximates the integral of f over the texel's solid angle, and the weights
// sum to probeTexelSolidAngle. Lat-long: 2x2 Gauss-Legendre in (cos theta, phi), whose area element is the
// solid angle itself. Angular: 2x2 Gauss-Legendre in image coordinates weighted by the mapping's Jacobian
// (points outside the disc weigh 0). SH projection uses this, so a piecewise-constant probe projects with an
// error of the fourth order in the texel size instead of the second order of texel-centre sampling.
struct TexelPoint {
    glm::vec3 direction;
    double weight;
};
std::array<TexelPoint, 4> probeTexelQuadrature(const Probe& probe, uint32_t x, uint32_t y);

// "latlong" or "angular" (any case), for --probe-layout; the CLI handles "auto" itself.
Result<ProbeLayout> parseProbeLayout(std::string_view name);

} // namespace vkprt
