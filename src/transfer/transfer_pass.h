// src/transfer/transfer_pass.h: the shadowed-transfer bake on the device: owns the BVH and per-vertex inputs
// on the GPU, the running sums, the shown transfer (fp32 or fp16, read by the shading pass as vertex
// attributes), the visibility sets and the ray counter; records batches of compute/transfer_batch.comp.
//  - A batch is a vertex range times a sample range; batches over one vertex range must come in sample order
//    starting at 0 (the shader restarts the sums at sample 0 and writes the estimate after sampleEnd samples).
//  - recordBatch() only records; bake() submits every batch and waits, for the offline `vkprt bake`.
//  - Upload methods rewrite device buffers in place: call them only when no batch or frame that reads those
//    buffers is pending.
#pragma once

#include <memory>

#include "bvh/bvh.h"
#include "transfer/transfer.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

namespace vkprt {

class TransferPass {
public:
    TransferPass(vk::Context& ctx, const bvh::BvhScene& bvh, const transfer::Inputs& inputs,
                 const transfer::Settings& settings);
    ~TransferPass();

    void uploadInputs(const transfer::Inputs& inputs); // vertices and objects (after updateInputs)
    void uploadTopLevel(const bvh::BvhScene& bvh);     // after bvh::rebuildTopLevel (same instance count)

    // Records one batch; the visibility bits and the ray counter accumulate until clearStatistics().
    void recordBatch(VkCommandBuffer cmd, uint32_t firstVertex, uint32_t vertexCount, uint32_t firstSample,
                     uint32_t sampleEnd);
    void recordClearStatistics(VkCommandBuffer cmd);

    // Bakes every vertex with every sample, `batchVertices` vertices per batch, and reads the result back.
    // On lavapipe, whose shader invocations may take only 65535 loop iterations, a batch covers at most
    // samplesPerDispatch() samples; if even that runs out, the bake halves it and starts again.
    transfer::Result bake(uint32_t batchVertices = 4096);
    uint32_t samplesPerDispatch() const { return samplesPerDispatch_; }
    // Reads back the shown transfer, the visibility sets and the ray count as they are now.
    transfer::Result readBack() const;

    const vk::Buffer& shownTransfer() const { return shown_; }
    uint32_t shownStrideBytes() const; // per vertex, in the shown-transfer buffer
    const transfer::Settings& settings() const { return settings_; }

private:
    struct Device;
    vk::Context& ctx_;
    transfer::Settings settings_;
    uint32_t vertexCount_ = 0, objectCount_ = 0, visibilityWords_ = 0, tlasRoot_ = 0;
    uint32_t samplesPerDispatch_ = 0;
    float contact_ = 0.0f;
    std::unique_ptr<Device> d_;
    vk::Buffer shown_;

    void uploadBvh(const bvh::BvhScene& bvh);
    void writeDescriptors();
};

} // namespace vkprt
