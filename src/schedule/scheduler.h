// src/schedule/scheduler.h: frames and compute work on one or two queues, ordered by timeline semaphores.
//  - Every submit signals its queue's timeline (vk::Context::submit); the returned ticket is the only handle
//    to the work. A frame waits (on the GPU) for exactly the tickets it consumes; nothing here calls
//    vkQueueWaitIdle or vkDeviceWaitIdle, and the CPU blocks only on the ticket of the frame slot it reuses.
//  - kMaxFramesInFlight frame slots, each with a graphics command buffer, a compute command buffer (on the
//    compute queue when the device has a separate one, else on the graphics queue, as on lavapipe) and
//    timestamp queries, read back without waiting when the slot comes round again: the two submissions' times
//    and, in the graphics one, each pass the recording code ends with endPass (schedule/frame_pass.h). On one
//    queue the compute submission runs right after the graphics one and is timed from the graphics' end (one
//    timestamp of its own: on lavapipe each costs ~0.05-0.1 ms). A queue whose timestampValidBits is 0 writes
//    none, and its times read 0.
//  - retire() keeps a resource alive until a ticket has passed; nothing else delays destruction.
//  - Not thread-safe: use it from the thread that owns the Context.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "schedule/frame_pass.h"
#include "vk/context.h"
#include "vk/resources.h"

namespace vkprt {

using vk::GpuTicket;

class Scheduler {
public:
    static constexpr uint32_t kMaxFramesInFlight = 2;

    explicit Scheduler(vk::Context& ctx);
    ~Scheduler(); // waits for every ticket it handed out (shutdown only)
    Scheduler(const Scheduler&) = delete;
    Scheduler& operator=(const Scheduler&) = delete;

    // Device times of one frame, known once it has finished (timestamps); 0 where the queue has none.
    struct FrameTimes {
        uint64_t frame = 0;      // frame index
        double computeMs = 0.0;  // the frame's compute submission (0 without one)
        double graphicsMs = 0.0; // the frame's graphics submission (transfer copies and rendering)
        double graphicsEndMs = 0.0; // when the graphics submission ended, on the device's clock (ms): the
                                    // difference between two frames' values is the interval between them
        // Per FramePass, the device time from the end of the pass before it (or the submission's start) to its
        // own end; passMask has bit p set for each pass p that the frame ended (endPass). Their sum is at most
        // graphicsMs.
        std::array<double, kFramePassCount> passMs{};
        uint32_t passMask = 0;
    };

    // Starts frame `index`: waits until the slot's previous frame has finished (the one blocking wait of
    // the frame loop), collects its timestamps (see takeFinishedTimes), frees retired resources whose tickets
    // passed, and opens the slot's two command buffers.
    void beginFrame();
    // Record batches and their uploads here. The compute submission goes only in frames that asked for these
    // commands: on lavapipe an empty submission costs as much as a small pass.
    VkCommandBuffer computeCommands();
    VkCommandBuffer graphicsCommands() const; // record transfer copies and the frame here
    vk::UploadArena& uploads();               // staging for this frame's copies (both command buffers)
    uint32_t slot() const { return uint32_t(frame_ % kMaxFramesInFlight); } // of the frame begun last
    // Ends `pass` in the open frame's graphics commands: a timestamp after everything recorded there so far
    // (nothing where the graphics queue has no timestamps, or after kMaxPassMarks marks in one frame).
    void endPass(FramePass pass);
    static constexpr uint32_t kMaxPassMarks = 16;

    // Submits the graphics commands, which wait (on the GPU) for `graphicsWaits` only (the tickets of the
    // batches whose results the frame shows), then the compute commands if the frame asked for them, which wait
    // for `computeWaits` only (the frames that read what the batches overwrite). On one queue the graphics of a
    // frame thus run before its batches: the frame is done as early as it can be, and the batches fill the time
    // until the next one.
    struct Submitted {
        GpuTicket graphics;
        GpuTicket compute; // of this frame's compute commands; without any, of the last ones submitted before
    };
    // `presentWaits`, `presentSignals`: binary semaphores of the graphics submission (swapchain acquire and
    // present), besides the tickets.
    // Waits, as beginFrame will, for the frame that last used the next frame's slot: after it, whatever that
    // frame's submissions waited for (a swapchain's acquire semaphore) is free to be used again.
    void waitForNextSlot();
    Submitted endFrame(std::span<const GpuTicket> graphicsWaits = {}, std::span<const GpuTicket> computeWaits = {},
                       std::span<const VkSemaphoreSubmitInfo> presentWaits = {},
                       std::span<const VkSemaphoreSubmitInfo> presentSignals = {});
    uint64_t frameIndex() const { return frame_; } // of the frame begun last

    // Frames that finished since the last call, oldest first.
    std::vector<FrameTimes> takeFinishedTimes();

    bool passed(GpuTicket ticket) const { return ticket.value == 0 || ctx_.passed(ticket); }
    void wait(GpuTicket ticket) { if (ticket.value) ctx_.wait(ticket); }
    void waitAll(); // every submitted ticket, and their frames' times (captures and shutdown, never in the frame loop)
    // Every submitted ticket, never throwing (destructors, and unwinding after a failure; a lost device: none).
    void waitAtShutdown() noexcept;

    // Keeps `anything` (a replaced buffer, a BVH's bindings) alive until every command recorded so far has
    // finished: those of the open frame, or with no frame open, those submitted.
    void retire(std::shared_ptr<void> anything);

    vk::Context& context() { return ctx_; }
    uint32_t computeQueue() const { return ctx_.computeQueueIndex(); }

private:
    struct Slot {
        std::unique_ptr<vk::UploadArena> uploads;
        VkCommandPool graphicsPool = VK_NULL_HANDLE, computePool = VK_NULL_HANDLE;
        VkCommandBuffer graphics = VK_NULL_HANDLE, compute = VK_NULL_HANDLE;
        VkQueryPool queries = VK_NULL_HANDLE; // 0-1 compute, 2-3 graphics, then the graphics pass marks
        std::vector<FramePass> marks;          // the pass each mark (query 4 + i) ended
        GpuTicket computeTicket, graphicsTicket;
        uint64_t frame = 0;
        bool used = false;
        bool computeUsed = false;      // the open frame asked for its compute commands
        bool computeSubmitted = false; // its frame's compute commands were submitted (their timestamps exist)
        bool timesPending = false; // its frame's timestamps are still to be read
    };
    bool oneQueue() const { return ctx_.computeQueueIndex() == vk::Context::kGraphicsQueue; }
    void collect();
    void readTimes(Slot& slot);
    bool readQueries(const Slot& slot, uint32_t first, uint32_t count, uint64_t* ticks) const;
    double ticksToMs(uint64_t a, uint64_t b, uint32_t queue) const;

    vk::Context& ctx_;
    Slot slots_[kMaxFramesInFlight];
    uint64_t frame_ = 0;
    bool open_ = false;
    std::vector<FrameTimes> finished_;
    struct Retired {
        std::shared_ptr<void> object;
        GpuTicket graphics, compute;
    };
    std::deque<Retired> retired_;
    std::vector<std::shared_ptr<void>> retiredThisFrame_;
    GpuTicket lastGraphics_, lastCompute_;
};

} // namespace vkprt
