// src/app/cli.cpp: argument parsing and help text from the command declarations.
#include "app/cli.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace vkprt::cli {

const std::vector<Option>& commonOptions() {
    static const std::vector<Option> options = {
        {"--device", "INDEX|NAME", "Vulkan device: an index from `vkprt devices` or part of its name", "best: discrete GPU, then integrated, then CPU"},
        {"--validate", "", "enable VK_LAYER_KHRONOS_validation and report every message", ""},
        {"--verbose", "", "print progress and device information", ""},
        {"--help", "", "show this help", ""},
    };
    return options;
}

namespace {
const Option* findOption(const Command& c, const std::string& name) {
    for (const Option& o : c.options)
        if (o.name == name) return &o;
    for (const Option& o : commonOptions())
        if (o.name == name) return &o;
    return nullptr;
}
} // namespace

std::string Args::get(const std::string& option, const std::string& fallback) const {
    auto it = values.find(option);
    return it == values.end() ? fallback : it->second;
}

Result<long> Args::getInt(const std::string& option, long fallback, long min, long max) const {
    if (!has(option)) return fallback;
    const std::string& text = values.at(option);
    errno = 0;
    char* end = nullptr;
    long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno == ERANGE)
        return Error{option + ": '" + text + "' is not a whole number"};
    if (v < min || v > max)
        return Error{option + ": " + text + " is out of range (" + std::to_string(min) + " to " + std::to_string(max) + ")"};
    return v;
}

Result<double> Args::getFloat(const std::string& option, double fallback, double min, double max) const {
    if (!has(option)) return fallback;
    const std::string& text = values.at(option);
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

Result<Args> parse(const Command& command, std::span<const std::string> args) {
    Args out;
    const std::string hint = " (see `vkprt " + command.name + " --help`)";
    for (size_t i = 0; i < args.size(); ++i) {
        std::string a = args[i];
        if (a == "-h" || a == "--help") {
            out.help = true;
            continue;
        }
        if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
            std::string value;
            bool inlineValue = false;
            if (size_t eq = a.find('='); eq != std::string::npos) {
                value = a.substr(eq + 1);
                a = a.substr(0, eq);
                inlineValue = true;
            }
            const Option* o = findOption(command, a);
            if (!o) return Error{"unknown option " + a + hint};
            if (o->valueName.empty()) {
                if (inlineValue) return Error{a + " takes no value" + hint};
                out.values[a] = "";
                continue;
            }
            if (!inlineValue) {
                if (i + 1 >= args.size()) return Error{a + " needs a value (" + o->valueName + ")" + hint};
                value = args[++i];
            }
            out.values[a] = value;
            continue;
        }
        out.positional.push_back(a);
    }
    if (out.help) return out;
    if (out.positional.size() < command.minPositionals)
        return Error{"missing " + command.positionals + hint};
    if (out.positional.size() > command.maxPositionals)
        return Error{"unexpected argument '" + out.positional[command.maxPositionals] + "'" + hint};
    return out;
}

namespace {
void appendOptions(std::ostringstream& s, const std::vector<Option>& options) {
    for (const Option& o : options) {
        std::string left = "  " + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
        s << left;
        s << std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') << o.help;
        if (!o.defaultValue.empty()) s << " (default: " << o.defaultValue << ")";
        s << "\n";
    }
}
} // namespace

std::string commandHelp(const Command& c) {
    std::ostringstream s;
    s << "usage: vkprt " << c.name << (c.positionals.empty() ? "" : " " + c.positionals) << " [options]\n\n";
    s << c.description << "\n\noptions:\n";
    appendOptions(s, c.options);
    s << "\ncommon options:\n";
    appendOptions(s, commonOptions());
    return s.str();
}

} // namespace vkprt::cli
