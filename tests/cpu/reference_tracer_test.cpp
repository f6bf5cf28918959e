// tests/cpu/reference_tracer_test.cpp: the reference tracer (tests/reference/) checked on its own, before the GPU
// tests trust it: its contact policy ray by ray on one triangle (front and back faces, inside and beyond the band,
// a mirrored transform), its SH basis against closed forms and the product's (itself checked against scipy's
// values in sh_test.cpp), its frames against transfer::frameRotation, and its estimate against the analytic
// transfer of a plane under a square occluder.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "math/sh.h"
#include "reference/hard_scenes.h"
#include "reference/reference_tracer.h"
#include "transfer/transfer.h"

using namespace vkprt;

namespace {
constexpr double kPi = std::numbers::pi;

// One 2 x 2 m quad at y = 0 facing +y (two triangles), placed by `m`.
Scene quadScene(const glm::mat4& m) {
    Scene s;
    Mesh quad;
    test::appendGrid(quad, {-1, 0, 1}, {2, 0, 0}, {0, 0, -2}, 1, 1);
    test::addObject(s, test::finish(std::move(quad), "quad"), m);
    return s;
}
} // namespace

TEST(ReferenceTracer, ContactPolicyOnOneTriangle) {
    EXPECT_TRUE(reference::contactPolicyBlocks(0.5, false, 0.1, 0.5));  // beyond the band: either side
    EXPECT_TRUE(reference::contactPolicyBlocks(0.05, true, 0.1, 0.0));  // in the band, through the front
    // In the band, through the back: only when the origin lies behind the plane by more than 1/40 of the band.
    EXPECT_FALSE(reference::contactPolicyBlocks(0.05, false, 0.1, 0.002));
    EXPECT_TRUE(reference::contactPolicyBlocks(0.05, false, 0.1, 0.003));
    EXPECT_FALSE(reference::contactPolicyBlocks(-0.05, false, 0.1, 0.05)); // behind the origin: never
    EXPECT_TRUE(reference::contactPolicyBlocks(-0.05, true, 0.1, 0.0));
    EXPECT_FALSE(reference::contactPolicyBlocks(-0.2, true, 0.1, 0.0)); // behind the band

    const double band = 0.01;
    const glm::dvec3 up(0, 1, 0), down(0, -1, 0);
    for (bool mirrored : {false, true}) {
        // A mirror about y turns the quad's front face (its normals) to -y; glTF winds it the other way.
        reference::Tracer t(quadScene(mirrored ? glm::scale(glm::mat4(1), {1, -1, 1}) : glm::mat4(1)));
        const glm::dvec3 front = mirrored ? down : up; // the side the front face faces
        const std::string what = mirrored ? "mirrored" : "plain";
        uint32_t hit = 99;
        EXPECT_TRUE(t.occluded(glm::dvec3(0.1, 1, 0.2), down, band, &hit)) << what;
        EXPECT_EQ(hit, 0u);
        EXPECT_TRUE(t.occluded(glm::dvec3(0.1, -1, 0.2), up, band, nullptr)) << what;
        // Within the band: blocked going in through the front face, on either side of the plane; going out
        // through the back face only from behind the plane by more than 1/40 of the band (from inside a solid).
        const glm::dvec3 p(0.3, 0.0, 0.1); // inside one triangle, off the quad's diagonal
        EXPECT_TRUE(t.occluded(p + 0.5 * band * front, -front, band, nullptr)) << what;
        EXPECT_TRUE(t.occluded(p - 0.5 * band * front, -front, band, nullptr)) << what;
        EXPECT_FALSE(t.occluded(p + 0.5 * band * front, front, band, nullptr)) << what;
        EXPECT_TRUE(t.occluded(p - 0.5 * band * front, front, band, nullptr)) << what;
        EXPECT_FALSE(t.occluded(p - 0.01 * band * front, front, band, nullptr)) << what; // on the plane, nearly
        EXPECT_TRUE(t.occluded(p - 0.05 * band * front, front, band, nullptr)) << what;
        // Just beyond the band, a back face blocks too; a surface behind the band never does.
        EXPECT_TRUE(t.occluded(p - 1.5 * band * front, front, band, nullptr)) << what;
        EXPECT_FALSE(t.occluded(p + 1.5 * band * front, front, band, nullptr)) << what;
        EXPECT_FALSE(t.occluded(p - 1.5 * band * front, -front, band, nullptr)) << what;
        // Beside the quad: nothing.
        EXPECT_FALSE(t.occluded(glm::dvec3(1.5, 1, 0), down, band, nullptr)) << what;
    }
}

TEST(ReferenceTracer, ShBasisMatchesClosedFormsAndTheProductsBasis) {
    std::mt19937 rng(5);
    std::normal_distribution<double> g;
    for (int k = 0; k < 200; ++k) {
        glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
        double y[64];
        reference::shBasis(d, 8, y);
        const double c1 = std::sqrt(3.0 / (4.0 * kPi));
        EXPECT_NEAR(y[0], 0.5 / std::sqrt(kPi), 1e-12);
        EXPECT_NEAR(y[1], -c1 * d.y, 1e-12);
        EXPECT_NEAR(y[2], c1 * d.z, 1e-12);
        EXPECT_NEAR(y[3], -c1 * d.x, 1e-12);
        EXPECT_NEAR(y[4], 0.5 * std::sqrt(15.0 / kPi) * d.x * d.y, 1e-12);            // Y2-2
        EXPECT_NEAR(y[6], 0.25 * std::sqrt(5.0 / kPi) * (3 * d.z * d.z - 1), 1e-12);  // Y20
        EXPECT_NEAR(y[8], 0.25 * std::sqrt(15.0 / kPi) * (d.x * d.x - d.y * d.y), 1e-12); // Y22
        gpu::ShBasis product = gpu::shEvaluate(glm::vec3(d), 8);
        for (int i = 0; i < 64; ++i) EXPECT_NEAR(y[i], product.v[i], 2e-5) << "coefficient " << i;
    }
}

TEST(ReferenceTracer, FramesAreTheProductsFrameRotation) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int k = 0; k < 50; ++k) {
        glm::vec3 axis = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
        glm::vec3 scale(1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng));
        if (k % 2) scale.x = -scale.x; // mirrored
        glm::mat4 m = glm::translate(glm::mat4(1), {u(rng), u(rng), u(rng)}) *
                      glm::rotate(glm::mat4(1), 3.0f * u(rng), axis) * glm::scale(glm::mat4(1), scale);
        glm::dmat3 ours = reference::frameOf(m);
        glm::mat3 theirs = transfer::frameRotation(m);
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) EXPECT_NEAR(ours[c][r], theirs[c][r], 1e-5) << k;
        EXPECT_NEAR(glm::determinant(ours), 1.0, 1e-9);
    }
}

// A point under the centre of a square occluder of half-size a at height h loses 4 F(a/h, a/h) of its
// cosine-weighted hemisphere (the form factor to a rectangle from a point below its corner).
TEST(ReferenceTracer, SquareOccluderBlocksTheAnalyticFraction) {
    Scene s;
    Mesh receiver, occluder;
    test::appendGrid(receiver, {-0.01f, 0, 0.01f}, {0.02f, 0, 0}, {0, 0, -0.02f}, 2, 2);
    test::appendGrid(occluder, {-1, 1, -1}, {2, 0, 0}, {0, 0, 2}, 1, 1); // facing down
    test::addObject(s, test::finish(std::move(receiver), "receiver"));
    test::addObject(s, test::finish(std::move(occluder), "occluder"));
    reference::Estimator est{16384, 3, 5, 1e-4f};
    reference::Sums r = reference::trace(s, est, 0, est.samples);
    std::vector<double> t = r.estimate(est.samples);
    auto formFactor = [](double x, double y) {
        double sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
        return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * kPi);
    };
    const double expected = 1.0 - 4.0 * formFactor(1.0, 1.0);
    for (uint32_t v = 0; v < 9; ++v) EXPECT_NEAR(2.0 * std::sqrt(kPi) * t[v * 9], expected, 0.01) << "vertex " << v;
    EXPECT_TRUE(r.sees[0][1]);
    EXPECT_FALSE(r.sees[0][0]);
    // About half of the directions are above the horizon.
    EXPECT_NEAR(double(r.rays) / (double(r.vertexCount) * est.samples), 0.5, 0.01);
}

// The hard-case scenes are what they say: closed where they should be, in contact where they should be.
TEST(ReferenceTracer, HardScenesHaveTheirContacts) {
    Scene room = test::roomWithWindow();
    reference::Tracer t(room);
    uint32_t hit = 0;
    // From the room's centre: through the window (+x) the ray escapes, through a wall it does not.
    EXPECT_FALSE(t.occluded({0, 0.95, 0.0}, {1, 0, 0}, 1e-4, &hit));
    EXPECT_TRUE(t.occluded({0, 0.95, 0.0}, {-1, 0, 0}, 1e-4, &hit));
    EXPECT_TRUE(t.occluded({0, 0.95, 0.0}, {0, 1, 0}, 1e-4, &hit));
    Scene wall = test::wallOnFloor();
    reference::Tracer w(wall);
    // A floor vertex at the wall's foot looking through the wall's foot sees the wall (blocked), not past it.
    EXPECT_TRUE(w.occluded({0.0, 2e-4, 0.1 + 1e-4}, glm::normalize(glm::dvec3(0, 0.01, -1)), 4e-4, &hit));
    EXPECT_EQ(hit, 1u);
}
