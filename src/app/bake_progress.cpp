// src/app/bake_progress.cpp: the progress line and the SIGINT flag of a bake (bake_progress.h).
#include "app/bake_progress.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>

#include <unistd.h>

#include "app/command_common.h"

namespace vkprt::app {

namespace {
// Written by the signal handler: lock-free, so that the handler may touch it.
std::atomic<bool> gInterrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

void onInterrupt(int) { gInterrupted.store(true); }

std::string millions(double n) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f M", n * 1e-6);
    return text;
}
} // namespace

InterruptGuard::InterruptGuard() {
    gInterrupted.store(false);
    sigaction(SIGINT, nullptr, &previous_);
    if (!(previous_.sa_flags & SA_SIGINFO) && previous_.sa_handler == SIG_IGN) return;
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART | SA_RESETHAND; // SA_RESETHAND: a second Ctrl-C finds the default (ends the process)
    installed_ = sigaction(SIGINT, &action, nullptr) == 0;
}

InterruptGuard::~InterruptGuard() {
    if (installed_) sigaction(SIGINT, &previous_, nullptr);
}

bool InterruptGuard::requested() { return gInterrupted.load(); }

ProgressLine::ProgressLine(ProgressMode mode)
    : show_(mode == ProgressMode::Always || (mode == ProgressMode::Auto && isatty(fileno(stderr)))) {}

ProgressLine::~ProgressLine() { end(); }

bool ProgressLine::update(const transfer::BakeProgress& p) {
    const bool finished = p.doneVertexSamples >= p.totalVertexSamples;
    if (!finished && InterruptGuard::requested()) {
        end();
        return false;
    }
    if (!show_) return true;
    // The first report at once, then at most every 0.25 s; a restarted bake (lavapipe's loop budget) starts over.
    if (finished || !open_ || p.seconds >= lastSeconds_ + 0.25 || p.seconds < lastSeconds_) {
        print(p, finished);
        lastSeconds_ = p.seconds;
    }
    if (finished) end();
    return true;
}

void ProgressLine::print(const transfer::BakeProgress& p, bool finished) {
    const double done = double(p.doneVertexSamples), total = double(p.totalVertexSamples);
    const double seconds = std::max(p.seconds, 1e-9);
    std::string line = "bake: " + std::to_string(int(std::floor(done / std::max(total, 1.0) * 100.0))) + "% (";
    line += finished ? millions(total) : millions(done) + " of " + millions(total);
    line += " vertex samples), " + millions(double(p.raysTraced) / seconds) + " rays/s, ";
    if (finished) line += formatDuration(p.seconds);
    else if (done > 0) line += formatDuration((total - done) * p.seconds / done) + " left";
    else line += "starting";
    const size_t width = line.size();
    if (width < width_) line.append(width_ - width, ' ');
    width_ = width;
    std::fprintf(stderr, "\r%s", line.c_str());
    std::fflush(stderr);
    open_ = true;
}

void ProgressLine::end() {
    if (!open_) return;
    std::fputc('\n', stderr);
    std::fflush(stderr);
    open_ = false;
    width_ = 0;
}

Result<transfer::Baked> bakeWithProgress(vk::Context* ctx, const Scene& scene, transfer::BakeRequest request,
                                         ProgressMode mode) {
    InterruptGuard guard;
    ProgressLine line(mode);
    request.progress = [&line](const transfer::BakeProgress& p) { return line.update(p); };
    return transfer::bakeScene(ctx, scene, request);
}

int bakeError(const Error& e) {
    int status = userError(e);
    return InterruptGuard::requested() ? kExitInterrupted : status;
}

std::string formatDuration(double seconds) {
    char text[32];
    const long s = std::lround(std::max(seconds, 0.0));
    if (seconds < 10.0) std::snprintf(text, sizeof text, "%.1f s", std::max(seconds, 0.0));
    else if (s < 60) std::snprintf(text, sizeof text, "%ld s", s);
    else if (s < 3600) std::snprintf(text, sizeof text, "%ld min %02ld s", s / 60, s % 60);
    else std::snprintf(text, sizeof text, "%ld h %02ld min", s / 3600, s / 60 % 60);
    return text;
}

} // namespace vkprt::app
