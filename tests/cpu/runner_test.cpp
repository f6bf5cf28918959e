// tests/cpu/runner_test.cpp: src/session/runner.h's rules that need no device, on injected time points (nothing
// here reads or waits on the clock): SessionClock's three rules (a fixed step puts frame k at exactly k * step;
// the limited clock follows the clock's intervals but never advances more than kMaxStep a frame; the plain one is
// the time since the start) and FramePacer's next start (one period after the last, or the late frame's start).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include "session/runner.h"

using namespace vkprt;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;

namespace {

const SteadyClock::time_point kStart = SteadyClock::time_point(std::chrono::hours(100000)); // some 11 years on

// Frame intervals from 1 ms to 0.4 s, from a fixed LCG (some over SessionClock::kMaxStep, most under).
std::vector<nanoseconds> unevenIntervals(size_t count) {
    std::vector<nanoseconds> out;
    uint32_t state = 12345;
    for (size_t i = 0; i < count; ++i) {
        state = state * 1664525u + 1013904223u;
        out.push_back(milliseconds(1 + (state >> 8) % 400));
    }
    return out;
}

double seconds(nanoseconds d) { return std::chrono::duration<double>(d).count(); }

} // namespace

TEST(SessionClock, FixedStepPutsFrameKAtKSteps) {
    const double step = 0.016666;
    SessionClock clock(step, /*limited=*/true, kStart); // a fixed step wins over the limit
    SteadyClock::time_point now = kStart;
    const std::vector<nanoseconds> intervals = unevenIntervals(500);
    for (size_t k = 0; k < intervals.size(); ++k) {
        EXPECT_EQ(clock.tick(now), double(k) * step) << "frame " << k; // exactly, not a running sum
        EXPECT_EQ(clock.t(), double(k) * step);
        EXPECT_EQ(clock.frames(), k + 1);
        now += intervals[k];
    }
}

TEST(SessionClock, LimitedNeverAdvancesMoreThanMaxStepAFrame) {
    SessionClock clock(0.0, /*limited=*/true, kStart);
    EXPECT_EQ(clock.t(), 0.0);
    // A hand-made run: 50 ms, a 3 s stall, 20 ms.
    EXPECT_NEAR(clock.tick(kStart + milliseconds(50)), 0.05, 1e-12);
    EXPECT_NEAR(clock.tick(kStart + milliseconds(3050)), 0.15, 1e-12) << "the stall counts as kMaxStep";
    EXPECT_NEAR(clock.tick(kStart + milliseconds(3070)), 0.17, 1e-12);

    SessionClock uneven(0.0, true, kStart);
    SteadyClock::time_point now = kStart;
    double previous = 0.0, expected = 0.0;
    bool sawLimit = false, sawClock = false;
    for (nanoseconds dt : unevenIntervals(1000)) {
        now += dt;
        const double t = uneven.tick(now);
        const double step = t - previous;
        EXPECT_LE(step, SessionClock::kMaxStep + 1e-12);
        EXPECT_GE(step, 0.0);
        EXPECT_NEAR(step, std::min(seconds(dt), SessionClock::kMaxStep), 1e-9);
        sawLimit = sawLimit || seconds(dt) > SessionClock::kMaxStep;
        sawClock = sawClock || seconds(dt) < SessionClock::kMaxStep;
        expected += std::min(seconds(dt), SessionClock::kMaxStep);
        previous = t;
    }
    EXPECT_TRUE(sawLimit && sawClock) << "the intervals cover both sides of the limit";
    EXPECT_NEAR(previous, expected, 1e-9);
    EXPECT_LT(previous, seconds(now - kStart)) << "the limited clock fell behind the stalls";
}

TEST(SessionClock, UnlimitedIsTheTimeSinceTheStart) {
    SessionClock clock(0.0, /*limited=*/false, kStart);
    SteadyClock::time_point now = kStart;
    for (nanoseconds dt : unevenIntervals(200)) {
        now += dt;
        EXPECT_DOUBLE_EQ(clock.tick(now), seconds(now - kStart));
    }
    EXPECT_EQ(clock.frames(), 200u);
}

TEST(FramePacer, NextStartIsOnePeriodOnOrTheLateFramesStart) {
    FramePacer pacer(100.0, kStart); // 10 ms
    ASSERT_TRUE(pacer.capped());
    EXPECT_EQ(pacer.due(), kStart) << "the first frame starts at once";
    pacer.started(kStart + milliseconds(1)); // woken a little after its start: the grid holds
    EXPECT_EQ(pacer.due(), kStart + milliseconds(10));
    pacer.started(kStart + milliseconds(10)); // on time
    EXPECT_EQ(pacer.due(), kStart + milliseconds(20));
    pacer.started(kStart + milliseconds(55)); // late by 35 ms: the next frame is due at once, no catching up
    EXPECT_EQ(pacer.due(), kStart + milliseconds(55));
    pacer.started(kStart + milliseconds(55));
    EXPECT_EQ(pacer.due(), kStart + milliseconds(65)) << "one period after the late frame";

    FramePacer sixty(60.0, kStart);
    sixty.started(kStart);
    EXPECT_EQ(sixty.due(), kStart + nanoseconds(16666666)) << "1/60 s in whole clock ticks";
}

TEST(FramePacer, ZeroCapDoesNotPace) {
    FramePacer pacer(0.0, kStart);
    EXPECT_FALSE(pacer.capped());
    pacer.wait(); // returns at once: an uncapped pacer never sleeps (kStart lies far in the future)
    EXPECT_EQ(pacer.due(), kStart);
}
