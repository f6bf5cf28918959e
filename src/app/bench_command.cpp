// src/app/bench_command.cpp: `vkprt bench`: a scripted session played headless, its report and plots' data.
#include "app/command_common.h"
#include "app/command_list.h"

#include <cstdio>

#include "core/file_io.h"
#include "core/log.h"
#include "session/bench.h"
#include "session/runner.h"
#include "transfer/cache.h"

namespace vkprt::app {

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
    "1e-4, or when the update did not settle)."};

namespace {
class BenchFront final : public Front {
public:
    BenchFront() {
        // The defaults: BenchOptions and SessionOptions.
        SessionOptions& s = bench_.session;
        scriptOptions(options_, {&script_, &bench_.captureDir, &report_, &bench_.frameCapHz, &bench_.fixedStep},
                      true, "captures skipped");
        options_.number("--frames", "N", "stop after N frames", bench_.maxFrames, uint64_t(1), uint64_t(1) << 40)
            .defaultText = "when the script and its updates are done";
        options_.flag("--verify", "compare the final transfer with a from-scratch bake of the final scene",
                      bench_.verify);
        options_.flag("--image-error", "play the script twice, the convergence filter on and off, and report each "
                                       "shown frame's RMSE against the converged image (\"image_error\")",
                      bench_.imageError);
        options_.text("--cache", "DIR", "start from the bake cached in DIR when it matches, else bake and save it "
                                        "there (updates then retrace each changed chunk in full once)",
                      cacheDir_, "no cache");
        sceneOptions(options_, load_, &cameraNode_);
        probeOptions(options_, probe_);
        transferOptions(options_, s.settings);
        updateOptions(options_, s);
        imageOptions(options_, {&s.width, &s.height, &s.background, &s.exposure, &s.toneCurve});
        shadingOptions(options_, {.display = &s.display, .ambient = &s.ambient, .displayFlags = &s.displayFlags,
                                  .convergeFilter = &s.convergeFilter});
        lightingOptions(options_, s.window, s.windowStrength);
    }
    int run(const std::vector<std::string>& positional) override;

private:
    BenchOptions bench_;
    std::string cacheDir_;
    std::string script_, report_;
    ProbeArgs probe_;
    LoadOptions load_;
    std::string cameraNode_;
};

// What the bench prints when it has run; returns why the update did not settle ("" when it did).
std::string printSummary(const BenchReport& r, const BenchOptions& options, const std::string& scenePath,
                         const std::string& reportPath) {
    std::string pacing = options.frameCapHz > 0 ? "capped at " + numberText(options.frameCapHz) + " Hz" : "uncapped";
    std::string budget = options.session.samplesPerFrame
                             ? std::to_string(options.session.samplesPerFrame) + " samples a frame for updates"
                             : "update budget timed";
    std::printf("bench %s, script %s, on %s: %zu frames, %s, %s\n", scenePath.c_str(), r.script.c_str(),
                r.device.c_str(), r.frames.size(), pacing.c_str(), budget.c_str());
    printFrameTimes(r);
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
    if (r.updateFrameRatio.count > 0)
        std::printf("updating frames against their own drawing: the update adds %.2f ms (p95 %.2f), frame / drawing "
                    "%.3f (p95 %.3f, mean %.3f) (device time, %zu frames)\n",
                    r.updateAddedMs.median, r.updateAddedMs.p95, r.updateFrameRatio.median, r.updateFrameRatio.p95,
                    r.updateFrameRatio.mean, size_t(r.updateFrameRatio.count));
    if (r.memory.frames > 0) std::printf("%s\n", memoryLine(r.memory).c_str());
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
    if (!reportPath.empty()) std::printf("report: %s\n", reportPath.c_str());
    return unsettled;
}

int BenchFront::run(const std::vector<std::string>& positional) {
    applyVerbosity(device_);
    if (script_.empty()) return userError(Error{"bench: --script FILE is required"});
    const BenchOptions& options = bench_;
    Result<Script> script = loadScript(script_);
    if (!script) return userError(script.error());
    Result<Scene> scene = loadScene(positional[0], load_);
    if (!scene) return userError(scene.error());
    Result<std::optional<Camera>> camera = fileCamera(*scene, cameraNode_);
    if (!camera) return userError(camera.error());
    bench_.session.camera = *camera;
    printWarnings(*scene);
    if (Status s = checkObjects(*script, *scene); !s) return userError(s.error());
    Result<Probe> probe = loadProbeArg(probe_);
    if (!probe) return userError(probe.error());
    Result<std::unique_ptr<vk::Context>> ctx = openContext(device_);
    if (!ctx) return contextError(ctx.error());
    vk::Context& context = **ctx;
    const std::string scenePath = scene->path;
    if (!cacheDir_.empty()) {
        transfer::CacheLookup found =
            transfer::lookUpCache(cacheDir_, *scene, scenePath, bench_.session.settings, loadVariant(load_));
        bench_.cacheKey = found.key;
        bench_.cacheFile = found.file;
        bench_.cacheScene = scenePath;
        transfer::CacheLoad& cached = found.load;
        if (cached.state == transfer::CacheState::Loaded) {
            bench_.session.cached = std::make_shared<transfer::Result>(std::move(cached.result));
            std::printf("cache: loaded %s\n", bench_.cacheFile.c_str());
        } else if (cached.state != transfer::CacheState::Missing) {
            log::warning(cached.message);
        }
    }
    Result<BenchReport> report = playBench(context, std::move(scene.value()), *probe, *script, options);
    if (!report) return userError(report.error());
    if (!report_.empty()) {
        if (Status s = writeReportFile(report_, *report); !s) return userError(s.error());
    }

    const BenchReport& r = *report;
    const std::string unsettled = printSummary(r, options, scenePath, report_);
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

} // namespace

std::unique_ptr<Front> makeBenchFront() { return std::make_unique<BenchFront>(); }

} // namespace vkprt::app
