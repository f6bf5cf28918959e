// src/session/update_planner.cpp: chunk queue and per-frame job choice of the progressive update.
#include "session/update_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"

namespace vkprt {

std::vector<Chunk> makeChunks(std::span<const std::pair<uint32_t, uint32_t>> objectVertexRanges) {
    std::vector<Chunk> out;
    for (uint32_t o = 0; o < objectVertexRanges.size(); ++o) {
        auto [first, count] = objectVertexRanges[o];
        for (uint32_t v = 0; v < count; v += TRANSFER_THREADS)
            out.push_back({o, first + v, std::min<uint32_t>(TRANSFER_THREADS, count - v)});
    }
    return out;
}

UpdatePlanner::UpdatePlanner(std::vector<Chunk> chunks, const Settings& settings)
    : chunks_(std::move(chunks)), state_(chunks_.size()), settings_(settings) {
    PRT_ASSERT(settings.samples >= 1 && settings.coarseSamples >= 1 && settings.maxStep >= 1, "empty steps");
    for (State& s : state_) s.nextSample = settings_.samples;
}

void UpdatePlanner::setMaxStep(uint32_t samples) {
    PRT_ASSERT(samples >= 1, "empty steps");
    settings_.maxStep = samples;
}

namespace {
int strength(uint32_t mode) { return mode == TRANSFER_TRACE_ALL ? 2 : mode == TRANSFER_TRACE_UNLESS_SELF ? 1 : 0; }
} // namespace

void UpdatePlanner::invalidate(uint32_t chunk, uint32_t mode, const Bounds& before, const Bounds& after) {
    PRT_ASSERT(chunk < state_.size(), "chunk index out of range");
    PRT_ASSERT(mode <= TRANSFER_TRACE_UNLESS_SELF, "unknown trace mode");
    State& s = state_[chunk];
    if (s.nextSample >= settings_.samples) {
        ++incomplete_;
        s.mode = TRANSFER_TRACE_BOX;
        s.oldBox = s.newBox = Bounds{};
    }
    s.nextSample = 0;
    s.raysPerSample = -1.0f;
    ++s.generation;
    if (strength(mode) > strength(s.mode)) s.mode = mode;
    if (s.mode == TRANSFER_TRACE_BOX) {
        s.oldBox.extend(before);
        s.newBox.extend(after);
    }
}

uint32_t boxStepLimit(float raysPerSampleBound, uint32_t maxStep, uint32_t samples) {
    const double bound = std::max(double(raysPerSampleBound), 1e-6);
    const double fits = std::floor(0.5 * double(maxStep) / bound * (1.0 + 1e-6)); // (a float bound of 0.2 is 0.2000000030)
    return uint32_t(std::clamp(fits, double(std::min(maxStep, samples)), double(samples)));
}

uint32_t UpdatePlanner::step(uint32_t from, const State& s) const {
    // A box-mode chunk whose boxes take few of its rays takes every sample left at once, within its limit (its
    // sums keep every sample's old answer, so a step costs little but its showing: one show per vertex); one
    // that may trace as much as any chunk takes its coarse step and then the rest (64 -> 320 -> 400 at maxStep
    // 256); the others double.
    const uint32_t rest = settings_.samples - from;
    if (s.mode == TRANSFER_TRACE_BOX) {
        const uint32_t limit = boxStepLimit(s.boxRaysBound, settings_.maxStep, settings_.samples);
        if (limit > settings_.maxStep) return std::min(rest, limit);
        return std::min({from == 0 ? settings_.coarseSamples : rest, rest, settings_.maxStep});
    }
    const uint32_t want = from == 0 ? settings_.coarseSamples : std::max(settings_.coarseSamples, from);
    return std::min({want, rest, settings_.maxStep});
}

uint64_t UpdatePlanner::remainingSamples() const {
    uint64_t n = 0;
    for (size_t i = 0; i < chunks_.size(); ++i)
        if (state_[i].nextSample < settings_.samples)
            n += uint64_t(chunks_[i].vertexCount) * (settings_.samples - state_[i].nextSample);
    return n;
}

std::vector<gpu::TransferJob> UpdatePlanner::plan(uint64_t sampleBudget, uint64_t frame, std::vector<uint32_t>* chunksOut) {
    return plan(double(sampleBudget), [](uint32_t, uint64_t vertexSamples) { return double(vertexSamples); }, frame,
                chunksOut);
}

std::vector<gpu::TransferJob> UpdatePlanner::plan(double budget, const JobCost& jobCost, uint64_t frame,
                                                  std::vector<uint32_t>* chunksOut) {
    std::vector<gpu::TransferJob> jobs;
    if (chunksOut) chunksOut->clear();
    if (incomplete_ == 0) return jobs;
    std::vector<uint32_t> coarse, refine;
    for (uint32_t i = 0; i < state_.size(); ++i) {
        if (state_[i].nextSample >= settings_.samples) continue;
        (state_[i].nextSample < settings_.coarseSamples ? coarse : refine).push_back(i);
    }
    std::sort(coarse.begin(), coarse.end(), [&](uint32_t a, uint32_t b) {
        const State &x = state_[a], &y = state_[b];
        // chunks whose coarse step was begun by shrunk jobs first, furthest first: their first estimate goes
        // on screen once it has the coarse count (Session)
        if ((x.nextSample > 0) != (y.nextSample > 0)) return x.nextSample > 0;
        if (x.nextSample != y.nextSample) return x.nextSample > y.nextSample;
        if (x.lastCoarseFrame != y.lastCoarseFrame) return x.lastCoarseFrame < y.lastCoarseFrame;
        if (x.priority != y.priority) return x.priority > y.priority;
        return a < b;
    });
    std::sort(refine.begin(), refine.end(), [&](uint32_t a, uint32_t b) {
        const State &x = state_[a], &y = state_[b];
        if (x.nextSample != y.nextSample) return x.nextSample < y.nextSample;
        if (x.priority != y.priority) return x.priority > y.priority;
        return a < b;
    });
    double used = 0.0;
    for (const std::vector<uint32_t>* list : {&coarse, &refine}) {
        for (uint32_t i : *list) {
            State& s = state_[i];
            uint32_t n = step(s.nextSample, s);
            double cost = jobCost(i, uint64_t(chunks_[i].vertexCount) * n);
            if (!jobs.empty() && used + cost > budget) return jobs;
            if (jobs.empty() && cost > budget && n > kMinStepSamples) {
                // The one job a frame always gets, shrunk to what the budget holds (in whole kMinStepSamples),
                // so that a frame with no room left pays only for the smallest step.
                const double unit = jobCost(i, uint64_t(chunks_[i].vertexCount) * kMinStepSamples);
                const double units = unit > 0.0 ? std::floor(std::max(budget, 0.0) / unit) : 0.0;
                n = std::clamp(uint32_t(std::min(units, double(n))) * kMinStepSamples, kMinStepSamples, n);
                cost = jobCost(i, uint64_t(chunks_[i].vertexCount) * n);
            }
            gpu::TransferJob job{chunks_[i].firstVertex, chunks_[i].vertexCount, s.nextSample, s.nextSample + n, s.mode};
            if (s.mode == TRANSFER_TRACE_BOX) {
                // an empty box: the absent box, which no ray enters (bvh.h; an inverted min > max box is entered
                // by every ray, rayBoxEntry ordering each slab)
                const float inf = std::numeric_limits<float>::infinity();
                auto corner = [&](const Bounds& b, bool max) {
                    return b.empty() ? glm::vec4(inf, -inf, 0.0f, 0.0f) : glm::vec4(max ? b.max : b.min, 0.0f);
                };
                job.oldMin = corner(s.oldBox, false);
                job.oldMax = corner(s.oldBox, true);
                job.newMin = corner(s.newBox, false);
                job.newMax = corner(s.newBox, true);
            }
            jobs.push_back(job);
            if (chunksOut) chunksOut->push_back(i);
            if (s.nextSample == 0) s.lastCoarseFrame = frame;
            s.nextSample += n;
            if (s.nextSample >= settings_.samples) --incomplete_;
            used += cost;
        }
    }
    return jobs;
}

std::vector<gpu::TransferJob> splitJobs(std::vector<gpu::TransferJob> jobs, std::vector<uint32_t>& chunks,
                                        size_t minJobs, size_t capacity) {
    PRT_ASSERT(chunks.size() == jobs.size(), "a chunk per job");
    constexpr uint32_t kLanes = 8, kMinHalf = 8;
    while (!jobs.empty() && jobs.size() < std::min(minJobs, capacity)) {
        size_t widest = 0;
        auto work = [&](size_t i) { return uint64_t(jobs[i].vertexCount) * (jobs[i].sampleEnd - jobs[i].firstSample); };
        for (size_t i = 1; i < jobs.size(); ++i)
            if (work(i) > work(widest)) widest = i;
        gpu::TransferJob& j = jobs[widest];
        const uint32_t front = (j.vertexCount / 2 + kLanes - 1) / kLanes * kLanes;
        if (j.vertexCount < front + kMinHalf) break;
        gpu::TransferJob back = j;
        j.vertexCount = front;
        back.firstVertex += front;
        back.vertexCount -= front;
        jobs.insert(jobs.begin() + std::ptrdiff_t(widest) + 1, back);
        chunks.insert(chunks.begin() + std::ptrdiff_t(widest) + 1, chunks[widest]);
    }
    return jobs;
}

// ---- CostModel -------------------------------------------------------------------------------------------

CostModel::CostModel(const Costs& prior, double decay) : prior_(prior), fit_(prior), decay_(decay) {}

void CostModel::observe(uint64_t samples, uint64_t rays, double ms) {
    const double x[3] = {1.0, double(samples), double(rays)};
    // Huber weights: a frame far off the fit (lavapipe's share of two cores makes one in twenty take 3-5x its
    // time) counts as if it were kHuber of the prediction off, so that a few such frames do not lift the fixed
    // cost (seen: 0.94 ms fitted where the frames' own line gave 0.4), which starves every later frame's jobs;
    // a lasting change of speed still moves the fit, more slowly.
    constexpr double kHuber = 0.25;
    const double predicted = fit_.fixedMs + fit_.msPerSample * x[1] + fit_.msPerRay * x[2];
    const double limit = std::max(kHuber * predicted, 0.05), off = std::abs(ms - predicted);
    const double w = observed_ >= 3 && off > limit ? limit / off : 1.0;
    ++observed_;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) ata_[i][j] = decay_ * ata_[i][j] + w * x[i] * x[j];
        atb_[i] = decay_ * atb_[i] + w * x[i] * ms;
        scale_[i] = i == 0 ? 1.0 : 0.9 * scale_[i] + 0.1 * std::max(x[i], 1.0);
    }
    if (samples > 0) raysPerSample_ = 0.8 * raysPerSample_ + 0.2 * double(rays) / double(samples);
    solve();
}

void CostModel::observeJob(uint32_t mode, uint64_t samples, uint64_t rays) {
    PRT_ASSERT(mode <= TRANSFER_TRACE_UNLESS_SELF, "unknown trace mode");
    if (samples == 0) return;
    modeRaysPerSample_[mode] = 0.9 * modeRaysPerSample_[mode] + 0.1 * double(rays) / double(samples);
}

void CostModel::solve() {
    // Ridge towards the prior: (A^T A + L) c = A^T b + L c0, L = w diag(scale^2): w = 1/100 of a typical
    // frame per coefficient, enough to keep the system solvable before the frames vary, too little to bend
    // the fit of the ~20 frames the forgetting keeps.
    constexpr double kPriorWeight = 0.01;
    const double c0[3] = {prior_.fixedMs, prior_.msPerSample, prior_.msPerRay};
    double m[3][4];
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m[i][j] = ata_[i][j] + (i == j ? kPriorWeight * scale_[i] * scale_[i] : 0.0);
        m[i][3] = atb_[i] + kPriorWeight * scale_[i] * scale_[i] * c0[i];
    }
    for (int i = 0; i < 3; ++i) { // Gauss-Jordan; the matrix is symmetric positive definite
        for (int k = 0; k < 3; ++k) {
            if (k == i) continue;
            double f = m[k][i] / m[i][i];
            for (int j = i; j < 4; ++j) m[k][j] -= f * m[i][j];
        }
    }
    double c[3];
    for (int i = 0; i < 3; ++i) c[i] = m[i][3] / m[i][i];
    // Costs are not negative: a noisy fit that says so falls back to the prior's share of that term.
    fit_.fixedMs = std::max(c[0], 0.0);
    fit_.msPerSample = c[1] > 0.0 ? c[1] : prior_.msPerSample * 0.1;
    fit_.msPerRay = std::max(c[2] > 0.0 ? c[2] : prior_.msPerRay * 0.1, minMsPerRay_);
}

uint64_t CostModel::samplesFor(double budgetMs) const {
    const double left = budgetMs - fit_.fixedMs;
    const double perSample = fit_.msPerSample + fit_.msPerRay * raysPerSample_;
    return left > 0.0 ? uint64_t(left / perSample) : 0;
}

} // namespace vkprt
