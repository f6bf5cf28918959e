// src/session/update_planner.cpp: chunk queue and per-frame job choice of the progressive update.
#include "session/update_planner.h"

#include <algorithm>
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

void UpdatePlanner::invalidate(uint32_t chunk, uint32_t mode, const Bounds& box) {
    PRT_ASSERT(chunk < state_.size(), "chunk index out of range");
    PRT_ASSERT(mode <= TRANSFER_TRACE_UNLESS_SELF, "unknown trace mode");
    State& s = state_[chunk];
    if (s.nextSample >= settings_.samples) {
        ++incomplete_;
        s.mode = TRANSFER_TRACE_BOX;
        s.box = Bounds{};
    }
    s.nextSample = 0;
    if (strength(mode) > strength(s.mode)) s.mode = mode;
    if (s.mode == TRANSFER_TRACE_BOX) s.box.extend(box);
}

uint32_t UpdatePlanner::step(uint32_t from) const {
    uint32_t want = from == 0 ? settings_.coarseSamples : std::max(settings_.coarseSamples, from); // doubling
    return std::min({want, settings_.samples - from, settings_.maxStep});
}

uint64_t UpdatePlanner::remainingSamples() const {
    uint64_t n = 0;
    for (size_t i = 0; i < chunks_.size(); ++i)
        if (state_[i].nextSample < settings_.samples)
            n += uint64_t(chunks_[i].vertexCount) * (settings_.samples - state_[i].nextSample);
    return n;
}

std::vector<gpu::TransferJob> UpdatePlanner::plan(uint64_t sampleBudget, uint64_t frame, std::vector<uint32_t>* chunksOut) {
    std::vector<gpu::TransferJob> jobs;
    if (chunksOut) chunksOut->clear();
    if (incomplete_ == 0) return jobs;
    std::vector<uint32_t> coarse, refine;
    for (uint32_t i = 0; i < state_.size(); ++i) {
        if (state_[i].nextSample >= settings_.samples) continue;
        (state_[i].nextSample == 0 ? coarse : refine).push_back(i);
    }
    std::sort(coarse.begin(), coarse.end(), [&](uint32_t a, uint32_t b) {
        const State &x = state_[a], &y = state_[b];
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
    uint64_t used = 0;
    for (const std::vector<uint32_t>* list : {&coarse, &refine}) {
        for (uint32_t i : *list) {
            State& s = state_[i];
            const uint32_t n = step(s.nextSample);
            const uint64_t cost = uint64_t(chunks_[i].vertexCount) * n;
            if (!jobs.empty() && used + cost > sampleBudget) return jobs;
            gpu::TransferJob job{chunks_[i].firstVertex, chunks_[i].vertexCount, s.nextSample, s.nextSample + n, s.mode};
            if (s.mode == TRANSFER_TRACE_BOX && !s.box.empty()) {
                job.boxMin = glm::vec4(s.box.min, 0.0f);
                job.boxMax = glm::vec4(s.box.max, 0.0f);
            } else if (s.mode == TRANSFER_TRACE_BOX) { // nothing moved near it: the box no ray enters (bvh.h)
                const float inf = std::numeric_limits<float>::infinity();
                job.boxMin = job.boxMax = glm::vec4(inf, -inf, 0.0f, 0.0f);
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

} // namespace vkprt
