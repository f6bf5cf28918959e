// tests/gpu/layout_test.cpp: the structs in shaders/shared/ have the same layout in GLSL as in C++, and the
// GLSL SH basis equals the C++ one (both include shaders/shared/sh_basis.h).
#include "gpu_fixture.h"

#include <cstring>
#include <random>

#include "math/sh.h"
#include "shared/frame_types.h"
#include "shared/tonemap_types.h"
#include "shared/converge_filter_types.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {
// Runs a one-dispatch compute shader over storage/uniform buffers bound at 0..n-1 in one set.
void dispatch(vk::Context& ctx, const std::string& shader, const std::vector<std::pair<VkDescriptorType, const vk::Buffer*>>& buffers,
              const void* push, uint32_t pushBytes, uint32_t groups) {
    std::vector<vk::Binding> bindings;
    for (uint32_t i = 0; i < buffers.size(); ++i) bindings.push_back({i, buffers[i].first, VK_SHADER_STAGE_COMPUTE_BIT});
    vk::DescriptorSetLayout setLayout = vk::createDescriptorSetLayout(ctx, bindings);
    VkDescriptorSetLayout sets[] = {setLayout.handle()};
    vk::PipelineLayout layout = vk::createPipelineLayout(ctx, sets, pushBytes, VK_SHADER_STAGE_COMPUTE_BIT);
    vk::Pipeline pipeline = vk::createComputePipeline(ctx, shader, layout.handle());
    vk::DescriptorPool pool = vk::createDescriptorPool(ctx, bindings, 1);
    VkDescriptorSet set = vk::allocateDescriptorSet(ctx, pool.handle(), setLayout.handle());
    vk::DescriptorWriter writer(set);
    for (uint32_t i = 0; i < buffers.size(); ++i) writer.buffer(i, buffers[i].first, buffers[i].second->handle());
    writer.update(ctx);
    ctx.runOnce([&](VkCommandBuffer cmd) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.handle());
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout.handle(), 0, 1, &set, 0, nullptr);
        vkCmdPushConstants(cmd, layout.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
        vkCmdDispatch(cmd, groups, 1, 1);
        // the shader writes -> the host reads after the wait
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    });
}

// Fills a struct with distinct words 1000, 1001, ... so that any shifted field shows.
template <class T>
T numbered(uint32_t first) {
    static_assert(sizeof(T) % 4 == 0);
    T value;
    uint32_t words[sizeof(T) / 4];
    for (uint32_t i = 0; i < sizeof(T) / 4; ++i) words[i] = first + i;
    std::memcpy(&value, words, sizeof(T));
    return value;
}
} // namespace

TEST_F(GpuTest, SharedStructsHaveTheSameLayoutInGlsl) {
    vk::Context& ctx = context();
    auto frame = numbered<gpu::FrameUniforms>(1000);
    gpu::ObjectData objects[2] = {numbered<gpu::ObjectData>(5000), numbered<gpu::ObjectData>(6000)};
    struct Push {
        gpu::ToneMapParams tone;
        gpu::RadiancePush radiance;
        gpu::FilterPush filter;
    };
    static_assert(sizeof(Push) == sizeof(gpu::ToneMapParams) + sizeof(gpu::RadiancePush) + sizeof(gpu::FilterPush));
    auto tone = numbered<Push>(9000);
    vk::Buffer frameBuf(ctx, sizeof(frame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk::MemoryKind::Upload);
    vk::Buffer objectBuf(ctx, sizeof(objects), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Upload);
    std::memcpy(frameBuf.mapped(), &frame, sizeof(frame));
    std::memcpy(objectBuf.mapped(), objects, sizeof(objects));
    size_t words = (sizeof(frame) + sizeof(objects) + sizeof(tone)) / 4;
    vk::Buffer out(ctx, words * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Readback);
    dispatch(ctx, "layout_echo.comp",
             {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, &frameBuf}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &objectBuf},
              {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &out}},
             &tone, sizeof(tone), 1);
    out.invalidate();
    const uint32_t* got = static_cast<const uint32_t*>(out.mapped());
    std::vector<uint32_t> expected;
    for (uint32_t i = 0; i < sizeof(frame) / 4; ++i) expected.push_back(1000 + i);
    for (uint32_t i = 0; i < sizeof(gpu::ObjectData) / 4; ++i) expected.push_back(5000 + i);
    for (uint32_t i = 0; i < sizeof(gpu::ObjectData) / 4; ++i) expected.push_back(6000 + i);
    for (uint32_t i = 0; i < sizeof(tone) / 4; ++i) expected.push_back(9000 + i);
    ASSERT_EQ(expected.size(), words);
    for (size_t i = 0; i < words; ++i) EXPECT_EQ(got[i], expected[i]) << "word " << i;
}

TEST_F(GpuTest, GlslShBasisEqualsCpp) {
    vk::Context& ctx = context();
    std::mt19937 rng(11);
    std::normal_distribution<float> n;
    std::vector<glm::vec4> dirs;
    for (int i = 0; i < 1000; ++i) dirs.push_back(glm::vec4(glm::normalize(glm::vec3(n(rng), n(rng), n(rng))), 0));
    for (glm::vec3 axis : {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)})
        dirs.push_back(glm::vec4(axis, 0));
    for (int bands : {3, 8}) {
        vk::Buffer dirBuf(ctx, dirs.size() * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Upload);
        std::memcpy(dirBuf.mapped(), dirs.data(), dirs.size() * 16);
        size_t per = size_t(bands) * bands;
        vk::Buffer out(ctx, dirs.size() * per * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Readback);
        struct { uint32_t count; int32_t bands; } push{uint32_t(dirs.size()), bands};
        dispatch(ctx, "sh_eval.comp", {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &dirBuf}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, &out}},
                 &push, sizeof(push), uint32_t((dirs.size() + 63) / 64));
        out.invalidate();
        const float* gpuValues = static_cast<const float*>(out.mapped());
        float cpu[SH_MAX_COEFFS];
        for (size_t i = 0; i < dirs.size(); ++i) {
            sh::evaluate(glm::vec3(dirs[i]), bands, cpu);
            for (size_t k = 0; k < per; ++k)
                ASSERT_NEAR(gpuValues[i * per + k], cpu[k], 1e-5f) << "direction " << i << " coefficient " << k;
        }
    }
}
