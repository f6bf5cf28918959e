// src/app/commands.h: the CLI's commands, each a thin front over the engine. main() only dispatches.
// Exit status: 0 success, 2 a problem the user can fix (arguments, files), 1 anything else (device failure).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/error.h"

namespace vkprt::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

struct CommandEntry {
    cli::Command spec;
    int (*run)(const cli::Args& args);
};

const std::vector<CommandEntry>& commands();

// `vkprt ARGS...` without the program name; prints errors as one line "vkprt: ..." on stderr.
int runCli(std::span<const std::string> args);

std::string mainHelp();

// A bundled data file (the default scene or probe): `relative` as given if it exists, else under the data
// root (paths::dataFile: the source tree, or <prefix>/share/vkprt for an installed vkprt); an Error naming
// the full path when it is not there either.
Result<std::string> resolveDataPath(const std::string& relative);

inline const char* kDefaultScene = "scenes/sphere_cube.gltf";
inline const char* kDefaultProbe = "scenes/probes/immenstadter_horn_1k.hdr";

} // namespace vkprt::app
