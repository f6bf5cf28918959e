// src/core/log.cpp: writes each message as one line on stderr, prefixed by its level.
#include "core/log.h"

#include <atomic>
#include <cstdint>
#include <mutex>

namespace vkprt::log {
namespace {
std::atomic<Level> gLevel{Level::Warning};
std::mutex gMutex;
} // namespace

Level level() { return gLevel.load(); }
void setLevel(Level l) { gLevel.store(l); }

void write(Level l, std::string_view message) {
    if (l > gLevel.load()) return;
    static constexpr const char* kPrefix[] = {"error", "warning", "info", "debug"};
    const std::string text = printable(message);
    std::lock_guard lock(gMutex);
    std::fprintf(stderr, "vkprt: %s: %s\n", kPrefix[static_cast<int>(l)], text.c_str());
}

void failure(std::string_view message) {
    const std::string text = printable(message);
    std::lock_guard lock(gMutex);
    std::fprintf(stderr, "vkprt: %s\n", text.c_str());
}

std::string printable(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        if (uint8_t(c) < 0x20 || uint8_t(c) == 0x7f) c = '?';
    return out;
}

std::string oneLine(std::string_view text) {
    std::string out;
    for (char c : text) {
        if (c == '\n' || c == '\r' || c == '\t') c = ' ';
        if (c == ' ' && (out.empty() || out.back() == ' ')) continue;
        out += c;
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
}

} // namespace vkprt::log
