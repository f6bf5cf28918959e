// src/app/command_common.h: what the command fronts (src/app/*_command.cpp) share: error printing, the device,
// the probe, display and tone options, the bake's options and request, and images written to files.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/cli.h"
#include "core/error.h"
#include "core/exit_status.h"
#include "math/sh.h"
#include "render/renderer.h"
#include "scene/probe.h"
#include "scene/scene.h"
#include "transfer/bake.h"
#include "vk/context.h"

namespace vkprt::app {

int userError(const Error& e);

void applyVerbosity(const cli::Args& args);

Result<std::unique_ptr<vk::Context>> openContext(const cli::Args& args);

Result<Probe> loadProbeArg(const cli::Args& args);

Result<ScenePass::DisplayMode> parseDisplayMode(const std::string& word);

// What the objects show, as render, bench and view take it: --display, --ambient, --shown-bands (0: all).
struct ShadingArgs {
    ScenePass::DisplayMode display = ScenePass::DisplayMode::Diffuse;
    float ambient = 0.0f;
    int shownBands = 0;
};

Result<ShadingArgs> parseShadingArgs(const cli::Args& args);

// --converge-filter on|off (bench, view): SessionOptions::convergeFilter.
Result<bool> parseConvergeFilter(const cli::Args& args);

Result<uint32_t> parseToneCurve(const cli::Args& args);

Status writeImage(const std::string& path, const RenderedFrame& frame);

void printWarnings(const Scene& scene);

Result<std::pair<sh::Window, double>> parseWindow(const cli::Args& args, const char* fallback);

// A bake's shown transfer for ScenePass: the device pass's own buffer when it baked on the device, else one
// uploaded from the result (a cached or CPU bake) into `upload`, which must outlive the view.
TransferView shownTransferView(vk::Context& ctx, transfer::Baked& baked, const transfer::Settings& settings,
                               vk::Buffer& upload);

// The bake options, shared by bake and render.
std::string defaultCacheDir();

extern const std::vector<cli::Option> kBakeOptions; // --samples, --bands, --seed, --fp16, --cpu, --batch

Result<transfer::BakeRequest> bakeRequest(const cli::Args& args, const std::string& cacheDir);

std::vector<cli::Option> withBakeOptions(std::vector<cli::Option> own);

std::string jsonNumber(double v);

} // namespace vkprt::app
