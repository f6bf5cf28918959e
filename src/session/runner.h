// src/session/runner.h: what `vkprt bench` (session/bench.cpp) and `vkprt view` (viewer/viewer.cpp) share
// around a Session's frames: the frame cap's pacing, the session-time rules, playing a script's events and
// captures, and assembling, writing and printing the report. The loops themselves (the bench's settle and stall
// rules, the viewer's window, input and presenting) stay with their callers.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "session/bench.h"
#include "session/script.h"
#include "session/session.h"

namespace vkprt {

using SteadyClock = std::chrono::steady_clock;

// --frame-cap: frames start at most capHz times a second. Each frame sleeps until its start (due()); the next
// is one period after it, or, when the frame was late, the time it began (started()): a late frame never makes
// the following ones hurry to catch up.
class FramePacer {
public:
    // capHz <= 0: no pacing, wait() returns at once.
    FramePacer(double capHz, SteadyClock::time_point start);

    // Sleeps until due(), then started(now).
    void wait();
    bool capped() const { return period_.count() > 0; }
    SteadyClock::time_point due() const { return next_; }
    // The frame due at due() began at `now` (>= due()): the next is due at max(due() + period, now).
    void started(SteadyClock::time_point now);

private:
    SteadyClock::duration period_{0};
    SteadyClock::time_point next_;
};

// Session time, frame by frame, by one of three rules (tick() once per frame, in order):
//  - a fixed step (> 0): frame k is at exactly k * step, whatever the machine's speed (the bench's and the
//    viewer's --fixed-step);
//  - limited: the clock, but advancing at most kMaxStep a frame, so that a stall (lavapipe compiling shader
//    variants on first use, a loaded machine) never jumps over a script's events and captures out of order;
//    the viewer while it plays a script;
//  - else the clock since the start (the bench's default, and the viewer's without a script).
class SessionClock {
public:
    static constexpr double kMaxStep = 0.1; // seconds, the limited rule's most per frame

    SessionClock(double fixedStep, bool limited, SteadyClock::time_point start);

    // The session time of the next frame, begun at `now`.
    double tick(SteadyClock::time_point now);
    double t() const { return t_; }              // the last tick's; 0 before the first
    uint64_t frames() const { return frames_; }  // ticks so far

private:
    double fixedStep_;
    bool limited_;
    SteadyClock::time_point start_, last_;
    double t_ = 0.0;
    uint64_t frames_ = 0;
};

// The probes a script switches to, loaded up front (a file read mid-session would show as a frame spike);
// errors name the script and the event.
Result<std::map<std::string, Probe>> loadScriptProbes(const Script& script);

// Applies a script's events to a Session frame by frame.
class ScriptDriver {
public:
    ScriptDriver(const Script& script, std::map<std::string, Probe> probes, const Bounds& sceneBounds,
                 std::string captureDir);
    // The actions due by session time t; returns the paths of the captures it requested (none without a
    // capture folder).
    std::vector<std::string> apply(Session& session, double t);
    bool finished(double t) const { return player_.finished(t); }

private:
    ScriptPlayer player_;
    std::map<std::string, Probe> probes_;
    Bounds bounds_;
    std::string captureDir_;
    std::map<int, float> deformStart_;   // event number -> the object's amount when it started
    std::map<int, Camera> cameraStart_;  // event number -> the camera when it started
};

struct RunnerOptions {
    double frameCapHz = 0.0;    // FramePacer
    double fixedStep = 0.0;     // SessionClock: > 0, the fixed step
    bool limitScriptStep = false; // SessionClock's limited rule while a script plays (with the clock)
};

// The frame pacing, the session time and the script of one run over a Session. Per frame, in this order:
//  - pace() (before anything of the frame is timed), then advance(now) gives the frame's session time;
//  - applyScript() makes the script's edits due by then and returns the captures they requested;
//  - then the caller renders the frame at t() (Session::frame).
// The session outlives the runner; the runner owns the driver.
class SessionRunner {
public:
    SessionRunner(Session& session, std::optional<ScriptDriver> driver, const RunnerOptions& options,
                  SteadyClock::time_point start = SteadyClock::now());

    void pace() { pacer_.wait(); }
    double advance(SteadyClock::time_point now) { return clock_.tick(now); }
    std::vector<std::string> applyScript();
    double t() const { return clock_.t(); }
    // A script plays and has ended by t() (its updates may still run).
    bool scriptFinished() const { return driver_ && driver_->finished(clock_.t()); }

private:
    Session& session_;
    std::optional<ScriptDriver> driver_;
    FramePacer pacer_;
    SessionClock clock_;
};

// ---- the report (BenchReport, session/bench.h) ----

// A report of a run of `script` (its name; "" for none) on `scene` (its path and its counts of objects, vertices
// and drawn triangles) on `device`, with `options`.
BenchReport startReport(const Scene& scene, std::string script, std::string device, const BenchOptions& options);
// The session's records into the report: the frames (`earlier`, those taken from it before, then those it still
// holds), its updates and its cost fit; then the frame summaries (summarizeFrames; idle leaves out the first
// warmupFrames).
void collectReport(BenchReport& report, Session& session, std::vector<FrameRecord> earlier, uint32_t warmupFrames);
// reportJson(report), written atomically to `path`.
Status writeReportFile(const std::string& path, const BenchReport& report);
// The two lines "frame time, idle:   median M ms, p95 P ms (N frames)" and "frame time, update: ..." on stdout.
void printFrameTimes(const BenchReport& report);

} // namespace vkprt
