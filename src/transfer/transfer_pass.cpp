// src/transfer/transfer_pass.cpp: device buffers, the transfer pipeline and its batches.
#include "transfer/transfer_pass.h"

#include <chrono>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "core/check.h"
#include "core/log.h"
#include "shared/bvh_types.h"
#include "transfer/chunk_sizer.h"

namespace vkprt {

namespace {
enum Binding : uint32_t {
    kBvh, kAlpha, kUnused2, kUnused3, kDirections, kVertices, kObjects, kSums, kOutput, kOutputHalf,
    kVisibility, kCounters, kJobs, kBits, kJobRays, kBindingCount
};

std::vector<vk::Binding> bindings() {
    std::vector<vk::Binding> b;
    for (uint32_t i = 0; i < kBindingCount; ++i) {
        if (i == kUnused2 || i == kUnused3) continue;
        // The BVH and the directions as storage texel buffers: lavapipe inlines their loads (imageLoad), a
        // uniform texel buffer's texelFetch is a call (see compute/transfer_batch.comp).
        VkDescriptorType type = i == kBvh || i == kDirections ? VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER
                                                               : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        b.push_back({i, type, VK_SHADER_STAGE_COMPUTE_BIT});
    }
    return b;
}

// A device buffer holding `bytes` with a texel view of it, for the BVH arrays and the directions.
struct TexelArray {
    vk::Buffer buffer;
    vk::BufferView view;
    void upload(vk::Context& ctx, const void* bytes, size_t sizeBytes, const char* name,
                std::span<const uint32_t> families) {
        view.reset();
        buffer = vk::uploadBuffer(ctx, bytes, std::max<size_t>(sizeBytes, 16),
                                  VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                      VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  name,
                                  families);
        view = vk::createBufferView(ctx, buffer.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
    }
};

// The queue families that touch the pass's buffers: the graphics queue (set-up, offline bakes, copies to the
// shown transfer) and the compute queue when it is another family. Shared buffers are concurrent, so that no
// queue-family ownership transfers are needed.
std::vector<uint32_t> queueFamilies(vk::Context& ctx) {
    std::vector<uint32_t> families = {ctx.queue(vk::Context::kGraphicsQueue).family};
    uint32_t compute = ctx.queue(ctx.computeQueueIndex()).family;
    if (compute != families[0]) families.push_back(compute);
    return families;
}

// Every later compute-shader access -> waits for the copies, fills and dispatches recorded before it.
void computeAfterEverything(VkCommandBuffer cmd) {
    vk::memoryBarrier(cmd,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT |
                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}
// Copies and fills that overwrite what earlier dispatches read or wrote.
void transferAfterCompute(VkCommandBuffer cmd) {
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_TRANSFER_READ_BIT);
}
} // namespace

// The BVH in one texel array (bvh_types.h: the bottom levels' nodes, the top level's, the instances, the
// triangles) and the descriptor set that binds it (with every other buffer): replaced as a whole when a
// deformation rebuilds bottom levels, while dispatches recorded earlier still use the old one.
struct TransferPass::BvhBinding {
    TexelArray bvh;
    uint32_t blasNodeCount = 0, tlasCapacity = 0, tlasRoot = 0; // nodes: bottom levels, then the top level
    uint32_t instanceTexel = 0, triangleTexel = 0;              // where the instances and the triangles begin
    vk::Buffer alpha; // the cut-outs' words (shared/alpha_mask.h; one unused word when there are none)
    vk::DescriptorPool pool;
    VkDescriptorSet set = VK_NULL_HANDLE;
};

struct TransferPass::Device {
    TexelArray directions;
    vk::Buffer vertices, objects, sums, outputs, visibility, counters, jobs, bits, jobRays;
    vk::Buffer statistics[kSlots];
    vk::DescriptorSetLayout setLayout;
    vk::PipelineLayout layout;
    vk::Pipeline pipeline;
};

Status checkTransferLimits(const vk::Context& ctx, uint32_t vertices, const transfer::Settings& settings) {
    const uint64_t range = ctx.properties().limits.maxStorageBufferRange;
    const uint64_t perWord = uint64_t(std::max(vertices, 1u)) * 2 * 4; // two words a vertex per 32 samples
    const uint64_t bitsBytes = perWord * ((uint64_t(settings.samples) + 31) / 32);
    if (bitsBytes <= range) return {};
    const uint64_t most = range / perWord * 32;
    return Error{std::to_string(vertices) + " vertices at " + std::to_string(settings.samples) + " samples need " +
                 std::to_string(bitsBytes >> 20) + " MiB of per-sample bits, beyond the device's " +
                 std::to_string(range >> 20) + " MiB storage-buffer range: at most " + std::to_string(most) +
                 " samples on this scene"};
}

TransferPass::TransferPass(vk::Context& ctx, const bvh::BvhScene& bvh, const transfer::Inputs& inputs,
                           const transfer::Settings& settings, SampleBits sampleBits)
    : ctx_(ctx), settings_(settings), d_(std::make_unique<Device>()) {
    vertexCount_ = uint32_t(inputs.vertices.size());
    contact_ = transfer::contactBand(inputs);
    objectCount_ = uint32_t(inputs.objects.size());
    visibilityWords_ = inputs.visibilityWords;
    for (const gpu::TransferObject& o : inputs.objects) {
        PRT_ASSERT(o.info.x + o.info.y <= vertexCount_, "an object's vertex range exceeds the vertices");
        objectVertices_.push_back(glm::uvec2(o.info.x, o.info.y));
    }
    PRT_ASSERT(vertexCount_ > 0, "a bake needs vertices");
    PRT_ASSERT(inputs.directions.size() >= settings.samples, "the direction set is shorter than the sample count");
    families_ = queueFamilies(ctx);
    const std::span<const uint32_t> families = families_;
    d_->directions.upload(ctx, inputs.directions.data(), inputs.directions.size() * 16, "directions", families);
    d_->vertices = vk::uploadBuffer(ctx, std::span<const gpu::TransferVertex>(inputs.vertices),
                                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "transfer vertices", families);
    d_->objects = vk::uploadBuffer(ctx, std::span<const gpu::TransferObject>(inputs.objects),
                                   VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, "transfer objects", families);
    const uint32_t n = uint32_t(settings.bands * settings.bands);
    // (transfer both ways: a stopped bake's state is read back and a resumed one's uploaded, BakeState)
    d_->sums = vk::Buffer(ctx, VkDeviceSize(vertexCount_) * 2 * n * 4,
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                              VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                          vk::MemoryKind::DeviceLocal, "transfer sums", families);
    d_->outputs = vk::Buffer(ctx, VkDeviceSize(kSlots) * vertexCount_ * shownStrideBytes(),
                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                 VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                             vk::MemoryKind::DeviceLocal, "transfer outputs", families);
    shown_ = vk::Buffer(ctx, VkDeviceSize(vertexCount_) * shownStrideBytes(),
                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                            VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT |
                            VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                        vk::MemoryKind::DeviceLocal, "shown transfer", families);
    const VkDeviceSize visibilityBytes = std::max<VkDeviceSize>(VkDeviceSize(objectCount_) * visibilityWords_ * 4, 4);
    d_->visibility = vk::Buffer(ctx, visibilityBytes,
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                    VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                vk::MemoryKind::DeviceLocal, "visibility sets", families);
    bitWords_ = sampleBits == SampleBits::Kept ? (settings.samples + 31) / 32 : 0; // 0: the shader keeps none
    d_->bits = vk::Buffer(ctx, std::max<VkDeviceSize>(VkDeviceSize(vertexCount_) * 2 * bitWords_ * 4, 4),
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                          vk::MemoryKind::DeviceLocal, "transfer bits", families);
    // A loop budget only on llvmpipe; elsewhere one dispatch may take every sample.
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(ctx.physicalDevice(), &props);
    samplesPerDispatch_ = driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE ? std::min(settings.samples, 256u)
                                                                        : settings.samples;
    d_->counters = vk::Buffer(ctx, (TRANSFER_RAY_COUNTERS + 1) * 4,
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                  VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                              vk::MemoryKind::DeviceLocal, "ray counter", families);
    // Jobs: a list per slot, each long enough for every vertex in its own job (jobs never span objects in a
    // Session, so one more job per object).
    jobCapacity_ = (vertexCount_ + TRANSFER_THREADS - 1) / TRANSFER_THREADS + objectCount_;
    d_->jobs = vk::Buffer(ctx, VkDeviceSize(kSlots) * jobCapacity_ * sizeof(gpu::TransferJob),
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryKind::Upload, "transfer jobs", families);
    // Per slot, zeroed by the host before the slot's dispatch and read by it after: on lavapipe a fill in front
    // of the dispatch cost the update's frame ~0.5 ms (the dispatch waits for the fill behind the frame's
    // rasterisation), a third of its share on the chessboard.
    d_->jobRays = vk::Buffer(ctx, VkDeviceSize(kSlots) * jobCapacity_ * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                             vk::MemoryKind::Readback, "transfer job rays", families);
    for (vk::Buffer& b : d_->statistics)
        b = vk::Buffer(ctx, d_->counters.size() + visibilityBytes,
                       VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                       vk::MemoryKind::Readback, "transfer statistics", families);

    std::vector<vk::Binding> b = bindings();
    d_->setLayout = vk::createDescriptorSetLayout(ctx, b);
    VkDescriptorSetLayout sets[] = {d_->setLayout.handle()};
    d_->layout = vk::createPipelineLayout(ctx, sets, sizeof(gpu::TransferParams), VK_SHADER_STAGE_COMPUTE_BIT);
    // With no cut-out in the scene the alpha test is not compiled in: opaque scenes trace as fast as before it.
    hasAlphaMasks_ = bvh.hasAlphaMasks();
    const uint32_t spec[] = {uint32_t(settings.bands), settings.halfPrecision ? 1u : 0u, hasAlphaMasks_ ? 1u : 0u};
    d_->pipeline = vk::createComputePipeline(ctx, "transfer_batch.comp", d_->layout.handle(), spec);
    bvh_ = createBvhBinding(bvh);
    // One empty dispatch: lavapipe compiles a pipeline's machine code at its first dispatch, which is set-up,
    // not baking. Its one job has no vertices.
    static_cast<gpu::TransferJob*>(d_->jobs.mapped())[0] = gpu::TransferJob{0, 0, 0, 1, TRANSFER_TRACE_ALL};
    ctx.runOnce([&](VkCommandBuffer cmd) {
        // the shown transfer starts at zero (black objects), what a session shows before its first estimates land
        vkCmdFillBuffer(cmd, shown_.handle(), 0, VK_WHOLE_SIZE, 0); // nothing here reads it; the submit's wait orders the rest
        recordClearStatistics(cmd);
        recordDispatch(cmd, 0, 1, 0, 0, 0);
        recordClearStatistics(cmd);
    });
}

TransferPass::~TransferPass() = default;

uint32_t TransferPass::shownStrideBytes() const {
    return transfer::coefficientStride(settings_.bands) * (settings_.halfPrecision ? 2u : 4u);
}

void TransferPass::halveSamplesPerDispatch() {
    PRT_ASSERT(samplesPerDispatch_ > 1, "one sample per dispatch exceeds lavapipe's loop budget");
    samplesPerDispatch_ = std::max(1u, samplesPerDispatch_ / 2);
    log::info("lavapipe's loop budget ran out; now " + std::to_string(samplesPerDispatch_) + " samples per dispatch");
}

void TransferPass::setSamplesPerDispatch(uint32_t samples) {
    PRT_ASSERT(samples >= 1 && samples <= settings_.samples, "samples per dispatch out of range");
    samplesPerDispatch_ = samples;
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

std::shared_ptr<TransferPass::BvhBinding> TransferPass::createBvhBinding(const bvh::BvhScene& bvh) {
    // The shader's stack holds BVH_MAX_STACK entries per level; the builders keep every depth below that.
    PRT_ASSERT(bvh.maxBlasDepth <= BVH_MAX_STACK && bvh.tlasDepth < BVH_MAX_STACK, "BVH deeper than the stack");
    // The shader packs leaves into stack entries: at most 7 primitives and 2^28 of them.
    PRT_ASSERT(bvh.options.maxLeafTriangles <= 7 && bvh.options.maxLeafInstances <= 7, "leaves too large");
    PRT_ASSERT(bvh.triangles.size() < (1u << 28) && bvh.instances.size() < (1u << 28), "BVH too large");
    PRT_ASSERT(bvh.instances.size() == objectCount_, "one instance per object");
    auto b = std::make_shared<BvhBinding>();
    // One node array for both levels, so that the traversal fetches nodes from one place whatever the level.
    // A binary top level over N instances has at most max(N - 1, 1) nodes: room for every rebuild.
    b->blasNodeCount = uint32_t(bvh.blasNodes.size());
    b->tlasCapacity = std::max<uint32_t>(uint32_t(bvh.instances.size()), 2u);
    b->tlasRoot = b->blasNodeCount;
    b->instanceTexel = (b->blasNodeCount + b->tlasCapacity) * BVH_NODE_TEXELS;
    b->triangleTexel = b->instanceTexel + objectCount_ * BVH_INSTANCE_TEXELS;
    const size_t texels = size_t(b->triangleTexel) + bvh.triangles.size() * BVH_TRIANGLE_TEXELS + BVH_FETCH_TEXELS;
    PRT_ASSERT(texels <= ctx_.properties().limits.maxTexelBufferElements, "the BVH exceeds the device's texel buffer size");
    std::vector<glm::vec4> all(texels, glm::vec4(0.0f));
    std::vector<gpu::BvhNode> top = shiftedTopLevel(bvh, b->blasNodeCount, b->tlasCapacity);
    std::memcpy(all.data(), bvh.blasNodes.data(), bvh.blasNodes.size() * sizeof(gpu::BvhNode));
    std::memcpy(all.data() + size_t(b->blasNodeCount) * BVH_NODE_TEXELS, top.data(), top.size() * sizeof(gpu::BvhNode));
    std::memcpy(all.data() + b->instanceTexel, bvh.instances.data(), bvh.instances.size() * sizeof(gpu::BvhInstance));
    std::memcpy(all.data() + b->triangleTexel, bvh.triangles.data(), bvh.triangles.size() * sizeof(gpu::BvhTriangle));
    b->bvh.upload(ctx_, all.data(), all.size() * sizeof(glm::vec4), "bvh", families_);
    PRT_ASSERT(bvh.hasAlphaMasks() == hasAlphaMasks_,
               "a new BVH keeps whether the scene has cut-outs (the pipeline's)");
    PRT_ASSERT(bvh.alphaWords.size() * 4 <= ctx_.properties().limits.maxStorageBufferRange,
               "the cut-outs exceed the device's storage buffer size");
    const uint32_t noWords = 0;
    b->alpha = vk::uploadBuffer(ctx_, bvh.hasAlphaMasks() ? static_cast<const void*>(bvh.alphaWords.data()) : &noWords,
                                std::max<size_t>(bvh.alphaWords.size() * 4, 4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                "cut-outs", families_);

    std::vector<vk::Binding> layout = bindings();
    b->pool = vk::createDescriptorPool(ctx_, layout, 1);
    b->set = vk::allocateDescriptorSet(ctx_, b->pool.handle(), d_->setLayout.handle());
    const VkDescriptorType texel = VK_DESCRIPTOR_TYPE_STORAGE_TEXEL_BUFFER, storage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    vk::DescriptorWriter(b->set)
        .texelBuffer(kBvh, texel, b->bvh.view.handle())
        .texelBuffer(kDirections, texel, d_->directions.view.handle())
        .buffer(kAlpha, storage, b->alpha.handle())
        .buffer(kVertices, storage, d_->vertices.handle())
        .buffer(kObjects, storage, d_->objects.handle())
        .buffer(kSums, storage, d_->sums.handle())
        .buffer(kOutput, storage, d_->outputs.handle())     // the shader writes one of these two views,
        .buffer(kOutputHalf, storage, d_->outputs.handle()) // by its HALF_OUTPUT constant
        .buffer(kVisibility, storage, d_->visibility.handle())
        .buffer(kCounters, storage, d_->counters.handle())
        .buffer(kJobs, storage, d_->jobs.handle())
        .buffer(kBits, storage, d_->bits.handle())
        .buffer(kJobRays, storage, d_->jobRays.handle())
        .update(ctx_);
    return b;
}

std::shared_ptr<void> TransferPass::replaceBvh(const bvh::BvhScene& bvh) {
    std::shared_ptr<void> old = bvh_;
    bvh_ = createBvhBinding(bvh);
    return old;
}

void TransferPass::recordUploadTopLevel(VkCommandBuffer cmd, vk::UploadArena& arena, const bvh::BvhScene& bvh) {
    PRT_ASSERT(bvh.tlasNodes.size() <= bvh_->tlasCapacity, "the top level outgrew its room");
    PRT_ASSERT(bvh.instances.size() == objectCount_, "one instance per object");
    std::vector<gpu::BvhNode> top = shiftedTopLevel(bvh, bvh_->blasNodeCount, bvh_->tlasCapacity);
    vk::UploadArena::Slice nodes = arena.stage(top.data(), top.size() * sizeof(gpu::BvhNode));
    vk::UploadArena::Slice instances = arena.stage(bvh.instances.data(), bvh.instances.size() * sizeof(gpu::BvhInstance));
    transferAfterCompute(cmd); // earlier dispatches read the top level -> the copies overwrite it
    VkBufferCopy n{nodes.offset, VkDeviceSize(bvh_->blasNodeCount) * sizeof(gpu::BvhNode), top.size() * sizeof(gpu::BvhNode)};
    vkCmdCopyBuffer(cmd, nodes.buffer, bvh_->bvh.buffer.handle(), 1, &n);
    VkBufferCopy i{instances.offset, VkDeviceSize(bvh_->instanceTexel) * sizeof(glm::vec4),
                   bvh.instances.size() * sizeof(gpu::BvhInstance)};
    vkCmdCopyBuffer(cmd, instances.buffer, bvh_->bvh.buffer.handle(), 1, &i);
    // (recordJobs orders its dispatch after these copies)
}

void TransferPass::recordUploadInputs(VkCommandBuffer cmd, vk::UploadArena& arena, const transfer::Inputs& inputs,
                                      std::span<const uint32_t> objects) {
    PRT_ASSERT(inputs.vertices.size() == vertexCount_ && inputs.objects.size() == objectCount_,
               "the inputs keep their sizes");
    transferAfterCompute(cmd); // earlier dispatches read the inputs -> the copies overwrite them
    for (uint32_t o : objects) {
        PRT_ASSERT(o < objectCount_, "object index out of range");
        uint32_t first = inputs.objects[o].info.x, count = inputs.objects[o].info.y;
        if (count == 0) continue;
        VkDeviceSize bytes = VkDeviceSize(count) * sizeof(gpu::TransferVertex);
        vk::UploadArena::Slice s = arena.stage(&inputs.vertices[first], bytes);
        VkBufferCopy c{s.offset, VkDeviceSize(first) * sizeof(gpu::TransferVertex), bytes};
        vkCmdCopyBuffer(cmd, s.buffer, d_->vertices.handle(), 1, &c);
    }
    VkDeviceSize bytes = inputs.objects.size() * sizeof(gpu::TransferObject);
    vk::UploadArena::Slice s = arena.stage(inputs.objects.data(), bytes);
    VkBufferCopy c{s.offset, 0, bytes};
    vkCmdCopyBuffer(cmd, s.buffer, d_->objects.handle(), 1, &c);
}

void TransferPass::uploadTopLevel(const bvh::BvhScene& bvh) {
    vk::UploadArena arena(ctx_, 1 << 16, "top level staging");
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        recordUploadTopLevel(cmd, arena, bvh);
        computeAfterEverything(cmd);
    });
}

void TransferPass::uploadInputs(const transfer::Inputs& inputs) {
    std::vector<uint32_t> all(objectCount_);
    for (uint32_t i = 0; i < objectCount_; ++i) all[i] = i;
    vk::UploadArena arena(ctx_, 1 << 20, "inputs staging");
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        recordUploadInputs(cmd, arena, inputs, all);
        computeAfterEverything(cmd);
    });
}

void TransferPass::recordClearVisibility(VkCommandBuffer cmd, std::span<const uint32_t> objects) {
    if (objects.empty()) return;
    transferAfterCompute(cmd); // earlier dispatches' atomics -> the fills
    for (uint32_t o : objects) {
        PRT_ASSERT(o < objectCount_, "object index out of range");
        vkCmdFillBuffer(cmd, d_->visibility.handle(), VkDeviceSize(o) * visibilityWords_ * 4,
                        VkDeviceSize(visibilityWords_) * 4, 0);
    }
}

void TransferPass::clearStatistics() {
    ctx_.runOnce([&](VkCommandBuffer cmd) { recordClearStatistics(cmd); });
}

void TransferPass::recordClearStatistics(VkCommandBuffer cmd) {
    transferAfterCompute(cmd); // earlier dispatches' atomics -> the clears
    vkCmdFillBuffer(cmd, d_->visibility.handle(), 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, d_->counters.handle(), 0, VK_WHOLE_SIZE, 0);
    computeAfterEverything(cmd); // the clears -> later dispatches' atomics
}

void TransferPass::recordDispatch(VkCommandBuffer cmd, uint32_t jobBase, uint32_t jobCount, uint32_t outputBase,
                                  uint32_t firstSample, uint32_t sampleEnd) {
    gpu::TransferParams params{jobBase, outputBase, firstSample, sampleEnd, uint32_t(settings_.bands),
                               objectCount_, visibilityWords_, bvh_->tlasRoot, 2u, contact_, bitWords_, settings_.samples,
                               bvh_->instanceTexel, bvh_->triangleTexel};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->pipeline.handle());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->layout.handle(), 0, 1, &bvh_->set, 0, nullptr);
    vkCmdPushConstants(cmd, d_->layout.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(params), &params);
    vkCmdDispatch(cmd, jobCount, 1, 1);
}

uint64_t TransferPass::sampleBitsBytes() const { return d_->bits.size(); }

void TransferPass::recordJobs(VkCommandBuffer cmd, uint32_t slot, std::span<const gpu::TransferJob> jobs) {
    PRT_ASSERT(slot < kSlots, "slot out of range");
    PRT_ASSERT(jobs.size() <= jobCapacity_, "more jobs than one list holds");
    if (jobs.empty()) return;
    for (const gpu::TransferJob& j : jobs) {
        PRT_ASSERT(j.vertexCount >= 1 && j.vertexCount <= TRANSFER_THREADS && j.firstVertex + j.vertexCount <= vertexCount_,
                   "job vertex range out of range");
        PRT_ASSERT(j.firstSample < j.sampleEnd && j.sampleEnd <= settings_.samples, "job sample range out of order");
        // (a box-mode job may be longer: few of its samples trace, UpdatePlanner::boxStep)
        PRT_ASSERT(j.mode == TRANSFER_TRACE_BOX || j.sampleEnd - j.firstSample <= samplesPerDispatch_,
                   "job longer than a dispatch may be");
        PRT_ASSERT(j.mode <= TRANSFER_TRACE_UNLESS_SELF, "unknown job mode");
        PRT_ASSERT(j.mode == TRANSFER_TRACE_ALL || bitWords_ != 0, "an update job on a pass that keeps no sample bits");
    }
    jobCount_[slot] = uint32_t(jobs.size());
    // The slot's list and per-job ray counts were last used by the dispatch of kSlots frames ago, which has
    // finished (Scheduler), and read by the host since (readStatistics): the counts start at 0.
    gpu::TransferJob* list = static_cast<gpu::TransferJob*>(d_->jobs.mapped()) + size_t(slot) * jobCapacity_;
    std::memcpy(list, jobs.data(), jobs.size_bytes());
    d_->jobs.flush();
    std::memset(static_cast<uint32_t*>(d_->jobRays.mapped()) + size_t(slot) * jobCapacity_, 0, jobs.size() * 4);
    d_->jobRays.flush();
    // Uploads and earlier dispatches (sums, atomics) -> this dispatch. On one queue the barrier also orders the
    // output writes after the graphics copies that read this slot before (write after read).
    vk::memoryBarrier(cmd,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT |
                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    recordDispatch(cmd, slot * jobCapacity_, uint32_t(jobs.size()), slot * vertexCount_, 0, 0);
}

void TransferPass::recordStatistics(VkCommandBuffer cmd, uint32_t slot) {
    PRT_ASSERT(slot < kSlots, "slot out of range");
    // the dispatches' atomics -> the copies read them
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
    VkBufferCopy counters{0, 0, d_->counters.size()};
    vkCmdCopyBuffer(cmd, d_->counters.handle(), d_->statistics[slot].handle(), 1, &counters);
    VkBufferCopy visibility{0, d_->counters.size(), d_->visibility.size()};
    vkCmdCopyBuffer(cmd, d_->visibility.handle(), d_->statistics[slot].handle(), 1, &visibility);
    // the copy read the counters -> the clear overwrites them (a fill counts as a copy-stage write to the
    // synchronisation validation layer: all transfer stages)
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, 0, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, 0);
    vkCmdFillBuffer(cmd, d_->counters.handle(), 0, VK_WHOLE_SIZE, 0);
    // the copies and the dispatches' per-job counts write -> the host reads, after the submission's ticket
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                      VK_ACCESS_2_HOST_READ_BIT);
}

TransferPass::Statistics TransferPass::readStatistics(uint32_t slot) const {
    PRT_ASSERT(slot < kSlots, "slot out of range");
    const vk::Buffer& b = d_->statistics[slot];
    b.invalidate();
    const uint32_t* words = static_cast<const uint32_t*>(b.mapped());
    Statistics s;
    for (int i = 0; i < TRANSFER_RAY_COUNTERS; ++i) s.rays += words[i];
    s.loopBudgetExceeded = words[TRANSFER_BUDGET_FLAG] != 0;
    const uint32_t* vis = words + TRANSFER_RAY_COUNTERS + 1;
    s.visibility.assign(vis, vis + size_t(objectCount_) * visibilityWords_);
    d_->jobRays.invalidate();
    const uint32_t* rays = static_cast<const uint32_t*>(d_->jobRays.mapped()) + size_t(slot) * jobCapacity_;
    s.jobRays.assign(rays, rays + jobCount_[slot]);
    return s;
}

void TransferPass::recordShow(VkCommandBuffer cmd, uint32_t slot, std::span<const gpu::TransferJob> jobs) {
    PRT_ASSERT(slot < kSlots, "slot out of range");
    if (jobs.empty()) return;
    const VkDeviceSize stride = shownStrideBytes();
    std::vector<VkBufferCopy> copies;
    copies.reserve(jobs.size());
    for (const gpu::TransferJob& j : jobs) {
        VkDeviceSize at = VkDeviceSize(j.firstVertex) * stride;
        if (!copies.empty() && copies.back().dstOffset + copies.back().size == at) { // adjacent: one copy
            copies.back().size += VkDeviceSize(j.vertexCount) * stride;
            continue;
        }
        copies.push_back({VkDeviceSize(slot) * vertexCount_ * stride + at, at, VkDeviceSize(j.vertexCount) * stride});
    }
    // earlier frames' vertex fetches read the shown transfer -> the copies overwrite it; the batches wrote the
    // outputs -> the copies read them (across queues the semaphore wait orders it; on one queue this does)
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                      VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
    vkCmdCopyBuffer(cmd, d_->outputs.handle(), shown_.handle(), uint32_t(copies.size()), copies.data());
    // the copies write -> this frame's shading (the radiance pass, through a texel view or a storage buffer) reads
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_READ_BIT |
                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

transfer::Result TransferPass::bake(const BakeOptions& options) {
    PRT_ASSERT(options.batchVertices > 0, "batches need vertices");
    PRT_ASSERT(options.chunkSeconds > 0.0, "chunks need a positive target time");
    // Every vertex in jobs of up to 64 vertices of one object in list 0, each starting at a multiple of
    // TRANSFER_ROTATION_CHUNK in its object (a subgroup then holds whole chunks of one rotation); the sample
    // ranges come from the push constants.
    std::vector<gpu::TransferJob> jobs;
    for (const glm::uvec2& range : objectVertices_)
        for (uint32_t v = 0; v < range.y; v += TRANSFER_THREADS)
            jobs.push_back({range.x + v, std::min<uint32_t>(TRANSFER_THREADS, range.y - v), 0, 0, TRANSFER_TRACE_ALL});
    std::memcpy(d_->jobs.mapped(), jobs.data(), jobs.size() * sizeof(gpu::TransferJob));
    d_->jobs.flush();
    auto start = std::chrono::steady_clock::now();
    BakeCursor cursor;
    cursor.progress.totalVertexSamples = uint64_t(vertexCount_) * settings_.samples;
    if (const transfer::BakeState* resume = options.resume) {
        samplesPerDispatch_ = resume->samplesPerDispatch;
        const uint64_t ranges = (settings_.samples + samplesPerDispatch_ - 1) / samplesPerDispatch_;
        PRT_ASSERT(samplesPerDispatch_ >= 1 && samplesPerDispatch_ <= settings_.samples &&
                       resume->nextItem < ranges * jobs.size(),
                   "a resumed bake's place is outside this bake");
        restoreBakeState(*resume);
        cursor.nextItem = resume->nextItem;
        cursor.progress.doneVertexSamples = resume->doneVertexSamples;
        cursor.secondsBefore = resume->seconds;
    }
    BakeEnd end;
    while ((end = bakeChunks(jobs, options, cursor)) == BakeEnd::LoopBudget) {
        halveSamplesPerDispatch();
        cursor = BakeCursor{0, {0, cursor.progress.totalVertexSamples, 0, 0.0}, 0.0}; // from the start
    }
    const double seconds =
        cursor.secondsBefore + std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (end == BakeEnd::Stopped) {
        if (options.stoppedState) {
            *options.stoppedState = saveBakeState(cursor);
            options.stoppedState->seconds = seconds;
        }
        transfer::Result r;
        r.bands = settings_.bands;
        r.samples = settings_.samples;
        r.vertexCount = vertexCount_;
        r.seconds = seconds;
        r.device = ctx_.deviceInfo().name;
        r.stopped = true;
        return r;
    }
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        // the last range's outputs -> the copy into the shown transfer
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                          VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
        VkBufferCopy all{0, 0, shown_.size()};
        vkCmdCopyBuffer(cmd, d_->outputs.handle(), shown_.handle(), 1, &all);
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT |
                              VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                          VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_TRANSFER_READ_BIT |
                              VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    });
    transfer::Result r = readBack();
    r.seconds = seconds;
    return r;
}

// One pass of the bake: item r * jobs.size() + j is sample range r of job j, the order in which a single submit
// would run them; each chunk takes the next items that fit the sizer's budget and is waited for before the next.
TransferPass::BakeEnd TransferPass::bakeChunks(std::span<const gpu::TransferJob> jobs, const BakeOptions& options,
                                               BakeCursor& cursor) {
    const uint32_t jobCount = uint32_t(jobs.size()), perRange = samplesPerDispatch_;
    const uint64_t items = uint64_t((settings_.samples + perRange - 1) / perRange) * jobCount;
    auto cost = [&](uint64_t item) -> uint64_t { // vertex samples
        const uint32_t s0 = uint32_t(item / jobCount) * perRange;
        return uint64_t(jobs[item % jobCount].vertexCount) * (std::min(settings_.samples, s0 + perRange) - s0);
    };
    transfer::ChunkSizer sizer(options.chunkSeconds, double(cost(cursor.nextItem)));
    transfer::BakeProgress& progress = cursor.progress;
    const auto start = std::chrono::steady_clock::now();
    uint32_t chunks = 0;
    for (uint64_t first = cursor.nextItem; first < items; ++chunks) {
        uint64_t end = first, chunkCost = 0;
        while (end < items && (end == first || double(chunkCost + cost(end)) <= sizer.budget()) &&
               (options.maxChunkJobs == 0 || end - first < options.maxChunkJobs))
            chunkCost += cost(end++);
        const auto t0 = std::chrono::steady_clock::now();
        ctx_.runOnce([&](VkCommandBuffer cmd) { recordChunk(cmd, jobCount, first, end, options.batchVertices); });
        const auto t1 = std::chrono::steady_clock::now();
        sizer.measured(double(chunkCost), std::chrono::duration<double>(t1 - t0).count());
        const vk::Buffer& statistics = d_->statistics[0];
        statistics.invalidate();
        const uint32_t* counters = static_cast<const uint32_t*>(statistics.mapped());
        if (counters[TRANSFER_BUDGET_FLAG] != 0) return BakeEnd::LoopBudget;
        progress.doneVertexSamples += chunkCost;
        progress.raysTraced = 0;
        for (int i = 0; i < TRANSFER_RAY_COUNTERS; ++i) progress.raysTraced += counters[i];
        progress.seconds = cursor.secondsBefore + std::chrono::duration<double>(t1 - start).count();
        first = cursor.nextItem = end;
        if (options.progress && !options.progress(progress) && first < items) return BakeEnd::Stopped;
    }
    log::info("baked in " + std::to_string(chunks) + " submits");
    return BakeEnd::Done;
}

// Items [first, end) of bakeChunks' order, then the ray counters and the loop-budget flag into statistics[0].
void TransferPass::recordChunk(VkCommandBuffer cmd, uint32_t jobCount, uint64_t first, uint64_t end,
                               uint32_t batchVertices) {
    const uint32_t perRange = samplesPerDispatch_;
    const uint32_t perDispatch = std::max<uint32_t>(1, (batchVertices + TRANSFER_THREADS - 1) / TRANSFER_THREADS);
    if (first == 0) recordClearStatistics(cmd);
    else computeAfterEverything(cmd); // the earlier chunks' sums and atomics -> this chunk adds to them
    for (uint64_t item = first; item < end;) {
        const uint32_t range = uint32_t(item / jobCount), s0 = range * perRange;
        const uint32_t s1 = std::min(settings_.samples, s0 + perRange);
        const uint64_t rangeEnd = std::min<uint64_t>(end, uint64_t(range + 1) * jobCount);
        const uint32_t jobEnd = uint32_t(rangeEnd - uint64_t(range) * jobCount);
        // Dispatches write disjoint vertices and only atomics overlap: no barriers between them.
        for (uint32_t j = uint32_t(item % jobCount); j < jobEnd; j += perDispatch)
            recordDispatch(cmd, j, std::min(perDispatch, jobEnd - j), 0, s0, s1);
        computeAfterEverything(cmd); // this sample range's sums -> the next range adds to them
        item = rangeEnd;
    }
    // the dispatches' atomics -> the copy reads them; the last chunk's copy -> this one overwrites it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
    VkBufferCopy counters{0, 0, d_->counters.size()};
    vkCmdCopyBuffer(cmd, d_->counters.handle(), d_->statistics[0].handle(), 1, &counters);
    // the copy writes -> the host reads, after the submission's ticket
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                      VK_ACCESS_2_HOST_READ_BIT);
}

transfer::BakeStateShape TransferPass::bakeStateShape() const {
    transfer::BakeStateShape shape;
    shape.sumWords = uint64_t(vertexCount_) * 2 * settings_.bands * settings_.bands;
    shape.outputWords = uint64_t(vertexCount_) * shownStrideBytes() / 4;
    shape.visibilityWords = uint64_t(objectCount_) * visibilityWords_;
    shape.counterWords = TRANSFER_RAY_COUNTERS + 1;
    for (const glm::uvec2& range : objectVertices_) shape.jobCount += (range.y + TRANSFER_THREADS - 1) / TRANSFER_THREADS;
    return shape;
}

transfer::BakeState TransferPass::saveBakeState(const BakeCursor& cursor) const {
    transfer::BakeState state;
    state.samplesPerDispatch = samplesPerDispatch_;
    state.nextItem = cursor.nextItem;
    state.doneVertexSamples = cursor.progress.doneVertexSamples;
    const transfer::BakeStateShape shape = bakeStateShape();
    state.sums.resize(shape.sumWords);
    state.outputs.resize(shape.outputWords); // slot 0, where the bake writes
    state.visibility.resize(shape.visibilityWords);
    state.counters.resize(shape.counterWords);
    struct Part {
        const vk::Buffer& from;
        std::vector<uint32_t>& to;
    } parts[] = {{d_->sums, state.sums}, {d_->outputs, state.outputs}, {d_->visibility, state.visibility},
                 {d_->counters, state.counters}};
    VkDeviceSize total = 0;
    for (const Part& p : parts) total += p.to.size() * 4;
    vk::Buffer readback(ctx_, std::max<VkDeviceSize>(total, 4), VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                        vk::MemoryKind::Readback, "bake state readback");
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        // the chunks' dispatches write -> the copies read
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
        VkDeviceSize at = 0;
        for (const Part& p : parts) {
            if (p.to.empty()) continue;
            const VkBufferCopy copy{0, at, p.to.size() * 4};
            vkCmdCopyBuffer(cmd, p.from.handle(), readback.handle(), 1, &copy);
            at += copy.size;
        }
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    });
    readback.invalidate();
    const uint8_t* bytes = static_cast<const uint8_t*>(readback.mapped());
    for (Part& p : parts) {
        std::memcpy(p.to.data(), bytes, p.to.size() * 4);
        bytes += p.to.size() * 4;
    }
    return state;
}

void TransferPass::restoreBakeState(const transfer::BakeState& state) {
    const transfer::BakeStateShape shape = bakeStateShape();
    PRT_ASSERT(state.sums.size() == shape.sumWords && state.outputs.size() == shape.outputWords &&
                   state.visibility.size() == shape.visibilityWords && state.counters.size() == shape.counterWords,
               "a resumed bake's state is not of this pass's size");
    struct Part {
        const std::vector<uint32_t>& from;
        const vk::Buffer& to;
    } parts[] = {{state.sums, d_->sums}, {state.outputs, d_->outputs}, {state.visibility, d_->visibility},
                 {state.counters, d_->counters}};
    VkDeviceSize total = 0;
    for (const Part& p : parts) total += p.from.size() * 4;
    vk::Buffer staging(ctx_, std::max<VkDeviceSize>(total, 4), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                       vk::MemoryKind::Upload, "bake state upload");
    uint8_t* bytes = static_cast<uint8_t*>(staging.mapped());
    for (const Part& p : parts) {
        std::memcpy(bytes, p.from.data(), p.from.size() * 4);
        bytes += p.from.size() * 4;
    }
    staging.flush();
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        // earlier dispatches and copies -> the copies overwrite their buffers
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
        VkDeviceSize at = 0;
        for (const Part& p : parts) {
            if (p.from.empty()) continue;
            const VkBufferCopy copy{at, 0, p.from.size() * 4};
            vkCmdCopyBuffer(cmd, staging.handle(), p.to.handle(), 1, &copy);
            at += copy.size;
        }
        computeAfterEverything(cmd); // the copies -> the chunks' dispatches
    });
}

transfer::Result TransferPass::readBack() const {
    const VkDeviceSize shownBytes = shown_.size(), visibilityBytes = d_->visibility.size();
    const VkDeviceSize counterBytes = d_->counters.size();
    vk::Buffer readback(ctx_, shownBytes + visibilityBytes + counterBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                        vk::MemoryKind::Readback, "transfer readback");
    ctx_.runOnce([&](VkCommandBuffer cmd) {
        // dispatches and copies write -> the copies read
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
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
    r.coefficients = transfer::decodeRecords(bytes, vertexCount_, r.bands, settings_.halfPrecision);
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
