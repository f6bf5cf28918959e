// src/transfer/transfer_pass.cpp: device buffers, the transfer pipeline and its batches.
#include "transfer/transfer_pass.h"

#include <chrono>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "core/check.h"
#include "core/log.h"
#include "shared/bvh_types.h"

namespace vkprt {

namespace {
enum Binding : uint32_t {
    kNodes, kTriangles, kUnused, kInstances, kDirections, kVertices, kObjects, kSums, kShown, kShownHalf,
    kVisibility, kCounters, kBindingCount
};

std::vector<vk::Binding> bindings() {
    std::vector<vk::Binding> b;
    for (uint32_t i = 0; i < kBindingCount; ++i) {
        if (i == kUnused) continue;
        VkDescriptorType type = i <= kDirections ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                                 : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        b.push_back({i, type, VK_SHADER_STAGE_COMPUTE_BIT});
    }
    return b;
}

// A device buffer holding `bytes` with a texel view of it, for the BVH arrays and the directions.
struct TexelArray {
    vk::Buffer buffer;
    vk::BufferView view;
    void upload(vk::Context& ctx, const void* bytes, size_t sizeBytes, const char* name) {
        view.reset();
        buffer = vk::uploadBuffer(ctx, bytes, std::max<size_t>(sizeBytes, 16),
                                  VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, name);
        view = vk::createBufferView(ctx, buffer.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
    }
};
} // namespace

struct TransferPass::Device {
    TexelArray nodes, triangles, instances, directions;
    uint32_t blasNodeCount = 0, tlasCapacity = 0; // nodes: [0, blasNodeCount) bottom levels, then the top level
    vk::Buffer vertices, objects, sums, visibility, counters;
    vk::DescriptorSetLayout setLayout;
    vk::PipelineLayout layout;
    vk::Pipeline pipeline;
    vk::DescriptorPool pool;
    VkDescriptorSet set = VK_NULL_HANDLE;
};

TransferPass::TransferPass(vk::Context& ctx, const bvh::BvhScene& bvh, const transfer::Inputs& inputs,
                           const transfer::Settings& settings)
    : ctx_(ctx), settings_(settings), d_(std::make_unique<Device>()) {
    vertexCount_ = uint32_t(inputs.vertices.size());
    contact_ = transfer::contactBand(inputs);
    objectCount_ = uint32_t(inputs.objects.size());
    visibilityWords_ = inputs.visibilityWords;
    PRT_ASSERT(vertexCount_ > 0, "a bake needs vertices");
    PRT_ASSERT(inputs.directions.size() >= settings.samples, "the direction set is shorter than the sample count");
    uploadBvh(bvh);
    d_->directions.upload(ctx, inputs.directions.data(), inputs.directions.size() * 16, "directions");
    uploadInputs(inputs);
    const uint32_t n = uint32_t(settings.bands * settings.bands);
    d_->sums = vk::Buffer(ctx, VkDeviceSize(vertexCount_) * n * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                          vk::MemoryKind::DeviceLocal, "transfer sums");
    shown_ = vk::Buffer(ctx, VkDeviceSize(vertexCount_) * shownStrideBytes(),
                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                            VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                        vk::MemoryKind::DeviceLocal, "shown transfer");
    d_->visibility = vk::Buffer(ctx, std::max<VkDeviceSize>(VkDeviceSize(objectCount_) * visibilityWords_ * 4, 4),
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                    VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                vk::MemoryKind::DeviceLocal, "visibility sets");
    // A loop budget only on llvmpipe; elsewhere one dispatch may take every sample.
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(ctx.physicalDevice(), &props);
    samplesPerDispatch_ = driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE ? std::min(settings.samples, 256u)
                                                                        : settings.samples;
    d_->counters = vk::Buffer(ctx, (TRANSFER_RAY_COUNTERS + 1) * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                           VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                              vk::MemoryKind::DeviceLocal, "ray counter");

    std::vector<vk::Binding> b = bindings();
    d_->setLayout = vk::createDescriptorSetLayout(ctx, b);
    VkDescriptorSetLayout sets[] = {d_->setLayout.handle()};
    d_->layout = vk::createPipelineLayout(ctx, sets, sizeof(gpu::TransferParams), VK_SHADER_STAGE_COMPUTE_BIT);
    // The shader's stack holds BVH_MAX_STACK entries per level; the builders keep every depth below that.
    PRT_ASSERT(bvh.maxBlasDepth <= BVH_MAX_STACK && bvh.tlasDepth < BVH_MAX_STACK, "BVH deeper than the stack");
    const uint32_t spec[] = {uint32_t(settings.bands), settings.halfPrecision ? 1u : 0u};
    // The shader packs leaves into stack entries: at most 7 primitives and 2^28 of them.
    PRT_ASSERT(bvh.options.maxLeafTriangles <= 7 && bvh.options.maxLeafInstances <= 7, "leaves too large");
    PRT_ASSERT(bvh.triangles.size() < (1u << 28) && bvh.instances.size() < (1u << 28), "BVH too large");
    d_->pipeline = vk::createComputePipeline(ctx, "transfer_batch.comp", d_->layout.handle(), spec);
    d_->pool = vk::createDescriptorPool(ctx, b, 1);
    d_->set = vk::allocateDescriptorSet(ctx, d_->pool.handle(), d_->setLayout.handle());
    writeDescriptors();
    // One empty batch: lavapipe compiles a pipeline's machine code at its first dispatch, which is set-up,
    // not baking. Every invocation of it returns at once.
    ctx.runOnce([&](VkCommandBuffer cmd) {
        recordBatch(cmd, 0, 0, 0, 1);
        recordClearStatistics(cmd);
    });
}

TransferPass::~TransferPass() = default;

uint32_t TransferPass::shownStrideBytes() const {
    return transfer::coefficientStride(settings_.bands) * (settings_.halfPrecision ? 2u : 4u);
}

namespace {
// The top level's nodes as they sit behind the bottom levels in the shared array: inner refs move by `offset`
// (leaf refs index the instances and stay).
std::vector<gpu::BvhNode> shiftedTopLevel(const bvh::BvhScene& bvh, uint32_t offset, uint32_t capacity) {
    std::vector<gpu::BvhNode> nodes(capacity, bvh.tlasNodes.front());
    for (size_t i = 0; i < bvh.tlasNodes.size(); ++i) {
        gpu::BvhNode n = bvh.tlasNodes[i];
        if (glm::floatBitsToUint(n.aMax.w) == 0) n.aMin.w = glm::uintBitsToFloat(glm::floatBitsToUint(n.aMin.w) + offset);
        if (glm::floatBitsToUint(n.bMax.w) == 0) n.bMin.w = glm::uintBitsToFloat(glm::floatBitsToUint(n.bMin.w) + offset);
        nodes[i] = n;
    }
    return nodes;
}
} // namespace

void TransferPass::uploadBvh(const bvh::BvhScene& bvh) {
    // One node array for both levels, so that the traversal fetches nodes from one place whatever the level.
    // A binary top level over N instances has at most max(N - 1, 1) nodes: room for every rebuild.
    d_->blasNodeCount = uint32_t(bvh.blasNodes.size());
    d_->tlasCapacity = std::max<uint32_t>(uint32_t(bvh.instances.size()), 2u);
    std::vector<gpu::BvhNode> all = bvh.blasNodes;
    std::vector<gpu::BvhNode> top = shiftedTopLevel(bvh, d_->blasNodeCount, d_->tlasCapacity);
    all.insert(all.end(), top.begin(), top.end());
    d_->nodes.upload(ctx_, all.data(), all.size() * sizeof(gpu::BvhNode), "bvh nodes");
    d_->triangles.upload(ctx_, bvh.triangles.data(), bvh.triangles.size() * sizeof(gpu::BvhTriangle), "triangles");
    d_->instances.upload(ctx_, bvh.instances.data(), bvh.instances.size() * sizeof(gpu::BvhInstance), "instances");
    tlasRoot_ = d_->blasNodeCount;
}

void TransferPass::uploadTopLevel(const bvh::BvhScene& bvh) {
    PRT_ASSERT(bvh.tlasNodes.size() <= d_->tlasCapacity, "the top level outgrew its room");
    std::vector<gpu::BvhNode> top = shiftedTopLevel(bvh, d_->blasNodeCount, d_->tlasCapacity);
    vk::Buffer staging(ctx_, top.size() * sizeof(gpu::BvhNode), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                       vk::MemoryKind::Upload, "top level staging");
    std::memcpy(staging.mapped(), top.data(), top.size() * sizeof(gpu::BvhNode));
    vk::Buffer instanceStaging(ctx_, bvh.instances.size() * sizeof(gpu::BvhInstance), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                               vk::MemoryKind::Upload, "instances staging");
    std::memcpy(instanceStaging.mapped(), bvh.instances.data(), bvh.instances.size() * sizeof(gpu::BvhInstance));
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        // earlier batches read the top level -> the copies overwrite it
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT, 0);
        VkBufferCopy nodes{0, VkDeviceSize(d_->blasNodeCount) * sizeof(gpu::BvhNode), staging.size()};
        vkCmdCopyBuffer(cmd, staging.handle(), d_->nodes.buffer.handle(), 1, &nodes);
        VkBufferCopy instances{0, 0, instanceStaging.size()};
        vkCmdCopyBuffer(cmd, instanceStaging.handle(), d_->instances.buffer.handle(), 1, &instances);
        // the copies write -> later batches read
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    });
}

void TransferPass::uploadInputs(const transfer::Inputs& inputs) {
    PRT_ASSERT(inputs.vertices.size() == vertexCount_ && inputs.objects.size() == objectCount_,
               "the inputs keep their sizes");
    d_->vertices = vk::uploadBuffer(ctx_, std::span<const gpu::TransferVertex>(inputs.vertices),
                                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "transfer vertices");
    d_->objects = vk::uploadBuffer(ctx_, std::span<const gpu::TransferObject>(inputs.objects),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "transfer objects");
    if (d_->set) writeDescriptors();
}

void TransferPass::writeDescriptors() {
    const VkDescriptorType texel = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, storage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    vk::DescriptorWriter(d_->set)
        .texelBuffer(kNodes, texel, d_->nodes.view.handle())
        .texelBuffer(kTriangles, texel, d_->triangles.view.handle())
        .texelBuffer(kInstances, texel, d_->instances.view.handle())
        .texelBuffer(kDirections, texel, d_->directions.view.handle())
        .buffer(kVertices, storage, d_->vertices.handle())
        .buffer(kObjects, storage, d_->objects.handle())
        .buffer(kSums, storage, d_->sums.handle())
        .buffer(kShown, storage, shown_.handle())     // the shader writes one of these two views,
        .buffer(kShownHalf, storage, shown_.handle()) // by its HALF_OUTPUT constant
        .buffer(kVisibility, storage, d_->visibility.handle())
        .buffer(kCounters, storage, d_->counters.handle())
        .update(ctx_);
}

void TransferPass::recordClearStatistics(VkCommandBuffer cmd) {
    // earlier batches' atomics -> the clears
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    vkCmdFillBuffer(cmd, d_->visibility.handle(), 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, d_->counters.handle(), 0, VK_WHOLE_SIZE, 0);
    // the clears -> later batches' atomics
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
}

void TransferPass::recordBatch(VkCommandBuffer cmd, uint32_t firstVertex, uint32_t vertexCount, uint32_t firstSample,
                               uint32_t sampleEnd) {
    PRT_ASSERT(firstVertex + vertexCount <= vertexCount_, "batch past the last vertex");
    const uint32_t groups = std::max(1u, (vertexCount + TRANSFER_THREADS - 1) / TRANSFER_THREADS);
    PRT_ASSERT(firstSample < sampleEnd && sampleEnd <= settings_.samples, "batch sample range out of order");
    gpu::TransferParams params{firstVertex, vertexCount, firstSample, sampleEnd, uint32_t(settings_.bands),
                               objectCount_, visibilityWords_, tlasRoot_, 2u, contact_, 0u, 0u};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->pipeline.handle());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->layout.handle(), 0, 1, &d_->set, 0, nullptr);
    vkCmdPushConstants(cmd, d_->layout.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(params), &params);
    vkCmdDispatch(cmd, groups, 1, 1);
}

transfer::Result TransferPass::bake(uint32_t batchVertices) {
    PRT_ASSERT(batchVertices > 0, "batches need vertices");
    auto start = std::chrono::steady_clock::now();
    for (;;) {
        ctx_.runOnce([&](VkCommandBuffer cmd) {
            recordClearStatistics(cmd);
            for (uint32_t s0 = 0; s0 < settings_.samples; s0 += samplesPerDispatch_) {
                uint32_t s1 = std::min(settings_.samples, s0 + samplesPerDispatch_);
                // Batches write disjoint vertices and only atomics overlap: no barriers between them.
                for (uint32_t first = 0; first < vertexCount_; first += batchVertices)
                    recordBatch(cmd, first, std::min(batchVertices, vertexCount_ - first), s0, s1);
                // this sample range's sums -> the next range adds to them
                vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                  VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                  VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
            }
        });
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        transfer::Result r = readBack();
        r.seconds = seconds;
        if (!r.loopBudgetExceeded) return r;
        PRT_ASSERT(samplesPerDispatch_ > 1, "one sample per dispatch exceeds lavapipe's loop budget");
        samplesPerDispatch_ = std::max(1u, samplesPerDispatch_ / 2);
        log::info("lavapipe's loop budget ran out; baking again with " + std::to_string(samplesPerDispatch_) +
                  " samples per dispatch");
    }
}

transfer::Result TransferPass::readBack() const {
    const VkDeviceSize shownBytes = shown_.size(), visibilityBytes = d_->visibility.size();
    const VkDeviceSize counterBytes = d_->counters.size();
    vk::Buffer readback(ctx_, shownBytes + visibilityBytes + counterBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                        vk::MemoryKind::Readback, "transfer readback");
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        // batches write -> the copies read
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
        VkBufferCopy copies[3] = {{0, 0, shownBytes}, {0, shownBytes, visibilityBytes}, {0, shownBytes + visibilityBytes, counterBytes}};
        vkCmdCopyBuffer(cmd, shown_.handle(), readback.handle(), 1, &copies[0]);
        vkCmdCopyBuffer(cmd, d_->visibility.handle(), readback.handle(), 1, &copies[1]);
        vkCmdCopyBuffer(cmd, d_->counters.handle(), readback.handle(), 1, &copies[2]);
        // the copies write -> the host reads
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    });
    readback.invalidate();
    const uint8_t* bytes = static_cast<const uint8_t*>(readback.mapped());
    transfer::Result r;
    r.bands = settings_.bands;
    r.samples = settings_.samples;
    r.vertexCount = vertexCount_;
    const uint32_t n = uint32_t(r.bands * r.bands), stride = transfer::coefficientStride(r.bands);
    r.coefficients.resize(size_t(vertexCount_) * n);
    for (uint32_t v = 0; v < vertexCount_; ++v)
        for (uint32_t i = 0; i < n; ++i) {
            size_t at = size_t(v) * stride + i;
            if (settings_.halfPrecision) {
                uint16_t h;
                std::memcpy(&h, bytes + at * 2, 2);
                r.coefficients[size_t(v) * n + i] = glm::unpackHalf1x16(h);
            } else {
                std::memcpy(&r.coefficients[size_t(v) * n + i], bytes + at * 4, 4);
            }
        }
    r.visibilityWords = visibilityWords_;
    r.visibility.resize(size_t(objectCount_) * visibilityWords_);
    std::memcpy(r.visibility.data(), bytes + shownBytes, r.visibility.size() * 4);
    uint32_t counters[TRANSFER_RAY_COUNTERS + 1];
    std::memcpy(counters, bytes + shownBytes + visibilityBytes, sizeof counters);
    for (int i = 0; i < TRANSFER_RAY_COUNTERS; ++i) r.raysTraced += counters[i];
    r.loopBudgetExceeded = counters[TRANSFER_BUDGET_FLAG] != 0;
    r.device = ctx_.deviceInfo().name;
    return r;
}

} // namespace vkprt
