// src/app/devices_command.cpp: `vkprt devices`: the Vulkan devices and which one vkprt would choose.
#include "app/command_common.h"
#include "app/command_list.h"

#include <cstdio>

#include "vk/context.h"

namespace vkprt::app {

const cli::Command kDevicesSpec = {
    "devices", "", 0, 0, "list Vulkan devices and which one vkprt would pick",
    "Lists every Vulkan device with its index (for --device), type, Vulkan version and driver, and says why\n"
    "a device cannot be used when it cannot."};

namespace {
class DevicesFront final : public Front {
public:
    int run(const std::vector<std::string>& positional) override;
};

int DevicesFront::run(const std::vector<std::string>&) {
    applyVerbosity(device_);
    Result<std::vector<vk::DeviceInfo>> devices = vk::Context::listDevices();
    if (!devices) return userError(devices.error());
    for (const vk::DeviceInfo& d : *devices) {
        std::printf("%u: %s (%s, Vulkan %u.%u, %s)%s%s\n", d.index, d.name.c_str(), vk::deviceTypeName(d.type),
                    VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion), d.driver.c_str(),
                    d.unsuitableBecause.empty() ? "" : ": not usable, ", d.unsuitableBecause.c_str());
    }
    Result<std::unique_ptr<vk::Context>> ctx = openContext(device_);
    if (!ctx) return contextError(ctx.error());
    std::printf("vkprt uses %u: %s\n", (*ctx)->deviceInfo().index, (*ctx)->deviceInfo().name.c_str());
    return kExitOk;
}

} // namespace

std::unique_ptr<Front> makeDevicesFront() { return std::make_unique<DevicesFront>(); }

} // namespace vkprt::app
