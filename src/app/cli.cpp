// src/app/cli.cpp: option declarations bound to fields, argument parsing, and the help text from them.
#include "app/cli.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/log.h"

namespace vkprt::cli {

std::string formatDefault(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
}

std::string formatDefault(long long v) { return std::to_string(v); }

Result<long long> parseWhole(const std::string& option, const std::string& text, long long min, long long max) {
    errno = 0;
    char* end = nullptr;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE)
        return Error{option + ": '" + text + "' is not a whole number"};
    if (v < min || v > max)
        return Error{option + ": " + text + " is out of range (" + std::to_string(min) + " to " + std::to_string(max) + ")"};
    return v;
}

Result<double> parseReal(const std::string& option, const std::string& text, double min, double max) {
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v)) return Error{option + ": '" + text + "' is not a number"};
    if (v < min || v > max) {
        std::ostringstream range;
        range << min << " to " << max;
        return Error{option + ": " + text + " is out of range (" + range.str() + ")"};
    }
    return v;
}

OptionSet& OptionSet::group(const std::string& title) {
    for (size_t i = 0; i < groups_.size(); ++i)
        if (groups_[i].title == title) {
            current_ = i;
            return *this;
        }
    groups_.push_back({title, {}});
    current_ = groups_.size() - 1;
    return *this;
}

Option& OptionSet::add(Option option) {
    if (groups_.empty()) group("options");
    std::vector<Option>& options = groups_[current_].options;
    options.push_back(std::move(option));
    return options.back();
}

Option& OptionSet::text(std::string name, std::string valueName, std::string help, std::string& field,
                        std::string whenEmpty) {
    Option o{std::move(name), std::move(valueName), std::move(help), field.empty() ? std::move(whenEmpty) : field, {}};
    o.set = [&field](const std::string& value) -> Status {
        field = value;
        return {};
    };
    return add(std::move(o));
}

Option& OptionSet::flag(std::string name, std::string help, bool& field, bool value) {
    Option o{std::move(name), {}, std::move(help), {}, {}};
    o.set = [&field, value](const std::string&) -> Status {
        field = value;
        return {};
    };
    return add(std::move(o));
}

const Option* OptionSet::find(const std::string& name) const {
    for (const Group& g : groups_)
        for (const Option& o : g.options)
            if (o.name == name) return &o;
    return nullptr;
}

namespace {
// "-1.5" and ".5" are values, not options.
bool looksLikeOption(const std::string& a) {
    return a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1])) && a[1] != '.';
}

Result<Parsed> parseArguments(const Command& command, const OptionSet& options, std::span<const std::string> args) {
    Parsed out;
    const std::string hint = " (see `vkprt " + command.name + " --help`)";
    // Names first, so that --help works beside a bad value and a value error is never reported for an
    // argument list with an unknown option.
    std::vector<std::pair<const Option*, std::string>> given;
    for (size_t i = 0; i < args.size(); ++i) {
        std::string a = args[i];
        if (a == "-h" || a == "--help") {
            out.help = true;
            continue;
        }
        if (!looksLikeOption(a)) {
            out.positional.push_back(a);
            continue;
        }
        std::string value;
        bool inlineValue = false;
        if (size_t eq = a.find('='); eq != std::string::npos) {
            value = a.substr(eq + 1);
            a = a.substr(0, eq);
            inlineValue = true;
        }
        const Option* o = options.find(a);
        if (!o) return Error{"unknown option " + a + hint};
        if (o->valueName.empty()) {
            if (inlineValue) return Error{a + " takes no value" + hint};
        } else if (!inlineValue) {
            if (i + 1 >= args.size()) return Error{a + " needs a value (" + o->valueName + ")" + hint};
            value = args[++i];
        }
        given.emplace_back(o, value);
    }
    if (out.help) return out;
    for (const auto& [o, value] : given)
        if (Status s = o->set(value); !s) return s.error();
    if (out.positional.size() < command.minPositionals)
        return Error{"missing " + command.positionals + hint};
    if (out.positional.size() > command.maxPositionals)
        return Error{"unexpected argument '" + out.positional[command.maxPositionals] + "'" + hint};
    return out;
}
} // namespace

Result<Parsed> parse(const Command& command, const OptionSet& options, std::span<const std::string> args) {
    Result<Parsed> parsed = parseArguments(command, options, args);
    if (!parsed) return Error{log::printable(parsed.error().message)}; // the arguments' control characters as '?'
    return parsed;
}

std::string optionLines(const Group& group) {
    constexpr size_t kColumn = 28, kWidth = 110; // help text starts at kColumn and wraps before kWidth
    std::ostringstream s;
    for (const Option& o : group.options) {
        std::string line = "  " + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
        if (line.size() + 1 > kColumn) { // a long name: the help goes on the next line
            s << line << "\n";
            line.clear();
        }
        line.resize(kColumn, ' ');
        std::string text = o.help + (o.defaultText.empty() ? "" : " (default: " + o.defaultText + ")");
        std::istringstream words(text);
        bool first = true;
        for (std::string word; words >> word; first = false) {
            if (!first && line.size() + 1 + word.size() > kWidth) {
                s << line << "\n";
                line = std::string(kColumn, ' ');
                first = true;
            }
            line += (first ? "" : " ") + word;
        }
        s << line << "\n";
    }
    return s.str();
}

std::string commandHelp(const Command& c, const OptionSet& options) {
    std::ostringstream s;
    s << "usage: vkprt " << c.name << (c.positionals.empty() ? "" : " " + c.positionals) << " [options]\n\n";
    s << c.description << "\n";
    for (const Group& g : options.groups()) s << "\n" << g.title << " options:\n" << optionLines(g);
    return s.str();
}

} // namespace vkprt::cli
