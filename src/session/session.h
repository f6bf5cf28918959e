// src/session/session.h: a live PRT scene: edits (move, rotate, scale, deform objects; turn or swap the
// lighting; move the camera), each frame rendered offscreen, and the progressive background update of the
// transfer the edits invalidate (the shading cache). `vkprt bench` drives it from a script, the viewer from a
// window.
//
// Each frame (frame()):
//  1. Scheduler::beginFrame waits for the frame two back (the loop's one blocking wait) and hands over its
//     timestamps and statistics: device times, rays traced, the visibility its rays found.
//  2. The edits made since the last frame are applied: object transforms rebuild the top-level BVH and the
//     moved objects' ray origins; deformations rebuild the mesh, its bottom level and the drawn geometry. The
//     chunks they affect (change_set.h) go back into the planner's queue with a priority.
//  3. Graphics commands: copies of the previous frame's job estimates into the shown transfer (waiting, on the
//     GPU, for that frame's compute ticket), the convergence filter over them and their neighbours (what the
//     frame shows while an update converges: render/converge_filter.h; SessionOptions::convergeFilter), then the
//     frame: the probe as background, every object shaded by
//     sum L_i T_i with the lighting rotated into its frame, tone mapped into an sRGB RGBA8 image (what a
//     window would present).
//  4. Compute commands (submitted only in frames that have some): the uploads for the edits, then this frame's
//     jobs (UpdatePlanner::plan under a budget: by default the target frame time minus the measured render time
//     minus a margin, in device time by the fitted cost per sample; or a fixed count of samples,
//     SessionOptions::samplesPerFrame), then the statistics readback. They wait for the graphics ticket of the
//     previous frame, which read the output slot they write.
//  Edits never stall the loop: the old shading stays on screen until each chunk's new estimate is copied in.
//  Probe switches wait for the probe's own upload only.
// Conventions: session time t in seconds, as the caller gives it; frame times in milliseconds; the ray-origin
// epsilon is that of the scene as loaded, for the whole session.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "math/sh_rotation.h"
#include "render/converge_filter.h"
#include "render/renderer.h"
#include "scene/deform.h"
#include "schedule/scheduler.h"
#include "session/change_set.h"
#include "session/update_planner.h"
#include "transfer/transfer_pass.h"

namespace vkprt {

// Which rays an update traces again (the measurement of what the per-sample bits save): Incremental, the
// rules of TRANSFER_TRACE_* (the default); NoSelfBits, the edited object's own vertices every ray; Full,
// every ray of every affected vertex.
enum class RetraceRule { Incremental, NoSelfBits, Full };

struct SessionOptions {
    transfer::Settings settings{400, 5, 1, false}; // the thesis's 400 samples per vertex
    uint32_t width = 1280, height = 720;
    // The frame's format: VK_FORMAT_R8G8B8A8_SRGB or VK_FORMAT_B8G8R8A8_SRGB (captures are RGBA PNGs either way).
    // A viewer takes its swapchain's, so that presenting a frame is a copy, not a converting blit.
    VkFormat colorFormat = VK_FORMAT_R8G8B8A8_SRGB;
    double targetHz = 60.0;   // the frame rate the update's budget keeps
    double marginMs = 1.0;    // of every frame, kept free of update work
    uint32_t coarseSamples = 64;
    sh::Window window = sh::Window::Hanning;
    double windowStrength = 1.0;
    float exposure = 0.0f;
    uint32_t toneCurve = TONEMAP_ACES;
    bool background = true;   // the probe behind the scene
    RetraceRule retrace = RetraceRule::Incremental;
    ScenePass::DisplayMode display = ScenePass::DisplayMode::Diffuse;
    uint32_t displayFlags = 0; // DISPLAY_FLAG_*
    float ambient = 0.0f;      // ScenePass::setAmbient
    // The update's budget per frame. 0 (the default): timed, sized from GPU timestamps to what the target frame
    // time leaves (at least kMinUpdateShare of it; half of it until a frame of the update has been measured), so
    // an update's frame count depends on the machine's speed.
    // N > 0: deterministic, every frame's jobs are planned against N vertex samples (UpdatePlanner::plan's
    // sample budget; targetHz, marginMs, the host reserve and the measured times are then ignored), so what
    // each frame plans depends only on the edits and the frame count: an update takes the same frames and
    // samples on any device and under any load. Tests and reproducible captures use it. A frame plans at most
    // N samples (or its one job, shrunk to whole 8-sample steps, when N is below a chunk's step), and more than
    // N minus the job that did not fit unless every incomplete chunk got its one job of the frame.
    uint64_t samplesPerFrame = 0;
    // While an update converges, show its coarse estimates averaged over mesh neighbourhoods
    // (render/converge_filter.h) instead of raw: a soft image that sharpens, not noise. Each vertex shows its own
    // estimate once it has the full count, so the final image is the bake's either way.
    bool convergeFilter = true;
    // The first view: this camera (the scene file's, fileCamera), or when unset one that frames the whole scene.
    std::optional<Camera> camera;
    // How the session starts (a viewer that must not block on its bake):
    //  - `cached`: a bake of this scene with these settings (the bake cache): shown from the first frame, no bake.
    //    Its per-sample bits are not in the cache, so each chunk's first update traces all its rays (TRACE_ALL);
    //  - else with `progressiveStart`: no bake before the first frame either: the bake runs as a progressive
    //    update of every vertex (coarse estimates everywhere first, the chunks on screen first, then refined), at
    //    least kFirstBakeShare of each frame, while frames, edits and the HUD go on; the objects are black until
    //    their first estimates land. takeFirstBake() hands its result over once it settles;
    //  - else the session bakes in its constructor (bench: every update then starts from a converged bake).
    std::shared_ptr<const transfer::Result> cached;
    bool progressiveStart = false;
};

// One frame, once the device has finished it.
struct FrameRecord {
    uint64_t frame = 0;
    double t = 0.0;          // the session time it was made for
    double wallMs = 0.0;     // CPU: since the previous frame began
    double frameMs = 0.0;    // device: between the ends of the previous frame's and this frame's graphics (0 for
                             // the first frame): the interval a display would show them at
    double cpuMs = 0.0;      // CPU: applying edits, recording and submitting (not the wait for a free slot)
    double graphicsMs = 0.0; // device: the frame's graphics submission
    double computeMs = 0.0;  // device: the frame's compute submission (its update jobs)
    bool updating = false;   // an update was running: jobs planned or shown in this frame
    uint32_t jobs = 0;
    uint64_t samples = 0;    // vertex samples of its jobs
    uint64_t rays = 0;       // rays its jobs traced
    uint32_t queued = 0;     // vertices of the running update
    uint32_t done = 0;       // of them, those at the full sample count (after this frame's jobs)
    // device: per FramePass, the time of that pass of the graphics submission (Scheduler::FrameTimes); bit p of
    // passMask is set for each pass p the frame had and timed (none where the queue has no timestamps)
    std::array<double, kFramePassCount> passMs{};
    uint32_t passMask = 0;
    uint32_t shownVertices = 0; // vertices whose new estimates this frame showed (and filtered, with the filter)
    uint32_t shownPartialVertices = 0; // of them, those short of the full count (filtered with their neighbours)
    bool partialRadiance = false; // its radiance pass shaded only what the shown estimates changed
    // device: the showing of the update's estimates in it, from passMs: their copy, the filter and (where it
    // shaded only what those changed) the radiance pass; the rest of the graphics is the drawing
    double showingMs() const {
        double ms = 0.0;
        for (FramePass p : {FramePass::Show, FramePass::Filter, FramePass::Radiance})
            if ((passMask >> uint32_t(p)) & 1u && (p != FramePass::Radiance || partialRadiance))
                ms += passMs[uint32_t(p)];
        return ms;
    }
};

// One update: from the edit that started it to the frame that showed its last estimate. Edits made while it
// runs (a drag) join it.
struct UpdateRecord {
    uint64_t startFrame = 0, firstVisibleFrame = 0, endFrame = 0; // 0: not yet
    double start = 0.0, firstVisible = 0.0, end = 0.0;           // session times of those frames
    uint32_t vertices = 0; // distinct vertices it recomputed
    uint32_t edits = 0;
    uint64_t samples = 0;  // vertex samples of its jobs (more than vertices x samples when edits restarted chunks)
    uint64_t rays = 0;
};

// The share of each frame an update gets even when rendering leaves none: of the drawing's device time (the
// frame's graphics without the passes that show an update's estimates), all the update's work included (its jobs
// and the showing of their estimates). The thesis reports a 1-5% frame-rate cost during updates; 4% keeps the
// frames within 5% of the idle ones where the cost model's guess is a little short, and an update on a
// saturated device still advances.
constexpr double kMinUpdateShare = 0.04;
// ... and while the first bake of a progressive start runs (nothing converged on screen yet): half the drawing's
// time, so that a scene whose drawing fills the frame bakes in tens of seconds while the window stays responsive.
constexpr double kFirstBakeShare = 0.5;

class Session {
public:
    // Bakes every vertex first (blocking; TransferPass::bake).
    Session(vk::Context& ctx, Scene scene, const Probe& probe, const SessionOptions& options);
    ~Session();

    // ---- edits, applied at the next frame() ----
    void setTransform(uint32_t object, const glm::mat4& worldFromObject);
    void setDeformation(uint32_t object, const Deformation& deformation); // of the object's rest shape
    float deformationAmount(uint32_t object) const;                        // 0 until deformed
    const Deformation& deformation(uint32_t object) const { return deformations_.at(object); }
    // Kept a rotation however many turns are composed onto it (sh::nearestRotation).
    void setLightingRotation(const glm::mat3& worldFromProbe) {
        pass_.setLightingRotation(sh::nearestRotation(worldFromProbe));
    }
    const glm::mat3& lightingRotation() const { return pass_.lightingRotation(); }
    void setProbe(const Probe& probe) { pass_.setProbe(probe); }
    void setProbe(const Probe& probe, const sh::ShRgb& radiance) { pass_.setProbe(probe, radiance); }
    // New sample count, bands, seed or precision, from the next frame on: every vertex is recomputed
    // progressively (coarse first, as after an edit); with the same bands and precision the old shading stays
    // on screen until the new estimates land. The next frame first waits for the frames in flight (a user's
    // change, not a frame-loop event).
    void setTransferSettings(const transfer::Settings& settings);
    const transfer::Settings& transferSettings() const { return options_.settings; }
    // What the objects show (ScenePass::DisplayMode) and which highlights (DISPLAY_FLAG_*: the chunks being
    // recomputed, the objects they belong to).
    void setDisplayMode(ScenePass::DisplayMode mode) { pass_.setDisplayMode(mode); }
    ScenePass::DisplayMode displayMode() const { return pass_.displayMode(); }
    void setDisplayFlags(uint32_t flags) { pass_.setDisplayFlags(flags); }
    uint32_t displayFlags() const { return pass_.displayFlags(); }
    void setShownBands(int bands) { pass_.setShownBands(bands); } // ScenePass::setShownBands
    void setAmbient(float strength) { pass_.setAmbient(strength); } // ScenePass::setAmbient
    // Milliseconds of every frame the update's batches leave to the caller's own serialized work, beyond the
    // margin: a viewer on a CPU device, where presenting (the copy to the window) shares the cores with
    // rendering, measures it and reserves it here. 0 by default (the bench).
    void setHostReserveMs(double ms) { hostReserveMs_ = std::max(ms, 0.0); }
    double hostReserveMs() const { return hostReserveMs_; }
    // The running update's objects (those with a chunk in it) and how many of them are recomputed in full.
    struct ObjectProgress {
        uint32_t queued = 0, done = 0;
    };
    ObjectProgress updateObjectProgress() const;
    // The device time an update's batch got in the latest frame, and whether that was only the minimum share
    // (kMinUpdateShare: rendering, and a window's presenting, left no room); with SessionOptions::samplesPerFrame,
    // ms is 0 and `samples` is that fixed count instead.
    struct UpdateBudget {
        double ms = 0.0;
        bool minimum = false;
        uint64_t samples = 0; // the deterministic budget in vertex samples; 0: the timed one (ms)
    };
    const UpdateBudget& updateBudget() const { return updateBudget_; }
    // The device time (graphics + compute) of the latest finished frame.
    double lastDeviceMs() const { return lastDeviceMs_; }
    float ambient() const { return pass_.ambient(); }
    int shownBands() const { return pass_.shownBands(); }
    void setBackground(bool on) { view_.background = on; }
    bool background() const { return view_.background; }
    // Display: radiance x 2^exposure, then the tone curve (TONEMAP_*).
    void setToneMap(float exposure, uint32_t curve) {
        options_.exposure = exposure;
        options_.toneCurve = curve;
        pass_.setToneMap(exposure, curve);
    }
    float exposure() const { return options_.exposure; }
    uint32_t toneCurve() const { return options_.toneCurve; }
    void setCamera(const Camera& camera) { view_.camera = camera; }
    const Camera& camera() const { return view_.camera; }
    // The frame that the next frame() renders is also written to `path` (PNG) once it has finished.
    void requestCapture(const std::string& path) { captureRequest_ = path; }
    // The frame that the next frame() renders is also kept in memory (8-bit RGBA, row 0 at the top), for
    // takeImages() once it has finished: what a benchmark compares with the converged image.
    struct FrameImage {
        uint64_t frame = 0;
        double t = 0.0;
        uint32_t width = 0, height = 0;
        std::vector<uint8_t> rgba;
    };
    void requestImage() { imageRequest_ = true; }
    std::vector<FrameImage> takeImages() {
        std::vector<FrameImage> out;
        out.swap(images_);
        return out;
    }

    // ---- frames ----
    // What a caller adds to a frame's graphics submission: commands recorded after the frame (given the colour
    // image, in `layout`: COLOR_ATTACHMENT_OPTIMAL, or TRANSFER_SRC_OPTIMAL after a capture copy), and binary
    // semaphores to wait for and signal (a swapchain's acquire and present).
    struct FrameOutput {
        std::function<void(VkCommandBuffer, const vk::Image& color, VkImageLayout layout)> record;
        std::vector<VkSemaphoreSubmitInfo> waits, signals;
    };
    void frame(double t, const FrameOutput* output = nullptr);
    // Ends a pass of the frame being recorded (FrameOutput::record's passes: Present, Hud), for its timestamp.
    void endPass(FramePass pass) { scheduler_->endPass(pass); }
    // Waits for the frame two back, which the next frame() would wait for anyway: what it waited for (an
    // acquire semaphore of the same slot) can be reused once this returns. nextSlot(): that frame's slot.
    void waitForNextSlot() { scheduler_->waitForNextSlot(); }
    uint32_t nextSlot() const { return uint32_t((scheduler_->frameIndex() + 1) % Scheduler::kMaxFramesInFlight); }
    // The frame size from the next frame on (a window's framebuffer size).
    void resize(uint32_t width, uint32_t height);
    uint32_t width() const { return view_.width; }
    GpuTicket lastGraphicsTicket() const { return lastGraphics_; } // of the frame submitted last
    uint32_t height() const { return view_.height; }
    bool updating() const { return !planner_.complete() || update_.has_value(); }
    // Waits for every frame and returns their records (and those of earlier finished frames not yet taken).
    void finish();
    std::vector<FrameRecord> takeFrames();
    // The host bytes the finished records not yet taken hold (by capacity): a bench's own data, which grows by a
    // record a frame, for its memory figures.
    size_t keptFrameBytes() const { return finished_.capacity() * sizeof(FrameRecord); }
    const std::vector<UpdateRecord>& updates() const { return updates_; } // finished ones
    const std::optional<UpdateRecord>& currentUpdate() const { return update_; }
    // The first capture that could not be written, if any (complete after finish()).
    const std::optional<Error>& captureError() const { return captureError_; }

    // ---- state ----
    const Scene& scene() const { return scene_; }
    const transfer::Inputs& inputs() const { return inputs_; }
    const bvh::BvhScene& bvh() const { return bvh_; }
    vk::Context& context() { return ctx_; }
    // Waits for every frame and reads back the shown transfer (and the visibility sets, ray count).
    transfer::Result readShown();
    // A progressive start's bake: running (no frame has shown it settled yet); and, once, when it has settled with
    // no edit and no settings change during it, its result (the shown transfer and the visibility rows, as
    // TransferPass::bake gives them) for the bake cache. Waits for every frame when it returns one.
    bool firstBakeRunning() const { return firstBake_; }
    // Before the first frame of a session that baked in its constructor: that bake (the shown transfer and the
    // visibility rows), for the bake cache.
    transfer::Result readStartBake();
    std::optional<transfer::Result> takeFirstBake();
    // Waits for every frame and reads back what the shading pass shows: the convergence filter's output, or the
    // shown transfer when the filter is off ([v * bands^2 + i], as transfer::Result::coefficients).
    std::vector<float> readDisplayed();
    // The convergence filter (null when SessionOptions::convergeFilter is off or the device cannot run it).
    const ConvergeFilter* convergeFilter() const { return filter_.get(); }
    // A from-scratch bake of the current configuration with the same settings, seed and epsilon: what the
    // progressive update must converge to.
    transfer::Result bakeReference();
    const UpdatePlanner& planner() const { return planner_; }
    const CostModel& costModel() const { return cost_; }

private:
    struct SlotState {
        std::vector<gpu::TransferJob> jobs; // planned into this output slot
        std::vector<uint32_t> chunks;
        std::vector<uint32_t> generations;  // each job's chunk's UpdatePlanner::generation when planned
        GpuTicket compute, graphics;        // the tickets of the frame that used the slot last
        uint64_t frame = 0;
        std::vector<uint32_t> completedObjects; // objects whose recompute the slot's jobs completed
        std::string capture;                // the PNG its frame writes once finished
        bool keepImage = false;             // its frame goes into images_ once finished
        double t = 0.0;                     // its frame's session time
        uint32_t captureWidth = 0, captureHeight = 0;
        vk::Buffer captureBuffer;
        bool collected = true;              // its statistics and capture have been taken
    };
    void applyEdits(VkCommandBuffer graphics); // and the compute commands, when there are edits
    // frame()'s steps, in order (session.cpp)
    FrameRecord startFrame(double t, double startMs);
    struct Shown {
        bool showing = false; // the previous frame's estimates go on screen in this frame
        bool ending = false;  // they are the running update's last
    };
    Shown recordShownEstimates(VkCommandBuffer graphics, const SlotState& previous, uint32_t slotIndex,
                               FrameRecord& record, double t, const PassMarker& endPass);
    void updateHighlights();
    VkImageLayout recordCapture(VkCommandBuffer graphics, SlotState& slot, double t, const PassMarker& endPass);
    void recordCompute(SlotState& slot, uint32_t slotIndex, uint64_t frame);
    void countWork(const SlotState& slot, FrameRecord& record);
    void endUpdateIfDone(uint64_t frame, double t, bool ending, bool plannedJobs);
    void createTargets(uint32_t width, uint32_t height);
    void applyTransferSettings(const transfer::Settings& settings, double t);
    // Every chunk recomputed from scratch, every ray traced, every visibility row rebuilt: an update like any other.
    void restartAll(double t);
    // For transfer_, and the shading pass's transfer (filtered or not).
    void createFilter(ConvergeFilter::Start start = ConvergeFilter::Start::Converged);
    // The ranges the filter recomputes after `chunks` were shown (shownCounts_ already theirs): their vertices
    // and those vertices' neighbours short of their full count.
    std::vector<glm::uvec2> filterRanges(std::span<const uint32_t> chunks);
    uint32_t chunkOf(uint32_t vertex) const; // the planner's chunk that holds a global vertex
    void invalidate(const std::vector<uint32_t>& chunks, uint32_t edited, bool deformed, const Bounds& before,
                    const Bounds& after);
    void collectFinished(uint32_t slot);
    void takeTimes();
    void joinCaptures(bool all); // takes the results of the finished PNG writes (all: waits for every one)
    void retireRecords(uint64_t lastFinished);
    double budgetMs() const; // this frame's device time for update jobs (the timed budget)
    std::vector<gpu::TransferJob> planJobs(uint64_t frame, std::vector<uint32_t>& chunks); // sets updateBudget_

    vk::Context& ctx_;
    SessionOptions options_;
    Scene scene_;
    std::vector<Mesh> restMeshes_;          // per object, the shape deformations start from
    std::vector<Deformation> deformations_; // per object, the last one set (amount 0: the rest shape)
    bvh::BvhScene bvh_;
    transfer::Inputs inputs_;
    std::unique_ptr<Scheduler> scheduler_;
    std::unique_ptr<TransferPass> transfer_;
    std::unique_ptr<ConvergeFilter> filter_;
    std::vector<uint8_t> filterMark_;          // per vertex: scratch for filterRanges
    std::vector<uint32_t> shownCounts_;        // per chunk: the convergence filter's count of its vertices
    std::vector<glm::uvec2> restarted_;        // vertex ranges of chunks invalidated since the last frame
    std::shared_ptr<GpuScene> gpuScene_;
    ScenePass pass_;                        // display output: tone-mapped sRGB straight from the shaders
    std::shared_ptr<vk::Image> color_, depth_; // the frame (SessionOptions::colorFormat) and its depth
    ViewSettings view_;
    UpdatePlanner planner_;
    KnownVisibility known_;
    std::vector<uint8_t> rebuilding_;       // per object: all its chunks restarted, its visibility row cleared
    std::vector<uint8_t> inUpdate_;         // per chunk: part of the running update
    std::vector<uint32_t> objectChunks_;    // per object, its first chunk (chunks are in object order)
    std::vector<uint32_t> clearRows_;       // visibility rows to clear before this frame's jobs
    std::vector<float> boxRays_;            // per chunk in TRANSFER_TRACE_BOX: boxRaysPerSampleBound of its boxes

    std::vector<uint32_t> moved_, deformed_; // edits waiting for the next frame
    std::optional<std::string> captureRequest_;
    bool imageRequest_ = false;
    std::vector<FrameImage> images_;
    std::optional<transfer::Settings> pendingSettings_;
    std::optional<Error> captureError_;
    std::vector<std::future<Status>> captureWrites_; // PNGs being written (joinCaptures)

    SlotState slots_[Scheduler::kMaxFramesInFlight];
    GpuTicket lastGraphics_;
    std::deque<FrameRecord> pending_;       // made, not yet finished on the device
    std::vector<FrameRecord> finished_;
    double lastGraphicsEndMs_ = 0.0;
    std::optional<UpdateRecord> update_;
    std::vector<UpdateRecord> updates_;
    uint64_t endingFrame_ = 0;              // the frame that shows the running update's last jobs
    std::deque<double> renderTimes_;        // the last frames' measured graphics times
    double lastDeviceMs_ = 0.0;             // the last finished frame's graphics + compute device time
    double hostReserveMs_ = 0.0;
    UpdateBudget updateBudget_;
    CostModel cost_;                        // of update jobs, from their measured device times
    // The graphics device time of showing a frame's estimates (the copy into the shown transfer, the convergence
    // filter's pass over the shown vertices and, for those short of their full count, their neighbours, the
    // radiance pass over what those changed), fitted as fixed + per vertex shown with its full count + per
    // vertex shown short of it (~5x: its neighbourhood too) over the measured frames (CostModel, its "samples"
    // the first, its "rays" the second): the timed budget sets the fixed part aside and charges each job for
    // its vertices'. A mean per vertex instead charged a frame's fixed cost to its one job, which then never had
    // company.
    CostModel showCost_{JobCosts{0.3, 1e-3, 5e-3}};
    uint64_t lastMeasuredFrame_ = 0; // the newest frame whose jobs' device time the cost model has seen
    // Per chunk: its per-sample bits and sums describe its transfer (false after a cached start until the chunk's
    // first update, which then traces every ray).
    std::vector<uint8_t> bitsKnown_;
    bool firstBake_ = false;      // a progressive start's bake is running
    bool firstBakeClean_ = false; // ... and no edit or settings change joined it
    bool firstBakeDone_ = false;  // ... it settled clean; takeFirstBake has not handed it over yet
    double firstBakeStartMs_ = 0.0;
    uint64_t startBakeRays_ = 0;   // the constructor's bake, for readStartBake
    double startBakeSeconds_ = 0.0;
    double lastFrameStart_ = 0.0;
};

} // namespace vkprt
