// tests/cpu/update_planner_test.cpp: src/session/update_planner.h: makeChunks, UpdatePlanner's steps (coarse,
// then doubling, capped by maxStep and the samples left; box mode: then the rest), its order (coarse steps by wait, priority, index;
// refinement by fewest samples, priority), budgets, the merging of trace modes and boxes, and that any run
// of invalidations ends with every chunk at exactly its full count in contiguous ranges from 0; and
// CostModel's fit (prior, recovery of known linear costs, samplesFor, tracking a change of speed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "session/update_planner.h"

using namespace vkprt;

namespace {

// `count` chunks of `vertices` vertices each, one object per chunk.
std::vector<Chunk> uniformChunks(uint32_t count, uint32_t vertices = TRANSFER_THREADS) {
    std::vector<Chunk> out;
    for (uint32_t i = 0; i < count; ++i) out.push_back({i, i * vertices, vertices});
    return out;
}

Bounds box(glm::vec3 min, glm::vec3 max) {
    Bounds b;
    b.extend(min);
    b.extend(max);
    return b;
}

std::vector<std::pair<uint32_t, uint32_t>> ranges(const std::vector<gpu::TransferJob>& jobs) {
    std::vector<std::pair<uint32_t, uint32_t>> out;
    for (const gpu::TransferJob& j : jobs) out.emplace_back(j.firstSample, j.sampleEnd);
    return out;
}

// Plans one job per frame for a single chunk until it completes; returns the sample ranges.
std::vector<std::pair<uint32_t, uint32_t>> stepsOfOneChunk(const UpdatePlanner::Settings& settings,
                                                            uint32_t mode = TRANSFER_TRACE_ALL,
                                                            float boxRaysBound = 1.0f) {
    UpdatePlanner p(uniformChunks(1), settings);
    Bounds box;
    box.extend(glm::vec3(0.0f));
    box.extend(glm::vec3(1.0f));
    p.invalidate(0, mode, box, box);
    p.setBoxRaysBound(0, boxRaysBound);
    std::vector<std::pair<uint32_t, uint32_t>> out;
    for (uint64_t frame = 1; !p.complete() && frame < 1000; ++frame) {
        std::vector<gpu::TransferJob> jobs = p.plan(std::numeric_limits<uint64_t>::max(), frame);
        EXPECT_EQ(jobs.size(), 1u) << "frame " << frame;
        for (auto r : ranges(jobs)) out.push_back(r);
    }
    return out;
}

} // namespace

// ---- makeChunks -----------------------------------------------------------------------------------------

TEST(PlannerTest, MakeChunksSplitsEachObjectIntoRunsOf64) {
    const std::vector<std::pair<uint32_t, uint32_t>> objects = {{0, 130}, {130, 0}, {130, 64}, {194, 1}};
    const std::vector<Chunk> c = makeChunks(objects);
    ASSERT_EQ(c.size(), 5u);
    const uint32_t expected[5][3] = {{0, 0, 64}, {0, 64, 64}, {0, 128, 2}, {2, 130, 64}, {3, 194, 1}};
    for (size_t i = 0; i < c.size(); ++i) {
        EXPECT_EQ(c[i].object, expected[i][0]) << "chunk " << i;
        EXPECT_EQ(c[i].firstVertex, expected[i][1]) << "chunk " << i;
        EXPECT_EQ(c[i].vertexCount, expected[i][2]) << "chunk " << i;
    }
    EXPECT_TRUE(makeChunks({}).empty());
}

// ---- steps ----------------------------------------------------------------------------------------------

TEST(PlannerTest, StartsCompleteAndPlansNothing) {
    UpdatePlanner p(uniformChunks(3), {});
    EXPECT_TRUE(p.complete());
    EXPECT_EQ(p.incompleteChunks(), 0u);
    EXPECT_EQ(p.remainingSamples(), 0u);
    for (uint32_t i = 0; i < 3; ++i) EXPECT_EQ(p.nextSample(i), 1024u);
    std::vector<uint32_t> chunks = {7};
    EXPECT_TRUE(p.plan(1u << 30, 1, &chunks).empty());
    EXPECT_TRUE(chunks.empty()) << "chunksOut is cleared";
}

TEST(PlannerTest, StepsAreCoarseThenDoublingCappedByMaxStepAndTheRest) {
    using R = std::vector<std::pair<uint32_t, uint32_t>>;
    EXPECT_EQ(stepsOfOneChunk({400, 64, 1000}), (R{{0, 64}, {64, 128}, {128, 256}, {256, 400}}));
    EXPECT_EQ(stepsOfOneChunk({1000, 64, 256}),
              (R{{0, 64}, {64, 128}, {128, 256}, {256, 512}, {512, 768}, {768, 1000}}));
    // A coarse step larger than the cap is cut to it; one larger than the count, to the count.
    EXPECT_EQ(stepsOfOneChunk({300, 128, 100}), (R{{0, 100}, {100, 200}, {200, 300}}));
    EXPECT_EQ(stepsOfOneChunk({48, 64, 256}), (R{{0, 48}}));
    EXPECT_EQ(stepsOfOneChunk({400, 64, 1000}, TRANSFER_TRACE_UNLESS_SELF), (R{{0, 64}, {64, 128}, {128, 256}, {256, 400}}));
}

// A box-mode chunk (its sums keep every sample's old answer: its steps cost little, their showing does not) takes
// the rest after its coarse step, in steps of at most maxStep.
TEST(PlannerTest, BoxModeStepsAreCoarseThenTheRest) {
    using R = std::vector<std::pair<uint32_t, uint32_t>>;
    EXPECT_EQ(stepsOfOneChunk({400, 64, 1000}, TRANSFER_TRACE_BOX), (R{{0, 64}, {64, 400}}));
    EXPECT_EQ(stepsOfOneChunk({400, 64, 256}, TRANSFER_TRACE_BOX), (R{{0, 64}, {64, 320}, {320, 400}}));
    EXPECT_EQ(stepsOfOneChunk({48, 64, 256}, TRANSFER_TRACE_BOX), (R{{0, 48}}));
}

// A box-mode chunk whose boxes few of its rays can reach (the bound from boxRaysPerSampleBound) takes every
// sample in one step, up to the samples that keep its rays within a maxStep job that traces every ray above the
// horizon (maxStep / 2 a vertex): one show per vertex. With a high bound it steps as above.
TEST(PlannerTest, BoxModeChunksThatTraceLittleTakeEverySampleAtOnce) {
    using R = std::vector<std::pair<uint32_t, uint32_t>>;
    EXPECT_EQ(boxStepLimit(0.05f, 256, 400), 400u);   // 0.5 * 256 / 0.05 = 2560, cut to the count
    EXPECT_EQ(boxStepLimit(0.2f, 256, 4096), 640u);   // 128 / 0.2
    EXPECT_EQ(boxStepLimit(0.6f, 256, 4096), 256u);   // never below maxStep
    EXPECT_EQ(boxStepLimit(0.0f, 256, 4096), 4096u);  // no ray at all
    EXPECT_EQ(boxStepLimit(0.6f, 256, 100), 100u);
    EXPECT_EQ(stepsOfOneChunk({400, 64, 256}, TRANSFER_TRACE_BOX, 0.05f), (R{{0, 400}}));
    EXPECT_EQ(stepsOfOneChunk({1600, 64, 256}, TRANSFER_TRACE_BOX, 0.2f), (R{{0, 640}, {640, 1280}, {1280, 1600}}));
    EXPECT_EQ(stepsOfOneChunk({400, 64, 256}, TRANSFER_TRACE_BOX, 0.6f), (R{{0, 64}, {64, 320}, {320, 400}}));
    // the other modes ignore the bound
    EXPECT_EQ(stepsOfOneChunk({400, 64, 1000}, TRANSFER_TRACE_UNLESS_SELF, 0.0f), (R{{0, 64}, {64, 128}, {128, 256}, {256, 400}}));
    // the limit follows maxStep (lavapipe's loop budget halving it)
    UpdatePlanner p(uniformChunks(1), {1600, 64, 256});
    p.invalidate(0, TRANSFER_TRACE_BOX, box({0, 0, 0}, {1, 1, 1}), box({0, 1, 0}, {1, 2, 1}));
    p.setBoxRaysBound(0, 0.2f);
    EXPECT_EQ(p.boxStep(0), 640u);
    p.setMaxStep(128);
    EXPECT_EQ(p.boxStep(0), 320u);
    EXPECT_EQ(ranges(p.plan(1u << 30, 1)), (R{{0, 320}}));
}

TEST(PlannerTest, SetMaxStepCapsTheFollowingSteps) {
    UpdatePlanner p(uniformChunks(1), {1024, 64, 256});
    p.invalidate(0);
    EXPECT_EQ(ranges(p.plan(1u << 30, 1)), (std::vector<std::pair<uint32_t, uint32_t>>{{0, 64}}));
    p.setMaxStep(16);
    EXPECT_EQ(ranges(p.plan(1u << 30, 2)), (std::vector<std::pair<uint32_t, uint32_t>>{{64, 80}}));
    EXPECT_EQ(p.settings().maxStep, 16u);
}

TEST(PlannerTest, JobsCarryTheChunksVerticesAndCountsGoDown) {
    const std::vector<std::pair<uint32_t, uint32_t>> objects = {{0, 70}, {70, 5}};
    UpdatePlanner p(makeChunks(objects), {128, 64, 256});
    ASSERT_EQ(p.size(), 3u);
    p.invalidate(1);
    p.invalidate(2);
    EXPECT_FALSE(p.complete());
    EXPECT_TRUE(p.complete(0));
    EXPECT_FALSE(p.complete(1));
    EXPECT_EQ(p.incompleteChunks(), 2u);
    EXPECT_EQ(p.remainingSamples(), (6u + 5u) * 128u);
    std::vector<uint32_t> chunks;
    std::vector<gpu::TransferJob> jobs = p.plan(1u << 30, 1, &chunks);
    ASSERT_EQ(jobs.size(), 2u);
    EXPECT_EQ(chunks, (std::vector<uint32_t>{1, 2}));
    EXPECT_EQ(jobs[0].firstVertex, 64u);
    EXPECT_EQ(jobs[0].vertexCount, 6u);
    EXPECT_EQ(jobs[1].firstVertex, 70u);
    EXPECT_EQ(jobs[1].vertexCount, 5u);
    EXPECT_EQ(jobs[0].mode, TRANSFER_TRACE_ALL);
    EXPECT_EQ(p.remainingSamples(), (6u + 5u) * 64u);
    p.plan(1u << 30, 2);
    EXPECT_TRUE(p.complete());
    EXPECT_EQ(p.remainingSamples(), 0u);
}

// ---- budget and order -----------------------------------------------------------------------------------

TEST(PlannerTest, BudgetTakesJobsWhileTheyFitAndAlwaysAtLeastOne) {
    const uint64_t coarse = 64 * 64; // a full chunk's coarse step
    for (auto [budget, expected] : {std::pair<uint64_t, size_t>{0, 1}, {1, 1}, {2 * coarse - 1, 1},
                                    {2 * coarse, 2}, {3 * coarse, 3}, {100 * coarse, 5}}) {
        UpdatePlanner p(uniformChunks(5), {});
        for (uint32_t i = 0; i < 5; ++i) p.invalidate(i);
        std::vector<gpu::TransferJob> jobs = p.plan(budget, 1);
        EXPECT_EQ(jobs.size(), expected) << "budget " << budget;
        // the one job of a budget too small for a coarse step is shrunk to whole 8-sample steps that fit
        const uint32_t first = jobs[0].sampleEnd - jobs[0].firstSample;
        EXPECT_EQ(first, budget < coarse ? 8u : 64u) << "budget " << budget;
    }
    UpdatePlanner p(uniformChunks(1), {});
    p.invalidate(0);
    EXPECT_EQ(p.plan(64 * 8 * 5 + 100, 1)[0].sampleEnd, 40u) << "5 whole 8-sample steps fit";
    EXPECT_EQ(p.plan(0, 2)[0].firstSample, 40u) << "and the chunk goes on from there";
}

// With no budget each frame's one job is 8 samples, and it stays on the same chunk until that chunk has its
// coarse count (so its first estimate can be shown soon), then goes on to the next; then doubling as usual.
TEST(PlannerTest, ShrunkJobsFinishOneChunksCoarseStepBeforeTheNext) {
    UpdatePlanner p(uniformChunks(2), {});
    p.invalidate(0);
    p.invalidate(1);
    p.setPriority(1, 1.0f); // chunk 1 first
    std::vector<std::pair<uint32_t, uint32_t>> seen; // (chunk, samples after the job)
    for (uint64_t frame = 1; frame <= 17; ++frame) {
        std::vector<uint32_t> chunks;
        std::vector<gpu::TransferJob> jobs = p.plan(0, frame, &chunks);
        ASSERT_EQ(jobs.size(), 1u);
        EXPECT_EQ(jobs[0].sampleEnd - jobs[0].firstSample, 8u);
        seen.push_back({chunks[0], jobs[0].sampleEnd});
    }
    for (int k = 0; k < 8; ++k) EXPECT_EQ(seen[k], std::make_pair(1u, 8u * (k + 1))) << k;
    for (int k = 8; k < 16; ++k) EXPECT_EQ(seen[k], std::make_pair(0u, 8u * (k - 7))) << k;
    EXPECT_EQ(seen[16], std::make_pair(1u, 72u)) << "then refinement, fewest samples first";
    EXPECT_EQ(p.plan(1u << 30, 18)[0].sampleEnd, 128u) << "a full step from 64 doubles as before";
}

TEST(PlannerTest, AChunkGetsAtMostOneJobPerFrame) {
    UpdatePlanner p(uniformChunks(2), {});
    p.invalidate(0);
    p.invalidate(1);
    for (uint64_t frame = 1; !p.complete(); ++frame) {
        std::vector<uint32_t> chunks;
        p.plan(std::numeric_limits<uint64_t>::max(), frame, &chunks);
        EXPECT_LE(chunks.size(), 2u);
        if (chunks.size() == 2) EXPECT_NE(chunks[0], chunks[1]);
        ASSERT_LT(frame, 100u);
    }
}

TEST(PlannerTest, CoarseStepsGoByPriorityThenIndex) {
    UpdatePlanner p(uniformChunks(4), {});
    const float priority[4] = {1.0f, 3.0f, 3.0f, 2.0f};
    for (uint32_t i = 0; i < 4; ++i) {
        p.invalidate(i);
        p.setPriority(i, priority[i]);
    }
    std::vector<uint32_t> order;
    for (uint64_t frame = 1; frame <= 4; ++frame) {
        std::vector<uint32_t> chunks;
        p.plan(64 * 64, frame, &chunks); // one full coarse step per frame
        ASSERT_EQ(chunks.size(), 1u);
        order.push_back(chunks[0]);
    }
    EXPECT_EQ(order, (std::vector<uint32_t>{1, 2, 3, 0}));
}

// A drag invalidates everything every frame: the chunks that waited longest get the coarse steps, so each
// one is reached in turn whatever the priorities.
TEST(PlannerTest, RepeatedInvalidationsReachEveryChunkInTurn) {
    UpdatePlanner p(uniformChunks(4), {});
    std::vector<uint32_t> order;
    for (uint64_t frame = 1; frame <= 8; ++frame) {
        for (uint32_t i = 0; i < 4; ++i) {
            p.invalidate(i, TRANSFER_TRACE_BOX, box({0, 0, 0}, {1, 1, 1}), box({0, 1, 0}, {1, 2, 1}));
            p.setPriority(i, i == 3 ? 10.0f : 1.0f); // chunk 3 is always nearest
        }
        std::vector<uint32_t> chunks;
        p.plan(2 * 64 * 64, frame, &chunks); // two coarse steps a frame
        ASSERT_EQ(chunks.size(), 2u) << "frame " << frame;
        order.insert(order.end(), chunks.begin(), chunks.end());
    }
    EXPECT_EQ(order, (std::vector<uint32_t>{3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2}));
}

TEST(PlannerTest, CoarseStepsComeBeforeRefinementAndRefinementTakesTheFewestSamplesFirst) {
    UpdatePlanner p(uniformChunks(4), {});
    for (uint32_t i = 0; i < 3; ++i) p.invalidate(i);
    p.setPriority(0, 1.0f);
    p.setPriority(1, 2.0f);
    p.setPriority(2, 5.0f);
    EXPECT_EQ(p.plan(1u << 30, 1).size(), 3u); // all three at 64
    auto next = [&](uint64_t budget, uint64_t frame) {
        std::vector<uint32_t> chunks;
        p.plan(budget, frame, &chunks);
        return chunks;
    };
    const uint64_t one = 64 * 64;
    EXPECT_EQ(next(one, 2), (std::vector<uint32_t>{2})); // all at 64: the highest priority
    EXPECT_EQ(next(one, 3), (std::vector<uint32_t>{1})); // 0 and 1 at 64 before 2 at 128
    EXPECT_EQ(next(one, 4), (std::vector<uint32_t>{0}));
    EXPECT_EQ(p.nextSample(0), 128u);
    // A new coarse step comes first even at the lowest priority; then the refinement, fewest samples first.
    p.invalidate(3);
    p.setPriority(3, 0.0f);
    EXPECT_EQ(next(one + 2 * one, 5), (std::vector<uint32_t>{3, 2})); // 2's 128-sample step costs two
    EXPECT_EQ(next(one, 6), (std::vector<uint32_t>{3}));              // at 64, fewer than the others' 128
    EXPECT_EQ(next(one, 7), (std::vector<uint32_t>{1}));              // 0, 1 and 3 at 128, 1 first
}

// Random invalidations and budgets: every job continues its chunk where the last one ended (0 after an
// invalidation), stays within maxStep, and every chunk ends at exactly `samples`; plans are deterministic.
TEST(PlannerTest, AnyRunEndsWithEveryChunkCompleteInContiguousRanges) {
    const std::vector<std::pair<uint32_t, uint32_t>> objects = {{0, 200}, {200, 3}, {203, 64}, {267, 65}};
    const UpdatePlanner::Settings settings{1000, 48, 200};
    auto run = [&](std::vector<std::vector<gpu::TransferJob>>* log) {
        UpdatePlanner p(makeChunks(objects), settings);
        std::mt19937 rng(42);
        std::vector<uint32_t> expectedNext(p.size(), settings.samples);
        uint64_t frame = 1;
        for (; frame < 10000 && (frame < 60 || !p.complete()); ++frame) {
            if (frame < 60) {
                for (uint32_t i = 0; i < p.size(); ++i) {
                    if (rng() % 4 != 0) continue;
                    const uint32_t mode = rng() % 3;
                    const float x = float(rng() % 10);
                    p.invalidate(i, mode, box({x, 0, 0}, {x + 1, 1, 1}), box({x, 1, 0}, {x + 1, 2, 1}));
                    p.setPriority(i, float(rng() % 5));
                    expectedNext[i] = 0;
                }
            }
            uint32_t incomplete = 0;
            for (uint32_t i = 0; i < p.size(); ++i) incomplete += expectedNext[i] < settings.samples;
            EXPECT_EQ(p.incompleteChunks(), incomplete);
            const uint64_t remaining = p.remainingSamples();
            const uint64_t budget = rng() % 3 == 0 ? 0 : rng() % 60000;
            std::vector<uint32_t> chunks;
            std::vector<gpu::TransferJob> jobs = p.plan(budget, frame, &chunks);
            if (log) log->push_back(jobs);
            EXPECT_EQ(jobs.empty(), incomplete == 0) << "frame " << frame;
            ASSERT_EQ(jobs.size(), chunks.size());
            uint64_t cost = 0;
            std::vector<int> seen(p.size(), 0);
            for (size_t k = 0; k < jobs.size(); ++k) {
                const gpu::TransferJob& j = jobs[k];
                const uint32_t c = chunks[k];
                ASSERT_LT(c, p.size());
                EXPECT_EQ(seen[c]++, 0) << "chunk " << c << " twice in frame " << frame;
                EXPECT_EQ(j.firstVertex, p.chunk(c).firstVertex);
                EXPECT_EQ(j.vertexCount, p.chunk(c).vertexCount);
                EXPECT_EQ(j.firstSample, expectedNext[c]) << "chunk " << c << " frame " << frame;
                EXPECT_GT(j.sampleEnd, j.firstSample);
                EXPECT_LE(j.sampleEnd - j.firstSample, settings.maxStep);
                EXPECT_LE(j.sampleEnd, settings.samples);
                EXPECT_EQ(j.mode, p.mode(c));
                expectedNext[c] = j.sampleEnd;
                cost += uint64_t(j.vertexCount) * (j.sampleEnd - j.firstSample);
            }
            if (jobs.size() > 1) EXPECT_LE(cost, budget);
            if (jobs.size() == 1 && cost > budget)
                EXPECT_LE(jobs[0].sampleEnd - jobs[0].firstSample, UpdatePlanner::kMinStepSamples)
                    << "an overfull frame's job is the smallest step";
            EXPECT_EQ(p.remainingSamples(), remaining - cost);
        }
        EXPECT_TRUE(p.complete());
        EXPECT_LT(frame, 10000u);
        for (uint32_t i = 0; i < p.size(); ++i) {
            EXPECT_EQ(expectedNext[i], settings.samples) << "chunk " << i;
            EXPECT_EQ(p.nextSample(i), settings.samples) << "chunk " << i;
        }
    };
    std::vector<std::vector<gpu::TransferJob>> a, b;
    run(&a);
    run(&b);
    ASSERT_EQ(a.size(), b.size());
    for (size_t f = 0; f < a.size(); ++f) {
        ASSERT_EQ(a[f].size(), b[f].size()) << "frame " << f + 1;
        for (size_t k = 0; k < a[f].size(); ++k) {
            EXPECT_EQ(a[f][k].firstVertex, b[f][k].firstVertex);
            EXPECT_EQ(a[f][k].firstSample, b[f][k].firstSample);
            EXPECT_EQ(a[f][k].sampleEnd, b[f][k].sampleEnd);
            EXPECT_EQ(a[f][k].mode, b[f][k].mode);
        }
    }
}

// A fixed sample budget B (SessionOptions::samplesPerFrame) makes an update's frame count a function of its
// work: each frame plans at most B samples, and more than B minus the largest job J unless every incomplete
// chunk got its one job of the frame, which happens at most once per step of a chunk; so an update of S
// samples takes between S / B and S / (B - J + 1) + steps frames, whatever the chunks and settings.
TEST(PlannerTest, AFixedSampleBudgetTakesTheFramesItsWorkSays) {
    const std::vector<std::vector<std::pair<uint32_t, uint32_t>>> layouts = {
        {{0, 10450}}, {{0, 200}, {200, 3}, {203, 64}, {267, 65}}, {{0, 1520}, {1520, 1520}, {3040, 4784}, {7824, 24}}};
    const UpdatePlanner::Settings settings[] = {{128, 32, 128}, {400, 64, 256}, {64, 64, 64}, {192, 32, 64}};
    for (const auto& objects : layouts)
        for (const UpdatePlanner::Settings& st : settings)
            for (uint64_t budget : {uint64_t(1) << 15, uint64_t(1) << 16, uint64_t(100000)}) {
                UpdatePlanner p(makeChunks(objects), st);
                for (uint32_t i = 0; i < p.size(); ++i) p.invalidate(i);
                const uint64_t work = p.remainingSamples();
                uint32_t steps = 0, largest = 0;
                for (uint32_t at = 0; at < st.samples; ++steps) {
                    const uint32_t n = std::min({at == 0 ? st.coarseSamples : std::max(st.coarseSamples, at),
                                                 st.samples - at, st.maxStep});
                    largest = std::max(largest, n);
                    at += n;
                }
                const uint64_t job = uint64_t(TRANSFER_THREADS) * largest;
                ASSERT_GT(budget, job);
                uint64_t frames = 0, planned = 0;
                for (; !p.complete() && frames < 100000; ++frames) {
                    const uint32_t incomplete = p.incompleteChunks();
                    std::vector<gpu::TransferJob> jobs = p.plan(budget, frames + 1);
                    uint64_t samples = 0;
                    for (const gpu::TransferJob& j : jobs) samples += uint64_t(j.vertexCount) * (j.sampleEnd - j.firstSample);
                    EXPECT_LE(samples, budget);
                    if (jobs.size() < incomplete) EXPECT_GT(samples, budget - job) << "a frame left a job's room";
                    planned += samples;
                }
                EXPECT_EQ(planned, work);
                EXPECT_GE(frames, (work + budget - 1) / budget);
                EXPECT_LE(frames, work / (budget - job + 1) + steps)
                    << work << " samples, budget " << budget << ", " << steps << " steps";
            }
}

// ---- trace modes and boxes ------------------------------------------------------------------------------

TEST(PlannerTest, BoxInvalidationsUnionTheOldAndTheNewBoxesSeparately) {
    UpdatePlanner p(uniformChunks(1), {});
    p.invalidate(0, TRANSFER_TRACE_BOX, box({0, 0, 0}, {1, 1, 1}), box({5, 0, 0}, {6, 1, 1}));
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_BOX);
    p.plan(1u << 30, 1); // partway: later invalidations still merge
    EXPECT_EQ(p.nextSample(0), 64u);
    p.invalidate(0, TRANSFER_TRACE_BOX, box({-1, 2, 0}, {0, 3, 1}), box({5, -2, 3}, {7, -1, 4}));
    EXPECT_EQ(p.nextSample(0), 0u);
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_BOX);
    EXPECT_EQ(p.oldBox(0).min, glm::vec3(-1, 0, 0));
    EXPECT_EQ(p.oldBox(0).max, glm::vec3(1, 3, 1));
    EXPECT_EQ(p.newBox(0).min, glm::vec3(5, -2, 0));
    EXPECT_EQ(p.newBox(0).max, glm::vec3(7, 1, 4));
    std::vector<gpu::TransferJob> jobs = p.plan(1u << 30, 2);
    ASSERT_EQ(jobs.size(), 1u);
    EXPECT_EQ(jobs[0].mode, TRANSFER_TRACE_BOX);
    EXPECT_EQ(jobs[0].firstSample, 0u);
    EXPECT_EQ(jobs[0].oldMin, glm::vec4(-1, 0, 0, 0));
    EXPECT_EQ(jobs[0].oldMax, glm::vec4(1, 3, 1, 0));
    EXPECT_EQ(jobs[0].newMin, glm::vec4(5, -2, 0, 0));
    EXPECT_EQ(jobs[0].newMax, glm::vec4(7, 1, 4, 0));
}

TEST(PlannerTest, ModesMergeAllOverUnlessSelfOverBox) {
    UpdatePlanner p(uniformChunks(1), {});
    const Bounds b = box({0, 0, 0}, {1, 1, 1});
    p.invalidate(0, TRANSFER_TRACE_BOX, b, b);
    p.invalidate(0, TRANSFER_TRACE_UNLESS_SELF);
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_UNLESS_SELF);
    p.invalidate(0, TRANSFER_TRACE_BOX, b, b);
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_UNLESS_SELF);
    p.invalidate(0, TRANSFER_TRACE_ALL);
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_ALL);
    p.invalidate(0, TRANSFER_TRACE_UNLESS_SELF);
    p.invalidate(0, TRANSFER_TRACE_BOX, b, b);
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_ALL);
    EXPECT_EQ(p.plan(1u << 30, 1).at(0).mode, TRANSFER_TRACE_ALL);
}

TEST(PlannerTest, ACompleteChunkStartsClean) {
    UpdatePlanner p(uniformChunks(1), {128, 64, 256});
    p.invalidate(0, TRANSFER_TRACE_ALL);
    p.plan(1u << 30, 1);
    p.invalidate(0, TRANSFER_TRACE_BOX, box({0, 0, 0}, {1, 1, 1}), box({0, 0, 0}, {1, 1, 1}));
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_ALL) << "not complete yet: merges";
    p.plan(1u << 30, 2);
    p.plan(1u << 30, 3);
    ASSERT_TRUE(p.complete());
    p.invalidate(0, TRANSFER_TRACE_BOX, box({2, 2, 2}, {3, 3, 3}), box({4, 4, 4}, {5, 5, 5}));
    EXPECT_EQ(p.mode(0), TRANSFER_TRACE_BOX);
    EXPECT_EQ(p.oldBox(0).min, glm::vec3(2));
    EXPECT_EQ(p.oldBox(0).max, glm::vec3(3));
    EXPECT_EQ(p.newBox(0).min, glm::vec3(4));
    EXPECT_EQ(p.newBox(0).max, glm::vec3(5));
    // Complete again, then a box invalidation after a stronger one's chunk completed: the boxes of before
    // are gone too.
    p.plan(1u << 30, 4);
    p.plan(1u << 30, 5);
    ASSERT_TRUE(p.complete());
    p.invalidate(0, TRANSFER_TRACE_BOX, box({7, 7, 7}, {8, 8, 8}), Bounds{});
    EXPECT_EQ(p.oldBox(0).min, glm::vec3(7));
    EXPECT_TRUE(p.newBox(0).empty());
}

TEST(PlannerTest, AnEmptyBoxBecomesTheAbsentBox) {
    UpdatePlanner p(uniformChunks(1), {});
    p.invalidate(0, TRANSFER_TRACE_BOX, Bounds{}, box({1, 2, 3}, {4, 5, 6}));
    std::vector<gpu::TransferJob> jobs = p.plan(1u << 30, 1);
    ASSERT_EQ(jobs.size(), 1u);
    const float inf = std::numeric_limits<float>::infinity();
    EXPECT_EQ(jobs[0].oldMin, glm::vec4(inf, -inf, 0, 0));
    EXPECT_EQ(jobs[0].oldMax, glm::vec4(inf, -inf, 0, 0));
    EXPECT_EQ(jobs[0].newMin, glm::vec4(1, 2, 3, 0));
    EXPECT_EQ(jobs[0].newMax, glm::vec4(4, 5, 6, 0));
}

// ---- CostModel ------------------------------------------------------------------------------------------

namespace {

struct Truth {
    double fixedMs, msPerSample, msPerRay;
    double ms(uint64_t samples, uint64_t rays) const { return fixedMs + msPerSample * samples + msPerRay * rays; }
};

// `count` noiseless frames with samples from 2k to 40k and 5% to 90% of them traced.
void observeVaried(CostModel& m, const Truth& t, int count, uint32_t seed = 3) {
    std::mt19937 rng(seed);
    for (int i = 0; i < count; ++i) {
        const uint64_t samples = 2000 + rng() % 38000;
        const uint64_t rays = samples * (5 + rng() % 86) / 100;
        m.observe(samples, rays, t.ms(samples, rays));
    }
}

void expectCostsNear(const CostModel& m, const Truth& t, double relative) {
    EXPECT_NEAR(m.costs().fixedMs, t.fixedMs, relative * t.fixedMs);
    EXPECT_NEAR(m.costs().msPerSample, t.msPerSample, relative * t.msPerSample);
    EXPECT_NEAR(m.costs().msPerRay, t.msPerRay, relative * t.msPerRay);
}

double predictedMs(const CostModel& m, uint64_t samples, uint64_t rays) {
    return m.costs().fixedMs + m.costs().msPerSample * double(samples) + m.costs().msPerRay * double(rays);
}

} // namespace

TEST(CostModelTest, UsesThePriorBeforeAnyObservation) {
    const JobCosts prior{0.7, 3e-5, 4e-4};
    CostModel m(prior);
    EXPECT_EQ(m.costs().fixedMs, 0.7);
    EXPECT_EQ(m.costs().msPerSample, 3e-5);
    EXPECT_EQ(m.costs().msPerRay, 4e-4);
    EXPECT_EQ(m.raysPerSample(), 0.5);
    // (10 - 0.7) / (3e-5 + 0.5 * 4e-4) = 40434.8
    EXPECT_NEAR(double(m.samplesFor(10.0)), 40434.0, 1.0);
    EXPECT_EQ(m.samplesFor(0.5), 0u);
    EXPECT_EQ(m.samplesFor(0.0), 0u);
    EXPECT_EQ(CostModel().costs().fixedMs, JobCosts{}.fixedMs);
}

// With a long memory (decay 0.999: ~1000 frames against the prior's one) noiseless frames give the costs.
TEST(CostModelTest, RecoversKnownLinearCosts) {
    const Truth t{1.5, 3e-5, 4e-4};
    CostModel m({}, 0.999); // the default prior: 0.5, 2e-5, 2e-4
    observeVaried(m, t, 5000);
    expectCostsNear(m, t, 0.03);
    for (auto [samples, rays] : {std::pair<uint64_t, uint64_t>{5000, 1000}, {30000, 20000}, {3000, 2700}})
        EXPECT_NEAR(predictedMs(m, samples, rays), t.ms(samples, rays), 0.01 * t.ms(samples, rays));
}

// The same with the default decay (~20 frames' memory). The prior's pull, a hundredth of a typical frame on each
// coefficient (diag(scale^2) / 100), is weak against those 20 frames: the fit lands within ~1% of the truth
// (msPerSample, the least determined term, 1.2% high) and predicts frames within 0.2%. (With a whole frame's
// pull, before 28e61b7, msPerSample came out ~1.6x the truth however many frames it saw.)
TEST(CostModelTest, RecoversKnownLinearCostsWithTheDefaultDecay) {
    const Truth t{1.5, 3e-5, 4e-4};
    CostModel m;
    observeVaried(m, t, 300);
    expectCostsNear(m, t, 0.05);
    for (auto [samples, rays] : {std::pair<uint64_t, uint64_t>{5000, 1000}, {30000, 20000}, {3000, 2700}})
        EXPECT_NEAR(predictedMs(m, samples, rays), t.ms(samples, rays), 0.02 * t.ms(samples, rays));
}

TEST(CostModelTest, RaysPerSampleIsARunningMeanOfTheFrames) {
    CostModel m;
    for (int i = 0; i < 60; ++i) m.observe(10000, 2000, 1.0);
    EXPECT_NEAR(m.raysPerSample(), 0.2, 1e-4);
    m.observe(0, 0, 0.5); // a frame without samples says nothing about the ratio
    EXPECT_NEAR(m.raysPerSample(), 0.2, 1e-4);
    m.observe(1000, 1000, 1.0);
    EXPECT_NEAR(m.raysPerSample(), 0.8 * 0.2 + 0.2 * 1.0, 1e-4);
}

TEST(CostModelTest, SamplesForInvertsTheFit) {
    const Truth t{1.5, 3e-5, 4e-4};
    CostModel m({}, 0.999);
    observeVaried(m, t, 5000);
    // Then frames that trace 30% of their samples, as the next one will.
    for (int i = 0; i < 40; ++i) {
        const uint64_t samples = 5000 + 1000 * (i % 7);
        m.observe(samples, samples * 3 / 10, t.ms(samples, samples * 3 / 10));
    }
    ASSERT_NEAR(m.raysPerSample(), 0.3, 1e-3);
    for (double budget : {3.0, 8.0, 20.0}) {
        const double expected = (budget - t.fixedMs) / (t.msPerSample + 0.3 * t.msPerRay);
        const uint64_t n = m.samplesFor(budget);
        EXPECT_NEAR(double(n), expected, 0.03 * expected) << "budget " << budget;
        EXPECT_NEAR(t.ms(n, n * 3 / 10), budget, 0.03 * budget) << "budget " << budget;
        // exactly the fit's own inverse
        const JobCosts& c = m.costs();
        EXPECT_EQ(n, uint64_t((budget - c.fixedMs) / (c.msPerSample + c.msPerRay * m.raysPerSample())));
    }
    EXPECT_EQ(m.samplesFor(0.9 * t.fixedMs), 0u);
    EXPECT_EQ(m.samplesFor(0.0), 0u);
}

TEST(CostModelTest, FollowsAChangeOfSpeed) {
    const Truth t{1.0, 2e-5, 3e-4}, slow{2.0, 4e-5, 6e-4};
    {
        CostModel m({}, 0.999);
        observeVaried(m, t, 8000);
        expectCostsNear(m, t, 0.03);
        const double rps = m.raysPerSample();
        EXPECT_NEAR(double(m.samplesFor(10.0)), 9.0 / (2e-5 + 3e-4 * rps), 0.03 * 9.0 / (2e-5 + 3e-4 * rps));
        observeVaried(m, slow, 8000); // the same frames (so the same rays per sample), twice as slow
        expectCostsNear(m, slow, 0.04); // further from the prior: a little more of its pull
        ASSERT_EQ(m.raysPerSample(), rps);
        // What is left of the budget after the (doubled) fixed cost buys half as many samples.
        EXPECT_NEAR(double(m.samplesFor(10.0)), 8.0 / (4e-5 + 6e-4 * rps), 0.03 * 8.0 / (4e-5 + 6e-4 * rps));
    }
    {
        // The default memory: a hundred frames later its predictions are the new speed's (the old fit would be
        // 50% off), to within the prior's pull.
        CostModel m;
        observeVaried(m, t, 300);
        observeVaried(m, slow, 100);
        for (auto [samples, rays] : {std::pair<uint64_t, uint64_t>{5000, 1000}, {30000, 20000}, {3000, 2700}})
            EXPECT_NEAR(predictedMs(m, samples, rays), slow.ms(samples, rays), 0.1 * slow.ms(samples, rays));
    }
}

// A frame's few jobs split into halves at whole subgroups until there are four (one workgroup is one thread of
// lavapipe's pool): the halves cover each job's vertices in order, with its samples and mode, and their chunks
// side by side; a job too small to halve, the capacity, or four jobs already, stop it.
TEST(SplitJobsTest, HalvesTheWidestJobsUntilThereAreFour) {
    gpu::TransferJob one{128, 64, 0, 100, TRANSFER_TRACE_BOX};
    std::vector<uint32_t> chunks{2};
    std::vector<gpu::TransferJob> jobs = splitJobs({one}, chunks);
    ASSERT_EQ(jobs.size(), 4u);
    EXPECT_EQ(chunks, (std::vector<uint32_t>{2, 2, 2, 2}));
    uint32_t next = 128;
    for (const gpu::TransferJob& j : jobs) {
        EXPECT_EQ(j.firstVertex, next);
        EXPECT_EQ(j.vertexCount, 16u);
        EXPECT_EQ(j.firstSample, 0u);
        EXPECT_EQ(j.sampleEnd, 100u);
        EXPECT_EQ(j.mode, uint32_t(TRANSFER_TRACE_BOX));
        next += j.vertexCount;
    }
    // Two jobs: the one with more vertex samples is halved first; a 20-vertex job would leave a half of 4 (< 8).
    gpu::TransferJob wide{0, 64, 0, 256, TRANSFER_TRACE_ALL}, small{64, 20, 64, 128, TRANSFER_TRACE_ALL};
    chunks = {0, 1};
    jobs = splitJobs({wide, small}, chunks);
    ASSERT_EQ(jobs.size(), 4u);
    EXPECT_EQ(chunks, (std::vector<uint32_t>{0, 0, 0, 1}));
    EXPECT_EQ(jobs[0].vertexCount + jobs[1].vertexCount + jobs[2].vertexCount, 64u);
    EXPECT_EQ(jobs[3].firstVertex, 64u);
    EXPECT_EQ(jobs[3].vertexCount, 20u);
    chunks = {1};
    EXPECT_EQ(splitJobs({small}, chunks).size(), 1u) << "no half under 8 vertices";
    chunks = {0};
    EXPECT_EQ(splitJobs({wide}, chunks, 4, 2).size(), 2u) << "at most the capacity";
    chunks = {0, 0, 1, 1};
    EXPECT_EQ(splitJobs({wide, wide, small, small}, chunks).size(), 4u) << "four already";
    chunks.clear();
    EXPECT_TRUE(splitJobs({}, chunks).empty());
}

// Frames far off the fit (one in ten at 4x its cost, as lavapipe's share of two cores makes them) count as if they
// were a quarter of the prediction off: the fit stays near the other frames' costs, where least squares puts the
// fixed cost at several times its value.
TEST(CostModelTest, OutlierFramesBarelyMoveTheFit) {
    const Truth t{0.4, 5e-6, 6e-4};
    CostModel m;
    std::mt19937 rng(5);
    for (int i = 0; i < 400; ++i) {
        const uint64_t samples = 500 + rng() % 8000;
        const uint64_t rays = samples * (5 + rng() % 50) / 100;
        m.observe(samples, rays, t.ms(samples, rays) * (i % 10 == 9 ? 4.0 : 1.0));
    }
    EXPECT_NEAR(m.costs().fixedMs, t.fixedMs, 0.25 * t.fixedMs);
    for (auto [samples, rays] : {std::pair<uint64_t, uint64_t>{512, 256}, {4096, 400}, {8000, 4000}})
        EXPECT_NEAR(predictedMs(m, samples, rays), t.ms(samples, rays), 0.3 * t.ms(samples, rays));
}


// Frames whose rays are few and alike (box-mode chunks) leave a ray's cost to the noise: the fit may put it near
// 0. setMinMsPerRay keeps it at the floor the Session takes from its bake, whatever the frames say, and a fit
// above the floor is left as it is.
TEST(CostModelTest, TheRayCostNeverFallsBelowItsFloor) {
    CostModel m;
    std::mt19937 rng(9);
    for (int i = 0; i < 200; ++i) {
        const uint64_t samples = 20000 + rng() % 40000, rays = 50 + rng() % 20; // rays nearly constant
        m.observe(samples, rays, 0.3 + 3e-6 * double(samples) + 1e-3 * double(rng() % 100) / 100.0);
    }
    const double free = m.costs().msPerRay;
    m.setMinMsPerRay(2e-4);
    EXPECT_LT(free, 2e-4) << "the frames should not have pinned the ray cost";
    EXPECT_EQ(m.costs().msPerRay, 2e-4);
    m.observe(30000, 60, 0.4);
    EXPECT_GE(m.costs().msPerRay, 2e-4);
    CostModel fitted; // rays that do vary: a fit above the floor stays the fit
    const Truth t{0.4, 5e-6, 6e-4};
    for (int i = 0; i < 200; ++i) {
        const uint64_t samples = 500 + rng() % 8000, rays = samples * (5 + rng() % 50) / 100;
        fitted.observe(samples, rays, t.ms(samples, rays));
    }
    fitted.setMinMsPerRay(1e-4);
    EXPECT_NEAR(fitted.costs().msPerRay, t.msPerRay, 0.1 * t.msPerRay);
}
