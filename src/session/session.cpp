// src/session/session.cpp: the frame loop of a live scene and its progressive transfer update.
#include "session/session.h"

#include <algorithm>
#include <chrono>

#include "core/check.h"
#include "core/fault.h"
#include "core/log.h"
#include "image/image_io.h"
#include "transfer/bake.h"

namespace vkprt {

static_assert(ConvergeFilter::kSlots == Scheduler::kMaxFramesInFlight, "one filter range list per frame slot");
static_assert(ConvergeFilter::kRangeVertices == TRANSFER_THREADS, "filter ranges are the planner's chunks");

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double nowMs() { return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count(); }

std::vector<std::pair<uint32_t, uint32_t>> objectRanges(const transfer::Inputs& inputs) {
    std::vector<std::pair<uint32_t, uint32_t>> r;
    for (const gpu::TransferObject& o : inputs.objects) r.emplace_back(o.info.x, o.info.y);
    return r;
}

// Per global vertex, its planner chunk.
std::vector<uint32_t> vertexChunks(const UpdatePlanner& planner, size_t vertexCount) {
    std::vector<uint32_t> chunkOf(vertexCount, 0);
    for (uint32_t c = 0; c < planner.size(); ++c)
        for (uint32_t k = 0; k < planner.chunk(c).vertexCount; ++k) chunkOf[planner.chunk(c).firstVertex + k] = c;
    return chunkOf;
}

UpdatePlanner::Settings plannerSettings(const SessionOptions& o, uint32_t maxStep) {
    return {o.settings.samples, std::min(o.coarseSamples, o.settings.samples), maxStep};
}
} // namespace

Session::Session(vk::Context& ctx, Scene scene, const Probe& probe, const SessionOptions& options)
    : ctx_(ctx), options_(options), scene_(std::move(scene)), bvh_(bvh::buildBvh(scene_)),
      inputs_(transfer::prepareInputs(scene_, options.settings)), scheduler_(std::make_unique<Scheduler>(ctx)),
      transfer_(std::make_unique<TransferPass>(ctx, bvh_, inputs_, options.settings)),
      gpuScene_(std::make_shared<GpuScene>(ctx, scene_)), pass_(ctx, options.colorFormat),
      planner_(makeChunks(objectRanges(inputs_)), plannerSettings(options, transfer_->samplesPerDispatch())),
      known_(uint32_t(scene_.objects.size()), std::vector<uint32_t>(scene_.objects.size() * inputs_.visibilityWords)) {
    PRT_ASSERT(options.colorFormat == VK_FORMAT_R8G8B8A8_SRGB || options.colorFormat == VK_FORMAT_B8G8R8A8_SRGB,
               "a session's frame is 8-bit sRGB");
    for (const Object& o : scene_.objects) restMeshes_.push_back(scene_.meshes[o.mesh]);
    deformations_.assign(scene_.objects.size(), Deformation{DeformKind::Bend, 0.0f, 1.0f});
    rebuilding_.assign(scene_.objects.size(), 0);
    inUpdate_.assign(planner_.size(), 0);
    boxRays_.assign(planner_.size(), 1.0f);
    objectChunks_.assign(scene_.objects.size() + 1, uint32_t(planner_.size()));
    for (uint32_t i = planner_.size(); i-- > 0;) objectChunks_[planner_.chunk(i).object] = i;
    for (uint32_t o = uint32_t(scene_.objects.size()); o-- > 0;)
        objectChunks_[o] = std::min(objectChunks_[o], objectChunks_[o + 1]);

    bitsKnown_.assign(planner_.size(), 1);
    // The first estimate of the cost of a sample, until frames measure it: the bake's cost per ray (its samples
    // below the horizon are nearly free), or without a bake a guess (lavapipe's on two cores), until frames tell.
    CostModel::Costs prior;
    prior.msPerRay = 5e-4;
    const bool progressive = !options.cached && options.progressiveStart;
    if (options.cached) {
        const transfer::Result& c = *options.cached;
        PRT_ASSERT(c.vertexCount == inputs_.vertices.size() && c.bands == options.settings.bands &&
                       c.samples == options.settings.samples && c.visibility.size() == known_.rows().size(),
                   "the cached bake is of this scene and settings");
        vk::Buffer staged = transfer::uploadShownTransfer(ctx, c, options.settings.halfPrecision,
                                                          VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
        ctx.runOnce([&](VkCommandBuffer cmd) {
            VkBufferCopy all{0, 0, staged.size()};
            vkCmdCopyBuffer(cmd, staged.handle(), transfer_->shownTransfer().handle(), 1, &all);
        });
        known_ = KnownVisibility(uint32_t(scene_.objects.size()), c.visibility);
        bitsKnown_.assign(planner_.size(), 0);
    } else if (progressive) {
        firstBake_ = firstBakeClean_ = true;
        firstBakeStartMs_ = nowMs();
    } else {
        transfer::Result initial = transfer_->bake();
        transfer_->clearStatistics(); // frames count their own rays
        known_ = KnownVisibility(uint32_t(scene_.objects.size()), initial.visibility);
        startBakeRays_ = initial.raysTraced;
        startBakeSeconds_ = initial.seconds;
        prior.msPerRay = initial.seconds * 1000.0 / std::max<double>(1.0, double(initial.raysTraced));
    }
    prior.msPerSample = 0.1 * prior.msPerRay;
    cost_ = CostModel(prior);
    if (startBakeRays_ > 0) cost_.setMinMsPerRay(0.5 * prior.msPerRay); // a measured bake's cost per ray

    pass_.setRetire([this](std::shared_ptr<void> old) { scheduler_->retire(std::move(old)); });
    pass_.setProbe(probe);
    createFilter(progressive ? ConvergeFilter::Start::Empty : ConvergeFilter::Start::Converged);
    pass_.setLightingWindow(options.window, options.windowStrength);
    pass_.setVertexGroups(vertexChunks(planner_, inputs_.vertices.size()), uint32_t(planner_.size()));
    pass_.setDisplayMode(options.display);
    pass_.setAmbient(options.ambient);
    pass_.setDisplayFlags(options.displayFlags);
    view_.background = options.background;
    view_.width = options.width;
    view_.height = options.height;
    view_.camera = fitDepthRange(options.camera ? *options.camera
                                                : frameBounds(scene_.worldBounds(), float(options.width) / options.height),
                                 scene_.worldBounds());
    pass_.setToneMap(options.exposure, options.toneCurve);
    createTargets(options.width, options.height);
    if (progressive) restartAll(0.0);
}

Session::~Session() {
    if (scheduler_) scheduler_->waitAtShutdown(); // before the members its frames use go
}

// ---- edits ----------------------------------------------------------------------------------------------

void Session::setTransform(uint32_t object, const glm::mat4& worldFromObject) {
    PRT_ASSERT(object < scene_.objects.size(), "object index out of range");
    scene_.objects[object].worldFromObject = worldFromObject;
    if (std::find(moved_.begin(), moved_.end(), object) == moved_.end()) moved_.push_back(object);
}

void Session::setDeformation(uint32_t object, const Deformation& deformation) {
    PRT_ASSERT(object < scene_.objects.size(), "object index out of range");
    Object& o = scene_.objects[object];
    // Copy on write: a mesh other objects share gets a copy of its own for this object.
    bool shared = false;
    for (uint32_t i = 0; i < scene_.objects.size(); ++i) shared |= i != object && scene_.objects[i].mesh == o.mesh;
    if (shared) {
        scene_.meshes.push_back(scene_.meshes[o.mesh]);
        o.mesh = uint32_t(scene_.meshes.size() - 1);
    }
    applyDeformation(restMeshes_[object], deformation, scene_.meshes[o.mesh]);
    deformations_[object] = deformation;
    if (std::find(deformed_.begin(), deformed_.end(), object) == deformed_.end()) deformed_.push_back(object);
}

void Session::createTargets(uint32_t width, uint32_t height) {
    if (color_) scheduler_->retire(std::move(color_)); // recorded frames may still draw into them
    if (depth_) scheduler_->retire(std::move(depth_));
    color_ = std::make_shared<vk::Image>(
        ctx_, vk::ImageDesc{width, height, options_.colorFormat,
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                VK_IMAGE_USAGE_TRANSFER_DST_BIT}, // TRANSFER_DST: the cached background
        "session color");
    depth_ = std::make_shared<vk::Image>(ctx_, vk::ImageDesc{width, height, kDepthFormat,
                                                             VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                                                             VK_IMAGE_ASPECT_DEPTH_BIT},
                                         "session depth");
    view_.width = width;
    view_.height = height;
}

uint32_t Session::chunkOf(uint32_t vertex) const {
    const std::vector<Chunk>& chunks = planner_.chunks(); // consecutive, in vertex order
    auto after = std::upper_bound(chunks.begin(), chunks.end(), vertex,
                                  [](uint32_t v, const Chunk& c) { return v < c.firstVertex; });
    return uint32_t(after - chunks.begin()) - 1;
}

void Session::createFilter(ConvergeFilter::Start start) {
    const transfer::Settings& settings = options_.settings;
    filter_.reset();
    // the filter's counts, per chunk (every vertex of a chunk has its chunk's)
    shownCounts_.assign(planner_.size(), start == ConvergeFilter::Start::Converged ? settings.samples : 0u);
    std::string whyNot;
    if (options_.convergeFilter) {
        std::vector<uint32_t> first;
        for (const gpu::TransferObject& o : inputs_.objects) first.push_back(o.info.x);
        filter_ = ConvergeFilter::create(ctx_, scene_, restMeshes_, first, settings, transfer_->shownTransfer(), start,
                                         &whyNot);
    }
    if (!filter_ && options_.convergeFilter) {
        log::warning("the convergence filter is off: " + whyNot);
    }
    pass_.setTransfer({filter_ ? &filter_->output() : &transfer_->shownTransfer(), settings.bands,
                       settings.halfPrecision, transfer_->shownStrideBytes()});
}

std::vector<glm::uvec2> Session::filterRanges(std::span<const uint32_t> chunks) {
    // The vertices whose shown value a show may change (converge_filter.h): the shown vertices, and their
    // neighbours short of their full count (a vertex not shown yet in this update, or complete, shows its own
    // record; neighbourhoods are symmetric). Those alone, in runs of consecutive vertices (gaps of up to a
    // subgroup's 8 lanes filled: filtering a vertex again that nothing changed gives what it shows), of up to a
    // workgroup's 64: a shown chunk's neighbours lie in ~10 chunks (Morton order), mostly along its rim, and
    // filtering those whole chunks cost ~5 us a shown vertex on lavapipe.
    const std::vector<uint32_t>& offsets = filter_->neighbourOffsets();
    const std::vector<uint32_t>& indices = filter_->neighbourIndices();
    if (filterMark_.size() != inputs_.vertices.size()) filterMark_.assign(inputs_.vertices.size(), 0);
    std::vector<uint32_t> marked;
    auto mark = [&](uint32_t v) {
        if (!filterMark_[v]) {
            filterMark_[v] = 1;
            marked.push_back(v);
        }
    };
    const uint32_t full = options_.settings.samples;
    for (uint32_t c : chunks) {
        const Chunk& chunk = planner_.chunk(c);
        for (uint32_t v = chunk.firstVertex; v < chunk.firstVertex + chunk.vertexCount; ++v) {
            mark(v);
            for (uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
                const uint32_t count = shownCounts_[chunkOf(indices[e])];
                if (count > 0 && count < full) mark(indices[e]);
            }
        }
    }
    std::sort(marked.begin(), marked.end());
    constexpr uint32_t kGap = 8, kRun = ConvergeFilter::kRangeVertices;
    std::vector<glm::uvec2> ranges; // (first, count)
    for (uint32_t v : marked) {
        filterMark_[v] = 0;
        if (!ranges.empty() && v < ranges.back().x + ranges.back().y + kGap && v + 1 - ranges.back().x <= kRun)
            ranges.back().y = v + 1 - ranges.back().x;
        else
            ranges.emplace_back(v, 1u);
    }
    if (ranges.size() > planner_.size()) { // scattered beyond the filter's lists (2 x chunks, with the jobs'):
        // the chunks that hold them, whole
        const std::vector<uint32_t> vertexChunk = vertexChunks(planner_, inputs_.vertices.size());
        std::vector<uint32_t> whole;
        for (uint32_t v : marked) whole.push_back(vertexChunk[v]);
        whole.erase(std::unique(whole.begin(), whole.end()), whole.end()); // sorted with the vertices
        ranges.clear();
        for (uint32_t c : whole) ranges.emplace_back(planner_.chunk(c).firstVertex, planner_.chunk(c).vertexCount);
    }
    return ranges;
}

void Session::resize(uint32_t width, uint32_t height) {
    PRT_ASSERT(width > 0 && height > 0, "a frame has pixels");
    if (width == view_.width && height == view_.height) return;
    createTargets(width, height);
}

float Session::deformationAmount(uint32_t object) const { return deformations_.at(object).amount; }

void Session::invalidate(const std::vector<uint32_t>& chunks, uint32_t edited, bool deformed, const Bounds& before,
                         const Bounds& editBox) {
    if (chunks.empty()) return;
    firstBakeClean_ = false; // a first bake this edit joins is not the file's
    endingFrame_ = 0; // whatever was about to end goes on
    if (!update_) {
        update_ = UpdateRecord{};
        update_->startFrame = scheduler_->frameIndex();
        update_->start = pending_.empty() ? 0.0 : pending_.back().t;
    }
    const glm::mat4 clip = view_.camera.clipFromWorld(float(view_.width) / view_.height);
    // Objects all of whose chunks restart get their visibility row rebuilt from scratch; the others keep
    // theirs (a union, so still conservative).
    std::vector<uint32_t> perObject(scene_.objects.size(), 0);
    // Which rays to trace again: the edited object's own vertices all but those it blocks itself (a rigid move)
    // or all (a deformation); the others' only those that were blocked into the box the object left, or that
    // escaped into the box it entered.
    for (uint32_t c : chunks) {
        const bool own = planner_.chunk(c).object == edited;
        uint32_t mode = own ? (deformed ? TRANSFER_TRACE_ALL : TRANSFER_TRACE_UNLESS_SELF) : TRANSFER_TRACE_BOX;
        if (options_.retrace == RetraceRule::Full || (own && options_.retrace == RetraceRule::NoSelfBits) ||
            !bitsKnown_[c])
            mode = TRANSFER_TRACE_ALL;
        bitsKnown_[c] = 1; // every ray of it is traced again where they were not known
        planner_.invalidate(c, mode, before, editBox);
        if (planner_.mode(c) == TRANSFER_TRACE_BOX) {
            boxRays_[c] = boxRaysPerSampleBound(inputs_, planner_.chunk(c), planner_.oldBox(c), planner_.newBox(c));
            planner_.setBoxRaysBound(c, boxRays_[c]);
        }
        restarted_.emplace_back(planner_.chunk(c).firstVertex, planner_.chunk(c).vertexCount);
        planner_.setPriority(c, chunkPriority(inputs_, planner_.chunk(c), editBox, clip));
        ++perObject[planner_.chunk(c).object];
        if (!inUpdate_[c]) {
            inUpdate_[c] = 1;
            update_->vertices += planner_.chunk(c).vertexCount;
        }
    }
    // An object whose every chunk traces every ray again rebuilds its visibility row from scratch; the others
    // add to theirs (the rays they do not trace keep what they hit), so the rows stay conservative.
    for (uint32_t o = 0; o < perObject.size(); ++o) {
        if (!perObject[o]) continue;
        bool all = perObject[o] == objectChunks_[o + 1] - objectChunks_[o];
        for (uint32_t k = objectChunks_[o]; k < objectChunks_[o + 1] && all; ++k)
            all = planner_.mode(k) == TRANSFER_TRACE_ALL;
        rebuilding_[o] = all;
        if (all) clearRows_.push_back(o);
    }
}

void Session::applyEdits(VkCommandBuffer graphics) {
    if (moved_.empty() && deformed_.empty()) return;
    VkCommandBuffer compute = scheduler_->computeCommands();
    vk::UploadArena& uploads = scheduler_->uploads();
    const float pad = transfer::contactBand(inputs_);
    std::vector<uint32_t> edited = moved_;
    for (uint32_t o : deformed_)
        if (std::find(edited.begin(), edited.end(), o) == edited.end()) edited.push_back(o);
    std::vector<Bounds> before;
    for (uint32_t o : edited) before.push_back(objectBounds(inputs_, o, pad));

    transfer::updateInputs(scene_, options_.settings, edited, inputs_);
    if (!deformed_.empty()) {
        // New shapes: every bottom level again (a deformed mesh's tree changes shape), new bindings, new drawn
        // geometry; the old ones live until the frames using them are done.
        bvh_ = bvh::buildBvh(scene_);
        scheduler_->retire(transfer_->replaceBvh(bvh_));
        std::shared_ptr<const GpuMaterials> materials = gpuScene_->materials(); // textures stay as they are
        scheduler_->retire(std::move(gpuScene_));
        gpuScene_ = std::make_shared<GpuScene>(ctx_, scene_, std::move(materials));
    } else {
        bvh::rebuildTopLevel(bvh_, scene_);
        transfer_->recordUploadTopLevel(compute, uploads, bvh_);
        gpuScene_->recordUpdateObjects(graphics, uploads, scene_);
    }
    transfer_->recordUploadInputs(compute, uploads, inputs_, edited);

    for (size_t k = 0; k < edited.size(); ++k) {
        Bounds after = objectBounds(inputs_, edited[k], pad);
        const bool deformed = std::find(deformed_.begin(), deformed_.end(), edited[k]) != deformed_.end();
        invalidate(affectedChunks(planner_.chunks(), inputs_, edited[k], before[k], after, known_), edited[k], deformed,
                   before[k], after);
        if (update_) ++update_->edits;
    }
    if (filter_ && !deformed_.empty()) filter_->recordUpdateWeights(graphics, scheduler_->uploads(), scene_, deformed_);
    moved_.clear();
    deformed_.clear();
}

// ---- frames ---------------------------------------------------------------------------------------------

Session::ObjectProgress Session::updateObjectProgress() const {
    std::vector<uint8_t> state(scene_.objects.size(), 0); // 1: in the update, 2: with a chunk still to do
    for (uint32_t c = 0; c < planner_.size(); ++c) {
        if (!inUpdate_[c]) continue;
        uint8_t& s = state[planner_.chunk(c).object];
        s = std::max<uint8_t>(s, planner_.complete(c) ? 1 : 2);
    }
    ObjectProgress p;
    for (uint8_t s : state) {
        p.queued += s != 0;
        p.done += s == 1;
    }
    return p;
}

namespace {
double median(const std::deque<double>& values) {
    if (values.empty()) return 0.0;
    std::vector<double> sorted(values.begin(), values.end());
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    return sorted[sorted.size() / 2];
}
} // namespace

double Session::budgetMs() const {
    const double target = 1000.0 / options_.targetHz;
    // The median of the last frames' render times: lavapipe's share of two cores makes single frames jump by
    // half their time, and a mean would let every jump shrink the next budgets.
    const double render = renderTimes_.empty() ? 0.5 * target : median(renderTimes_);
    return std::max(target - render - options_.marginMs - hostReserveMs_, 0.0);
}

std::vector<gpu::TransferJob> Session::planJobs(uint64_t frame, std::vector<uint32_t>& chunks) {
    if (options_.samplesPerFrame > 0) { // deterministic: the same jobs on any machine
        updateBudget_ = {0.0, false, options_.samplesPerFrame};
        return planner_.plan(options_.samplesPerFrame, frame, &chunks);
    }
    const JobCosts& c = cost_.costs();
    // at least kMinUpdateShare of every frame (of the target frame time, or of the drawing's device time when it
    // takes longer), so that an update advances even when rendering (and a window's presenting) already fill the
    // frame: frames then run that much longer, no more
    double fits = budgetMs();
    const double drawing = renderTimes_.empty() ? 0.0 : median(renderTimes_);
    const double minimum = (firstBake_ ? kFirstBakeShare : kMinUpdateShare) * std::max(1000.0 / options_.targetHz, drawing);
    // Until a frame of this update has been measured, its jobs' costs rest on guesses (the bake's cost per ray,
    // each trace mode's rays per sample from earlier updates or a prior); the first frame of an update planned
    // against the whole budget ran 1.6x over it and made the update's slowest frame. Half the budget until then.
    if (update_ && lastMeasuredFrame_ < update_->startFrame) fits *= 0.5;
    updateBudget_ = {std::max(fits, minimum), fits < minimum, 0};
    const JobCosts& show = showCost_.costs();
    return planner_.plan(
        updateBudget_.ms - c.fixedMs - show.fixedMs,
        [&](uint32_t chunk, uint64_t vertexSamples) {
            double rays = planner_.raysPerSample(chunk);
            if (rays < 0.0) { // nothing counted since its invalidation: its mode's running mean, or a box's bound
                rays = cost_.raysPerSample(planner_.mode(chunk));
                if (planner_.mode(chunk) == TRANSFER_TRACE_BOX) rays = std::min(rays, double(boxRays_[chunk]));
            }
            // showing it: a job that completes its chunk is filtered alone (filterRanges), one that does not
            // with its neighbourhood (the show cost's second term)
            const uint32_t vertices = planner_.chunk(chunk).vertexCount;
            const bool completes = planner_.nextSample(chunk) + vertexSamples / vertices >= options_.settings.samples;
            return double(vertexSamples) * (c.msPerSample + c.msPerRay * rays) +
                   (completes ? show.msPerSample : show.msPerRay) * vertices;
        },
        frame, &chunks);
}

void Session::collectFinished(uint32_t slotIndex) {
    // The slot's previous frame has finished: its statistics and capture are readable.
    SlotState& slot = slots_[slotIndex];
    if (slot.collected) return;
    slot.collected = true;
    if (!slot.jobs.empty()) {
        TransferPass::Statistics stats = transfer_->readStatistics(slotIndex);
        for (FrameRecord& r : pending_)
            if (r.frame == slot.frame) r.rays = stats.rays;
        // Each chunk's rays per sample (over its jobs: splitJobs puts a chunk's halves side by side): the cost of
        // its next step, unless the chunk started over since.
        for (size_t i = 0; i < slot.jobs.size() && i < stats.jobRays.size();) {
            const uint32_t chunk = slot.chunks[i];
            uint64_t samples = 0, rays = 0;
            const uint32_t mode = slot.jobs[i].mode;
            const bool current = planner_.generation(chunk) == slot.generations[i];
            for (; i < slot.jobs.size() && i < stats.jobRays.size() && slot.chunks[i] == chunk; ++i) {
                const gpu::TransferJob& j = slot.jobs[i];
                samples += uint64_t(j.vertexCount) * (j.sampleEnd - j.firstSample);
                rays += stats.jobRays[i];
            }
            cost_.observeJob(mode, samples, rays);
            if (current) planner_.setRaysPerSample(chunk, float(double(rays) / double(samples)));
        }
        if (stats.loopBudgetExceeded) {
            // lavapipe cut the dispatch short: its sums and those built on them are garbage. Start those
            // chunks over with shorter steps.
            transfer_->halveSamplesPerDispatch();
            planner_.setMaxStep(transfer_->samplesPerDispatch());
            for (SlotState& s : slots_)
                for (uint32_t c : s.chunks) {
                    planner_.invalidate(c, TRANSFER_TRACE_ALL);
                    restarted_.emplace_back(planner_.chunk(c).firstVertex, planner_.chunk(c).vertexCount);
                }
        }
        known_.unite(stats.visibility);
        for (uint32_t o : slot.completedObjects)
            if (rebuilding_[o]) {
                known_.replace(o, stats.visibility);
                rebuilding_[o] = 0;
            }
    }
    if (slot.keepImage) {
        slot.captureBuffer.invalidate();
        const uint8_t* bytes = static_cast<const uint8_t*>(slot.captureBuffer.mapped());
        FrameImage image{slot.frame, slot.t, slot.captureWidth, slot.captureHeight,
                         std::vector<uint8_t>(bytes, bytes + size_t(slot.captureWidth) * slot.captureHeight * 4)};
        if (options_.colorFormat == VK_FORMAT_B8G8R8A8_SRGB)
            for (size_t i = 0; i < image.rgba.size(); i += 4) std::swap(image.rgba[i], image.rgba[i + 2]);
        images_.push_back(std::move(image));
        slot.keepImage = false;
    }
    if (!slot.capture.empty()) {
        // The PNG is encoded beside the frame loop (a 720p one takes a quarter of a second), from a copy.
        slot.captureBuffer.invalidate();
        const uint8_t* bytes = static_cast<const uint8_t*>(slot.captureBuffer.mapped());
        auto pixels = std::make_shared<std::vector<uint8_t>>(bytes, bytes + size_t(slot.captureWidth) *
                                                                                slot.captureHeight * 4);
        const bool bgra = options_.colorFormat == VK_FORMAT_B8G8R8A8_SRGB;
        captureWrites_.push_back(std::async(std::launch::async, [path = slot.capture, w = slot.captureWidth,
                                                                 h = slot.captureHeight, pixels, bgra] {
            if (bgra)
                for (size_t i = 0; i < pixels->size(); i += 4) std::swap((*pixels)[i], (*pixels)[i + 2]);
            return writePng(path, w, h, pixels->data());
        }));
        slot.capture.clear();
    }
}

void Session::joinCaptures(bool all) {
    for (auto it = captureWrites_.begin(); it != captureWrites_.end();) {
        if (!all && it->wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
            ++it;
            continue;
        }
        Status s = it->get();
        if (!s && !captureError_) captureError_ = s.error();
        it = captureWrites_.erase(it);
    }
}

void Session::setTransferSettings(const transfer::Settings& settings) {
    PRT_ASSERT(settings.samples >= 1 && settings.bands >= 1 && settings.bands <= sh::kMaxBands, "transfer settings");
    pendingSettings_ = settings;
}

void Session::applyTransferSettings(const transfer::Settings& settings, double t) {
    const transfer::Settings& old = options_.settings;
    if (settings.samples == old.samples && settings.bands == old.bands && settings.seed == old.seed &&
        settings.halfPrecision == old.halfPrecision)
        return;
    // A user's change, not a frame: the frames in flight finish first (their jobs belong to the old pass).
    firstBakeClean_ = false;
    scheduler_->waitAll();
    for (uint32_t k = 1; k <= Scheduler::kMaxFramesInFlight; ++k)
        collectFinished((scheduler_->slot() + k) % Scheduler::kMaxFramesInFlight);
    takeTimes();
    retireRecords(scheduler_->frameIndex());
    for (SlotState& s : slots_) {
        s.jobs.clear();
        s.chunks.clear();
        s.generations.clear();
        s.completedObjects.clear();
    }
    const bool sameLayout = settings.bands == old.bands && settings.halfPrecision == old.halfPrecision;
    options_.settings = settings;
    inputs_ = transfer::prepareInputs(scene_, settings, inputs_.epsilon);
    auto next = std::make_unique<TransferPass>(ctx_, bvh_, inputs_, settings);
    if (sameLayout) { // the old shading stays on screen until the new estimates land
        ctx_.runOnce([&](VkCommandBuffer cmd) {
            VkBufferCopy all{0, 0, transfer_->shownTransfer().size()};
            vkCmdCopyBuffer(cmd, transfer_->shownTransfer().handle(), next->shownTransfer().handle(), 1, &all);
        });
    }
    scheduler_->retire(std::shared_ptr<TransferPass>(std::move(transfer_)));
    transfer_ = std::move(next);
    if (filter_) scheduler_->retire(std::shared_ptr<ConvergeFilter>(std::move(filter_)));
    restarted_.clear();
    planner_ = UpdatePlanner(makeChunks(objectRanges(inputs_)), plannerSettings(options_, transfer_->samplesPerDispatch()));
    createFilter(sameLayout ? ConvergeFilter::Start::Restarting : ConvergeFilter::Start::Empty);
    restartAll(t);
}

void Session::restartAll(double t) {
    // Everything is recomputed, every ray traced, every visibility row rebuilt: an update like any other.
    endingFrame_ = 0;
    if (!update_) {
        update_ = UpdateRecord{};
        update_->startFrame = scheduler_->frameIndex() + 1;
        update_->start = t;
    }
    ++update_->edits;
    const glm::mat4 clip = view_.camera.clipFromWorld(float(view_.width) / view_.height);
    const Bounds everything = scene_.worldBounds();
    for (uint32_t c = 0; c < planner_.size(); ++c) {
        planner_.invalidate(c, TRANSFER_TRACE_ALL);
        planner_.setPriority(c, chunkPriority(inputs_, planner_.chunk(c), everything, clip));
        if (!inUpdate_[c]) {
            inUpdate_[c] = 1;
            update_->vertices += planner_.chunk(c).vertexCount;
        }
    }
    for (uint32_t o = 0; o < scene_.objects.size(); ++o) rebuilding_[o] = 1;
    bitsKnown_.assign(planner_.size(), 1);
}

// One frame, in the steps below: start it (settings, finished frames, the record), apply the edits, show the
// previous frame's estimates, draw, capture, plan and record this frame's jobs, count, submit, end the update.
void Session::frame(double t, const FrameOutput* output) {
    if (pendingSettings_) {
        transfer::Settings s = *pendingSettings_;
        pendingSettings_.reset();
        applyTransferSettings(s, t);
    }
    // VKPRT_FAULT=device-lost-in-update@N (core/fault.h): the device is lost in the Nth frame of updates
    if (update_ && fault::hit("device-lost-in-update")) ctx_.loseDevice("the frame loop, during an update");
    const double startMs = nowMs();
    scheduler_->beginFrame(); // waits for the frame two back
    const Clock::time_point cpu0 = Clock::now();
    FrameRecord record = startFrame(t, startMs);
    const uint32_t slotIndex = scheduler_->slot();
    SlotState& slot = slots_[slotIndex];
    SlotState& previous = slots_[(slotIndex + Scheduler::kMaxFramesInFlight - 1) % Scheduler::kMaxFramesInFlight];

    VkCommandBuffer graphics = scheduler_->graphicsCommands();
    applyEdits(graphics);
    if (update_ && update_->startFrame == record.frame) update_->start = t;

    // Graphics: the previous frame's estimates into the shown transfer, then the frame.
    std::vector<GpuTicket> graphicsWaits, computeWaits;
    const PassMarker endPass = [this](FramePass p) { scheduler_->endPass(p); };
    const Shown shown = recordShownEstimates(graphics, previous, slotIndex, record, t, endPass);
    if (shown.showing) graphicsWaits.push_back(previous.compute);
    updateHighlights();
    pass_.record(graphics, scheduler_->uploads(), *gpuScene_, view_, *color_, *depth_, endPass);
    record.partialRadiance = pass_.lastRadianceWork() == ScenePass::RadianceWork::Partial;
    const VkImageLayout colorLayout = recordCapture(graphics, slot, t, endPass);
    // The caller's commands on the finished frame (a viewer: the copy to its swapchain image and an overlay).
    if (output && output->record) output->record(graphics, *color_, colorLayout);

    // Compute: visibility rows that start over, this frame's jobs, their statistics.
    recordCompute(slot, slotIndex, record.frame);
    // The dispatch overwrites the output slot that the previous frame's graphics copied from.
    if (shown.showing) computeWaits.push_back(previous.graphics);
    countWork(slot, record);

    Scheduler::Submitted submitted =
        output ? scheduler_->endFrame(graphicsWaits, computeWaits, output->waits, output->signals)
               : scheduler_->endFrame(graphicsWaits, computeWaits);
    slot.compute = submitted.compute;
    slot.graphics = submitted.graphics;
    lastGraphics_ = submitted.graphics;
    record.cpuMs = msSince(cpu0);
    pending_.push_back(record);
    endUpdateIfDone(record.frame, t, shown.ending, !slot.jobs.empty());
}

// The finished frames' results and times, and this frame's record (`startMs`: when frame() began).
FrameRecord Session::startFrame(double t, double startMs) {
    collectFinished(scheduler_->slot());
    joinCaptures(false);
    takeTimes();
    retireRecords(scheduler_->frameIndex() - Scheduler::kMaxFramesInFlight);

    FrameRecord record;
    record.frame = scheduler_->frameIndex();
    record.t = t;
    record.wallMs = lastFrameStart_ > 0.0 ? startMs - lastFrameStart_ : 0.0;
    lastFrameStart_ = startMs;
    return record;
}

// The previous frame's estimates into the shown transfer (and through the convergence filter), when that frame
// was the one before this and planned jobs worth showing; the restarted chunks' filter counts reset first.
Session::Shown Session::recordShownEstimates(VkCommandBuffer graphics, const SlotState& previous, uint32_t slotIndex,
                                             FrameRecord& record, double t, const PassMarker& endPass) {
    // An estimate goes on screen once its chunk has at least the coarse step's samples: the one small job an
    // overfull frame gets (UpdatePlanner::kMinStepSamples) would otherwise show S + (N/k) D with k = 8, a
    // blotch; until then the old shading stays.
    std::vector<gpu::TransferJob> shownJobs;
    std::vector<uint32_t> shownChunks;
    const uint32_t showFrom = std::min(options_.coarseSamples, options_.settings.samples);
    for (size_t i = 0; i < previous.jobs.size(); ++i)
        if (previous.jobs[i].sampleEnd >= showFrom) {
            shownJobs.push_back(previous.jobs[i]);
            shownChunks.push_back(previous.chunks[i]);
        }
    Shown shown;
    shown.showing = !shownJobs.empty() && previous.frame + 1 == record.frame;
    // this frame shows the running update's last estimates (the update ends with it)
    shown.ending = update_ && shown.showing && previous.frame == endingFrame_ && endingFrame_ != 0;
    if (filter_ && !restarted_.empty()) { // a chunk invalidated twice (two edits in a frame) is filled once
        std::sort(restarted_.begin(), restarted_.end(), [](const glm::uvec2& a, const glm::uvec2& b) { return a.x < b.x; });
        restarted_.erase(std::unique(restarted_.begin(), restarted_.end()), restarted_.end());
        filter_->recordInvalidate(graphics, restarted_);
        for (const glm::uvec2& r : restarted_) shownCounts_[chunkOf(r.x)] = 0;
    }
    restarted_.clear();
    if (!shown.showing) return shown;
    transfer_->recordShow(graphics, (slotIndex + 1) % Scheduler::kMaxFramesInFlight, shownJobs);
    endPass(FramePass::Show);
    for (const gpu::TransferJob& j : shownJobs) {
        record.shownVertices += j.vertexCount;
        if (j.sampleEnd < options_.settings.samples) record.shownPartialVertices += j.vertexCount;
    }
    // What the scene pass shades with changed there: its radiance pass shades those vertices again.
    std::vector<glm::uvec2> written;
    if (filter_) {
        for (size_t i = 0; i < shownJobs.size(); ++i) shownCounts_[shownChunks[i]] = shownJobs[i].sampleEnd;
        written = filterRanges(shownChunks);
        filter_->recordShow(graphics, slotIndex, shownJobs, written);
        if (shown.ending) filter_->recordSettle(graphics);
        endPass(FramePass::Filter);
    } else {
        for (const gpu::TransferJob& j : shownJobs) written.emplace_back(j.firstVertex, j.vertexCount);
    }
    if (shown.ending) pass_.transferWritten(); // the settled transfer, everywhere

    else pass_.transferWritten(written);
    if (update_ && !update_->firstVisibleFrame) {
        update_->firstVisibleFrame = record.frame;
        update_->firstVisible = t;
    }
    return shown;
}

// With highlights on: the chunks being recomputed, and the rest of their objects.
void Session::updateHighlights() {
    if (pass_.displayFlags() == 0) return;
    std::vector<uint32_t> flags(planner_.size(), 0), objectBusy(scene_.objects.size(), 0);
    for (uint32_t c = 0; c < planner_.size(); ++c)
        if (inUpdate_[c] && !planner_.complete(c)) {
            flags[c] = DISPLAY_FLAG_QUEUED;
            objectBusy[planner_.chunk(c).object] = 1;
        }
    for (uint32_t c = 0; c < planner_.size(); ++c)
        if (!flags[c] && objectBusy[planner_.chunk(c).object]) flags[c] = DISPLAY_FLAG_AFFECTED;
    pass_.setGroupFlags(std::move(flags));
}

// A requested capture or kept image: the frame copied into the slot's readback buffer, written or kept once the
// frame has finished. Returns the colour image's layout after it.
VkImageLayout Session::recordCapture(VkCommandBuffer graphics, SlotState& slot, double t, const PassMarker& endPass) {
    if (!captureRequest_ && !imageRequest_) return VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    const VkDeviceSize bytes = VkDeviceSize(view_.width) * view_.height * 4;
    if (slot.captureBuffer && slot.captureBuffer.size() != bytes) slot.captureBuffer = vk::Buffer{}; // resized:
                                                                 // its last frame has finished (beginFrame)
    if (!slot.captureBuffer)
        slot.captureBuffer = vk::Buffer(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryKind::Readback,
                                        "capture readback");
    // the colour writes -> the copy (the image left in TRANSFER_SRC_OPTIMAL) -> the host, once the frame has
    // finished
    vk::recordColorReadback(graphics, *color_, slot.captureBuffer,
                            {VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                             VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT},
                            {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_NONE, 0});
    endPass(FramePass::Capture);
    slot.capture = captureRequest_.value_or(std::string());
    slot.keepImage = imageRequest_;
    slot.t = t;
    slot.captureWidth = view_.width;
    slot.captureHeight = view_.height;
    captureRequest_.reset();
    imageRequest_ = false;
    return VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
}

// The frame's compute work: the visibility rows that start over, then the jobs the planner picks for the
// budget, their statistics, and which objects they complete.
void Session::recordCompute(SlotState& slot, uint32_t slotIndex, uint64_t frame) {
    std::sort(clearRows_.begin(), clearRows_.end());
    clearRows_.erase(std::unique(clearRows_.begin(), clearRows_.end()), clearRows_.end());
    if (!clearRows_.empty()) transfer_->recordClearVisibility(scheduler_->computeCommands(), clearRows_);
    clearRows_.clear();
    slot.jobs = splitJobs(planJobs(frame, slot.chunks), slot.chunks, 4, transfer_->jobCapacity());
    slot.generations.clear();
    for (uint32_t c : slot.chunks) slot.generations.push_back(planner_.generation(c));
    slot.frame = frame;
    slot.completedObjects.clear();
    slot.collected = false;
    if (slot.jobs.empty()) return;
    VkCommandBuffer compute = scheduler_->computeCommands();
    transfer_->recordJobs(compute, slotIndex, slot.jobs);
    transfer_->recordStatistics(compute, slotIndex);
    // objects whose every chunk is now complete, with one of them completed by this frame
    for (uint32_t c : slot.chunks) {
        uint32_t o = planner_.chunk(c).object;
        if (!planner_.complete(c) ||
            std::find(slot.completedObjects.begin(), slot.completedObjects.end(), o) != slot.completedObjects.end())
            continue;
        bool all = true;
        for (uint32_t k = objectChunks_[o]; k < objectChunks_[o + 1] && all; ++k) all = planner_.complete(k);
        if (all) slot.completedObjects.push_back(o);
    }
}

// The record's count of the frame's work, and the running update's.
void Session::countWork(const SlotState& slot, FrameRecord& record) {
    record.jobs = uint32_t(slot.jobs.size());
    for (const gpu::TransferJob& j : slot.jobs) record.samples += uint64_t(j.vertexCount) * (j.sampleEnd - j.firstSample);
    record.updating = update_.has_value();
    if (!update_) return;
    update_->samples += record.samples;
    record.queued = update_->vertices;
    for (uint32_t c = 0; c < planner_.size(); ++c)
        if (inUpdate_[c] && planner_.complete(c)) record.done += planner_.chunk(c).vertexCount;
}

// The update ends with the frame that shows its last jobs (the next one, when this frame completed it).
void Session::endUpdateIfDone(uint64_t frame, double t, bool ending, bool plannedJobs) {
    if (ending) {
        if (firstBake_) {
            firstBake_ = false;
            firstBakeDone_ = firstBakeClean_;
        }
        update_->endFrame = frame;
        update_->end = t;
        updates_.push_back(*update_);
        update_.reset();
        std::fill(inUpdate_.begin(), inUpdate_.end(), 0);
        endingFrame_ = 0;
    }
    if (update_ && planner_.complete() && plannedJobs) endingFrame_ = frame;
}

void Session::takeTimes() {
    // Device times of finished frames: the render time and the cost of a sample, as running means.
    for (const Scheduler::FrameTimes& ft : scheduler_->takeFinishedTimes()) {
        for (FrameRecord& r : pending_) {
            if (r.frame != ft.frame) continue;
            r.graphicsMs = ft.graphicsMs;
            r.computeMs = ft.computeMs;
            r.frameMs = lastGraphicsEndMs_ > 0.0 ? ft.graphicsEndMs - lastGraphicsEndMs_ : 0.0;
            r.passMs = ft.passMs;
            r.passMask = ft.passMask;
            const double showMs = r.showingMs(); // the rest of the graphics is the drawing
            if (r.shownVertices > 0 && ft.passMask != 0)
                showCost_.observe(r.shownVertices - r.shownPartialVertices, r.shownPartialVertices, showMs);
            if (ft.graphicsMs > 0.0) {
                renderTimes_.push_back(std::max(ft.graphicsMs - showMs, 0.0));
                if (renderTimes_.size() > 15) renderTimes_.pop_front();
            }
        }
        lastGraphicsEndMs_ = ft.graphicsEndMs;
        lastDeviceMs_ = ft.graphicsMs + ft.computeMs;
    }
}

void Session::retireRecords(uint64_t lastFinished) {
    // Records whose times and statistics are both in leave the queue, oldest first; their rays count for the
    // update they belong to.
    while (!pending_.empty() && pending_.front().frame <= lastFinished) {
        FrameRecord r = pending_.front();
        pending_.pop_front();
        if (r.samples > 0 && r.computeMs > 0.0) {
            cost_.observe(r.samples, r.rays, r.computeMs);
            lastMeasuredFrame_ = std::max(lastMeasuredFrame_, r.frame);
        }
        if (update_ && update_->startFrame <= r.frame) update_->rays += r.rays;
        else if (!updates_.empty() && updates_.back().startFrame <= r.frame && r.frame <= updates_.back().endFrame)
            updates_.back().rays += r.rays;
        finished_.push_back(r);
    }
}

void Session::finish() {
    scheduler_->waitAll();
    joinCaptures(true);
    // Every frame has finished: the slots' statistics and captures, oldest frame first, and the last times.
    const uint32_t newest = scheduler_->slot();
    for (uint32_t k = 1; k <= Scheduler::kMaxFramesInFlight; ++k)
        collectFinished((newest + k) % Scheduler::kMaxFramesInFlight);
    takeTimes();
    retireRecords(scheduler_->frameIndex());
}

std::vector<FrameRecord> Session::takeFrames() {
    std::vector<FrameRecord> out;
    out.swap(finished_);
    return out;
}

transfer::Result Session::readShown() {
    scheduler_->waitAll();
    return transfer_->readBack();
}

transfer::Result Session::readStartBake() {
    PRT_ASSERT(scheduler_->frameIndex() == 0 && !options_.cached && !options_.progressiveStart, "a bake, no frames");
    transfer::Result r = readShown();
    r.visibility = known_.rows();
    r.raysTraced = startBakeRays_;
    r.seconds = startBakeSeconds_;
    return r;
}

std::optional<transfer::Result> Session::takeFirstBake() {
    if (!firstBakeDone_) return std::nullopt;
    firstBakeDone_ = false;
    transfer::Result r = readShown();
    r.visibility = known_.rows(); // every object's every ray traced: the rows are exact
    r.raysTraced = updates_.empty() ? 0 : updates_.back().rays;
    r.seconds = (nowMs() - firstBakeStartMs_) / 1000.0;
    return r;
}

std::vector<float> Session::readDisplayed() {
    scheduler_->waitAll();
    return filter_ ? filter_->readOutput() : transfer_->readBack().coefficients;
}

transfer::Result Session::bakeReference() {
    scheduler_->waitAll();
    bvh::BvhScene bvh = bvh::buildBvh(scene_);
    transfer::Inputs inputs = transfer::prepareInputs(scene_, options_.settings, inputs_.epsilon);
    TransferPass pass(ctx_, bvh, inputs, options_.settings);
    return pass.bake();
}

} // namespace vkprt
