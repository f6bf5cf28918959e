// tests/cpu/chunk_sizer_test.cpp: the offline bake's chunk-size rule (transfer/chunk_sizer.h), on a simulated
// device: the first chunk is small, chunks grow at most 4 times a step, settle near the target, shrink at once
// when the device slows, and an infinite target puts everything in one chunk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "transfer/chunk_sizer.h"

using vkprt::transfer::ChunkSizer;

TEST(ChunkSizer, StartsSmallGrowsAtMostFourTimesAndShrinksAtOnce) {
    ChunkSizer sizer(1.0, 100.0);
    EXPECT_EQ(sizer.budget(), 100.0);
    sizer.measured(100.0, 1e-6); // far under the target: grows by the cap, not by the rate
    EXPECT_EQ(sizer.budget(), 400.0);
    sizer.measured(400.0, 0.0); // too short for the clock: grows by the cap
    EXPECT_EQ(sizer.budget(), 1600.0);
    sizer.measured(1600.0, 0.8); // near the target: the rate times the target
    EXPECT_DOUBLE_EQ(sizer.budget(), 2000.0);
    sizer.measured(2000.0, 4.0); // the device slowed: down to the target at once
    EXPECT_DOUBLE_EQ(sizer.budget(), 500.0);
}

TEST(ChunkSizer, AnInfiniteTargetIsOneChunk) {
    ChunkSizer sizer(std::numeric_limits<double>::infinity(), 100.0);
    EXPECT_TRUE(std::isinf(sizer.budget()));
    sizer.measured(1e12, 1000.0);
    EXPECT_TRUE(std::isinf(sizer.budget()));
}

namespace {
// A device that does `rate` units a second after a fixed cost per submit; work comes in items of one unit.
struct Simulation {
    std::vector<double> seconds; // per chunk
    double total = 0.0;
};

Simulation run(double work, double target, double first, double overhead, double rate, double slowAt = -1.0,
               double slowRate = 0.0) {
    ChunkSizer sizer(target, first);
    Simulation s;
    for (double done = 0.0; done < work;) {
        const double chunk = std::min(work - done, std::max(1.0, std::floor(sizer.budget())));
        const double r = slowAt >= 0.0 && done >= slowAt ? slowRate : rate;
        const double t = overhead + chunk / r;
        sizer.measured(chunk, t);
        s.seconds.push_back(t);
        s.total += t;
        done += chunk;
    }
    return s;
}
} // namespace

// 1,000 s of work at 10 M units a second, 1 ms a submit, aiming at 1 s: about a thousand chunks after a short
// ramp, none over the target by more than the overhead, the overhead under 1% of the total.
TEST(ChunkSizer, SettlesNearTheTarget) {
    const Simulation s = run(1e10, 1.0, 16384.0, 1e-3, 1e7);
    EXPECT_GT(s.seconds.size(), 1000u);
    EXPECT_LT(s.seconds.size(), 1020u);
    EXPECT_LT(s.seconds.front(), 0.01) << "the first chunk is small";
    for (double t : s.seconds) EXPECT_LE(t, 1.0 + 1e-3 + 1e-9);
    size_t settled = 0;
    for (double t : s.seconds) settled += t > 0.9;
    EXPECT_GT(settled, s.seconds.size() - 20) << "all but the ramp and the last chunk near the target";
    EXPECT_LT(s.total, 1000.0 * 1.01);
}

// The device gets 8 times slower half way: one chunk overruns (by at most the slowdown), the next is back on target.
TEST(ChunkSizer, ShrinksWhenTheDeviceSlows) {
    const Simulation s = run(2e9, 1.0, 16384.0, 1e-3, 1e7, 1e9, 1.25e6);
    size_t over = 0;
    for (double t : s.seconds) {
        EXPECT_LE(t, 8.0 + 1e-3 + 1e-9);
        over += t > 1.0 + 1e-3 + 1e-9;
    }
    EXPECT_EQ(over, 1u);
}
