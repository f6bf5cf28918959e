// src/app/command_common.cpp: the helpers the command fronts share (command_common.h).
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

int userError(const Error& e) {
    std::fprintf(stderr, "vkprt: %s\n", e.message.c_str());
    return kExitUsage;
}

void applyVerbosity(const cli::Args& args) {
    if (args.has("--verbose")) log::setLevel(log::Level::Info);
}

Result<std::unique_ptr<vk::Context>> openContext(const cli::Args& args) {
    vk::ContextOptions options;
    options.validate = args.has("--validate");
    options.deviceSelector = args.get("--device");
    return vk::Context::create(options);
}

Result<Probe> loadProbeArg(const cli::Args& args) {
    Result<std::string> path = args.has("--probe") ? args.get("--probe") : resolveDataPath(kDefaultProbe);
    if (!path) return path.error();
    std::string layout = args.get("--probe-layout", "auto");
    ProbeLayoutRequest request = ProbeLayoutRequest::Auto;
    if (layout != "auto") {
        Result<ProbeLayout> parsed = parseProbeLayout(layout);
        if (!parsed) return parsed.error();
        request = *parsed == ProbeLayout::Angular ? ProbeLayoutRequest::Angular : ProbeLayoutRequest::LatLong;
    }
    return loadProbe(*path, request);
}

Result<ScenePass::DisplayMode> parseDisplayMode(const std::string& word) {
    if (word == "diffuse") return ScenePass::DisplayMode::Diffuse;
    if (word == "transfer") return ScenePass::DisplayMode::Transfer;
    if (word == "unshadowed") return ScenePass::DisplayMode::Unshadowed;
    if (word == "textured") return ScenePass::DisplayMode::Textured;
    return Error{"--display: '" + word + "' is not one of diffuse, transfer, unshadowed, textured"};
}

Result<ShadingArgs> parseShadingArgs(const cli::Args& args) {
    ShadingArgs out;
    Result<ScenePass::DisplayMode> display = parseDisplayMode(args.get("--display", "diffuse"));
    if (!display) return display.error();
    out.display = *display;
    Result<double> ambient = args.getFloat("--ambient", 0.0, 0.0, 16.0);
    if (!ambient) return ambient.error();
    out.ambient = float(*ambient);
    Result<long> shown = args.getInt("--shown-bands", 0, 0, sh::kMaxBands);
    if (!shown) return shown.error();
    out.shownBands = int(*shown);
    return out;
}

// --converge-filter on|off (bench, view): SessionOptions::convergeFilter.
Result<bool> parseConvergeFilter(const cli::Args& args) {
    const std::string v = args.get("--converge-filter", "on");
    if (v == "on") return true;
    if (v == "off") return false;
    return Error{"--converge-filter: expected on or off, got \"" + v + "\""};
}

Result<uint32_t> parseToneCurve(const cli::Args& args) {
    std::string curve = args.get("--tonemap", "clamp");
    if (curve == "clamp") return TONEMAP_CLAMP;
    if (curve == "reinhard") return TONEMAP_REINHARD;
    if (curve == "aces") return TONEMAP_ACES;
    return Error{"--tonemap: '" + curve + "' is not one of clamp, reinhard, aces"};
}

Status writeImage(const std::string& path, const RenderedFrame& frame) {
    std::string ext = fileExtension(path);
    if (ext == ".exr") return writeExr(path, frame.hdr);
    return writePng(path, frame.hdr.width, frame.hdr.height, frame.rgba8.data());
}

void printWarnings(const Scene& scene) {
    for (const std::string& w : scene.warnings) log::warning(scene.path + ": " + w);
}

Result<std::pair<sh::Window, double>> parseWindow(const cli::Args& args, const char* fallback) {
    Result<double> strength = args.getFloat("--window-strength", 1.0, 0.0, 8.0);
    if (!strength) return strength.error();
    std::string name = args.get("--window", fallback);
    if (name == "none") return std::pair{sh::Window::None, *strength};
    if (name == "hanning") return std::pair{sh::Window::Hanning, *strength};
    if (name == "lanczos") return std::pair{sh::Window::Lanczos, *strength};
    return Error{"--window: '" + name + "' is not one of none, hanning, lanczos"};
}

// A bake's shown transfer for ScenePass: the device pass's own buffer when it baked on the device, else one
// uploaded from the result (a cached or CPU bake) into `upload`, which must outlive the view.
TransferView shownTransferView(vk::Context& ctx, transfer::Baked& baked, const transfer::Settings& settings,
                               vk::Buffer& upload) {
    TransferView view{nullptr, settings.bands, settings.halfPrecision, 0};
    if (baked.pass) {
        view.buffer = &baked.pass->shownTransfer();
        view.strideBytes = baked.pass->shownStrideBytes();
    } else {
        upload = transfer::uploadShownTransfer(ctx, baked.result, settings.halfPrecision);
        view.buffer = &upload;
        view.strideBytes = transfer::coefficientStride(settings.bands) * (settings.halfPrecision ? 2 : 4);
    }
    return view;
}

// The bake options, shared by bake and render.

std::string defaultCacheDir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/vkprt";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/vkprt";
    return ".vkprt-cache";
}

const std::vector<cli::Option> kBakeOptions = {
    {"--samples", "N", "sample directions per vertex, over the whole sphere (1 to 1048576)", "1024"},
    {"--bands", "B", "SH bands of the transfer, 1 to 8", "5"},
    {"--seed", "S", "seed of the per-vertex random rotations of the direction set", "1"},
    {"--fp16", "", "keep the shown transfer in fp16 instead of fp32", ""},
    {"--cpu", "", "bake with the CPU reference path instead of the Vulkan device", ""},
    {"--batch", "V", "vertices per compute dispatch", "4096"},
};

Result<transfer::BakeRequest> bakeRequest(const cli::Args& args, const std::string& cacheDir) {
    transfer::BakeRequest r;
    Result<long> samples = args.getInt("--samples", 1024, 1, 1 << 20);
    if (!samples) return samples.error();
    Result<long> bands = args.getInt("--bands", 5, 1, sh::kMaxBands);
    if (!bands) return bands.error();
    Result<long> seed = args.getInt("--seed", 1, 0, 0xFFFFFFFFL);
    if (!seed) return seed.error();
    Result<long> batch = args.getInt("--batch", 4096, 1, 1 << 24);
    if (!batch) return batch.error();
    r.settings.samples = uint32_t(*samples);
    r.settings.bands = int(*bands);
    r.settings.seed = uint32_t(*seed);
    r.settings.halfPrecision = args.has("--fp16");
    r.cpu = args.has("--cpu");
    r.batchVertices = uint32_t(*batch);
    r.scenePath = args.positional[0];
    r.cacheDir = cacheDir;
    return r;
}


std::vector<cli::Option> withBakeOptions(std::vector<cli::Option> own) {
    own.insert(own.begin(), kBakeOptions.begin(), kBakeOptions.end());
    return own;
}

std::string jsonNumber(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.9g", v);
    return buffer;
}

} // namespace vkprt::app
