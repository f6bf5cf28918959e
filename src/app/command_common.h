// src/app/command_common.h: what the command fronts (src/app/*_command.cpp) share: error printing, the device,
// the probe, images written to files, the bake's shown transfer and the cache folder.
#pragma once

#include <memory>
#include <string>

#include "app/commands.h"
#include "app/option_groups.h"
#include "core/error.h"
#include "core/exit_status.h"
#include "render/renderer.h"
#include "scene/probe.h"
#include "scene/scene.h"
#include "transfer/bake.h"
#include "vk/context.h"

namespace vkprt::app {

// Prints "vkprt: MESSAGE" on stderr; returns kExitUsage.
int userError(const Error& e);
// Prints a failure of openContext: exit status 1 (no driver, no device, the device failing), or 2 where --device
// names no device.
int contextError(const Error& e);

void applyVerbosity(const DeviceArgs& device);

Result<std::unique_ptr<vk::Context>> openContext(const DeviceArgs& device);

// The probe the fields name (the bundled default when they name none).
Result<Probe> loadProbeArg(const ProbeArgs& probe);

Status writeImage(const std::string& path, const RenderedFrame& frame);

void printWarnings(const Scene& scene);

// A bake's shown transfer for ScenePass: the device pass's own buffer when it baked on the device, else one
// uploaded from the result (a cached or CPU bake) into `upload`, which must outlive the view.
TransferView shownTransferView(vk::Context& ctx, transfer::Baked& baked, const transfer::Settings& settings,
                               vk::Buffer& upload);

// $XDG_CACHE_HOME/vkprt, else ~/.cache/vkprt, else .vkprt-cache.
std::string defaultCacheDir();

// `v` with up to 9 significant digits (%.9g), for text lines (JSON goes through json::Writer).
std::string numberText(double v);

} // namespace vkprt::app
