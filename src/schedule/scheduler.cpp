// src/schedule/scheduler.cpp: frame slots, their submits and timestamps, and deferred destruction.
#include "schedule/scheduler.h"

#include "core/check.h"

namespace vkprt {

namespace {
VkCommandPool createPool(vk::Context& ctx, uint32_t family) {
    VkCommandPoolCreateInfo info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    info.queueFamilyIndex = family;
    VkCommandPool pool;
    VK_CHECK(vkCreateCommandPool(ctx.device(), &info, nullptr, &pool));
    return pool;
}

VkCommandBuffer allocate(vk::Context& ctx, VkCommandPool pool) {
    VkCommandBufferAllocateInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    info.commandPool = pool;
    info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    info.commandBufferCount = 1;
    VkCommandBuffer cmd;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device(), &info, &cmd));
    return cmd;
}

// A timestamp after everything recorded before it, taken at once. lavapipe flushes its rendering at such a
// timestamp but takes the time when its rasteriser reaches it, at the next flush: the empty dependency after it
// (which nothing else reads as anything) is that flush, so the time is not that of the commands that follow. For
// a submission's start; a pass mark needs none (endPass).
void writeTimestampNow(VkCommandBuffer cmd, VkQueryPool pool, uint32_t query) {
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool, query);
    VkDependencyInfo flush{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    vkCmdPipelineBarrier2(cmd, &flush);
}

void begin(VkCommandBuffer cmd) {
    VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &info));
}
} // namespace

Scheduler::Scheduler(vk::Context& ctx) : ctx_(ctx) {
    for (Slot& s : slots_) {
        s.uploads = std::make_unique<vk::UploadArena>(ctx, 1 << 20, "frame uploads");
        s.graphicsPool = createPool(ctx, ctx.queue(vk::Context::kGraphicsQueue).family);
        s.computePool = createPool(ctx, ctx.queue(ctx.computeQueueIndex()).family);
        s.graphics = allocate(ctx, s.graphicsPool);
        s.compute = allocate(ctx, s.computePool);
        VkQueryPoolCreateInfo q{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        q.queryType = VK_QUERY_TYPE_TIMESTAMP;
        q.queryCount = 4 + kMaxPassMarks;
        VK_CHECK(vkCreateQueryPool(ctx.device(), &q, nullptr, &s.queries));
    }
}

void Scheduler::waitAtShutdown() noexcept {
    for (Slot& s : slots_) {
        ctx_.waitAtShutdown(s.computeTicket);
        ctx_.waitAtShutdown(s.graphicsTicket);
    }
    ctx_.waitAtShutdown(lastCompute_);
    ctx_.waitAtShutdown(lastGraphics_);
}

Scheduler::~Scheduler() {
    waitAtShutdown();
    retiredThisFrame_.clear();
    retired_.clear();
    for (Slot& s : slots_) {
        vkDestroyQueryPool(ctx_.device(), s.queries, nullptr);
        vkDestroyCommandPool(ctx_.device(), s.graphicsPool, nullptr);
        vkDestroyCommandPool(ctx_.device(), s.computePool, nullptr);
    }
}

void Scheduler::waitAll() {
    for (Slot& s : slots_) {
        wait(s.computeTicket);
        wait(s.graphicsTicket);
    }
    // the submitted frames' times, oldest first, now rather than when their slots come round again
    for (uint64_t k = 0; k < kMaxFramesInFlight; ++k) {
        Slot& s = slots_[(frame_ + 1 + k) % kMaxFramesInFlight];
        if (s.timesPending && !(open_ && s.frame == frame_)) readTimes(s);
    }
    collect();
}

void Scheduler::waitForNextSlot() {
    PRT_ASSERT(!open_, "waitForNextSlot inside a frame");
    const Slot& s = slots_[(frame_ + 1) % kMaxFramesInFlight];
    if (!s.used) return;
    wait(s.graphicsTicket);
    wait(s.computeTicket);
}

void Scheduler::beginFrame() {
    PRT_ASSERT(!open_, "beginFrame twice without endFrame");
    ++frame_;
    Slot& s = slots_[frame_ % kMaxFramesInFlight];
    if (s.used) {
        // The frame loop's one blocking wait: the slot's frame from kMaxFramesInFlight frames ago.
        wait(s.graphicsTicket);
        wait(s.computeTicket);
        if (s.timesPending) readTimes(s);
    }
    collect();
    s.uploads->reset();
    VK_CHECK(vkResetCommandPool(ctx_.device(), s.graphicsPool, 0));
    VK_CHECK(vkResetCommandPool(ctx_.device(), s.computePool, 0));
    begin(s.compute);
    begin(s.graphics);
    s.marks.clear();
    if (oneQueue()) {
        // The compute commands run right after the graphics ones (submitted together, endFrame): they start when
        // the graphics end (query 3), and take no start timestamp of their own (on lavapipe a timestamp and its
        // flush cost ~0.1 ms, a tenth of an update frame's share on the chessboard).
        vkCmdResetQueryPool(s.graphics, s.queries, 0, 4 + kMaxPassMarks);
    } else {
        vkCmdResetQueryPool(s.compute, s.queries, 0, 2);
        vkCmdResetQueryPool(s.graphics, s.queries, 2, 2 + kMaxPassMarks);
        if (ctx_.queue(ctx_.computeQueueIndex()).timestampValidBits) writeTimestampNow(s.compute, s.queries, 0);
    }
    if (ctx_.queue(vk::Context::kGraphicsQueue).timestampValidBits) writeTimestampNow(s.graphics, s.queries, 2);
    s.frame = frame_;
    s.used = true;
    s.timesPending = true;
    s.computeUsed = false;
    open_ = true;
}

void Scheduler::endPass(FramePass pass) {
    PRT_ASSERT(open_, "endPass outside a frame");
    Slot& s = slots_[frame_ % kMaxFramesInFlight];
    if (!ctx_.queue(vk::Context::kGraphicsQueue).timestampValidBits || s.marks.size() >= kMaxPassMarks) return;
    // After all earlier commands. lavapipe takes the time when its rasteriser reaches the mark, at the next
    // flush: each pass begins with a barrier (or the submission ends), which is that flush, and flushing here as
    // well cost a frame 0.2-0.4 ms (each flush waits for the rasteriser threads to come round).
    vkCmdWriteTimestamp2(s.graphics, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, s.queries, 4 + uint32_t(s.marks.size()));
    s.marks.push_back(pass);
}

VkCommandBuffer Scheduler::computeCommands() {
    PRT_ASSERT(open_, "computeCommands outside a frame");
    Slot& s = slots_[frame_ % kMaxFramesInFlight];
    s.computeUsed = true;
    return s.compute;
}
VkCommandBuffer Scheduler::graphicsCommands() const { return slots_[frame_ % kMaxFramesInFlight].graphics; }
vk::UploadArena& Scheduler::uploads() { return *slots_[frame_ % kMaxFramesInFlight].uploads; }

Scheduler::Submitted Scheduler::endFrame(std::span<const GpuTicket> graphicsWaits,
                                         std::span<const GpuTicket> computeWaits,
                                         std::span<const VkSemaphoreSubmitInfo> presentWaits,
                                         std::span<const VkSemaphoreSubmitInfo> presentSignals) {
    PRT_ASSERT(open_, "endFrame without beginFrame");
    open_ = false;
    Slot& s = slots_[frame_ % kMaxFramesInFlight];
    if (ctx_.queue(ctx_.computeQueueIndex()).timestampValidBits)
        vkCmdWriteTimestamp2(s.compute, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, s.queries, 1);
    if (ctx_.queue(vk::Context::kGraphicsQueue).timestampValidBits)
        vkCmdWriteTimestamp2(s.graphics, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, s.queries, 3);
    VK_CHECK(vkEndCommandBuffer(s.compute));
    VK_CHECK(vkEndCommandBuffer(s.graphics));
    Submitted out;
    out.graphics = ctx_.submit(vk::Context::kGraphicsQueue, s.graphics, graphicsWaits, presentWaits, presentSignals);
    s.computeSubmitted = s.computeUsed;
    if (s.computeUsed) lastCompute_ = ctx_.submit(ctx_.computeQueueIndex(), s.compute, computeWaits);
    // Without compute commands the frame's compute ticket is the last one submitted: what was retired in it may
    // still be in use by those (on another queue they are not ordered with this frame's graphics).
    out.compute = lastCompute_;
    s.computeTicket = out.compute;
    s.graphicsTicket = lastGraphics_ = out.graphics;
    for (std::shared_ptr<void>& r : retiredThisFrame_) retired_.push_back({std::move(r), out.graphics, out.compute});
    retiredThisFrame_.clear();
    return out;
}

double Scheduler::ticksToMs(uint64_t a, uint64_t b, uint32_t queue) const {
    uint32_t bits = ctx_.queue(queue).timestampValidBits;
    if (!bits) return 0.0;
    uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
    return double((b - a) & mask) * ctx_.properties().limits.timestampPeriod * 1e-6;
}

bool Scheduler::readQueries(const Slot& s, uint32_t first, uint32_t count, uint64_t* ticks) const {
    VkResult r = vkGetQueryPoolResults(ctx_.device(), s.queries, first, count, count * sizeof(uint64_t), ticks,
                                       sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
    switch (r) {
    case VK_SUCCESS: return true;
    case VK_NOT_READY: return false; // not written: the frame's submission has not finished (never after its wait)
    default: throw VulkanError(__FILE__, __LINE__, "vkGetQueryPoolResults(device, slot queries, first, count, ...)", r);
    }
}

void Scheduler::readTimes(Slot& s) {
    s.timesPending = false;
    FrameTimes t;
    t.frame = s.frame;
    uint64_t ticks[4 + kMaxPassMarks] = {};
    const uint32_t compute = ctx_.computeQueueIndex(), graphics = vk::Context::kGraphicsQueue;
    if (s.computeSubmitted && ctx_.queue(compute).timestampValidBits && !oneQueue() && readQueries(s, 0, 2, ticks))
        t.computeMs = ticksToMs(ticks[0], ticks[1], compute);
    const uint32_t marks = uint32_t(s.marks.size());
    if (ctx_.queue(graphics).timestampValidBits && readQueries(s, 2, 2 + marks, ticks + 2)) {
        if (s.computeSubmitted && oneQueue() && readQueries(s, 1, 1, ticks + 1))
            t.computeMs = ticksToMs(ticks[3], ticks[1], graphics); // from the graphics' end (beginFrame)
        t.graphicsMs = ticksToMs(ticks[2], ticks[3], graphics);
        t.graphicsEndMs = ticksToMs(0, ticks[3], graphics);
        for (uint32_t i = 0; i < marks; ++i) {
            const uint32_t p = uint32_t(s.marks[i]);
            t.passMs[p] += ticksToMs(i == 0 ? ticks[2] : ticks[4 + i - 1], ticks[4 + i], graphics);
            t.passMask |= 1u << p;
        }
    }
    finished_.push_back(t);
}

std::vector<Scheduler::FrameTimes> Scheduler::takeFinishedTimes() {
    std::vector<FrameTimes> out;
    out.swap(finished_);
    return out;
}

void Scheduler::retire(std::shared_ptr<void> anything) {
    if (open_) retiredThisFrame_.push_back(std::move(anything));
    else retired_.push_back({std::move(anything), lastGraphics_, lastCompute_});
}

void Scheduler::collect() {
    // Tickets of one queue pass in order, but two queues interleave: test each.
    for (auto it = retired_.begin(); it != retired_.end();) {
        if (passed(it->graphics) && passed(it->compute)) it = retired_.erase(it);
        else ++it;
    }
}

} // namespace vkprt
