// tests/cpu/cutout_test.cpp: cut-outs (alphaMode MASK) on the CPU: the loader reads MASK and warns for BLEND, the
// texel rule of shaders/shared/alpha_mask.h (nearest texel, wrap modes, exact at texel edges), the CPU bake's
// patterned shadow under a checker of alpha 0 and 1 (solid when the same file says OPAQUE), and the bake cache's
// key telling the two apart.
#include <gtest/gtest.h>

#include <cmath>

#include "bvh/bvh.h"
#include "reference/cutout_scene.h"
#include "shared/alpha_mask.h"
#include "temp_dir_test.h"
#include "transfer/cache.h"
#include "transfer/transfer.h"

using namespace vkprt;
using CutoutTest = test::TempDirTest;

namespace {

bool warned(const Scene& scene, const std::string& what) {
    for (const std::string& w : scene.warnings)
        if (w.find(what) != std::string::npos) return true;
    return false;
}

// The constant-light value (radiance 1 from every direction: L_0 T_0) of each cell-centre floor vertex.
struct CellValues {
    double opaqueMax = 0.0, opaqueMean = 0.0, clearMin = 1e9, clearMax = 0.0, clearMean = 0.0;
    int opaque = 0, clear = 0;
};
CellValues cellValues(const Scene& scene, const std::vector<float>& coefficients, int bands, bool vertexAlpha = false) {
    const double l0 = 2.0 * std::sqrt(3.14159265358979);
    CellValues c;
    for (const test::CellVertex& v : test::cutoutCellVertices(scene, vertexAlpha)) {
        const double value = l0 * coefficients[size_t(v.vertex) * bands * bands];
        if (v.opaque) {
            c.opaqueMax = std::max(c.opaqueMax, value);
            c.opaqueMean += value;
            ++c.opaque;
        } else {
            c.clearMin = std::min(c.clearMin, value);
            c.clearMax = std::max(c.clearMax, value);
            c.clearMean += value;
            ++c.clear;
        }
    }
    c.opaqueMean /= std::max(c.opaque, 1);
    c.clearMean /= std::max(c.clear, 1);
    return c;
}

} // namespace

TEST_F(CutoutTest, MaskIsReadAndBlendWarns) {
    Result<Scene> mask = loadScene(test::writeCutoutScene(dir_, "MASK"));
    ASSERT_TRUE(mask.ok()) << mask.error().message;
    ASSERT_EQ(mask->objects.size(), 2u);
    EXPECT_FALSE(mask->objects[0].alphaMask);
    EXPECT_TRUE(mask->objects[1].alphaMask);
    EXPECT_FLOAT_EQ(mask->objects[1].alphaCutoff, 0.5f);
    EXPECT_FALSE(warned(*mask, "alphaMode"));
    Result<Scene> blend = loadScene(test::writeCutoutScene(dir_, "BLEND"));
    ASSERT_TRUE(blend.ok()) << blend.error().message;
    EXPECT_FALSE(blend->objects[1].alphaMask);
    EXPECT_TRUE(warned(*blend, "material 'checker': alphaMode BLEND is treated as OPAQUE")) << blend->warnings.size();
}

// Texel floor(u w), floor(v h) of mip 0, exact at texel edges whatever the division's rounding; the wrap modes on
// coordinates below 0 and past the size.
TEST(Cutout, TexelRuleIsNearestWithTheWrapModes) {
    EXPECT_EQ(gpu::alphaTexelFloor(3.0f, 1.0f), 3);
    EXPECT_EQ(gpu::alphaTexelFloor(std::nextafter(3.0f, 0.0f), 1.0f), 2);
    EXPECT_EQ(gpu::alphaTexelFloor(-0.5f, 1.0f), -1);
    EXPECT_EQ(gpu::alphaTexelFloor(0.3f * 7.0f, 0.3f), 7) << "i det <= x: 7 x 0.3f rounds to x itself";
    for (int i = -9; i <= 9; ++i) {
        EXPECT_EQ(gpu::alphaWrap(i, 4, ALPHA_WRAP_REPEAT), uint32_t(((i % 4) + 4) % 4)) << i;
        EXPECT_EQ(gpu::alphaWrap(i, 4, ALPHA_WRAP_CLAMP_TO_EDGE), uint32_t(std::clamp(i, 0, 3))) << i;
    }
    const uint32_t mirrored[] = {3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0}; // i = -4 .. 7
    for (int i = -4; i < 8; ++i) EXPECT_EQ(gpu::alphaWrap(i, 4, ALPHA_WRAP_MIRRORED_REPEAT), mirrored[i + 4]) << i;
    // A hit at barycentrics (0.3, 0.6) on a triangle with uv (0, 0), (1, 0), (0, 1) of a 4 x 2 mask: u 0.3, v 0.6,
    // texel (1, 1); the same point shifted by one whole texture repeats; clamped, it sticks to the edge.
    const gpu::vec3 b(0.3f * 2.0f, 0.6f * 2.0f, 2.0f);
    EXPECT_EQ(gpu::alphaTexel({0, 0}, {1, 0}, {0, 1}, b, 4, 2, ALPHA_WRAP_REPEAT), 1u * 4 + 1);
    EXPECT_EQ(gpu::alphaTexel({-1, 2}, {1, 0}, {0, 1}, b, 4, 2, ALPHA_WRAP_REPEAT), 1u * 4 + 1);
    const uint32_t clamped = ALPHA_WRAP_CLAMP_TO_EDGE | ALPHA_WRAP_CLAMP_TO_EDGE << 8;
    EXPECT_EQ(gpu::alphaTexel({-1, 2}, {1, 0}, {0, 1}, b, 4, 2, clamped), 1u * 4 + 0);
}

// The vertex alphas' test: m (a0 |det| + da1 u' + da2 v') >= cutoff |det|, with no division, so exact at the cutoff.
TEST(Cutout, VertexAlphaTestIsExactAtTheCutoff) {
    // alpha 1 at v0, 0 at v0 + e1: half way along e1 it is 0.5, the cutoff, which is opaque (glTF: >= cutoff)
    EXPECT_TRUE(gpu::alphaVertexOpaque(1.0f, glm::vec3(0.5f, 0.0f, 1.0f), 1.0f, -1.0f, 0.0f, 0.5f));
    EXPECT_FALSE(gpu::alphaVertexOpaque(1.0f, glm::vec3(std::nextafter(0.5f, 1.0f), 0.0f, 1.0f), 1.0f, -1.0f, 0.0f, 0.5f));
    // scaled barycentrics: the same point with |det| = 4
    EXPECT_TRUE(gpu::alphaVertexOpaque(1.0f, glm::vec3(2.0f, 0.0f, 4.0f), 1.0f, -1.0f, 0.0f, 0.5f));
    // the texel's alpha multiplies: 0.8 x 0.5 < 0.5
    EXPECT_FALSE(gpu::alphaVertexOpaque(0.8f, glm::vec3(2.0f, 0.0f, 4.0f), 1.0f, -1.0f, 0.0f, 0.5f));
    EXPECT_TRUE(gpu::alphaVertexOpaque(0.8f, glm::vec3(0.0f, 0.0f, 4.0f), 1.0f, -1.0f, 0.0f, 0.5f));
}

// The CPU bake: floor vertices under the checker's clear cells see the sky through them, those under opaque cells
// do not; with the same file's material OPAQUE (or BLEND) the quad's shadow is solid.
TEST_F(CutoutTest, CpuBakeCastsAPatternedShadowThroughAMask) {
    const transfer::Settings settings{256, 3, 5, false};
    auto bake = [&](const std::string& mode, bool vertexAlpha = false) {
        Result<Scene> scene = loadScene(test::writeCutoutScene(dir_, mode, vertexAlpha), test::cutoutLoadOptions());
        EXPECT_TRUE(scene.ok()) << scene.error().message;
        const bvh::BvhScene bvh = bvh::buildBvh(*scene);
        EXPECT_EQ(bvh.hasAlphaMasks(), mode == "MASK");
        const transfer::Result r = transfer::bakeCpu(transfer::prepareInputs(*scene, settings), bvh, settings, 2);
        return std::make_pair(std::move(*scene), r);
    };
    auto [mask, masked] = bake("MASK");
    const CellValues m = cellValues(mask, masked.coefficients, settings.bands);
    ASSERT_EQ(m.opaque, 8);
    ASSERT_EQ(m.clear, 8);
    std::printf("MASK: under opaque cells %.3f (max %.3f), under clear cells %.3f (min %.3f)\n", m.opaqueMean,
                m.opaqueMax, m.clearMean, m.clearMin);
    EXPECT_GT(m.clearMin, 0.5) << "a clear cell's floor sees the sky above it";
    EXPECT_LT(m.opaqueMax, 0.4) << "an opaque cell shades the floor under it";
    // COLOR_0's alpha multiplies the texture's: it falls below the cutoff past x = 0, where every cell is clear.
    auto [faded, fadedBake] = bake("MASK", true);
    const CellValues f = cellValues(faded, fadedBake.coefficients, settings.bands, true);
    ASSERT_EQ(f.opaque, 4);
    ASSERT_EQ(f.clear, 12);
    std::printf("MASK x vertex alpha: under opaque cells %.3f (max %.3f), under clear cells %.3f (min %.3f)\n",
                f.opaqueMean, f.opaqueMax, f.clearMean, f.clearMin);
    EXPECT_GT(f.clearMin, 0.5) << "a clear cell's floor sees the sky above it";
    EXPECT_LT(f.opaqueMax, 0.4) << "an opaque cell shades the floor under it";
    for (const char* mode : {"OPAQUE", "BLEND"}) {
        auto [solid, baked] = bake(mode);
        const CellValues s = cellValues(solid, baked.coefficients, settings.bands);
        std::printf("%s: under opaque cells %.3f, under clear cells %.3f\n", mode, s.opaqueMean, s.clearMean);
        // (the outer cells' floor sees some sky past the quad's edges: 0.19 at the corners)
        EXPECT_LT(std::max(s.opaqueMax, s.clearMax), 0.25) << mode << ": a solid quad shades every cell";
    }
}

// A cached bake of the file as OPAQUE is not the MASK one: the key covers what the alpha test reads.
TEST_F(CutoutTest, CacheKeyCoversTheMask) {
    const transfer::Settings settings{64, 3, 1, false};
    Result<Scene> mask = loadScene(test::writeCutoutScene(dir_, "MASK"));
    Result<Scene> opaque = loadScene(test::writeCutoutScene(dir_, "OPAQUE"));
    Result<Scene> blend = loadScene(test::writeCutoutScene(dir_, "BLEND"));
    ASSERT_TRUE(mask.ok() && opaque.ok() && blend.ok());
    EXPECT_NE(transfer::cacheKey(*mask, settings), transfer::cacheKey(*opaque, settings));
    EXPECT_EQ(transfer::cacheKey(*blend, settings), transfer::cacheKey(*opaque, settings)) << "BLEND bakes as OPAQUE";
    Scene cutoff = *mask;
    cutoff.objects[1].alphaCutoff = 0.25f; // the same texture cut elsewhere: no texel changes side (0 and 255)
    EXPECT_EQ(transfer::cacheKey(cutoff, settings), transfer::cacheKey(*mask, settings));
    cutoff.objects[1].alphaCutoff = 1.5f; // nothing opaque is left
    EXPECT_NE(transfer::cacheKey(cutoff, settings), transfer::cacheKey(*mask, settings));
    Result<Scene> faded = loadScene(test::writeCutoutScene(dir_, "MASK", true));
    ASSERT_TRUE(faded.ok()) << faded.error().message;
    EXPECT_NE(transfer::cacheKey(*faded, settings), transfer::cacheKey(*mask, settings)) << "vertex alphas cut too";
}
