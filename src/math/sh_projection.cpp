// src/math/sh_projection.cpp: the lat-long tables of the exact probe projection, shared by the CPU projection
// (src/scene/probe_projection.cpp) and the GPU's.
#include "math/sh_projection.h"

#include <cmath>
#include <numbers>

#include "core/check.h"
#include "math/sh_rotation.h"
#include "shared/sh_project_types.h"

namespace vkprt::sh {
namespace {

constexpr double kPi = std::numbers::pi;

// 8-point Gauss-Legendre on [-1, 1].
constexpr double kGaussNode[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                  -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                  0.7966664774136267,  0.9602898564975363};
constexpr double kGaussWeight[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                    0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                    0.2223810344533745, 0.1012285362903763};

// integral over [t0, t1] of Theta_lm(t) sin t dt for m >= 0, where Y_lm(p) = Theta_lm(t) cos(m f) in the
// probe frame: Theta_lm is the basis at (sin t, 0, cos t). Rows are split so that each piece spans at most
// 0.25 / bands radians: Gauss-Legendre of order 8 is then exact to double rounding for these smooth functions.
void rowIntegrals(double t0, double t1, int bands, float* out) {
    const int n = bands * bands;
    std::vector<double> sum(n, 0.0);
    int pieces = std::max(1, int(std::ceil((t1 - t0) * bands / 0.25)));
    double h = (t1 - t0) / pieces;
    for (int piece = 0; piece < pieces; ++piece) {
        double a = t0 + piece * h;
        for (int g = 0; g < 8; ++g) {
            double t = a + 0.5 * h * (1.0 + kGaussNode[g]);
            double w = 0.5 * h * kGaussWeight[g] * std::sin(t);
            gpu::ShBasis y = gpu::shEvaluate(glm::vec3(float(std::sin(t)), 0.0f, float(std::cos(t))), bands);
            for (int i = 0; i < n; ++i) sum[i] += w * y.v[i];
        }
    }
    for (int i = 0; i < n; ++i) out[i] = static_cast<float>(sum[i]);
}

} // namespace

glm::mat3 sceneFromProbeFrame() {
    // Columns are the images of the probe frame's x, y, z axes: x -> -z, y -> -x, z -> +y.
    return glm::mat3(glm::vec3(0, 0, -1), glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0));
}

LatLongTables makeLatLongTables(uint32_t width, uint32_t height, int bands) {
    PRT_ASSERT(bands >= 1 && bands <= SH_MAX_BANDS, "SH band count out of range");
    LatLongTables t;
    t.bands = bands;
    t.width = width;
    t.height = height;
    const int terms = 2 * bands - 1;
    t.columns.resize(size_t(terms) * width);
    for (uint32_t x = 0; x < width; ++x) {
        double f = gpu::shLatLongColumnAzimuth(x, width);
        for (int m = 0; m < bands; ++m) {
            t.columns[size_t(gpu::shAzimuthTerm(m, bands)) * width + x] = float(std::cos(m * f));
            if (m > 0) t.columns[size_t(gpu::shAzimuthTerm(-m, bands)) * width + x] = float(std::sin(m * f));
        }
    }
    // Over a column of width w centred on f, the integral of cos(m f') is (2/m) sin(m w/2) cos(m f) (w for
    // m = 0), and likewise for sin: that factor is the same for every column and goes into the row table.
    const double w = 2.0 * kPi / width;
    const int n = bands * bands;
    t.rows.resize(size_t(height) * n);
    for (uint32_t y = 0; y < height; ++y) {
        float* row = &t.rows[size_t(y) * n];
        rowIntegrals(kPi * y / height, kPi * (y + 1) / height, bands, row);
        for (int l = 0; l < bands; ++l)
            for (int m = 0; m <= l; ++m)
                row[index(l, m)] *= float(m == 0 ? w : 2.0 / m * std::sin(m * w / 2.0));
    }
    return t;
}

ShRgb combineLatLongRows(const LatLongTables& t, const std::vector<glm::vec3>& rowTerms) {
    const int bands = t.bands, n = bands * bands, terms = 2 * bands - 1;
    PRT_ASSERT(rowTerms.size() == size_t(t.height) * terms, "one set of azimuthal terms per row");
    std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
    for (uint32_t y = 0; y < t.height; ++y) {
        for (int l = 0; l < bands; ++l) {
            for (int m = -l; m <= l; ++m) {
                double r = t.rows[size_t(y) * n + index(l, std::abs(m))];
                sum[index(l, m)] += r * glm::dvec3(rowTerms[size_t(y) * terms + gpu::shAzimuthTerm(m, bands)]);
            }
        }
    }
    ShRgb probeFrame(bands);
    for (int i = 0; i < n; ++i) probeFrame.c[i] = glm::vec3(sum[i]);
    return probeFrameToScene(probeFrame);
}

ShRgb probeFrameToScene(const ShRgb& probeFrame) {
    // f(d) = g(P^-1 d) with P = sceneFromProbeFrame: the rotation rule of sh_rotation.h.
    return ShRotation::fromMatrix(sceneFromProbeFrame(), probeFrame.bands).apply(probeFrame);
}


} // namespace vkprt::sh
