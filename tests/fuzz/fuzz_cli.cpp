// tests/fuzz/fuzz_cli.cpp: the command-line parser (cli::parse with every command's options, app/cli.h), as
// `vkprt COMMAND ARGS...` meets a command line, without running the command. The input is the argument list,
// NUL-separated; when the first argument names a command the rest are its arguments, else the command is
// picked by the input's length and every argument is its.
// Promises checked: every error is one line; --help gives the command's help, which names every option; a
// parsed command line has no more positional arguments than the command takes.
#include <string>
#include <vector>

#include "app/commands.h"
#include "fuzz_common.h"

using namespace vkprt;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> args;
    std::string current;
    for (size_t i = 0; i < size; ++i) {
        if (data[i] == 0) {
            args.push_back(current);
            current.clear();
        } else {
            current += char(data[i]);
        }
    }
    if (!current.empty() || args.empty()) args.push_back(current);

    const std::vector<app::CommandEntry>& commands = app::commands();
    const app::CommandEntry* entry = &commands[size % commands.size()];
    std::span<const std::string> rest(args);
    for (const app::CommandEntry& c : commands)
        if (c.spec.name == args[0]) {
            entry = &c;
            rest = rest.subspan(1);
            break;
        }
    std::unique_ptr<app::Front> front = app::makeFront(*entry);
    Result<cli::Parsed> parsed = cli::parse(entry->spec, front->options(), rest);
    if (!parsed) {
        fuzz::note(parsed.error().message);
        fuzz::requireOneLine(parsed.error());
        return 0;
    }
    fuzz::note(entry->spec.name + (parsed->help ? ": help" : ": parsed"));
    if (parsed->help) {
        const std::string help = cli::commandHelp(entry->spec, front->options());
        for (const cli::Group& g : front->options().groups())
            for (const cli::Option& o : g.options)
                fuzz::require(help.find(o.name) != std::string::npos, "--help does not name " + o.name);
        return 0;
    }
    fuzz::require(parsed->positional.size() >= entry->spec.minPositionals &&
                      parsed->positional.size() <= entry->spec.maxPositionals,
                  "a positional count outside the command's");
    return 0;
}
