// tests/cpu/deform_test.cpp: src/scene/deform.h: the bend and wave formulas, amount 0 as an exact identity,
// recomputed normals and bounds, degenerate meshes, and the kind names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "scene/deform.h"

using namespace vkprt;

namespace {

// A grid in the plane y = 0.5 facing +y, x from 1 to 5 (so cx = 3, hx = 2), z from 0 to 1, with authored
// normals that computeNormals would not produce, so that a test can tell copied normals from recomputed ones.
Mesh gridMesh(int columns = 16) {
    Mesh m;
    m.name = "grid";
    for (int i = 0; i <= columns; ++i)
        for (int k = 0; k <= 1; ++k) {
            m.positions.push_back({1.0f + 4.0f * float(i) / float(columns), 0.5f, float(k)});
            m.normals.push_back(glm::normalize(glm::vec3(0.1f, 1.0f, 0.2f)));
        }
    for (uint32_t i = 0; i < uint32_t(columns); ++i) {
        uint32_t a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3; // a, c at z = 0; b, d at z = 1
        m.indices.insert(m.indices.end(), {a, b, c, c, b, d});             // counter-clockwise seen from +y
    }
    computeBounds(m);
    return m;
}

bool sameBits(const Mesh& a, const Mesh& b) {
    return a.positions.size() == b.positions.size() && a.normals.size() == b.normals.size() &&
           std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(glm::vec3)) == 0 &&
           std::memcmp(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(glm::vec3)) == 0 &&
           a.indices == b.indices && a.name == b.name &&
           std::memcmp(&a.bounds, &b.bounds, sizeof(Bounds)) == 0;
}

} // namespace

TEST(Deform, BendFollowsTheParabola) {
    const Mesh rest = gridMesh();
    Mesh out;
    applyDeformation(rest, {DeformKind::Bend, 0.25f}, out);
    ASSERT_EQ(out.positions.size(), rest.positions.size());
    const double cx = 3.0, hx = 2.0;
    for (size_t i = 0; i < rest.positions.size(); ++i) {
        const glm::vec3 p = rest.positions[i], q = out.positions[i];
        const double u = (p.x - cx) / hx;
        EXPECT_EQ(q.x, p.x);
        EXPECT_EQ(q.z, p.z);
        EXPECT_NEAR(q.y, p.y + 0.25 * hx * u * u, 1e-6) << "vertex " << i;
    }
    // The ends rise by amount * hx = 0.5; the centre stays.
    EXPECT_NEAR(out.positions[0].y, 0.5f + 0.5f, 1e-6f);
    EXPECT_NEAR(out.positions.back().y, 0.5f + 0.5f, 1e-6f);
    EXPECT_NEAR(out.positions[16].y, 0.5f, 1e-6f); // column 8 of 16: x = 3
}

TEST(Deform, WaveFollowsTheSine) {
    const Mesh rest = gridMesh();
    Mesh out;
    applyDeformation(rest, {DeformKind::Wave, 0.1f, 2.0f}, out);
    const double minX = 1.0, hx = 2.0, pi = 3.14159265358979323846;
    for (size_t i = 0; i < rest.positions.size(); ++i) {
        const glm::vec3 p = rest.positions[i];
        const double expected = p.y + 0.1 * hx * std::sin(2.0 * pi * 2.0 * (p.x - minX) / (2.0 * hx));
        EXPECT_NEAR(out.positions[i].y, expected, 1e-6) << "vertex " << i;
    }
    // Two periods over the width: zero at minX, the first crest (+amount * hx) a quarter period in, at x = 1.5.
    EXPECT_NEAR(out.positions[0].y, 0.5f, 1e-6f);
    EXPECT_NEAR(out.positions[4].y, 0.5f + 0.2f, 1e-6f); // column 2 of 16: x = 1.5
    // The default frequency is one period across.
    applyDeformation(rest, {DeformKind::Wave, 0.1f}, out);
    EXPECT_NEAR(out.positions[8].y, 0.5f + 0.2f, 1e-6f); // column 4: x = 2, a quarter of the width
}

TEST(Deform, AmountZeroRestoresTheRestShapeBitForBit) {
    Mesh rest = gridMesh();
    rest.positions[3].y = -0.0f; // a negative zero must survive too (y + 0 would make it +0)
    computeBounds(rest);
    for (DeformKind kind : {DeformKind::Bend, DeformKind::Wave}) {
        Mesh out;
        applyDeformation(rest, {kind, 0.3f, 3.0f}, out); // deformed first, so the output holds other values
        ASSERT_FALSE(sameBits(rest, out));
        applyDeformation(rest, {kind, 0.0f, 3.0f}, out);
        EXPECT_TRUE(sameBits(rest, out)) << deformKindName(kind);
        EXPECT_TRUE(std::signbit(out.positions[3].y));
        EXPECT_EQ(out.normalsComputed, rest.normalsComputed);
        applyDeformation(rest, {kind, -0.0f}, out);
        EXPECT_TRUE(sameBits(rest, out));
    }
}

TEST(Deform, RecomputesUnitNormals) {
    const Mesh rest = gridMesh();
    Mesh out;
    applyDeformation(rest, {DeformKind::Bend, 0.5f}, out);
    ASSERT_EQ(out.normals.size(), out.positions.size());
    Mesh expected = out;
    computeNormals(expected);
    for (size_t i = 0; i < out.normals.size(); ++i) {
        EXPECT_NEAR(glm::length(out.normals[i]), 1.0f, 1e-5f);
        EXPECT_EQ(out.normals[i], expected.normals[i]) << "vertex " << i;
    }
    EXPECT_TRUE(out.normalsComputed);
    // The surface rises to the right of the centre, so normals there lean toward -x; to the left, toward +x.
    EXPECT_LT(out.normals.back().x, -0.1f);
    EXPECT_GT(out.normals.front().x, 0.1f);
    EXPECT_LT(std::abs(out.normals[16].x), 0.25f * std::abs(out.normals.back().x)); // near flat at the centre
    for (const glm::vec3& n : out.normals) EXPECT_GT(n.y, 0.0f);
}

TEST(Deform, UpdatesBoundsAndCopiesTheRest) {
    const Mesh rest = gridMesh();
    Mesh out;
    out.positions.assign(100, glm::vec3(9.0f)); // stale contents must go
    applyDeformation(rest, {DeformKind::Bend, -0.5f}, out);
    EXPECT_EQ(out.positions.size(), rest.positions.size());
    EXPECT_EQ(out.indices, rest.indices);
    EXPECT_EQ(out.name, rest.name);
    EXPECT_EQ(out.bounds.min.x, 1.0f);
    EXPECT_EQ(out.bounds.max.x, 5.0f);
    EXPECT_NEAR(out.bounds.min.y, 0.5f - 1.0f, 1e-6f); // bent down: the ends sink by 0.5 * hx
    EXPECT_NEAR(out.bounds.max.y, 0.5f, 1e-6f);
    EXPECT_EQ(out.bounds.min.z, 0.0f);
    EXPECT_EQ(out.bounds.max.z, 1.0f);
    // The rest bounds, not the output's, normalise: applying again gives the same result.
    Mesh again = out;
    applyDeformation(rest, {DeformKind::Bend, -0.5f}, again);
    EXPECT_TRUE(sameBits(out, again));
}

TEST(Deform, LeavesMeshesWithoutWidthInXAlone) {
    Mesh wall = gridMesh();
    for (glm::vec3& p : wall.positions) p = glm::vec3(2.0f, p.x, p.z); // every vertex at x = 2: hx = 0
    computeBounds(wall);
    Mesh out;
    applyDeformation(wall, {DeformKind::Bend, 1.0f}, out);
    EXPECT_TRUE(sameBits(wall, out));
    applyDeformation(wall, {DeformKind::Wave, 1.0f}, out);
    EXPECT_TRUE(sameBits(wall, out));
    const Mesh empty;
    applyDeformation(empty, {DeformKind::Bend, 1.0f}, out);
    EXPECT_TRUE(out.positions.empty());
    EXPECT_TRUE(out.bounds.empty());
}

TEST(Deform, ParsesKindNames) {
    EXPECT_EQ(parseDeformKind("bend").value(), DeformKind::Bend);
    EXPECT_EQ(parseDeformKind("wave").value(), DeformKind::Wave);
    EXPECT_EQ(parseDeformKind("sine").value(), DeformKind::Wave);
    Result<DeformKind> bad = parseDeformKind("twist");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().message, "unknown deformation \"twist\" (use bend or wave)");
    EXPECT_FALSE(parseDeformKind("Bend").ok()); // exact words
    EXPECT_STREQ(deformKindName(DeformKind::Wave), "wave");
}
