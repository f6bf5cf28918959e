// tests/cpu/sh_test.cpp: the SH basis against closed forms, its recurrence tables against their formulas,
// orthonormality by quadrature, probe projection and the clamped-cosine convolution.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "math/sh.h"
#include "math/sh_projection.h"
#include "scene/probe_projection.h"
#include "math/sh_rotation.h"
#include "reference_data.h"

#include <glm/gtc/matrix_transform.hpp>
#include "scene/probe.h"
#include "shared/probe_mapping.h"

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

namespace {
// A lat-long probe whose texels hold f = sum c_i Y_i sampled at their centres.
Probe synthesize(const sh::ShRgb& c, uint32_t width, uint32_t height) {
    Probe p = makeConstantProbe(glm::vec3(0.0f), width, height);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            glm::vec3 v = sh::reconstruct(c, gpu::directionFromLatLongUv(glm::vec2((x + 0.5f) / width, (y + 0.5f) / height)));
            for (int k = 0; k < 3; ++k) p.rgb[3 * (size_t(y) * width + x) + k] = v[k];
        }
    return p;
}

sh::ShRgb randomCoefficients(int bands, uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n;
    sh::ShRgb c(bands);
    for (glm::vec3& v : c.c) v = 0.3f * glm::vec3(n(rng), n(rng), n(rng));
    return c;
}

double maxError(const sh::ShRgb& a, const sh::ShRgb& b) {
    double e = 0.0;
    for (size_t i = 0; i < a.c.size(); ++i) e = std::max(e, double(glm::length(a.c[i] - b.c[i])));
    return e;
}
} // namespace

TEST(ShProjection, SynthesizedProbeProjectsBackToItsCoefficients) {
    for (int bands : {3, 5}) {
        sh::ShRgb c = randomCoefficients(bands, 5);
        double e = maxError(sh::projectProbe(synthesize(c, 512, 256), bands), c);
        EXPECT_LT(e, 1e-4) << bands << " bands";
    }
    // At 8 bands the texel grid itself costs more than 1e-4 at 512x256, but the error is second order in the
    // texel size: it falls about fourfold when the resolution doubles.
    sh::ShRgb c = randomCoefficients(8, 6);
    double coarse = maxError(sh::projectProbe(synthesize(c, 512, 256), 8), c);
    double fine = maxError(sh::projectProbe(synthesize(c, 1024, 512), 8), c);
    std::printf("8-band round trip: max error %.3g at 512x256, %.3g at 1024x512\n", coarse, fine);
    EXPECT_LT(coarse, 1e-3);
    EXPECT_LT(fine, coarse / 3.0);
}

TEST(ShProjection, EachBasisFunctionProjectsToItsUnitVector) {
    constexpr uint32_t kWidth = 512, kHeight = 256;
    std::vector<float> basis(size_t(kWidth) * kHeight * 64); // every texel's 64 basis values, computed once
    for (uint32_t y = 0; y < kHeight; ++y)
        for (uint32_t x = 0; x < kWidth; ++x)
            sh::evaluate(gpu::directionFromLatLongUv(glm::vec2((x + 0.5f) / kWidth, (y + 0.5f) / kHeight)), 8,
                         &basis[(size_t(y) * kWidth + x) * 64]);
    Probe p = makeConstantProbe(glm::vec3(0.0f), kWidth, kHeight);
    for (int i = 0; i < 64; ++i) {
        for (size_t t = 0; t < size_t(kWidth) * kHeight; ++t) p.rgb[3 * t] = p.rgb[3 * t + 1] = p.rgb[3 * t + 2] = basis[t * 64 + i];
        sh::ShRgb back = sh::projectProbe(p, 8);
        for (int j = 0; j < 64; ++j) ASSERT_NEAR(back.c[j].g, i == j ? 1.0f : 0.0f, 1e-3f) << "Y" << i << " -> " << j;
    }
}

TEST(ShLights, ConstantSkyIsBandZeroOnly) {
    sh::ShRgb c = sh::projectConstant(glm::vec3(1.0f, 0.5f, 2.0f), 8);
    EXPECT_NEAR(c.c[0].r, 2 * std::sqrt(kPi), 1e-6);
    EXPECT_NEAR(c.c[0].b, 4 * std::sqrt(kPi), 1e-5);
    for (int i = 1; i < 64; ++i) EXPECT_EQ(glm::length(c.c[i]), 0.0f);
}

// The closed-form cap coefficients against a synthesized probe holding the disc, projected numerically.
TEST(ShLights, DiscLightMatchesItsNumericalProjection) {
    sh::DirectionalLight light;
    light.direction = glm::normalize(glm::vec3(0.4f, 0.7f, -0.3f));
    light.irradiance = glm::vec3(2.0f);
    light.angularRadius = 0.35f;
    sh::ShRgb exact = sh::projectDirectional(light, 6);
    float radiance = 2.0f / float(kPi * std::sin(0.35) * std::sin(0.35));
    Probe p = makeConstantProbe(glm::vec3(0.0f), 2048, 1024);
    for (uint32_t y = 0; y < p.height; ++y)
        for (uint32_t x = 0; x < p.width; ++x) {
            glm::vec3 d = gpu::directionFromLatLongUv(glm::vec2((x + 0.5f) / p.width, (y + 0.5f) / p.height));
            float v = glm::dot(d, light.direction) >= std::cos(0.35f) ? radiance : 0.0f;
            for (int k = 0; k < 3; ++k) p.rgb[3 * (size_t(y) * p.width + x) + k] = v;
        }
    sh::ShRgb numeric = sh::projectProbe(p, 6);
    for (int i = 0; i < 36; ++i) EXPECT_NEAR(exact.c[i].g, numeric.c[i].g, 2e-3 * 2.0) << i;
    // Its irradiance at normal incidence is the stated one, up to the clamped cosine's bands 6 and up that a
    // 6-band set leaves out (about 2% for a disc this wide).
    EXPECT_NEAR(sh::reconstruct(sh::irradiance(exact), light.direction).g, 2.0f, 0.05f);
}

TEST(ShLights, DeltaIsTheLimitOfSmallDiscsAndSunSkyAdds) {
    sh::DirectionalLight delta;
    delta.direction = glm::normalize(glm::vec3(-0.2f, 0.9f, 0.4f));
    delta.irradiance = glm::vec3(3.0f, 2.0f, 1.0f);
    sh::DirectionalLight disc = delta;
    disc.angularRadius = 0.0047f; // the sun
    sh::ShRgb a = sh::projectDirectional(delta, 8), b = sh::projectDirectional(disc, 8);
    float y[64];
    sh::evaluate(delta.direction, 8, y);
    for (int i = 0; i < 64; ++i) {
        EXPECT_NEAR(a.c[i].r, 3.0f * y[i], 1e-5f) << i; // a delta projects to E Y_i(direction)
        EXPECT_NEAR(a.c[i].r, b.c[i].r, 1e-3f * std::abs(a.c[i].r) + 1e-5f) << i;
    }
    sh::ShRgb both = sh::projectSunSky(delta, glm::vec3(0.5f), 8);
    EXPECT_NEAR(both.c[0].g, a.c[0].g + 0.5f * 2 * std::sqrt(kPi), 1e-5);
    EXPECT_NEAR(both.c[5].g, a.c[5].g, 1e-6);
    // The hemisphere sky: irradiance pi L facing up, 0 facing down (band-limited: approximately).
    sh::ShRgb sky = sh::irradiance(sh::projectHemisphereSky(glm::vec3(1.0f), 8));
    EXPECT_NEAR(sh::reconstruct(sky, glm::vec3(0, 1, 0)).g, kPi, 0.02);
    EXPECT_NEAR(sh::reconstruct(sky, glm::vec3(0, -1, 0)).g, 0.0, 0.02);
    EXPECT_NEAR(sh::reconstruct(sky, glm::vec3(1, 0, 0)).g, kPi / 2, 1e-4);
}

TEST(ShWindow, KeepsBandZeroAndReducesRinging) {
    sh::DirectionalLight sun;
    sun.direction = glm::vec3(0, 1, 0);
    sun.irradiance = glm::vec3(10.0f);
    sh::ShRgb raw = sh::projectDirectional(sun, 8);
    sh::RingingReport before = sh::ringing(raw);
    EXPECT_LT(before.minLighting, -0.1f); // a delta rings hard at 8 bands
    for (sh::Window w : {sh::Window::Hanning, sh::Window::Lanczos}) {
        sh::ShRgb windowed = sh::applyWindow(raw, w, 1.0);
        EXPECT_EQ(windowed.c[0], raw.c[0]);
        sh::RingingReport after = sh::ringing(windowed);
        EXPECT_GT(after.minLighting, before.minLighting * 0.5f) << "window " << int(w);
        EXPECT_GE(after.minIrradiance, before.minIrradiance);
        // Band weights fall monotonically and strength 0 is the identity.
        for (int l = 1; l < 8; ++l) EXPECT_LE(sh::windowWeight(w, 1.0, l, 8), sh::windowWeight(w, 1.0, l - 1, 8));
        EXPECT_EQ(maxError(sh::applyWindow(raw, w, 0.0), raw), 0.0);
    }
    EXPECT_NEAR(sh::windowWeight(sh::Window::Hanning, 1.0, 4, 8), 0.5, 1e-12); // (1 + cos(pi/2)) / 2
    EXPECT_NEAR(sh::windowWeight(sh::Window::Lanczos, 1.0, 4, 8), 2.0 / kPi, 1e-12); // sin(pi/2) / (pi/2)
}

// The independent reference (numpy/scipy, tests/data/sh-reference.json): all 64 basis functions at its 38
// directions, and the exact unoccluded transfer vectors.
TEST(ShReference, BasisMatchesTheIndependentReference) {
    test::ShReference ref = test::loadShReference();
    ASSERT_EQ(ref.bands, 8);
    ASSERT_EQ(ref.directions.size(), ref.values.size());
    ASSERT_GE(ref.directions.size(), 38u);
    float y[64];
    for (size_t k = 0; k < ref.directions.size(); ++k) {
        sh::evaluate(glm::vec3(glm::normalize(ref.directions[k])), 8, y);
        for (int i = 0; i < 64; ++i) ASSERT_NEAR(y[i], ref.values[k][i], 1e-5) << "direction " << k << " Y" << i;
    }
}

TEST(ShReference, UnoccludedTransferMatchesTheReference) {
    test::ShReference ref = test::loadShReference();
    ASSERT_FALSE(ref.unoccludedTransfer.empty());
    float t[64];
    for (const auto& [normal, expected] : ref.unoccludedTransfer) {
        sh::unoccludedTransfer(glm::vec3(glm::normalize(normal)), 8, t);
        for (int i = 0; i < 64; ++i) ASSERT_NEAR(t[i], expected[i], 1e-5) << "normal " << normal.x << "," << normal.y << "," << normal.z << " T" << i;
        // With this normalisation constant radiance 1 shades to exactly 1.
        EXPECT_NEAR(2.0 * std::sqrt(kPi) * t[0], 1.0, 1e-6);
    }
}

TEST(ShLights, RotatedZonalEqualsTheZonalTurnedByAnShRotation) {
    std::vector<double> zonal(6);
    for (int l = 0; l < 6; ++l) zonal[l] = sh::capZonal(l, 0.6);
    glm::vec3 axis = glm::normalize(glm::vec3(0.3f, -0.5f, 0.81f));
    sh::ShRgb aboutZ = sh::rotateZonal(zonal, glm::vec3(0, 0, 1), glm::vec3(1.0f), 6);
    // The rotation taking +z onto `axis` (about z x axis).
    glm::vec3 k = glm::normalize(glm::cross(glm::vec3(0, 0, 1), axis));
    float angle = std::acos(axis.z);
    glm::mat3 r = glm::mat3(glm::rotate(glm::mat4(1.0f), angle, k));
    sh::ShRgb turned = sh::ShRotation::fromMatrix(r, 6).apply(aboutZ);
    sh::ShRgb direct = sh::rotateZonal(zonal, axis, glm::vec3(1.0f), 6);
    for (int i = 0; i < 36; ++i) EXPECT_NEAR(turned.c[i].g, direct.c[i].g, 1e-5f) << i;
}
