// src/render/converge_filter.cpp: the neighbourhood lists on the device and the filter's dispatches.
#include "render/converge_filter.h"

#include <algorithm>
#include <cstring>

#include "core/check.h"
#include "shared/converge_filter_types.h"

namespace vkprt {

namespace {
const vk::Binding kBindings[] = {
    {0, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // T
    {1, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // B
    {2, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // D
    {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},       // F or D, written
    {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},       // T's bits
    {5, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // counts
    {6, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // offsets
    {7, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}, // edges
    {8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},       // ranges
};

VkFormat texelFormat(const transfer::Settings& s) {
    return s.halfPrecision ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT;
}
VkDeviceSize recordBytes(const transfer::Settings& s) {
    return VkDeviceSize(transfer::coefficientStride(s.bands)) * (s.halfPrecision ? 2 : 4);
}
// A buffer of at least 16 bytes (an empty list is still a valid binding and texel view).
template <class T>
vk::Buffer listBuffer(vk::Context& ctx, const std::vector<T>& data, const char* name, VkBufferUsageFlags extra = 0) {
    const VkDeviceSize bytes = std::max<VkDeviceSize>(data.size() * sizeof(T), 16); // a texel view's worth
    return vk::uploadBuffer(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | extra, name, [&](void* out) {
        std::memset(out, 0, bytes);
        if (!data.empty()) std::memcpy(out, data.data(), data.size() * sizeof(T));
    });
}
} // namespace

struct ConvergeFilter::Device {
    vk::DescriptorSetLayout setLayout;
    vk::PipelineLayout layout;
    vk::Pipeline filterPipeline, changePipeline;
    vk::DescriptorPool pool;
    VkDescriptorSet filterSets[kSlots] = {}, changeSets[kSlots] = {}; // they differ in binding 3 (F or D)
    vk::BufferView shownView, baseView, changeView, countsView, offsetsView, edgesView;
    vk::Buffer base, change, counts, offsets, edges; // edges: (neighbour, weight bits) per entry
    vk::Buffer ranges[kSlots];
    uint32_t rangeCapacity = 0;
    const vk::Buffer* shown = nullptr;
};

ConvergeFilter::NeighbourLists ConvergeFilter::buildLists(std::span<const Mesh> rest,
                                                         std::span<const uint32_t> objectFirst) {
    PRT_ASSERT(rest.size() == objectFirst.size(), "one rest mesh and one first vertex per object");
    // The global lists: each object's mesh neighbourhoods (computed once per distinct rest mesh shape would
    // save little: meshes shared by several nodes are small in the scenes that have them).
    NeighbourLists l;
    l.offsets.push_back(0);
    for (uint32_t o = 0; o < rest.size(); ++o) {
        PRT_ASSERT(objectFirst[o] == l.offsets.size() - 1, "objects' vertices are consecutive, in object order");
        Neighbourhoods n = meshNeighbourhoods(rest[o], kRings);
        const uint32_t base = uint32_t(l.indices.size());
        for (uint32_t v = 0; v + 1 < n.offsets.size(); ++v) l.offsets.push_back(base + n.offsets[v + 1]);
        for (uint32_t u : n.indices) l.indices.push_back(objectFirst[o] + u);
        l.ranges += (uint32_t(rest[o].positions.size()) + kRangeVertices - 1) / kRangeVertices;
    }
    return l;
}

std::unique_ptr<ConvergeFilter> ConvergeFilter::create(vk::Context& ctx, const Scene& current,
                                                       std::span<const Mesh> rest,
                                                       std::span<const uint32_t> objectFirst,
                                                       const transfer::Settings& settings, const vk::Buffer& shown,
                                                       Start start, std::string* whyNot) {
    NeighbourLists lists = buildLists(rest, objectFirst);
    const uint64_t limit = ctx.properties().limits.maxTexelBufferElements;
    const uint64_t vertices = lists.offsets.size() - 1;
    const uint64_t texels = vertices * transfer::coefficientStride(settings.bands) / 4;
    std::string why;
    if (texels > limit) why = "the transfer records exceed this device's texel buffers";
    else if (lists.indices.size() > limit || lists.offsets.size() > limit)
        why = "the neighbour lists exceed this device's texel buffers";
    if (!why.empty()) {
        if (whyNot) *whyNot = why;
        return nullptr;
    }
    return std::unique_ptr<ConvergeFilter>(
        new ConvergeFilter(ctx, current, std::move(lists), objectFirst, settings, shown, start));
}

ConvergeFilter::ConvergeFilter(vk::Context& ctx, const Scene& current, NeighbourLists lists,
                               std::span<const uint32_t> objectFirst, const transfer::Settings& settings,
                               const vk::Buffer& shown, Start start)
    : ctx_(ctx), settings_(settings), offsets_(std::move(lists.offsets)), indices_(std::move(lists.indices)),
      objectFirst_(objectFirst.begin(), objectFirst.end()), d_(std::make_unique<Device>()) {
    PRT_ASSERT(objectFirst.size() == current.objects.size(), "one first vertex per object");
    const uint32_t ranges = lists.ranges;
    vertexCount_ = uint32_t(offsets_.size() - 1);
    PRT_ASSERT(shown.size() == vertexCount_ * recordBytes(settings), "the shown transfer has one record per vertex");
    weights_.assign(indices_.size(), 0.0f);
    for (uint32_t o = 0; o < objectFirst_.size(); ++o) computeWeights(current, o);

    d_->offsets = listBuffer(ctx, offsets_, "filter offsets", VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    d_->edges = listBuffer(ctx, edgeRecords(0, uint32_t(indices_.size())), "filter edges",
                           VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    d_->counts = vk::Buffer(ctx, VkDeviceSize(std::max(vertexCount_, 1u)) * 4,
                            VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT |
                                VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                            vk::MemoryKind::DeviceLocal, "filter counts");
    d_->countsView = vk::createBufferView(ctx, d_->counts.handle(), VK_FORMAT_R32_UINT);
    d_->offsetsView = vk::createBufferView(ctx, d_->offsets.handle(), VK_FORMAT_R32_UINT);
    d_->edgesView = vk::createBufferView(ctx, d_->edges.handle(), VK_FORMAT_R32G32_UINT);
    const VkBufferUsageFlags records = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                       VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT |
                                       VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    filtered_ = vk::Buffer(ctx, shown.size(), records, vk::MemoryKind::DeviceLocal, "filtered transfer");
    d_->base = vk::Buffer(ctx, shown.size(), records, vk::MemoryKind::DeviceLocal, "filter base");
    d_->change = vk::Buffer(ctx, shown.size(), records, vk::MemoryKind::DeviceLocal, "filter change");
    d_->shown = &shown;
    // Each slot's list holds a frame's change ranges (its shown jobs) and then its filter ranges.
    d_->rangeCapacity = 2 * std::max(ranges, 1u);
    for (vk::Buffer& b : d_->ranges)
        b = vk::Buffer(ctx, VkDeviceSize(d_->rangeCapacity) * sizeof(glm::uvec2), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                       vk::MemoryKind::Upload, "filter ranges");
    d_->shownView = vk::createBufferView(ctx, shown.handle(), texelFormat(settings));
    d_->baseView = vk::createBufferView(ctx, d_->base.handle(), texelFormat(settings));
    d_->changeView = vk::createBufferView(ctx, d_->change.handle(), texelFormat(settings));

    d_->setLayout = vk::createDescriptorSetLayout(ctx, kBindings);
    VkDescriptorSetLayout sets[] = {d_->setLayout.handle()};
    d_->layout = vk::createPipelineLayout(ctx, sets, sizeof(gpu::FilterPush), VK_SHADER_STAGE_COMPUTE_BIT);
    const uint32_t filterSpec[] = {uint32_t(settings.bands), settings.halfPrecision ? 1u : 0u, 1u};
    const uint32_t changeSpec[] = {uint32_t(settings.bands), settings.halfPrecision ? 1u : 0u, 0u};
    d_->filterPipeline = vk::createComputePipeline(ctx, "converge_filter.comp", d_->layout.handle(), filterSpec);
    d_->changePipeline = vk::createComputePipeline(ctx, "converge_filter.comp", d_->layout.handle(), changeSpec);
    d_->pool = vk::createDescriptorPool(ctx, kBindings, 2 * kSlots);
    for (uint32_t s = 0; s < kSlots; ++s)
        for (int phase = 0; phase < 2; ++phase) {
            VkDescriptorSet& set = phase ? d_->filterSets[s] : d_->changeSets[s];
            set = vk::allocateDescriptorSet(ctx, d_->pool.handle(), d_->setLayout.handle());
            vk::DescriptorWriter(set)
                .texelBuffer(0, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, d_->shownView.handle())
                .texelBuffer(1, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, d_->baseView.handle())
                .texelBuffer(2, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, d_->changeView.handle())
                .buffer(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, phase ? filtered_.handle() : d_->change.handle())
                .buffer(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, shown.handle())
                .texelBuffer(5, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, d_->countsView.handle())
                .texelBuffer(6, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, d_->offsetsView.handle())
                .texelBuffer(7, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, d_->edgesView.handle())
                .buffer(8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, d_->ranges[s].handle())
                .update(ctx);
        }
    // What is shown now is what the filter shows; B is it (or nothing), D is 0.
    ctx.runOnce([&](VkCommandBuffer cmd) { recordStart(cmd, shown, start); });
}

// The starting state (see the constructor) and the warm-up dispatches, recorded.
void ConvergeFilter::recordStart(VkCommandBuffer cmd, const vk::Buffer& shown, Start start) {
    // the bake's dispatches and copies wrote the shown transfer -> these copies read it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferCopy all{0, 0, shown.size()};
    vkCmdCopyBuffer(cmd, shown.handle(), filtered_.handle(), 1, &all);
    if (start == Start::Empty) vkCmdFillBuffer(cmd, d_->base.handle(), 0, VK_WHOLE_SIZE, 0);
    else vkCmdCopyBuffer(cmd, shown.handle(), d_->base.handle(), 1, &all);
    vkCmdFillBuffer(cmd, d_->change.handle(), 0, VK_WHOLE_SIZE, 0);
    vkCmdFillBuffer(cmd, d_->counts.handle(), 0, VK_WHOLE_SIZE, start == Start::Converged ? settings_.samples : 0);
    // the copies and fills write -> frames (and the warm-up below) read and write
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_SAMPLED_READ_BIT |
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_READ_BIT |
                          VK_ACCESS_2_TRANSFER_WRITE_BIT);
    // Each phase once over an empty range (every invocation returns at once): lavapipe compiles a shader's
    // texel fetches for the formats bound when it first dispatches it, which took 0.17 s in the first frame
    // that showed an update; here it is part of the set-up.
    std::memset(d_->ranges[0].mapped(), 0, sizeof(glm::uvec2));
    d_->ranges[0].flush();
    const gpu::FilterPush push{settings_.samples, 0};
    for (int phase = 0; phase < 2; ++phase) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE,
                          phase ? d_->filterPipeline.handle() : d_->changePipeline.handle());
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->layout.handle(), 0, 1,
                                phase ? &d_->filterSets[0] : &d_->changeSets[0], 0, nullptr);
        vkCmdPushConstants(cmd, d_->layout.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
        vkCmdDispatch(cmd, 1, 1, 1);
        // the change phase writes D -> the filter phase reads it
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    }
    // the warm-up's (empty) dispatches -> later fills and dispatches
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
}

ConvergeFilter::~ConvergeFilter() = default;

void ConvergeFilter::computeWeights(const Scene& current, uint32_t object) {
    const Mesh& mesh = current.meshes[current.objects[object].mesh];
    const uint32_t first = objectFirst_[object];
    PRT_ASSERT(first + mesh.normals.size() + 1 <= offsets_.size(), "the object's mesh has its vertex count");
    for (uint32_t k = 0; k < mesh.normals.size(); ++k) {
        const uint32_t v = first + k;
        for (uint32_t e = offsets_[v]; e < offsets_[v + 1]; ++e)
            weights_[e] = normalWeight(mesh.normals[k], mesh.normals[indices_[e] - first]);
    }
}

std::vector<glm::uvec2> ConvergeFilter::edgeRecords(uint32_t first, uint32_t end) const {
    std::vector<glm::uvec2> out(end - first);
    for (uint32_t e = first; e < end; ++e) {
        uint32_t bits;
        std::memcpy(&bits, &weights_[e], 4);
        out[e - first] = {indices_[e], bits};
    }
    return out;
}

void ConvergeFilter::recordUpdateWeights(VkCommandBuffer cmd, vk::UploadArena& arena, const Scene& current,
                                         std::span<const uint32_t> objects) {
    bool first = true;
    for (uint32_t o : objects) {
        PRT_ASSERT(o < objectFirst_.size(), "object index out of range");
        computeWeights(current, o);
        const uint32_t v0 = objectFirst_[o];
        const uint32_t v1 = o + 1 < objectFirst_.size() ? objectFirst_[o + 1] : vertexCount_;
        const uint32_t e0 = offsets_[v0], e1 = offsets_[v1];
        if (e1 == e0) continue;
        if (first) // earlier frames' filter dispatches read the weights -> the copies overwrite them
            // (and earlier uploads wrote them)
            vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_COPY_BIT,
                              VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                              VK_ACCESS_2_TRANSFER_WRITE_BIT);
        first = false;
        const std::vector<glm::uvec2> records = edgeRecords(e0, e1);
        vk::UploadArena::Slice s = arena.stage(records.data(), VkDeviceSize(e1 - e0) * 8);
        VkBufferCopy copy{s.offset, VkDeviceSize(e0) * 8, VkDeviceSize(e1 - e0) * 8};
        vkCmdCopyBuffer(cmd, s.buffer, d_->edges.handle(), 1, &copy);
    }
    if (!first) // the copies write -> this frame's filter reads
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

void ConvergeFilter::recordInvalidate(VkCommandBuffer cmd, std::span<const glm::uvec2> ranges) {
    if (ranges.empty()) return;
    // earlier filter dispatches read the counts, earlier fills wrote them -> the fills overwrite them
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
    for (const glm::uvec2& r : ranges) {
        PRT_ASSERT(r.x + r.y <= vertexCount_, "range outside the vertices");
        vkCmdFillBuffer(cmd, d_->counts.handle(), VkDeviceSize(r.x) * 4, VkDeviceSize(r.y) * 4, 0);
    }
    // the fills write -> later filter dispatches read, later fills overwrite
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_SAMPLED_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
}

void ConvergeFilter::recordShow(VkCommandBuffer cmd, uint32_t slot, std::span<const gpu::TransferJob> jobs,
                                std::span<const glm::uvec2> ranges) {
    PRT_ASSERT(slot < kSlots, "slot out of range");
    PRT_ASSERT(jobs.size() + ranges.size() <= d_->rangeCapacity, "more filter ranges than chunks");
    if (jobs.empty()) return;
    // The slot's list: the jobs' ranges (the change phase), then `ranges` (the filter phase).
    glm::uvec2* list = static_cast<glm::uvec2*>(d_->ranges[slot].mapped());
    for (size_t i = 0; i < jobs.size(); ++i) {
        PRT_ASSERT(jobs[i].firstVertex + jobs[i].vertexCount <= vertexCount_, "job outside the vertices");
        list[i] = {jobs[i].firstVertex, jobs[i].vertexCount};
    }
    std::memcpy(list + jobs.size(), ranges.data(), ranges.size_bytes());
    d_->ranges[slot].flush();
    // earlier filter dispatches read the counts and D -> the fills and this change phase overwrite them
    // (TransferPass::recordShow's own barrier makes its copies into the shown transfer visible to compute reads)
    // (earlier fills, copies and change phases wrote them, and B)
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT |
                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    for (const gpu::TransferJob& j : jobs)
        vkCmdFillBuffer(cmd, d_->counts.handle(), VkDeviceSize(j.firstVertex) * 4, VkDeviceSize(j.vertexCount) * 4,
                        j.sampleEnd);
    // the fills write -> the dispatches read (the change phase does not, but binds the counts)
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    gpu::FilterPush push{settings_.samples, 0};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->changePipeline.handle());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->layout.handle(), 0, 1, &d_->changeSets[slot], 0,
                            nullptr);
    vkCmdPushConstants(cmd, d_->layout.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
    vkCmdDispatch(cmd, uint32_t(jobs.size()), 1, 1);
    if (ranges.empty()) return;
    // the fills and the change phase write -> the filter reads; earlier frames' shading read the filtered
    // transfer -> the filter overwrites it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT |
                               VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_SAMPLED_READ_BIT |
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    push.rangeBase = uint32_t(jobs.size());
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->filterPipeline.handle());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d_->layout.handle(), 0, 1, &d_->filterSets[slot], 0,
                            nullptr);
    vkCmdPushConstants(cmd, d_->layout.handle(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof push, &push);
    vkCmdDispatch(cmd, uint32_t(ranges.size()), 1, 1);
    // the filter writes -> this frame's shading reads (the radiance pass: texel view or storage buffer)
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_READ_BIT |
                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

void ConvergeFilter::recordSettle(VkCommandBuffer cmd) {
    // the filter and the shading read B and D, the copies into the shown transfer wrote T -> B = T, D = 0
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
    VkBufferCopy all{0, 0, d_->shown->size()};
    vkCmdCopyBuffer(cmd, d_->shown->handle(), d_->base.handle(), 1, &all);
    vkCmdFillBuffer(cmd, d_->change.handle(), 0, VK_WHOLE_SIZE, 0);
    // the copy and the fill write -> later filter dispatches read; the copy read the shown transfer -> later
    // copies into it overwrite it
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                      VK_ACCESS_2_SHADER_SAMPLED_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT |
                          VK_ACCESS_2_TRANSFER_WRITE_BIT);
}

namespace {
// Copies `buffer` into host memory (waits for the device).
std::vector<uint8_t> readBuffer(vk::Context& ctx, const vk::Buffer& buffer) {
    vk::Buffer readback(ctx, buffer.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback, "filter readback");
    ctx.runOnce([&](VkCommandBuffer cmd) {
        // dispatches and copies write -> the copy reads
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
        VkBufferCopy all{0, 0, buffer.size()};
        vkCmdCopyBuffer(cmd, buffer.handle(), readback.handle(), 1, &all);
        // the copy writes -> the host reads
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                          VK_ACCESS_2_HOST_READ_BIT);
    });
    readback.invalidate();
    const uint8_t* bytes = static_cast<const uint8_t*>(readback.mapped());
    return std::vector<uint8_t>(bytes, bytes + buffer.size());
}
} // namespace

std::vector<float> ConvergeFilter::readOutput() const {
    std::vector<uint8_t> bytes = readBuffer(ctx_, filtered_);
    return transfer::decodeRecords(bytes.data(), vertexCount_, settings_.bands, settings_.halfPrecision);
}

std::vector<uint32_t> ConvergeFilter::readCounts() const {
    std::vector<uint8_t> bytes = readBuffer(ctx_, d_->counts);
    std::vector<uint32_t> counts(vertexCount_);
    std::memcpy(counts.data(), bytes.data(), counts.size() * 4);
    return counts;
}

} // namespace vkprt
