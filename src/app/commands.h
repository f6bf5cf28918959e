// src/app/commands.h: the CLI's commands, each a thin front over the engine. main() only dispatches.
// Exit statuses: src/core/exit_status.h.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "app/cli.h"
#include "app/option_groups.h"
#include "core/error.h"
#include "core/exit_status.h"

namespace vkprt::app {

// A command front: the fields its options set, bound to them when it is made, and what runs with them. Its
// options' defaults are those fields' values then (cli.h), so each is written once.
class Front {
public:
    virtual ~Front() = default;
    Front(const Front&) = delete;
    Front& operator=(const Front&) = delete;
    const cli::OptionSet& options() const { return options_; }
    // Runs once parsing has written the options into the fields; returns the exit status.
    virtual int run(const std::vector<std::string>& positional) = 0;
    // Every command's device group, declared after the command's own options (makeFront does it).
    void declareDeviceOptions() { deviceOptions(options_, device_); }

protected:
    Front() = default;
    cli::OptionSet options_;
    DeviceArgs device_;
};

struct CommandEntry {
    cli::Command spec;
    std::unique_ptr<Front> (*make)();
};

const std::vector<CommandEntry>& commands();

// The entry's front, every option declared: the command's own groups, then the device group.
std::unique_ptr<Front> makeFront(const CommandEntry& entry);

// `vkprt ARGS...` without the program name; prints errors as one line "vkprt: ..." on stderr.
int runCli(std::span<const std::string> args);

std::string mainHelp();

} // namespace vkprt::app
