// src/app/bench_command.cpp: `vkprt bench`: a scripted session played headless, its report and plots' data.
#include "app/command_common.h"
#include "app/command_list.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <memory>
#include <optional>

#include "core/check.h"
#include "core/file_io.h"
#include "core/log.h"
#include "core/json.h"
#include "core/paths.h"
#include "core/version.h"
#include "math/sh_projection.h"
#include "scene/probe_projection.h"
#include "render/renderer.h"
#include "render/sh_project_pass.h"
#include "session/bench.h"
#include "transfer/bake.h"
#include "vk/context.h"

namespace vkprt::app {
using paths::kDefaultProbe;
using paths::kDefaultScene;
using paths::resolveDataPath;

const cli::Command kBenchSpec = {
    "bench", "SCENE", 1, 1, "play a scripted session headless and report frame times and update times",
    "Bakes SCENE, then renders it offscreen frame by frame while the script's timed events move, rotate, scale\n"
    "and deform objects, turn or swap the lighting and move the camera; the transfer they invalidate is\n"
    "recomputed progressively by compute batches between the frames, each frame's batch sized from GPU\n"
    "timestamps to fit the target frame time (or, with --samples-per-frame, a fixed count of samples: with\n"
    "--fixed-step and --frame-cap 0 the session's frames, samples and captures are then the same on any machine).\n"
    "Prints a summary and writes the full report (JSON) with --report; tools/plot-bench turns it into plots.\n"
    "After the script ends, frames go on until the running update has settled, as long as every frame makes\n"
    "progress; with --verify the final transfer is then compared with a from-scratch bake (exit status 1 above\n"
    "1e-4, or when the update did not settle).",
    {
        {"--script", "FILE", "the session script (JSON; see README)", "required"},
        {"--report", "FILE", "write the report here (JSON)", "none"},
        {"--frames", "N", "stop after N frames", "when the script and its updates are done"},
        {"--frame-cap", "HZ", "start frames at most HZ times a second; 0: as fast as they go", "60"},
        {"--fixed-step", "S", "advance session time by S seconds per frame instead of by the clock", "the clock"},
        {"--capture", "DIR", "write the script's captures into DIR", "captures skipped"},
        {"--verify", "", "compare the final transfer with a from-scratch bake of the final scene", ""},
        {"--image-error", "", "play the script twice, the convergence filter on and off, and report each shown "
                              "frame's RMSE against the converged image (\"image_error\")", ""},
        {"--probe", "FILE", "light probe, .exr or .hdr", kDefaultProbe},
        {"--samples", "N", "sample directions per vertex", "400"},
        {"--bands", "B", "SH bands of the transfer, 1 to 8", "5"},
        {"--seed", "S", "seed of the per-vertex rotations of the direction set", "1"},
        {"--coarse", "N", "samples of an update's first, coarse estimate per vertex", "64"},
        {"--target-hz", "HZ", "the frame rate the update's batches are sized for", "60"},
        {"--margin-ms", "MS", "of every frame, kept free of update work", "1"},
        {"--samples-per-frame", "N", "give each frame's update jobs N vertex samples instead of the time the frame "
                                     "leaves: deterministic, whatever the machine's speed", "the timed budget"},
        {"--retrace", "MODE", "which rays an update traces again: incremental (the bits' rules), no-self (the edited "
                              "object's own rays all, others by the box rules), full (every ray of every affected "
                              "vertex); for measuring what the bits save", "incremental"},
        {"--width", "W", "frame width in pixels", "1280"},
        {"--height", "H", "frame height in pixels", "720"},
        {"--no-background", "", "draw black instead of the probe behind the scene", ""},
        {"--display", "diffuse|transfer|unshadowed|textured", "what the objects show", "diffuse"},
        {"--ambient", "K", "add K x the unshadowed diffuse term (an ambient fill that lifts the shadows)", "0"},
        {"--show-update", "", "tint the vertices being recomputed and their objects", ""},
        {"--converge-filter", "on|off", "while an update converges, show its coarse estimates averaged over mesh "
                                        "neighbours (off: raw); the final image is the bake's either way", "on"},
    }};

namespace {
// The bench's options from its arguments: the frame pacing, the session's settings and what it shows.
Result<BenchOptions> benchOptions(const cli::Args& args) {
    Result<long> frames = args.getInt("--frames", 0, 1, 1L << 40);
    Result<double> cap = args.getFloat("--frame-cap", 60.0, 0.0, 10000.0);
    Result<double> step = args.getFloat("--fixed-step", 0.0, 1e-6, 3600.0);
    Result<long> samples = args.getInt("--samples", 400, 1, 1 << 20);
    Result<long> bands = args.getInt("--bands", 5, 1, sh::kMaxBands);
    Result<long> seed = args.getInt("--seed", 1, 0, 0xFFFFFFFFL);
    Result<long> coarse = args.getInt("--coarse", 64, 1, 1 << 20);
    Result<double> target = args.getFloat("--target-hz", 60.0, 1.0, 10000.0);
    Result<double> margin = args.getFloat("--margin-ms", 1.0, 0.0, 1000.0);
    Result<long> perFrame = args.getInt("--samples-per-frame", 0, 1, 1L << 40);
    Result<long> width = args.getInt("--width", 1280, 1, 16384);
    Result<long> height = args.getInt("--height", 720, 1, 16384);
    auto failed = [](const auto& r) -> const Error* { return r ? nullptr : &r.error(); };
    for (const Error* e : {failed(frames), failed(cap), failed(step), failed(samples), failed(bands), failed(seed),
                           failed(coarse), failed(target), failed(margin), failed(perFrame), failed(width),
                           failed(height)})
        if (e) return *e;
    BenchOptions options;
    options.maxFrames = args.has("--frames") ? uint64_t(*frames) : 0;
    options.frameCapHz = *cap;
    options.fixedStep = args.has("--fixed-step") ? *step : 0.0;
    options.captureDir = args.get("--capture");
    options.verify = args.has("--verify");
    options.imageError = args.has("--image-error");
    options.session.settings = transfer::Settings{uint32_t(*samples), int(*bands), uint32_t(*seed), false};
    options.session.coarseSamples = uint32_t(*coarse);
    options.session.targetHz = *target;
    options.session.marginMs = *margin;
    options.session.samplesPerFrame = args.has("--samples-per-frame") ? uint64_t(*perFrame) : 0;
    options.session.width = uint32_t(*width);
    options.session.height = uint32_t(*height);
    options.session.background = !args.has("--no-background");
    Result<ShadingArgs> shading = parseShadingArgs(args);
    if (!shading) return shading.error();
    options.session.display = shading->display;
    options.session.ambient = shading->ambient;
    options.session.displayFlags = args.has("--show-update") ? DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED : 0u;
    Result<bool> filter = parseConvergeFilter(args);
    if (!filter) return filter.error();
    options.session.convergeFilter = *filter;
    const std::string retrace = args.has("--retrace") ? args.get("--retrace") : "incremental";
    if (retrace == "incremental") options.session.retrace = RetraceRule::Incremental;
    else if (retrace == "no-self") options.session.retrace = RetraceRule::NoSelfBits;
    else if (retrace == "full") options.session.retrace = RetraceRule::Full;
    else return Error{"--retrace: expected incremental, no-self or full, got \"" + retrace + "\""};
    return options;
}

// What the bench prints when it has run; returns why the update did not settle ("" when it did).
std::string printSummary(const BenchReport& r, const BenchOptions& options, const std::string& scenePath,
                         const cli::Args& args) {
    std::string pacing = options.frameCapHz > 0 ? "capped at " + jsonNumber(options.frameCapHz) + " Hz" : "uncapped";
    std::string budget = options.session.samplesPerFrame
                             ? std::to_string(options.session.samplesPerFrame) + " samples a frame for updates"
                             : "update budget timed";
    std::printf("bench %s, script %s, on %s: %zu frames, %s, %s\n", scenePath.c_str(), r.script.c_str(),
                r.device.c_str(), r.frames.size(), pacing.c_str(), budget.c_str());
    std::printf("frame time, idle:   median %.2f ms, p95 %.2f ms (%zu frames)\n", r.idle.median, r.idle.p95, r.idle.count);
    std::printf("frame time, update: median %.2f ms, p95 %.2f ms (%zu frames)\n", r.update.median, r.update.p95,
                r.update.count);
    if (r.idlePasses.mask) {
        std::string passes;
        for (uint32_t p = 0; p < kFramePassCount; ++p)
            if (r.idlePasses.mask & (1u << p)) {
                char ms[64];
                std::snprintf(ms, sizeof ms, " %.2f", r.idlePasses.medianMs[p]);
                if (r.idlePasses.frames[p] < r.idlePasses.of) // a pass that runs only when needed: how often it did
                    std::snprintf(ms, sizeof ms, " %.2f in %zu of %zu frames", r.idlePasses.medianMs[p],
                                  r.idlePasses.frames[p], r.idlePasses.of);
                passes += std::string(passes.empty() ? "" : ", ") + framePassName(FramePass(p)) + ms;
            }
        std::printf("device time, idle:  graphics %.2f ms: %s (medians, ms)\n", r.idleGraphics.median, passes.c_str());
    }
    for (size_t i = 0; i < r.updates.size(); ++i) {
        const UpdateRecord& u = r.updates[i];
        std::printf("update %zu: %u vertices, %.3f s and %llu frames from t = %.3f s, first change visible %llu "
                    "frame(s) after the edit, %.2f M samples, %.2f M rays, %u edit(s)\n",
                    i + 1, u.vertices, u.end - u.start, (unsigned long long)(u.endFrame - u.startFrame), u.start,
                    (unsigned long long)(u.firstVisibleFrame - u.startFrame), double(u.samples) * 1e-6,
                    double(u.rays) * 1e-6, u.edits);
    }
    std::string unsettled;
    if (r.stalled)
        unsettled = "the update did not settle: " + std::to_string(options.stallFrames) +
                    " frames in a row made no progress, " + std::to_string(r.remainingSamples) + " vertex samples left";
    else if (!r.settled)
        unsettled = "the update had not settled when --frames stopped the bench, " +
                    std::to_string(r.remainingSamples) + " vertex samples left";
    else if (!r.updates.empty())
        std::printf("settled %llu frame(s) after the script's end\n", (unsigned long long)r.settleFrames);
    if (!unsettled.empty()) std::printf("%s\n", unsettled.c_str());
    for (const std::string& c : r.captures) std::printf("wrote %s\n", c.c_str());
    for (const ImageErrorRun& e : r.imageError)
        std::printf("image error, convergence filter %s: mean RMSE %.5f over the first update's frames (%zu frames "
                    "kept%s), its converged frame differs from the first run's by at most %.0f/255\n",
                    e.filter ? "on " : "off", e.meanRmse, e.points.size(), e.truncated ? ", truncated" : "",
                    e.finalDiff * 255.0);
    if (args.has("--report")) std::printf("report: %s\n", args.get("--report").c_str());
    return unsettled;
}
} // namespace

int runBench(const cli::Args& args) {
    applyVerbosity(args);
    if (!args.has("--script")) return userError(Error{"bench: --script FILE is required"});
    Result<BenchOptions> parsed = benchOptions(args);
    if (!parsed) return userError(parsed.error());
    const BenchOptions& options = *parsed;
    Result<Script> script = loadScript(args.get("--script"));
    if (!script) return userError(script.error());
    Result<Scene> scene = loadScene(args.positional[0]);
    if (!scene) return userError(scene.error());
    printWarnings(*scene);
    if (Status s = checkObjects(*script, *scene); !s) return userError(s.error());
    Result<Probe> probe = loadProbeArg(args);
    if (!probe) return userError(probe.error());
    Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
    if (!ctx) return userError(ctx.error());
    vk::Context& context = **ctx;
    const std::string scenePath = scene->path;
    Result<BenchReport> report = playBench(context, std::move(scene.value()), *probe, *script, options);
    if (!report) return userError(report.error());
    if (args.has("--report")) {
        std::string json = reportJson(*report);
        if (Status s = writeBytesAtomically(args.get("--report"), json.data(), json.size()); !s)
            return userError(s.error());
    }

    const BenchReport& r = *report;
    const std::string unsettled = printSummary(r, options, scenePath, args);
    int status = context.validationMessageCount() == 0 ? kExitOk : kExitFailure;
    if (options.verify && !r.settled) { // nothing to compare: say so, and fail
        std::fprintf(stderr, "vkprt: bench --verify: %s\n", unsettled.c_str());
        status = kExitFailure;
    }
    if (r.finalMaxDiff) {
        bool ok = *r.finalMaxDiff <= 1e-4;
        std::printf("final transfer vs a from-scratch bake: max difference %.3g (%s)\n", *r.finalMaxDiff,
                    ok ? "within 1e-4" : "ABOVE 1e-4");
        if (!ok) status = kExitFailure;
    }
    return status;
}

} // namespace vkprt::app
