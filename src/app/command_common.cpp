// src/app/command_common.cpp: the helpers the command fronts share (command_common.h).
#include "app/command_common.h"

#include <cstdio>
#include <cstdlib>

#include "core/file_io.h"
#include "core/log.h"
#include "core/paths.h"
#include "image/image_io.h"

namespace vkprt::app {
using paths::kDefaultProbe;
using paths::resolveDataPath;

int userError(const Error& e) {
    log::failure(e.message);
    return kExitUsage;
}

int contextError(const Error& e) {
    log::failure(e.message);
    return vk::contextFailureStatus(e);
}

void applyVerbosity(const DeviceArgs& device) {
    if (device.verbose) log::setLevel(log::Level::Info);
}

Result<std::unique_ptr<vk::Context>> openContext(const DeviceArgs& device) {
    vk::ContextOptions options;
    options.validate = device.validate || device.validateSync;
    options.synchronizationValidation = device.validateSync;
    options.deviceSelector = device.device;
    return vk::Context::create(options);
}

Result<Probe> loadProbeArg(const ProbeArgs& probe) {
    Result<std::string> path = !probe.path.empty() ? probe.path : resolveDataPath(kDefaultProbe);
    if (!path) return path.error();
    return loadProbe(*path, probe.layout);
}

Status writeImage(const std::string& path, const RenderedFrame& frame) {
    std::string ext = fileExtension(path);
    if (ext == ".exr") return writeExr(path, frame.hdr);
    return writePng(path, frame.hdr.width, frame.hdr.height, frame.rgba8.data());
}

void printWarnings(const Scene& scene) {
    for (const std::string& w : scene.warnings) log::warning(scene.path + ": " + w);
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

std::string defaultCacheDir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/vkprt";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/vkprt";
    return ".vkprt-cache";
}

std::string numberText(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.9g", v);
    return buffer;
}

} // namespace vkprt::app
