// src/app/devices_command.cpp: `vkprt devices`: the Vulkan devices and which one vkprt would choose.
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

const cli::Command kDevicesSpec = {
    "devices", "", 0, 0, "list Vulkan devices and which one vkprt would pick",
    "Lists every Vulkan device with its index (for --device), type, Vulkan version and driver, and says why\n"
    "a device cannot be used when it cannot.",
    {}};

int runDevices(const cli::Args& args) {
    applyVerbosity(args);
    Result<std::vector<vk::DeviceInfo>> devices = vk::Context::listDevices();
    if (!devices) return userError(devices.error());
    for (const vk::DeviceInfo& d : *devices) {
        std::printf("%u: %s (%s, Vulkan %u.%u, %s)%s%s\n", d.index, d.name.c_str(), vk::deviceTypeName(d.type),
                    VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion), d.driver.c_str(),
                    d.unsuitableBecause.empty() ? "" : ": not usable, ", d.unsuitableBecause.c_str());
    }
    Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
    if (!ctx) return userError(ctx.error());
    std::printf("vkprt uses %u: %s\n", (*ctx)->deviceInfo().index, (*ctx)->deviceInfo().name.c_str());
    return kExitOk;
}

} // namespace vkprt::app
