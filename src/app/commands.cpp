// src/app/commands.cpp: the command table, `vkprt --help` and `--version`, and the dispatch to the command fronts
// (src/app/*_command.cpp).
#include "app/commands.h"

#include "core/check.h"
#include "app/command_common.h"
#include "app/command_list.h"

#include <cstdio>

#include "core/check.h"
#include "core/version.h"

namespace vkprt::app {

const std::vector<CommandEntry>& commands() {
    static const std::vector<CommandEntry> all = {
        {kRenderSpec, makeRenderFront},
        {kBakeSpec, makeBakeFront},
        {kShSpec, makeShFront},
        {kBenchSpec, makeBenchFront},
        {kViewSpec, makeViewFront},
        {kDemoSpec, makeDemoFront},
        {kDevicesSpec, makeDevicesFront},
        {kCacheSpec, makeCacheFront},
    };
    return all;
}

std::unique_ptr<Front> makeFront(const CommandEntry& entry) {
    std::unique_ptr<Front> front = entry.make();
    front->declareDeviceOptions();
    return front;
}

std::string mainHelp() {
    std::string s =
        "vkprt: precomputed radiance transfer (soft shadows from environment light) for dynamic scenes, on Vulkan\n\n"
        "usage: vkprt COMMAND [ARGS] [options]\n       vkprt COMMAND --help\n       vkprt --version\n\ncommands:\n";
    for (const CommandEntry& c : commands()) {
        std::string left = "  " + c.spec.name;
        s += left + std::string(12 - left.size(), ' ') + c.spec.summary + "\n";
    }
    DeviceArgs unused;
    cli::OptionSet common;
    deviceOptions(common, unused);
    s += "\ncommon options (every command):\n";
    for (const cli::Group& g : common.groups()) s += cli::optionLines(g);
    s += "\nExit status: 0 on success, 2 for bad arguments or input files, 1 for device or internal failures.\n";
    return s;
}

namespace {
int runCommand(const CommandEntry& c, std::span<const std::string> args) {
    std::unique_ptr<Front> front = makeFront(c);
    Result<cli::Parsed> parsed = cli::parse(c.spec, front->options(), args);
    if (!parsed) return userError(parsed.error());
    if (parsed->help) {
        std::fputs(cli::commandHelp(c.spec, front->options()).c_str(), stdout);
        return kExitOk;
    }
    try {
        return front->run(parsed->positional);
    } catch (const LimitError& e) { // the input does not fit the device: name the input file
        if (parsed->positional.empty()) throw;
        throw LimitError(parsed->positional.back() + ": " + e.what());
    }
}
} // namespace

int runCli(std::span<const std::string> args) {
    if (!args.empty() && args[0] == "--version") {
        std::printf("%s\n", versionLine());
        return kExitOk;
    }
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        if (args.size() >= 2 && args[0] == "help")
            for (const CommandEntry& c : commands())
                if (c.spec.name == args[1]) return runCommand(c, std::vector<std::string>{"--help"});
        std::fputs(mainHelp().c_str(), args.empty() ? stderr : stdout);
        return args.empty() ? kExitUsage : kExitOk;
    }
    for (const CommandEntry& c : commands())
        if (c.spec.name == args[0]) return runCommand(c, args.subspan(1));
    return userError(Error{"unknown command '" + args[0] + "' (see `vkprt --help`)"});
}

} // namespace vkprt::app
