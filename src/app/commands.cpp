// src/app/commands.cpp: the command table, `vkprt --help` and `--version`, and the dispatch to the command fronts
// (src/app/*_command.cpp).
#include "app/commands.h"
#include "app/command_common.h"
#include "app/command_list.h"

#include <cstdio>

#include "core/version.h"

namespace vkprt::app {

const std::vector<CommandEntry>& commands() {
    static const std::vector<CommandEntry> all = {
        {kRenderSpec, runRender},
        {kBakeSpec, runBake},
        {kShSpec, runSh},
        {kBenchSpec, runBench},
        {kViewSpec, runView},
        {kDemoSpec, runDemo},
        {kDevicesSpec, runDevices},
    };
    return all;
}

std::string mainHelp() {
    std::string s =
        "vkprt: precomputed radiance transfer (soft shadows from environment light) for dynamic scenes, on Vulkan\n\n"
        "usage: vkprt COMMAND [ARGS] [options]\n       vkprt COMMAND --help\n       vkprt --version\n\ncommands:\n";
    for (const CommandEntry& c : commands()) {
        std::string left = "  " + c.spec.name;
        s += left + std::string(12 - left.size(), ' ') + c.spec.summary + "\n";
    }
    s += "\ncommon options (every command):\n";
    for (const cli::Option& o : cli::commonOptions()) {
        std::string left = "  " + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
        s += left + std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') + o.help + "\n";
    }
    s += "\nExit status: 0 on success, 2 for bad arguments or input files, 1 for device or internal failures.\n";
    return s;
}

int runCli(std::span<const std::string> args) {
    if (!args.empty() && args[0] == "--version") {
        std::printf("%s\n", versionLine());
        return kExitOk;
    }
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        if (args.size() >= 2 && args[0] == "help") {
            for (const CommandEntry& c : commands())
                if (c.spec.name == args[1]) { std::fputs(cli::commandHelp(c.spec).c_str(), stdout); return kExitOk; }
        }
        std::fputs(mainHelp().c_str(), args.empty() ? stderr : stdout);
        return args.empty() ? kExitUsage : kExitOk;
    }
    for (const CommandEntry& c : commands()) {
        if (c.spec.name != args[0]) continue;
        Result<cli::Args> parsed = cli::parse(c.spec, args.subspan(1));
        if (!parsed) return userError(parsed.error());
        if (parsed->help) {
            std::fputs(cli::commandHelp(c.spec).c_str(), stdout);
            return kExitOk;
        }
        return c.run(*parsed);
    }
    return userError(Error{"unknown command '" + args[0] + "' (see `vkprt --help`)"});
}

} // namespace vkprt::app
