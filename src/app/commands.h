// src/app/commands.h: the CLI's commands, each a thin front over the engine. main() only dispatches.
// Exit statuses: src/core/exit_status.h.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/error.h"
#include "core/exit_status.h"

namespace vkprt::app {

struct CommandEntry {
    cli::Command spec;
    int (*run)(const cli::Args& args);
};

const std::vector<CommandEntry>& commands();

// `vkprt ARGS...` without the program name; prints errors as one line "vkprt: ..." on stderr.
int runCli(std::span<const std::string> args);

std::string mainHelp();

} // namespace vkprt::app
