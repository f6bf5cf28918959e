// tests/cpu/sh_test.cpp: the SH basis against closed forms, its recurrence tables against their formulas,
// orthonormality by quadrature, probe projection and the clamped-cosine convolution.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "math/sh.h"
#include "scene/probe.h"

using namespace vkprt;

namespace {
constexpr double kPi = std::numbers::pi;

glm::vec3 randomDirection(std::mt19937& rng) {
    std::normal_distribution<float> n;
    glm::vec3 d(n(rng), n(rng), n(rng));
    return glm::normalize(d);
}
} // namespace

TEST(ShBasis, TablesMatchTheirClosedForms) {
    for (int m = 1; m < SH_MAX_BANDS; ++m) {
        double expected = -std::sqrt((2.0 * m + 1) / (2.0 * m)) * (m == 1 ? std::sqrt(2.0) : 1.0);
        EXPECT_FLOAT_EQ(gpu::SH_DIAG[m], float(expected)) << m;
    }
    for (int m = 0; m < SH_MAX_BANDS; ++m) EXPECT_FLOAT_EQ(gpu::SH_SUB[m], float(std::sqrt(2.0 * m + 3)));
    for (int l = 0; l < SH_MAX_BANDS; ++l) {
        for (int m = 0; m <= l; ++m) {
            double a = 0, b = 0;
            if (l >= m + 2) {
                a = std::sqrt((4.0 * l * l - 1) / (double(l) * l - double(m) * m));
                b = std::sqrt((double(l - 1) * (l - 1) - double(m) * m) / (4.0 * (l - 1) * (l - 1) - 1));
            }
            EXPECT_FLOAT_EQ(gpu::SH_REC_A[SH_TRI(l, m)], float(a)) << l << "," << m;
            EXPECT_FLOAT_EQ(gpu::SH_REC_B[SH_TRI(l, m)], float(b)) << l << "," << m;
        }
    }
}

// Closed forms of Sloan's "Stupid SH Tricks", appendix A1 (Condon-Shortley phase, polar axis z).
TEST(ShBasis, MatchesClosedFormsUpToBandTwo) {
    std::mt19937 rng(3);
    for (int k = 0; k < 200; ++k) {
        glm::vec3 d = randomDirection(rng);
        float y[9];
        sh::evaluate(d, 3, y);
        double x = d.x, yy = d.y, z = d.z;
        double expected[9] = {
            0.5 * std::sqrt(1 / kPi),
            -std::sqrt(3 / (4 * kPi)) * yy,
            std::sqrt(3 / (4 * kPi)) * z,
            -std::sqrt(3 / (4 * kPi)) * x,
            0.5 * std::sqrt(15 / kPi) * x * yy,
            -0.5 * std::sqrt(15 / kPi) * yy * z,
            0.25 * std::sqrt(5 / kPi) * (3 * z * z - 1),
            -0.5 * std::sqrt(15 / kPi) * x * z,
            0.25 * std::sqrt(15 / kPi) * (x * x - yy * yy),
        };
        for (int i = 0; i < 9; ++i) EXPECT_NEAR(y[i], expected[i], 2e-6) << "coefficient " << i;
    }
}

// Orthonormality of all 64 functions, by Gauss-Legendre in cos(theta) times a uniform rule in phi
// (exact for these polynomials of degree <= 14).
TEST(ShBasis, IsOrthonormalByQuadrature) {
    constexpr int kTheta = 16, kPhi = 32, n = 64;
    // Gauss-Legendre nodes on [-1, 1] by Newton iteration.
    std::vector<double> nodes(kTheta), weights(kTheta);
    for (int i = 0; i < kTheta; ++i) {
        double z = std::cos(kPi * (i + 0.75) / (kTheta + 0.5)), dp = 0;
        for (int it = 0; it < 50; ++it) {
            double p0 = 1, p1 = z;
            for (int k = 2; k <= kTheta; ++k) {
                double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = kTheta * (z * p1 - p0) / (z * z - 1);
            z -= p1 / dp;
        }
        nodes[i] = z;
        weights[i] = 2 / ((1 - z * z) * dp * dp);
    }
    std::vector<double> gram(n * n, 0.0);
    float y[n];
    for (int i = 0; i < kTheta; ++i) {
        for (int j = 0; j < kPhi; ++j) {
            double phi = 2 * kPi * (j + 0.5) / kPhi, s = std::sqrt(1 - nodes[i] * nodes[i]);
            sh::evaluate(glm::vec3(s * std::cos(phi), s * std::sin(phi), nodes[i]), 8, y);
            double w = weights[i] * 2 * kPi / kPhi;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) gram[a * n + b] += w * y[a] * y[b];
        }
    }
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) EXPECT_NEAR(gram[a * n + b], a == b ? 1.0 : 0.0, 2e-5) << a << "," << b;
}

TEST(ShProjection, ConstantProbeProjectsToBandZeroOnly) {
    Probe probe = makeConstantProbe(glm::vec3(1.0f, 2.0f, 0.5f), 256, 128);
    sh::ShRgb c = sh::projectProbe(probe, 3);
    double l0 = 2 * std::sqrt(kPi); // integral of Y00 over the sphere
    EXPECT_NEAR(c.c[0].r, l0 * 1.0, 1e-4);
    EXPECT_NEAR(c.c[0].g, l0 * 2.0, 2e-4);
    EXPECT_NEAR(c.c[0].b, l0 * 0.5, 1e-4);
    for (int i = 1; i < 9; ++i) EXPECT_NEAR(glm::length(c.c[i]), 0.0, 1e-5) << i;
}

TEST(ShProjection, ConstantAngularMapProjectsToBandZeroOnly) {
    Probe probe = makeConstantProbe(glm::vec3(1.0f), 256, 256);
    probe.layout = ProbeLayout::Angular;
    sh::ShRgb c = sh::projectProbe(probe, 4);
    EXPECT_NEAR(c.c[0].r, 2 * std::sqrt(kPi), 1e-4);
    // The rim (+z) is squeezed into a thin ring of partly covered texels: a little less exact than lat-long.
    for (int i = 1; i < 16; ++i) EXPECT_NEAR(glm::length(c.c[i]), 0.0, 2e-4) << i;
}

TEST(ShIrradiance, ClampedCosineBandsAreRamamoorthiHanrahan) {
    EXPECT_NEAR(sh::clampedCosineBand(0), kPi, 1e-12);
    EXPECT_NEAR(sh::clampedCosineBand(1), 2 * kPi / 3, 1e-12);
    EXPECT_NEAR(sh::clampedCosineBand(2), kPi / 4, 1e-12);
    EXPECT_NEAR(sh::clampedCosineBand(3), 0.0, 1e-12);
    EXPECT_NEAR(sh::clampedCosineBand(4), -kPi / 24, 1e-12);
    EXPECT_NEAR(sh::clampedCosineBand(6), kPi / 64, 1e-12);
}

// L(s) = 1 + s.y lies in bands 0 and 1, so its 3-band irradiance is exact: E(n) = pi + (2 pi / 3) n.y.
TEST(ShIrradiance, LinearSkyGivesTheExactIrradiance) {
    Probe probe = makeConstantProbe(glm::vec3(1.0f), 512, 256);
    for (uint32_t y = 0; y < probe.height; ++y) {
        float up = std::cos((y + 0.5f) / probe.height * float(kPi)); // direction.y of this row
        for (uint32_t x = 0; x < probe.width; ++x)
            for (int c = 0; c < 3; ++c) probe.rgb[3 * (size_t(y) * probe.width + x) + c] = 1.0f + up;
    }
    sh::ShRgb e = sh::irradiance(sh::projectProbe(probe, 3));
    for (glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), glm::vec3(1, 0, 0), glm::normalize(glm::vec3(1, 1, 1))})
        EXPECT_NEAR(sh::reconstruct(e, n).g, kPi + 2 * kPi / 3 * n.y, 2e-4) << n.x << "," << n.y << "," << n.z;
}
