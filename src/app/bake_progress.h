// src/app/bake_progress.h: what the bake and render fronts put around transfer::bakeScene: the progress line on
// stderr, and Ctrl-C stopping the bake between two of its submits with the cache file left as it was.
#pragma once

#include <csignal>
#include <cstddef>

#include "app/option_groups.h"
#include "core/error.h"
#include "transfer/bake.h"

namespace vkprt::app {

// While one lives, the first SIGINT sets a flag instead of ending the process; the handler is reset to the
// default as it runs, so a second Ctrl-C ends the process at once. The destructor puts back the handler that was
// there. A SIGINT that was ignored stays ignored (a background job of a non-interactive shell). Not reentrant:
// one at a time.
class InterruptGuard {
public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;
    // Since the last guard was made (it stays set after that guard is gone).
    static bool requested();

private:
    struct sigaction previous_ {};
    bool installed_ = false;
};

// The progress callback of a bake: "\rbake: 42% (1.23 M of 2.93 M vertex samples), 1.85 M rays/s, 12 s left" on
// stderr, at most 4 times a second, the last one ("bake: 100% ..., 3.1 s") ended by a newline; nothing unless
// `mode` says so. Stops the bake (returns false) once InterruptGuard::requested().
class ProgressLine {
public:
    explicit ProgressLine(ProgressMode mode);
    ~ProgressLine(); // ends a line left open
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;
    bool update(const transfer::BakeProgress& progress);

private:
    void print(const transfer::BakeProgress& progress, bool finished);
    void end();
    bool show_ = false, open_ = false;
    double lastSeconds_ = 0.0;
    size_t width_ = 0; // of the line on screen, to blank what a shorter one leaves
};

// transfer::bakeScene with the progress line `mode` asks for and an InterruptGuard around it.
Result<transfer::Baked> bakeWithProgress(vk::Context* ctx, const Scene& scene, transfer::BakeRequest request,
                                         ProgressMode mode);

// Prints a failed bake's one line; returns kExitInterrupted when Ctrl-C stopped it, else kExitUsage.
int bakeError(const Error& e);

// "12 s", "3 min 05 s", "2 h 10 min".
std::string formatDuration(double seconds);

} // namespace vkprt::app
