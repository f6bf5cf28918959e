// src/core/exit_status.h: vkprt's exit statuses, for every command and the viewer: 0 success, 2 a problem the
// user can fix (arguments, files), 130 a bake stopped by Ctrl-C (128 + SIGINT, as shells report a command that
// SIGINT ended), 1 anything else (a device failure, a validation message).
#pragma once

namespace vkprt {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInterrupted = 130;

} // namespace vkprt
