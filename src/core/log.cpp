// src/core/log.cpp: writes each message as one line on stderr, prefixed by its level.
#include "core/log.h"

#include <atomic>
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
    std::lock_guard lock(gMutex);
    std::fprintf(stderr, "vkprt: %s: %.*s\n", kPrefix[static_cast<int>(l)], static_cast<int>(message.size()),
                 message.data());
}

} // namespace vkprt::log
