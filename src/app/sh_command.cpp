// src/app/sh_command.cpp: `vkprt sh`: a probe's SH projection, CPU and GPU, and its ringing.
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

const cli::Command kShSpec = {
    "sh", "PROBE", 1, 1, "project a light probe to SH and report its coefficients and ringing",
    "Projects PROBE (.exr or .hdr) to spherical harmonics exactly (each texel weighted by its true solid\n"
    "angle), on the device with compute shaders (or on the CPU with --cpu), optionally windows the result\n"
    "against ringing, and prints a summary, then one JSON object on the last line of stdout:\n"
    "{\"bands\": B, \"coefficients\": [[r,g,b], ... B*B entries in index order l(l+1)+m], \"min_lighting\": ...,\n"
    "\"min_irradiance\": ...}: the most negative reconstructed radiance and irradiance over the sphere.",
    {
        {"--bands", "B", "SH bands, 1 to 8 (B*B coefficients per colour)", "3"},
        {"--window", "none|hanning|lanczos", "deringing window applied to the coefficients", "none"},
        {"--window-strength", "W", "window strength: 0 none, 1 zero at the first band not kept, more cuts harder", "1"},
        {"--probe-layout", "auto|latlong|angular", "probe layout; auto takes 2:1 as lat-long, square as angular", "auto"},
        {"--cpu", "", "project on the CPU instead of the Vulkan device", ""},
    }};


int runSh(const cli::Args& args) {
    applyVerbosity(args);
    Result<long> bands = args.getInt("--bands", 3, 1, sh::kMaxBands);
    if (!bands) return userError(bands.error());
    Result<std::pair<sh::Window, double>> parsedWindow = parseWindow(args, "none");
    if (!parsedWindow) return userError(parsedWindow.error());
    auto [window, strengthValue] = *parsedWindow;
    std::optional<double> strength = strengthValue;
    std::string windowName = args.get("--window", "none");
    cli::Args probeArgs = args;
    probeArgs.values["--probe"] = args.positional[0];
    Result<Probe> probe = loadProbeArg(probeArgs);
    if (!probe) return userError(probe.error());

    sh::ShRgb coefficients;
    std::string where = "CPU";
    if (args.has("--cpu")) {
        coefficients = sh::projectProbe(*probe, int(*bands));
    } else {
        Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
        if (!ctx) return userError(ctx.error());
        ShProjectPass pass(**ctx);
        coefficients = pass.project(*probe, int(*bands));
        where = (*ctx)->deviceInfo().name;
        if ((*ctx)->validationMessageCount() != 0) return kExitFailure;
    }
    coefficients = sh::applyWindow(coefficients, window, *strength);
    sh::RingingReport ring = sh::ringing(coefficients);
    std::printf("%s: %ux%u %s, %ld bands, projected on %s, window %s (strength %g)\n", probe->path.c_str(),
                probe->width, probe->height, probe->layout == ProbeLayout::Angular ? "angular map" : "lat-long",
                *bands, where.c_str(), windowName.c_str(), *strength);
    std::printf("most negative radiance %.6g, most negative irradiance %.6g\n", ring.minLighting, ring.minIrradiance);
    std::string json = "{\"bands\": " + std::to_string(*bands) + ", \"coefficients\": [";
    for (size_t i = 0; i < coefficients.c.size(); ++i) {
        const glm::vec3& c = coefficients.c[i];
        json += (i ? ", [" : "[") + jsonNumber(c.r) + ", " + jsonNumber(c.g) + ", " + jsonNumber(c.b) + "]";
    }
    json += "], \"min_lighting\": " + jsonNumber(ring.minLighting) +
            ", \"min_irradiance\": " + jsonNumber(ring.minIrradiance) + "}";
    std::printf("%s\n", json.c_str());
    return kExitOk;
}

} // namespace vkprt::app
