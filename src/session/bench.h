// src/session/bench.h: a scripted headless session (`vkprt bench`): plays a Script against a Session frame
// by frame, offscreen, paced at a frame cap or as fast as it goes, and reports every frame's times, every
// update's timeline, idle and update frame-time summaries and, on request, the final state's difference
// from a from-scratch bake. The report's JSON format is written down at reportJson(). The pacing, the session
// time and the script's driving are session/runner.h's (the viewer's too), as are the report's assembly,
// writing and printing.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "session/script.h"
#include "session/session.h"

namespace vkprt {

struct BenchOptions {
    SessionOptions session;
    double frameCapHz = 60.0;  // frames start at most this often; 0: as fast as they go
    double fixedStep = 0.0;    // > 0: session time advances by exactly this per frame instead of the clock
    uint64_t maxFrames = 0;    // > 0: stop after this many frames
    std::string captureDir;    // where the script's captures go; empty: captures are skipped
    bool verify = false;       // compare the final shown transfer with a from-scratch bake (once settled)
    // After the script's end frames go on until the running update has finished (settled), however long that
    // takes; the bench gives up (settled false) only when this many frames in a row leave the update's
    // remaining samples as they were: progress, not time, bounds it.
    uint32_t stallFrames = 16;
    uint32_t warmupFrames = 5; // left out of the idle summary (pipeline warm-up)
    // The error of what is shown while updates converge: the script is played twice, with the convergence
    // filter as session.convergeFilter says and then with it switched, keeping every frame from the first
    // update's start on; after each run settles one more frame is the converged image, and each kept frame's
    // error is its RMSE against the first run's converged image (BenchReport::imageError). Reading frames back
    // costs a little device time, so the first run's frame times are not those of a plain run. The two runs'
    // frames are the same only in the deterministic budget with a fixed step; with the clock, a drag's steps
    // (and so the last bits of the final transform) can differ, and its converged frames by a level or two.
    bool imageError = false;
    // The bake cache (--cache): the bench's session starts from session.cached when set (its updates then trace
    // every ray of each chunk they change the first time, so their figures are not those of a bench that baked),
    // else when cacheFile is set it writes its starting bake there (key cacheKey, scene file cacheScene).
    std::string cacheFile, cacheScene;
    uint64_t cacheKey = 0;
};

struct FrameSummary {
    size_t count = 0;
    double median = 0.0, p95 = 0.0, mean = 0.0, max = 0.0;
};
FrameSummary summarize(std::vector<double> values);

// Per FramePass, the median of its device time over the frames that had it (bit p of mask: some frame had pass p).
// Per pass, the median of its device time over the frames that ran it, and how many of the frames did (the
// radiance pass runs only when what it computes changed: see ScenePass::record).
struct PassSummary {
    std::array<double, kFramePassCount> medianMs{};
    std::array<size_t, kFramePassCount> frames{};
    size_t of = 0;     // frames summarized
    uint32_t mask = 0; // the passes that ran at least once
};

// One run's curve of BenchOptions::imageError: RMSE over every pixel and RGB channel of 8-bit sRGB values / 255.
struct ImageErrorRun {
    bool filter = false;
    struct Point {
        uint64_t frame = 0;
        double t = 0.0, rmse = 0.0;
    };
    std::vector<Point> points;
    double meanRmse = 0.0;     // over the points in the first update (start to end)
    double finalDiff = 0.0;    // largest channel difference of its converged image from the first run's (/255)
    bool truncated = false;    // more frames than kept (a memory bound): the curve stops early
};

struct BenchReport {
    std::string scene, script, device;
    uint32_t objects = 0, vertices = 0, triangles = 0; // of the scene as loaded (triangles: drawn ones)
    BenchOptions options;
    std::vector<FrameRecord> frames;
    std::vector<UpdateRecord> updates;
    FrameSummary idle, update;         // frame_ms of the frames without / with an update running
    FrameSummary idleWall, updateWall; // the same for wall_ms
    FrameSummary idleGraphics;         // graphics_ms of the idle frames
    PassSummary idlePasses, updatePasses; // the per-pass device times of the same frames
    // Of the updating frames with timestamps, each against its own drawing (so that the machine's drift over a
    // long update does not count): the device time the update added (its compute, and the showing of its
    // estimates: the show, filter and partial radiance passes), and (drawing + that) / drawing, the drawing
    // being the rest of the frame's graphics.
    FrameSummary updateAddedMs, updateFrameRatio;
    bool settled = true;               // every update finished before the bench stopped
    uint64_t settleFrames = 0;         // frames after the script's end, until then (or until the bench gave up)
    uint64_t remainingSamples = 0;     // vertex samples the running update had left to plan when it stopped
    bool stalled = false;              // it stopped because stallFrames frames made no progress (not --frames)
    std::optional<double> finalMaxDiff;
    std::vector<std::string> captures; // files written
    std::vector<ImageErrorRun> imageError; // BenchOptions::imageError: the filtered run and the raw one, in run order
    CostModel::Costs cost;             // the session's final fit of its jobs' device cost
    double raysPerSample = 0.0;
    // Memory over the run (the soak's figures): this process's resident host memory (hostResidentBytes), its heap
    // in use (hostHeapBytes: what was allocated and not freed, whatever the allocator keeps besides), and the
    // device memory its buffers and images hold (vk::liveDeviceMemoryBytes), after each frame. "Warm" is after
    // the frame a tenth of the way through (at least the 100th, or the last), the most is over the frames after it.
    struct Memory {
        uint64_t warmFrame = 0, frames = 0;
        uint64_t hostWarm = 0, hostEnd = 0, hostMost = 0;
        uint64_t heapWarm = 0, heapEnd = 0; // of the host memory, the heap in use (hostHeapBytes)
        // Of the heap, the run's own per-frame data: the session's frame records and these samples, by capacity.
        // It grows by ~200 bytes a frame, by design (the report has every frame).
        uint64_t recordsWarm = 0, recordsEnd = 0;
        // After the middle frame (frames / 2): the growth over the run's second half tells a warm-up that
        // settles from a leak, which grows on.
        uint64_t midFrame = 0, hostMid = 0, recordsMid = 0;
        uint64_t deviceWarm = 0, deviceEnd = 0, deviceMost = 0;
    } memory;
};

// A run's memory figures (BenchReport::Memory) from a sample after each frame: `bench` and `view --report`.
class MemoryTrack {
public:
    // After a frame; `ownBytes`: the run's own per-frame data it holds besides the session's records (a viewer's
    // frame list), by capacity.
    void sample(const Session& session, size_t ownBytes = 0);
    BenchReport::Memory summary() const;

private:
    struct Bytes {
        uint64_t host, heap, device, records;
    };
    std::vector<Bytes> samples_;
};

// The memory line a run prints: host (and, of it, the heap in use and the growth less the run's own frame records)
// and device memory from the warm frame to the end.
std::string memoryLine(const BenchReport::Memory& m);

// Plays `script` against a Session of `scene` (loaded, the script checked against it: checkObjects) and
// reports it. Probe files the script names are loaded before the first frame; an unreadable one is an error
// naming the script event. (The CLI's front for it is app::runBench.)
Result<BenchReport> playBench(vk::Context& ctx, Scene scene, const Probe& probe, const Script& script,
                              const BenchOptions& options);

// Fills the report's idle and update summaries from its frames (idle leaves out the first warmupFrames).
void summarizeFrames(BenchReport& report, uint32_t warmupFrames);

// The report as JSON:
// {"scene", "script", "device", "objects", "vertices", "triangles", "width", "height", "samples", "bands", "seed", "target_hz", "frame_cap_hz",
//  "fixed_step", "samples_per_frame" (0: the timed budget),
//  "frames": [{"frame", "t", "wall_ms", "frame_ms", "cpu_ms", "gpu_ms" (graphics + compute),
//  "graphics_ms", "compute_ms", "updating", "jobs", "samples", "rays", "queued", "done", "shown" (vertices whose
//  estimates the frame put on screen), "passes": {NAME: ms
//  for each FramePass the frame had, by framePassName: "show", "filter", "radiance", "background", "scene", "capture";
//  device time from the end of the pass before it, so they add up to at most graphics_ms; {} where the queue has
//  no timestamps}}],
//  "updates": [{"start", "first_visible", "end" (session seconds), "start_frame", "first_visible_frame",
//  "end_frame", "frames_to_first_visible", "frames" (start to end), "seconds", "vertices", "samples", "rays",
//  "edits"}],
//  "idle_ms", "update_ms", "idle_wall_ms", "update_wall_ms", "idle_graphics_ms": {"count", "median", "p95",
//  "mean", "max"}, "idle_pass_ms", "update_pass_ms": {NAME: the median of that pass's ms over the idle / updating
//  frames that had it},
//  "settled", "settle_frames", "remaining_samples", "final_max_diff" (null without --verify or unsettled),
//  "captures", "image_error": null, or with BenchOptions::imageError {"metric", "runs": [{"filter", "mean_rmse",
//  "final_diff", "truncated", "points": [{"frame", "t", "rmse"}]}]} (ImageErrorRun, the filtered and raw runs in
//  run order), "cost_model": {"fixed_ms", "ms_per_sample", "ms_per_ray", "rays_per_sample"}}
std::string reportJson(const BenchReport& report);

} // namespace vkprt
