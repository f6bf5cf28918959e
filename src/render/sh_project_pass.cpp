// src/render/sh_project_pass.cpp: records and runs the probe-projection dispatches.
#include "render/sh_project_pass.h"

#include <cstring>

#include "core/check.h"
#include "shared/sh_project_types.h"

namespace vkprt {

namespace {
// sh_project_rows and sh_project_texels read the probe as a texel buffer; the reductions read buffers.
const vk::Binding kProbeBindings[] = {
    {0, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
};
const vk::Binding kReduceBindings[] = {
    {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
    {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
};
constexpr uint32_t kTexelsPerGroup = 4096;

// shader writes -> the next dispatch (or the host) reads
void computeToCompute(VkCommandBuffer cmd) {
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
}
void computeToHost(VkCommandBuffer cmd) {
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}
} // namespace

struct ShProjectPass::Pipelines {
    vk::DescriptorSetLayout probeSetLayout, reduceSetLayout;
    vk::PipelineLayout probeLayout, reduceLayout;
    vk::Pipeline rows[SH_MAX_BANDS + 1]; // by band count (a specialization constant)
    vk::Pipeline combine, texels, reduce;
    vk::DescriptorPool probePool, reducePool;
    vk::BufferView probeView;
    VkQueryPool timestamps = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    ~Pipelines() {
        if (timestamps) vkDestroyQueryPool(device, timestamps, nullptr);
    }
};

ShProjectPass::ShProjectPass(vk::Context& ctx) : ctx_(ctx), p_(std::make_unique<Pipelines>()) {
    p_->device = ctx.device();
    p_->probeSetLayout = vk::createDescriptorSetLayout(ctx, kProbeBindings);
    p_->reduceSetLayout = vk::createDescriptorSetLayout(ctx, kReduceBindings);
    VkDescriptorSetLayout probeSets[] = {p_->probeSetLayout.handle()};
    VkDescriptorSetLayout reduceSets[] = {p_->reduceSetLayout.handle()};
    constexpr uint32_t push = sizeof(gpu::ShProjectParams);
    p_->probeLayout = vk::createPipelineLayout(ctx, probeSets, push, VK_SHADER_STAGE_COMPUTE_BIT);
    p_->reduceLayout = vk::createPipelineLayout(ctx, reduceSets, push, VK_SHADER_STAGE_COMPUTE_BIT);
    for (uint32_t bands = 1; bands <= SH_MAX_BANDS; ++bands)
        p_->rows[bands] = vk::createComputePipeline(ctx, "sh_project_rows.comp", p_->probeLayout.handle(),
                                                    std::span<const uint32_t>(&bands, 1));
    p_->texels = vk::createComputePipeline(ctx, "sh_project_texels.comp", p_->probeLayout.handle());
    p_->combine = vk::createComputePipeline(ctx, "sh_project_combine.comp", p_->reduceLayout.handle());
    p_->reduce = vk::createComputePipeline(ctx, "sh_project_reduce.comp", p_->reduceLayout.handle());
    VkQueryPoolCreateInfo query{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    query.queryType = VK_QUERY_TYPE_TIMESTAMP;
    query.queryCount = 2;
    VK_CHECK(vkCreateQueryPool(ctx.device(), &query, nullptr, &p_->timestamps));
}

ShProjectPass::~ShProjectPass() = default;

sh::ShRgb ShProjectPass::project(const Probe& probe, int bands) {
    PRT_ASSERT(probe.width > 0 && probe.height > 0, "projecting an empty probe");
    const size_t texels = size_t(probe.width) * probe.height;
    PRT_ASSERT(texels <= ctx_.properties().limits.maxTexelBufferElements, "probe larger than a texel buffer");
    p_->probeView.reset(); // its buffer goes next
    texels_ = vk::uploadBuffer(ctx_, texels * 16, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, "probe texels",
                               [&](void* out) {
                                   float* rgba = static_cast<float*>(out);
                                   for (size_t i = 0; i < texels; ++i) {
                                       for (size_t c = 0; c < 3; ++c) rgba[4 * i + c] = probe.rgb[3 * i + c];
                                       rgba[4 * i + 3] = 0.0f;
                                   }
                               });
    p_->probeView = vk::createBufferView(ctx_, texels_.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
    width_ = probe.width;
    height_ = probe.height;
    layout_ = probe.layout;
    tables_ = {};
    return projectUploaded(bands);
}

sh::ShRgb ShProjectPass::projectUploaded(int bands) {
    PRT_ASSERT(bands >= 1 && bands <= SH_MAX_BANDS, "SH band count out of range");
    PRT_ASSERT(texels_, "no probe uploaded");
    return layout_ == ProbeLayout::LatLong ? projectLatLong(bands) : projectAngular(bands);
}

namespace {
// Runs `dispatches` between two timestamps and returns the device milliseconds (0 if timestamps are absent).
double timedRun(vk::Context& ctx, VkQueryPool pool, const std::function<void(VkCommandBuffer)>& dispatches) {
    if (ctx.graphicsQueue().timestampValidBits == 0) {
        ctx.runOnce(dispatches);
        return 0.0;
    }
    ctx.runOnce([&](VkCommandBuffer cmd) {
        vkCmdResetQueryPool(cmd, pool, 0, 2);
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, pool, 0);
        dispatches(cmd);
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool, 1);
    });
    uint64_t ticks[2] = {0, 0};
    VkResult r = vkGetQueryPoolResults(ctx.device(), pool, 0, 2, sizeof(ticks), ticks, sizeof(uint64_t),
                                       VK_QUERY_RESULT_64_BIT);
    switch (r) {
    case VK_SUCCESS: break;
    case VK_NOT_READY: return 0.0; // cannot happen after the wait; treat as unmeasured
    default: throw VulkanError(__FILE__, __LINE__, "vkGetQueryPoolResults(device, pool, 0, 2, ...)", r);
    }
    return double(ticks[1] - ticks[0]) * ctx.properties().limits.timestampPeriod * 1e-6;
}

void bindAndDispatch(VkCommandBuffer cmd, VkPipeline pipeline, VkPipelineLayout layout, VkDescriptorSet set,
                     const gpu::ShProjectParams& params, uint32_t groups) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, nullptr);
    vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(params), &params);
    vkCmdDispatch(cmd, groups, 1, 1);
}

sh::ShRgb readCoefficients(const vk::Buffer& buffer, int bands) {
    buffer.invalidate();
    const glm::vec4* c = static_cast<const glm::vec4*>(buffer.mapped());
    sh::ShRgb out(bands);
    for (int i = 0; i < bands * bands; ++i) out.c[i] = glm::vec3(c[i]);
    return out;
}
} // namespace

sh::ShRgb ShProjectPass::runPasses(const Pass& first, const vk::Buffer& partials, const Pass& second,
                                   const vk::Buffer* table, int bands) {
    const uint32_t n = uint32_t(bands * bands);
    vk::Buffer coefficients(ctx_, n * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Readback,
                            "projection coefficients");
    p_->probePool = vk::createDescriptorPool(ctx_, kProbeBindings, 1);
    p_->reducePool = vk::createDescriptorPool(ctx_, kReduceBindings, 1);
    VkDescriptorSet firstSet = vk::allocateDescriptorSet(ctx_, p_->probePool.handle(), p_->probeSetLayout.handle());
    VkDescriptorSet secondSet = vk::allocateDescriptorSet(ctx_, p_->reducePool.handle(), p_->reduceSetLayout.handle());
    vk::DescriptorWriter(firstSet)
        .texelBuffer(0, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, p_->probeView.handle())
        .buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, partials.handle())
        .update(ctx_);
    vk::DescriptorWriter secondWriter(secondSet);
    secondWriter.buffer(0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, partials.handle());
    if (table) secondWriter.buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, table->handle());
    secondWriter.buffer(2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, coefficients.handle()).update(ctx_);
    lastGpuMs_ = timedRun(ctx_, p_->timestamps, [&](VkCommandBuffer cmd) {
        bindAndDispatch(cmd, first.pipeline, p_->probeLayout.handle(), firstSet, first.params, first.groups);
        computeToCompute(cmd); // partial sums written -> the second pass reads them
        bindAndDispatch(cmd, second.pipeline, p_->reduceLayout.handle(), secondSet, second.params, second.groups);
        computeToHost(cmd);    // coefficients written -> the host reads them
    });
    return readCoefficients(coefficients, bands);
}

sh::ShRgb ShProjectPass::projectLatLong(int bands) {
    if (tables_.bands != bands || tables_.width != width_ || tables_.height != height_) {
        tables_ = sh::makeLatLongTables(width_, height_, bands);
        rows_ = vk::uploadBuffer(ctx_, std::span<const float>(tables_.rows), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                 "projection rows");
    }
    const uint32_t terms = uint32_t(2 * bands - 1);
    vk::Buffer rowTerms(ctx_, VkDeviceSize(height_) * terms * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                        vk::MemoryKind::DeviceLocal, "projection row terms");
    gpu::ShProjectParams params{width_, height_, uint32_t(bands), 0};
    return sh::probeFrameToScene(runPasses({p_->rows[bands].handle(), params, height_}, rowTerms,
                                           {p_->combine.handle(), params, uint32_t(bands * bands)}, &rows_, bands));
}

sh::ShRgb ShProjectPass::projectAngular(int bands) {
    const uint32_t n = uint32_t(bands * bands);
    const uint32_t groups = (width_ * height_ + kTexelsPerGroup - 1) / kTexelsPerGroup;
    vk::Buffer partials(ctx_, VkDeviceSize(groups) * n * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                        vk::MemoryKind::DeviceLocal, "projection partials");
    gpu::ShProjectParams texelParams{width_, height_, uint32_t(bands), kTexelsPerGroup};
    gpu::ShProjectParams reduceParams{width_, groups, uint32_t(bands), 0};
    return runPasses({p_->texels.handle(), texelParams, groups}, partials, {p_->reduce.handle(), reduceParams, n},
                     nullptr, bands);
}

} // namespace vkprt
