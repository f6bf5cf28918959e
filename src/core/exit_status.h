// src/core/exit_status.h: vkprt's exit statuses, for every command and the viewer: 0 success, 2 a problem the
// user can fix (arguments, files), 130 a bake stopped by Ctrl-C (128 + SIGINT, as shells report a command that
// SIGINT ended), 1 anything else (a device failure, a validation message).
#pragma once

namespace vkprt {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInterrupted = 130;

// What a machine without a working Vulkan loader or driver needs (Debian's package names; the CPU driver is
// lavapipe): said, with exit status 1, by the launcher (no loader) and by vk::Context (no driver, no device).
constexpr const char* kVulkanInstallHint =
    "install a Vulkan driver: on Debian and Ubuntu, apt install mesa-vulkan-drivers libvulkan1 (lavapipe, on the "
    "CPU), or your GPU's driver";

} // namespace vkprt
