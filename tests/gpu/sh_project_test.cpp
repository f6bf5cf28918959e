// tests/gpu/sh_project_test.cpp: the compute-shader probe projection equals the CPU projection (the same
// exact sums), for lat-long probes (separable path) and angular maps (texel path), at several band counts.
#include "gpu_fixture.h"

#include <random>

#include "render/sh_project_pass.h"
#include "scene/probe_projection.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {
Probe noiseProbe(uint32_t width, uint32_t height, ProbeLayout layout, uint32_t seed) {
    std::mt19937 rng(seed);
    std::exponential_distribution<float> e(1.0f); // HDR-like: mostly dim, some bright texels
    Probe p = makeConstantProbe(glm::vec3(0.0f), width, height);
    p.layout = layout;
    for (float& v : p.rgb) v = e(rng);
    return p;
}

void expectClose(const sh::ShRgb& gpu, const sh::ShRgb& cpu, const char* what) {
    ASSERT_EQ(gpu.c.size(), cpu.c.size());
    float scale = glm::length(cpu.c[0]);
    for (size_t i = 0; i < cpu.c.size(); ++i)
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(gpu.c[i][k], cpu.c[i][k], 2e-5f * scale) << what << ": coefficient " << i << " channel " << k;
}
} // namespace

TEST_F(GpuTest, LatLongProjectionOnTheGpuEqualsTheCpu) {
    ShProjectPass pass(context());
    Probe probe = noiseProbe(256, 128, ProbeLayout::LatLong, 1);
    for (int bands : {1, 3, 5, 8}) expectClose(pass.project(probe, bands), sh::projectProbe(probe, bands), "lat-long");
    // A real probe, and a band count change without a new upload.
    Result<Probe> real = loadProbe(PRT_SOURCE_DIR "/scenes/probes/rooitou_park_1k.hdr");
    ASSERT_TRUE(real.ok()) << real.error().message;
    expectClose(pass.project(*real, 8), sh::projectProbe(*real, 8), "rooitou_park");
    expectClose(pass.projectUploaded(4), sh::projectProbe(*real, 4), "rooitou_park, 4 bands");
}

TEST_F(GpuTest, AngularProjectionOnTheGpuEqualsTheCpu) {
    ShProjectPass pass(context());
    Probe probe = noiseProbe(96, 96, ProbeLayout::Angular, 2);
    for (int bands : {2, 5, 8}) expectClose(pass.project(probe, bands), sh::projectProbe(probe, bands), "angular");
    // A constant angular map projects to band 0 only.
    Probe constant = makeConstantProbe(glm::vec3(1.0f), 128, 128);
    constant.layout = ProbeLayout::Angular;
    sh::ShRgb c = pass.project(constant, 3);
    EXPECT_NEAR(c.c[0].g, 2.0f * std::sqrt(3.14159265f), 1e-3f);
    for (int i = 1; i < 9; ++i) EXPECT_NEAR(glm::length(c.c[i]), 0.0f, 1e-3f) << i;
}
