// src/app/cli.h: the command-line grammar: `vkprt COMMAND [ARGS] [--option VALUE] [--flag]`. Each command
// declares its options once; parsing, validation messages and --help text all come from that declaration.
#pragma once

#include <map>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"

namespace vkprt::cli {

struct Option {
    std::string name;      // "--samples"
    std::string valueName; // "N"; empty for a flag
    std::string help;      // one sentence; the default goes in `defaultValue`
    std::string defaultValue;
};

struct Command {
    std::string name;                 // "render"
    std::string positionals;          // "SCENE" for the usage line
    size_t minPositionals = 0;
    size_t maxPositionals = 0;
    std::string summary;              // one line for `vkprt --help`
    std::string description;          // a paragraph for `vkprt render --help`
    std::vector<Option> options;
};

// Options every command takes (device choice, validation, verbosity).
const std::vector<Option>& commonOptions();

struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values; // option name -> value ("" for a flag that was given)
    bool help = false;

    bool has(const std::string& option) const { return values.count(option) != 0; }
    std::string get(const std::string& option, const std::string& fallback = "") const;
    // Typed getters: the Error names the option and the bad value.
    Result<long> getInt(const std::string& option, long fallback, long min, long max) const;
    Result<double> getFloat(const std::string& option, double fallback, double min, double max) const;
};

// Parses the arguments after the command name. Unknown options, missing values and wrong positional
// counts are Errors that name the argument and point to --help.
Result<Args> parse(const Command& command, std::span<const std::string> args);

std::string commandHelp(const Command& command);

} // namespace vkprt::cli
