// src/transfer/transfer_pass.h: the shadowed-transfer bake on the device: owns the BVH and per-vertex inputs
// on the GPU, the running sums, the job outputs, the shown transfer (fp32 or fp16, read by the shading pass as
// vertex attributes), the visibility sets and the ray counter; records dispatches of compute/transfer_batch.comp.
//  - Work comes as jobs (gpu::TransferJob: up to 64 consecutive vertices, a sample range, which rays to
//    trace). Jobs over one vertex must come in sample order starting at 0 (the shader restarts the sums at
//    sample 0); one dispatch takes any list of jobs over distinct vertices. Every traced ray leaves its answer
//    in a per-vertex bit buffer (blocked, blocked by its own object), which later jobs in the TRANSFER_TRACE_BOX
//    and _UNLESS_SELF modes read instead of tracing again: 2 bits per sample and vertex.
//  - A dispatch writes its estimates into one of kSlots output areas (one per frame slot); recordShow() copies
//    them into the shown transfer. So a frame in flight never sees a half-written estimate, and the batches of
//    frame N can run while frame N reads the shown transfer.
//  - Queues: dispatches, uploads of inputs and the statistics readback go to the compute queue, recordShow()
//    to the graphics queue; the output areas are shared concurrently when those are two queue families. The
//    caller orders the two by timeline semaphores (Session): the graphics frame that shows slot s waits for
//    the compute submission that wrote it, and the next dispatch into slot s waits for that frame. Every
//    buffer is shared concurrently when the two queues are different families (no ownership transfers).
//  - bake() is the offline path (`vkprt bake`): it submits every job in chunks of about BakeOptions::chunkSeconds
//    of device time (transfer/chunk_sizer.h), waiting for each (Context::waitTimeoutNs guards each wait, not
//    the bake: a bake of any length finishes), reporting progress and stopping when asked between chunks.
#pragma once

#include <memory>
#include <span>

#include "bvh/bvh.h"
#include "transfer/cache.h"
#include "transfer/transfer.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

namespace vkprt {

// Whether `ctx`'s device can hold a TransferPass of `vertices` vertices at `settings`: its per-sample bits (two
// bits a vertex and sample, one storage buffer) within maxStorageBufferRange (lavapipe: 128 MiB, e.g. 143,778
// vertices at 3,712 samples). An Error naming the sizes and the most samples that fit, for the caller to print.
Status checkTransferLimits(const vk::Context& ctx, uint32_t vertices, const transfer::Settings& settings);

class TransferPass {
public:
    static constexpr uint32_t kSlots = 2; // output areas and job lists: one per frame in flight

    // Kept: every traced ray leaves its answer in the per-sample bits (the frame loop's updates need them).
    // None: the offline bake's pass (`vkprt bake`, `render`), which runs only TRANSFER_TRACE_ALL jobs and never
    // reads them: the bits buffer is one word, so the sample count has no limit from maxStorageBufferRange
    // (checkTransferLimits is for kept bits) and the result is the same bit for bit.
    enum class SampleBits { Kept, None };
    TransferPass(vk::Context& ctx, const bvh::BvhScene& bvh, const transfer::Inputs& inputs,
                 const transfer::Settings& settings, SampleBits sampleBits = SampleBits::Kept);
    ~TransferPass();

    // ---- offline ----
    struct BakeOptions {
        uint32_t batchVertices = 4096; // vertices per dispatch (in 64-vertex jobs)
        double chunkSeconds = 1.0;     // device time each submit aims at; infinity: one submit for everything
        uint32_t maxChunkJobs = 0;     // at most this many jobs (64 vertices, one dispatch's samples) a submit; 0: any
        transfer::BakeProgressFn progress; // after every submit; false stops the bake (Result::stopped)
        // A stopped bake of this pass's scene and settings to go on from (its sizes must be this pass's; the
        // caller checks them, e.g. transfer::loadPartialBake). Its progress counts and seconds go on from there.
        const transfer::BakeState* resume = nullptr;
        transfer::BakeState* stoppedState = nullptr; // when set and the bake stops: where it stopped
    };
    // Bakes every vertex with every sample and reads the result back. Jobs go in sample ranges of
    // samplesPerDispatch() (all samples, except on lavapipe, whose shader invocations may take only 65535 loop
    // iterations: 256 at first); if even that runs out, the bake halves it and starts again (the progress's
    // count then starts again too). A submit holds whole jobs, in the order one submit would run them, so the
    // result is the same bit for bit however the bake is cut into chunks. Leaves the result in the shown
    // transfer (not when stopped).
    transfer::Result bake(const BakeOptions& options);
    transfer::Result bake(uint32_t batchVertices = 4096) {
        BakeOptions options;
        options.batchVertices = batchVertices;
        return bake(options);
    }
    // Reads back the shown transfer, the visibility sets and the ray count as they are now (waits).
    transfer::Result readBack() const;
    // Clears the ray counter and the visibility sets (after an offline bake, before frames).
    void clearStatistics();
    // Blocking uploads, for use between offline bakes (no frame in flight).
    void uploadInputs(const transfer::Inputs& inputs);
    void uploadTopLevel(const bvh::BvhScene& bvh);

    // ---- in a frame loop: recording only ----
    // Compute queue, before recordJobs: the top level and instances after bvh::rebuildTopLevel (same instance
    // count), the vertices of `objects` and the object table after transfer::updateInputs.
    void recordUploadTopLevel(VkCommandBuffer cmd, vk::UploadArena& arena, const bvh::BvhScene& bvh);
    void recordUploadInputs(VkCommandBuffer cmd, vk::UploadArena& arena, const transfer::Inputs& inputs,
                            std::span<const uint32_t> objects);
    // A new BVH of any shape (after a deformation rebuilt bottom levels): new device arrays and bindings for
    // the dispatches recorded from now on. Returns the old ones, to be kept until the work using them is done.
    [[nodiscard]] std::shared_ptr<void> replaceBvh(const bvh::BvhScene& bvh);
    // Compute queue: clears the visibility rows of `objects` (their recompute starts over).
    void recordClearVisibility(VkCommandBuffer cmd, std::span<const uint32_t> objects);
    // Compute queue: one dispatch of `jobs` into output slot `slot`, with the barriers that order it after the
    // earlier dispatches, uploads and (same queue) graphics copies.
    void recordJobs(VkCommandBuffer cmd, uint32_t slot, std::span<const gpu::TransferJob> jobs);
    // Compute queue, after the slot's jobs: copies the ray counters, the loop-budget flag and the visibility
    // sets into the slot's readback buffer and clears the counters.
    void recordStatistics(VkCommandBuffer cmd, uint32_t slot);
    struct Statistics {
        uint64_t rays = 0;
        bool loopBudgetExceeded = false;
        std::vector<uint32_t> visibility; // as transfer::Result::visibility
        std::vector<uint32_t> jobRays;    // per job of the slot's last recordJobs, in its order: rays traced
    };
    // The slot's readback, once the compute submission that recorded it has finished.
    Statistics readStatistics(uint32_t slot) const;
    // Graphics queue: copies the estimates `jobs` wrote into output slot `slot` into the shown transfer.
    void recordShow(VkCommandBuffer cmd, uint32_t slot, std::span<const gpu::TransferJob> jobs);

    uint32_t samplesPerDispatch() const { return samplesPerDispatch_; }
    void halveSamplesPerDispatch();
    // For tests: the next bake starts from `samples` per dispatch (on lavapipe it halves them while they overrun
    // the loop budget).
    void setSamplesPerDispatch(uint32_t samples);
    uint32_t vertexCount() const { return vertexCount_; }
    bool keepsSampleBits() const { return bitWords_ != 0; }
    // What a BakeState of this pass holds: its arrays' sizes in words and the bake's job count.
    transfer::BakeStateShape bakeStateShape() const;
    uint64_t sampleBitsBytes() const; // the per-sample bits buffer's size
    uint32_t jobCapacity() const { return jobCapacity_; } // jobs one recordJobs takes at most
    const vk::Buffer& shownTransfer() const { return shown_; }
    uint32_t shownStrideBytes() const; // per vertex, in the shown-transfer buffer
    const transfer::Settings& settings() const { return settings_; }

private:
    struct Device;
    struct BvhBinding;
    vk::Context& ctx_;
    transfer::Settings settings_;
    uint32_t vertexCount_ = 0, objectCount_ = 0, visibilityWords_ = 0, jobCapacity_ = 0, bitWords_ = 0;
    uint32_t samplesPerDispatch_ = 0;
    uint32_t jobCount_[kSlots] = {};
    float contact_ = 0.0f;
    bool hasAlphaMasks_ = false; // the pipeline has the alpha test (shared/alpha_mask.h)
    std::vector<uint32_t> families_;
    std::vector<glm::uvec2> objectVertices_; // per object: its first global vertex and its vertex count
    std::unique_ptr<Device> d_;
    std::shared_ptr<BvhBinding> bvh_;
    vk::Buffer shown_;

    std::shared_ptr<BvhBinding> createBvhBinding(const bvh::BvhScene& bvh);
    enum class BakeEnd { Done, LoopBudget, Stopped };
    struct BakeCursor { // where bakeChunks is: the next item, the progress so far
        uint64_t nextItem = 0;
        transfer::BakeProgress progress;
        double secondsBefore = 0.0; // a resumed bake's time before this run
    };
    BakeEnd bakeChunks(std::span<const gpu::TransferJob> jobs, const BakeOptions& options, BakeCursor& cursor);
    transfer::BakeState saveBakeState(const BakeCursor& cursor) const; // reads the device's state back (waits)
    void restoreBakeState(const transfer::BakeState& state);           // uploads it (waits)
    void recordChunk(VkCommandBuffer cmd, uint32_t jobCount, uint64_t first, uint64_t end, uint32_t batchVertices);
    void recordDispatch(VkCommandBuffer cmd, uint32_t jobBase, uint32_t jobCount, uint32_t outputBase,
                        uint32_t firstSample, uint32_t sampleEnd);
    void recordClearStatistics(VkCommandBuffer cmd);
};

} // namespace vkprt
