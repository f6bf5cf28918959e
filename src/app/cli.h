// src/app/cli.h: the command-line grammar: `vkprt COMMAND [ARGS] [--option VALUE] [--flag]`.
// Every option is declared once, in an OptionSet, bound to the field it sets. Declaring it reads that field's
// value as the option's default, so the default lives in one place (the field's initialiser, or what the command
// front sets before it declares its options), and parsing, validation messages and the --help text all come
// from that one declaration. Options come in groups (transfer, image, shading, probe, device, ...), each
// declared by one function (app/option_groups.h) that the commands taking it call.
#pragma once

#include <concepts>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace vkprt::cli {

struct Option {
    std::string name;        // "--samples"
    std::string valueName;   // "N"; empty for a flag
    std::string help;        // one sentence
    std::string defaultText; // shown as "(default: ...)"; empty for none. Set from the field when declared
    // Validates the text and writes the field (a flag's gets ""); the Error names the option and the value.
    std::function<Status(const std::string& value)> set;
};

struct Group {
    std::string title; // "transfer"
    std::vector<Option> options;
};

// Formats a default for the help text: whole numbers as they are, others with up to 6 significant digits.
std::string formatDefault(double v);
std::string formatDefault(long long v);

// Parsing the text of a number option; the Error names the option and the text.
Result<long long> parseWhole(const std::string& option, const std::string& text, long long min, long long max);
Result<double> parseReal(const std::string& option, const std::string& text, double min, double max);

// A command's options, in groups. The fields bound must outlive the set (a command front owns both).
class OptionSet {
public:
    // Following declarations go into the group of this title (a new one, or the existing one of that title).
    OptionSet& group(const std::string& title);

    // A whole or real number in [min, max]; its default is the field's value now.
    template <class T>
        requires std::integral<T> || std::floating_point<T>
    Option& number(std::string name, std::string valueName, std::string help, T& field, T min, T max) {
        Option o{std::move(name), std::move(valueName), std::move(help), {}, {}};
        if constexpr (std::integral<T>) {
            o.defaultText = formatDefault(static_cast<long long>(field));
            o.set = [&field, min, max, n = o.name](const std::string& text) -> Status {
                Result<long long> v = parseWhole(n, text, static_cast<long long>(min), static_cast<long long>(max));
                if (!v) return v.error();
                field = static_cast<T>(*v);
                return {};
            };
        } else {
            o.defaultText = formatDefault(static_cast<double>(field));
            o.set = [&field, min, max, n = o.name](const std::string& text) -> Status {
                Result<double> v = parseReal(n, text, double(min), double(max));
                if (!v) return v.error();
                field = static_cast<T>(*v);
                return {};
            };
        }
        return add(std::move(o));
    }

    // Text taken as it is; its default is the field's value now, or `whenEmpty` when that is empty.
    Option& text(std::string name, std::string valueName, std::string help, std::string& field,
                 std::string whenEmpty = "");

    // A flag: given, it sets the field to `value`.
    Option& flag(std::string name, std::string help, bool& field, bool value = true);

    // One word of `words`; the value name is "a|b|c" and the default the word of the field's value now.
    template <class T>
    Option& choice(std::string name, std::string help, T& field, std::vector<std::pair<std::string, T>> words) {
        Option o{std::move(name), {}, std::move(help), {}, {}};
        std::string list;
        for (size_t i = 0; i < words.size(); ++i) {
            o.valueName += (i ? "|" : "") + words[i].first;
            list += (i ? (i + 1 == words.size() ? " or " : ", ") : "") + words[i].first;
            if (words[i].second == field && o.defaultText.empty()) o.defaultText = words[i].first;
        }
        o.set = [&field, words, list, n = o.name](const std::string& text) -> Status {
            for (const auto& [word, value] : words)
                if (word == text) {
                    field = value;
                    return {};
                }
            return Error{n + ": '" + text + "' is not one of " + list};
        };
        return add(std::move(o));
    }

    // Anything else: the Option as given (its set does the work).
    Option& add(Option option);

    const std::vector<Group>& groups() const { return groups_; }
    const Option* find(const std::string& name) const;

private:
    std::vector<Group> groups_;
    size_t current_ = 0;
};

struct Command {
    std::string name;        // "render"
    std::string positionals; // "SCENE" for the usage line
    size_t minPositionals = 0;
    size_t maxPositionals = 0;
    std::string summary;     // one line for `vkprt --help`
    std::string description; // a paragraph for `vkprt render --help`
};

struct Parsed {
    std::vector<std::string> positional;
    bool help = false; // -h or --help was given: nothing was checked beyond the options' names
};

// Parses the arguments after the command name into the fields `options` binds, in the order given (a later
// option overrides an earlier one). Unknown options, missing values, bad values and wrong positional counts are
// Errors that name the argument and point to --help, on one line (an argument's control characters as '?').
Result<Parsed> parse(const Command& command, const OptionSet& options, std::span<const std::string> args);

// `vkprt COMMAND --help`: the usage line, the description and every group's options with their defaults.
std::string commandHelp(const Command& command, const OptionSet& options);

// The lines of a group's options, as commandHelp writes them.
std::string optionLines(const Group& group);

} // namespace vkprt::cli
