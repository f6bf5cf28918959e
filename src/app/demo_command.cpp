// src/app/demo_command.cpp: `vkprt demo`: the headless demo (bake, probe renders, a scripted cube move and its report).
#include "app/command_common.h"
#include "app/command_list.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/file_io.h"
#include "core/paths.h"
#include "session/bench.h"
#include "session/runner.h"
#include "transfer/bake.h"

namespace vkprt::app {
using paths::kDefaultProbe;
using paths::kDefaultScene;
using paths::resolveDataPath;

const cli::Command kDemoSpec = {
    "demo", "", 0, 0, "the headless demo `make run` runs: the default scene under every bundled probe",
    "Bakes scenes/sphere_cube.gltf's shadowed transfer (" + std::to_string(transfer::Settings{}.samples) +
        " samples, " + std::to_string(transfer::Settings{}.bands) + " bands, cached in DIR/cache) and renders\n"
    "it under the default probe (PNG and EXR) and under each bundled probe in scenes/probes/ (PNG), with soft\n"
    "shadows, into the output folder; then plays scenes/scripts/move_cube.json as `vkprt bench` does (640x360,\n"
    "60 Hz): the cube moves and its shadows update progressively; captures before and after go to\n"
    "DIR/move_cube/ and the frame-time report to DIR/move_cube.report.json."};

namespace {
// The bundled probes: the default one first, then the others of its folder in name order.
Result<std::vector<std::string>> demoProbes() {
    Result<std::string> defaultProbe = resolveDataPath(kDefaultProbe);
    if (!defaultProbe) return defaultProbe.error();
    std::vector<std::string> probes = {*defaultProbe};
    std::filesystem::path probeDir = std::filesystem::path(probes[0]).parent_path();
    std::vector<std::string> others;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(probeDir, ec)) {
        std::string ext = fileExtension(entry.path().string());
        if ((ext == ".hdr" || ext == ".exr") && entry.path() != std::filesystem::path(probes[0]))
            others.push_back(entry.path().string());
    }
    std::sort(others.begin(), others.end());
    probes.insert(probes.end(), others.begin(), others.end());
    return probes;
}

// The progressive update of the demo: the scripted cube move, paced at 60 Hz, its captures and frame-time report
// in `dir`, printed. Returns whether it settled.
Result<bool> demoUpdate(vk::Context& context, const Scene& scene, const std::string& probePath, const std::string& dir,
                        uint64_t samplesPerFrame) {
    Result<std::string> scriptPath = resolveDataPath("scenes/scripts/move_cube.json");
    if (!scriptPath) return scriptPath.error();
    Result<Script> script = loadScript(*scriptPath);
    if (!script) return script.error();
    Result<Probe> probe = loadProbe(probePath);
    if (!probe) return probe.error();
    BenchOptions bench;
    bench.session.width = 640;
    bench.session.height = 360;
    bench.session.toneCurve = TONEMAP_ACES;
    bench.session.samplesPerFrame = samplesPerFrame;
    bench.captureDir = dir + "/move_cube";
    bench.verify = true;
    Result<BenchReport> report = playBench(context, scene, *probe, *script, bench);
    if (!report) return report.error();
    const std::string reportPath = dir + "/move_cube.report.json";
    if (Status s = writeReportFile(reportPath, *report); !s) return s.error();
    std::printf("  the cube moved at t = 1 s: frame time idle %.2f ms, while updating %.2f ms (medians, 60 Hz cap);\n",
                report->idle.median, report->update.median);
    if (!report->settled)
        std::printf("  the update did not settle (%llu vertex samples left): nothing to compare with a fresh bake\n",
                    (unsigned long long)report->remainingSamples);
    else if (!report->updates.empty())
        std::printf("  update of %u vertices in %.2f s (%llu frames), first change %llu frame(s) after the edit, final "
                    "max difference from a fresh bake %.2g\n",
                    report->updates[0].vertices, report->updates[0].end - report->updates[0].start,
                    (unsigned long long)(report->updates[0].endFrame - report->updates[0].startFrame),
                    (unsigned long long)(report->updates[0].firstVisibleFrame - report->updates[0].startFrame),
                    report->finalMaxDiff.value_or(0.0));
    for (const std::string& c : report->captures) std::printf("  wrote %s\n", c.c_str());
    std::printf("  wrote %s (tools/plot-bench draws it)\n", reportPath.c_str());
    return report->settled;
}
class DemoFront final : public Front {
public:
    DemoFront() {
        options_.group("demo");
        options_.text("--out-dir", "DIR", "folder for the images", dir_);
        imageOptions(options_, {.width = &view_.width, .height = &view_.height});
        options_.number("--samples-per-frame", "N", "the cube move's update jobs get N vertex samples a frame (as "
                                                    "vkprt bench's)",
                        samplesPerFrame_, uint64_t(1), uint64_t(1) << 40)
            .defaultText = "the timed budget";
    }
    int run(const std::vector<std::string>& positional) override;

private:
    std::string dir_ = "out";
    ViewSettings view_;
    uint64_t samplesPerFrame_ = 0;
};

int DemoFront::run(const std::vector<std::string>&) {
    applyVerbosity(device_);
    const std::string& dir = dir_;
    Result<std::string> scenePath = resolveDataPath(kDefaultScene);
    if (!scenePath) return userError(scenePath.error());
    Result<Scene> scene = loadScene(*scenePath);
    if (!scene) return userError(scene.error());
    printWarnings(*scene);

    Result<std::vector<std::string>> found = demoProbes();
    if (!found) return userError(found.error());
    const std::vector<std::string>& probes = *found;
    Result<std::unique_ptr<vk::Context>> ctx = openContext(device_);
    if (!ctx) return contextError(ctx.error());
    vk::Context& context = **ctx;
    transfer::BakeRequest request;
    request.scenePath = scene->path;
    request.cacheDir = dir + "/cache";
    Result<transfer::Baked> baked = transfer::bakeScene(&context, *scene, request);
    if (!baked) return userError(baked.error());
    vk::Buffer shown;
    GpuScene gpuScene(context, *scene);
    ScenePass pass(context);
    pass.setTransfer(shownTransferView(context, *baked, request.settings, shown));
    pass.setLightingWindow(sh::Window::Hanning, 1.0); // the bundled suns ring at 5 bands without it
    ToneMapPass toneMap(context);
    ViewSettings view = view_;
    view.camera = frameBounds(scene->worldBounds(), float(view.width) / float(view.height));

    std::printf("vkprt demo: %s, %zu objects, %zu vertices, device: %s\n", scene->path.c_str(),
                scene->objects.size(), scene->vertexCount(), context.deviceInfo().name.c_str());
    std::printf("  transfer: %u samples x %d bands, %s\n", request.settings.samples, request.settings.bands,
                baked->fromCache ? "from the cache" : ("baked in " + std::to_string(baked->result.seconds) + " s").c_str());
    for (size_t i = 0; i < probes.size(); ++i) {
        Result<Probe> probe = loadProbe(probes[i]);
        if (!probe) return userError(probe.error());
        pass.setProbe(*probe);
        RenderedFrame frame = renderOffscreen(context, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_ACES);
        std::string stem = std::filesystem::path(probes[i]).stem().string();
        std::vector<std::string> outs = {dir + "/sphere_cube_" + stem + ".png"};
        if (i == 0) outs.push_back(dir + "/sphere_cube_" + stem + ".exr");
        for (const std::string& out : outs) {
            if (Status s = writeImage(out, frame); !s) return userError(s.error());
            std::printf("  wrote %s\n", out.c_str());
        }
    }
    Result<bool> settled = demoUpdate(context, *scene, probes[0], dir, samplesPerFrame_);
    if (!settled) return userError(settled.error());
    std::printf("images are in %s/\n", std::filesystem::absolute(dir).lexically_normal().string().c_str());
    return context.validationMessageCount() == 0 && *settled ? kExitOk : kExitFailure;
}

} // namespace

std::unique_ptr<Front> makeDemoFront() { return std::make_unique<DemoFront>(); }

} // namespace vkprt::app
