// src/session/update_planner.h: which transfer jobs run in each frame of a progressive update (after Tole et
// al. 2002's shading cache): the queue of vertex chunks whose transfer is out of date, their sample progress,
// and the per-frame choice under a sample budget. Pure CPU logic; the Session records what it returns.
//  - A chunk is up to 64 (TRANSFER_THREADS) consecutive vertices of one object: one workgroup, one job.
//  - invalidate() puts a chunk back to sample 0: the work done for the configuration it had is dropped (its
//    running sums restart with its next job). Its shown transfer stays until that next job's estimate lands.
//    It also says which rays the chunk's jobs must trace again (TRANSFER_TRACE_*): invalidations that come
//    before the chunk completes merge (trace everything > trace all but self-blocked > the unions of the old
//    and of the new boxes: bits written in any configuration since, and geometry anywhere it went since, are
//    covered), and a complete chunk starts clean.
//  - Each chunk advances in steps: a coarse first step (coarseSamples), then steps that double the count
//    (64 -> 128 -> 256 -> 400 ...), each at most maxStep samples (the loop budget of a lavapipe dispatch); a
//    chunk in TRANSFER_TRACE_BOX whose boxes few of its rays can reach takes every sample at once (0 -> 400) up
//    to its own limit (setBoxRaysBound, boxStepLimit: its rays bound it, not its samples), one that may trace
//    as much as any other takes its coarse step and then the rest (64 -> 320 -> 400 at maxStep 256): its steps
//    cost little (most samples keep their answers), while showing each costs as much as any other's.
//    Every step's estimate is unbiased (a prefix of the vertex's direction sequence), and after the last one the
//    sums are exactly those of a full bake with the same seed.
//  - plan() first gives coarse steps to chunks that have none, those that waited longest first (so that a
//    drag's repeated invalidations reach every chunk in turn), then by priority (nearest to the edit and
//    largest on screen first, set by the Session); the rest of the budget refines chunks with the fewest
//    samples first, then by priority. A chunk gets at most one job per frame (its jobs depend on each other).
//  - Deterministic: ties go to the lower chunk index.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "scene/scene.h"
#include "shared/transfer_types.h"

namespace vkprt {

struct Chunk {
    uint32_t object = 0;
    uint32_t firstVertex = 0; // global vertex numbering (transfer::Inputs)
    uint32_t vertexCount = 0; // 1 .. TRANSFER_THREADS
};

// Every object's vertices, in chunks that never cross objects. `objectVertexRanges`: per object, its first
// global vertex and vertex count (transfer::Inputs::objects[i].info.xy).
std::vector<Chunk> makeChunks(std::span<const std::pair<uint32_t, uint32_t>> objectVertexRanges);

// The device cost of a frame's jobs, ms = fixed + perSample * samples + perRay * rays, fitted to measured
// frames by least squares with exponential forgetting (the newest frame weighs 1, the one before `decay`, ...)
// and a weak pull towards the prior (a hundredth of a frame), so that it follows a machine whose speed drifts and
// stays defined before the frames vary. A dispatch has a fixed cost (on lavapipe ~0.5 ms for the thread pool)
// and rays cost ~10x a sample; jobs differ in how many of their samples need a ray (a moved object's own
// chunks trace most, far floor chunks almost none), so the Session costs each job at its chunk's rays per
// sample from the job before (UpdatePlanner::raysPerSample), or its mode's running mean after an invalidation.
struct JobCosts {
    double fixedMs = 0.5, msPerSample = 2e-5, msPerRay = 2e-4;
};
class CostModel {
public:
    using Costs = JobCosts;
    explicit CostModel(const Costs& prior = {}, double decay = 0.95);
    void observe(uint64_t samples, uint64_t rays, double ms);
    // One job's samples and rays in a trace mode (TRANSFER_TRACE_*): the running rays per sample of the mode,
    // the guess for a chunk's first job after an invalidation.
    void observeJob(uint32_t mode, uint64_t samples, uint64_t rays);
    double raysPerSample(uint32_t mode) const { return modeRaysPerSample_[mode]; }
    const Costs& costs() const { return fit_; }
    double raysPerSample() const { return raysPerSample_; }
    // The samples that fit in `budgetMs` at the current rays per sample (0 when not even the fixed cost does).
    uint64_t samplesFor(double budgetMs) const;
    // The fit's msPerRay never goes below `ms`: frames whose rays are few (box-mode chunks trace a twentieth of
    // their samples) say little about what a ray costs, and on the knight's jump such a fit fell to 1/20 of a
    // ray's cost, so the frames that held a moved object's own chunks (most of their samples traced) ran up to
    // 1.4x their drawing. The Session sets it from its bake (half a bake's cost per ray).
    void setMinMsPerRay(double ms) {
        minMsPerRay_ = ms;
        solve();
    }

private:
    void solve();
    Costs prior_, fit_;
    double decay_;
    double minMsPerRay_ = 0.0;
    double ata_[3][3] = {}, atb_[3] = {}; // decayed, Huber-weighted normal equations over (1, samples, rays) -> ms
    uint64_t observed_ = 0;               // frames observed (the first few weigh fully: the prior is a guess)
    double raysPerSample_ = 0.5;
    double modeRaysPerSample_[3] = {0.5, 0.05, 0.5}; // ALL, BOX, UNLESS_SELF: about half above the horizon
    double scale_[3] = {1.0, 1e4, 1e3};   // a typical frame's (1, samples, rays): the prior's weights
};

// One workgroup (a job) runs on one thread of lavapipe's pool: a frame of fewer than `minJobs` jobs (an update's
// frames mostly have one, whose rays then cost 2x a bake's) has its largest jobs' vertex ranges split in halves
// (at whole subgroups of 8 lanes, halves of at least 8 vertices, `capacity` jobs at most), so that the device's
// threads share them; `chunks` (each job's chunk) gets the halves' too, side by side. The sums are the same:
// each vertex's samples run in the same order in either half.
std::vector<gpu::TransferJob> splitJobs(std::vector<gpu::TransferJob> jobs, std::vector<uint32_t>& chunks,
                                        size_t minJobs = 4, size_t capacity = ~size_t(0));

// A TRANSFER_TRACE_BOX chunk's longest step (UpdatePlanner::boxStep) when at most `raysPerSampleBound` of
// its samples may need a ray (boxRaysPerSampleBound): as many samples as keep its rays within a maxStep job's
// that traces every ray above the horizon (maxStep / 2 rays a vertex), so that its traversal stays inside the
// loop budget maxStep was sized for; at least maxStep, at most `samples`.
uint32_t boxStepLimit(float raysPerSampleBound, uint32_t maxStep, uint32_t samples);

class UpdatePlanner {
public:
    static constexpr uint32_t kMinStepSamples = 8;
    struct Settings {
        uint32_t samples = 1024;       // the full count per vertex
        uint32_t coarseSamples = 64;   // the first step
        uint32_t maxStep = 256;        // samples per job at most
    };
    UpdatePlanner(std::vector<Chunk> chunks, const Settings& settings); // every chunk starts complete

    void setMaxStep(uint32_t samples);
    // `before`, `after`: TRANSFER_TRACE_BOX's old and new boxes (where the moved geometry was and is).
    void invalidate(uint32_t chunk, uint32_t mode = TRANSFER_TRACE_ALL, const Bounds& before = {},
                    const Bounds& after = {});
    uint32_t mode(uint32_t chunk) const { return state_[chunk].mode; }
    const Bounds& oldBox(uint32_t chunk) const { return state_[chunk].oldBox; }
    const Bounds& newBox(uint32_t chunk) const { return state_[chunk].newBox; }
    void setPriority(uint32_t chunk, float priority) { state_[chunk].priority = priority; }
    // What share of a TRANSFER_TRACE_BOX chunk's samples may need a ray at most (boxRaysPerSampleBound; 1 until
    // set): its jobs take every sample left at once up to boxStepLimit of it and the current maxStep.
    void setBoxRaysBound(uint32_t chunk, float raysPerSample) { state_[chunk].boxRaysBound = raysPerSample; }
    uint32_t boxStep(uint32_t chunk) const {
        return boxStepLimit(state_[chunk].boxRaysBound, settings_.maxStep, settings_.samples);
    }

    // One frame's jobs: chunks in the order above until their samples (vertexCount x step) reach
    // `sampleBudget`, and always at least one job while any chunk is incomplete; when even the first step does
    // not fit, that one job is shrunk to the multiple of kMinStepSamples that does (at least kMinStepSamples),
    // so that an overfull frame pays for the smallest step only and the update still advances. `chunksOut` (if given)
    // receives the chunk of each job. `frame` numbers frames (increasing): it orders the coarse steps.
    std::vector<gpu::TransferJob> plan(uint64_t sampleBudget, uint64_t frame, std::vector<uint32_t>* chunksOut = nullptr);
    // The same with each job's cost given by `cost(chunk, vertexSamples)` (vertexCount x step) against
    // `budget`, in any unit (the Session: device milliseconds).
    using JobCost = std::function<double(uint32_t chunk, uint64_t vertexSamples)>;
    std::vector<gpu::TransferJob> plan(double budget, const JobCost& cost, uint64_t frame,
                                       std::vector<uint32_t>* chunksOut = nullptr);
    // What the chunk's last job traced per sample (< 0: nothing measured since its last invalidation): the
    // next step of the same chunk traces about as many.
    void setRaysPerSample(uint32_t chunk, float raysPerSample) { state_[chunk].raysPerSample = raysPerSample; }
    float raysPerSample(uint32_t chunk) const { return state_[chunk].raysPerSample; }
    uint32_t generation(uint32_t chunk) const { return state_[chunk].generation; } // its invalidations so far

    bool complete() const { return incomplete_ == 0; }
    bool complete(uint32_t chunk) const { return state_[chunk].nextSample >= settings_.samples; }
    uint32_t nextSample(uint32_t chunk) const { return state_[chunk].nextSample; }
    uint32_t incompleteChunks() const { return incomplete_; }
    uint64_t remainingSamples() const; // vertex samples still to plan
    size_t size() const { return chunks_.size(); }
    const Chunk& chunk(uint32_t i) const { return chunks_[i]; }
    const std::vector<Chunk>& chunks() const { return chunks_; }
    const Settings& settings() const { return settings_; }

private:
    struct State {
        uint32_t nextSample = 0;
        uint64_t lastCoarseFrame = 0;
        float priority = 0.0f;
        uint32_t mode = TRANSFER_TRACE_BOX; // a complete chunk: nothing to retrace yet
        Bounds oldBox, newBox;
        float raysPerSample = -1.0f;
        uint32_t generation = 0;
        float boxRaysBound = 1.0f; // TRANSFER_TRACE_BOX: the share of its samples that may trace, at most
    };
    uint32_t step(uint32_t from, const State& s) const;
    std::vector<Chunk> chunks_;
    std::vector<State> state_;
    Settings settings_;
    uint32_t incomplete_ = 0;
};

} // namespace vkprt
