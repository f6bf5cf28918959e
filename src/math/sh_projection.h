// src/math/sh_projection.h: the tables of the exact SH projection of light probes, which the CPU projection
// (src/scene/probe_projection.h) and the GPU's (src/render/sh_project_pass.cpp) both use, so that both compute
// the same sums.
// Each texel is taken as a constant over its true solid angle, and the basis is integrated over it:
//  - lat-long: separably, in the probe frame whose polar axis is the scene's +y (see sceneFromProbeFrame):
//    azimuthal integrals are exact (differences of sines), polar ones Gauss-Legendre of high order; the
//    result is then rotated into the scene's SH frame (polar axis +z) with the exact SH rotation;
//  - angular map: 2x2 Gauss points per texel weighted by the mapping's Jacobian (probeTexelQuadrature).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "math/sh.h"

namespace vkprt::sh {

// The rotation taking probe-frame directions p = (sin t cos f, sin t sin f, cos t), t the angle from the
// scene's +y and f = -(u - 0.5) * 2 pi, to scene directions: d = (-p.y, p.z, -p.x).
glm::mat3 sceneFromProbeFrame();

struct LatLongTables {
    int bands = 0;
    uint32_t width = 0, height = 0;
    std::vector<float> columns; // [term * width + column]: cos/sin(m f) at the column's centre azimuth
    std::vector<float> rows;    // [row * bands^2 + l(l+1)+m], m >= 0: integral over the row of the polar
                                // part, times the azimuthal integral's column-width factor for this m
};
LatLongTables makeLatLongTables(uint32_t width, uint32_t height, int bands);

// Probe-frame coefficients from the per-row azimuthal sums F[row][term] (RGB), then the rotation to scene SH.
ShRgb combineLatLongRows(const LatLongTables& tables, const std::vector<glm::vec3>& rowTerms);
ShRgb probeFrameToScene(const ShRgb& probeFrame);

} // namespace vkprt::sh
