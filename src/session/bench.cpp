// src/session/bench.cpp: playing a script against a Session (through session/runner.h's SessionRunner) until its
// updates settle, the image-error runs, and the report's summaries and JSON.
#include "session/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/check.h"
#include "core/file_io.h"
#include "core/json.h"
#include "core/version.h"
#include "core/log.h"
#include "session/runner.h"
#include "transfer/cache.h"
#include "vk/resources.h"

namespace vkprt {

FrameSummary summarize(std::vector<double> v) {
    FrameSummary s;
    s.count = v.size();
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    const size_t rank = size_t(std::ceil(0.95 * double(v.size()))); // nearest rank
    s.p95 = v[std::max<size_t>(rank, 1) - 1];
    s.max = v.back();
    double sum = 0.0;
    for (double x : v) sum += x;
    s.mean = sum / double(v.size());
    return s;
}

namespace {
PassSummary summarizePasses(const std::vector<const FrameRecord*>& frames) {
    PassSummary s;
    for (const FrameRecord* f : frames) s.of += f->passMask != 0; // timed
    for (uint32_t p = 0; p < kFramePassCount; ++p) {
        std::vector<double> ms;
        for (const FrameRecord* f : frames)
            if (f->passMask & (1u << p)) ms.push_back(f->passMs[p]);
        if (ms.empty()) continue;
        s.medianMs[p] = summarize(ms).median;
        s.frames[p] = ms.size();
        s.mask |= 1u << p;
    }
    return s;
}
} // namespace

void summarizeFrames(BenchReport& report, uint32_t warmupFrames) {
    std::vector<double> idle, busy, idleWall, busyWall, idleGraphics;
    std::vector<const FrameRecord*> idleFrames, busyFrames;
    for (const FrameRecord& f : report.frames) {
        if (f.frameMs <= 0.0) continue; // the first frame has no interval
        if (f.updating) {
            busy.push_back(f.frameMs);
            busyWall.push_back(f.wallMs);
            busyFrames.push_back(&f);
        } else if (f.frame > warmupFrames) {
            idle.push_back(f.frameMs);
            idleWall.push_back(f.wallMs);
            idleGraphics.push_back(f.graphicsMs);
            idleFrames.push_back(&f);
        }
    }
    report.idle = summarize(idle);
    report.update = summarize(busy);
    report.idleWall = summarize(idleWall);
    report.updateWall = summarize(busyWall);
    report.idleGraphics = summarize(idleGraphics);
    report.idlePasses = summarizePasses(idleFrames);
    report.updatePasses = summarizePasses(busyFrames);
    std::vector<double> added, ratio;
    for (const FrameRecord* f : busyFrames) {
        if (f->passMask == 0 || f->graphicsMs <= 0.0) continue;
        const double showing = f->showingMs();
        const double drawing = f->graphicsMs - showing;
        if (drawing <= 0.0) continue;
        added.push_back(f->computeMs + showing);
        ratio.push_back((drawing + f->computeMs + showing) / drawing);
    }
    report.updateAddedMs = summarize(added);
    report.updateFrameRatio = summarize(ratio);
}

void MemoryTrack::sample(const Session& session, size_t ownBytes) {
    samples_.push_back({hostResidentBytes(), hostHeapBytes(), vk::liveDeviceMemoryBytes(),
                        session.keptFrameBytes() + ownBytes + samples_.capacity() * sizeof(Bytes)});
}

BenchReport::Memory MemoryTrack::summary() const {
    BenchReport::Memory m;
    if (samples_.empty()) return m;
    m.frames = samples_.size();
    m.warmFrame = std::min<uint64_t>(std::max<uint64_t>(m.frames / 10, 100), m.frames) - 1;
    const Bytes& warm = samples_[m.warmFrame];
    const Bytes& end = samples_.back();
    m.hostWarm = warm.host;
    m.heapWarm = warm.heap;
    m.deviceWarm = warm.device;
    m.recordsWarm = warm.records;
    m.hostEnd = end.host;
    m.heapEnd = end.heap;
    m.deviceEnd = end.device;
    m.recordsEnd = end.records;
    m.midFrame = std::max<uint64_t>(m.frames / 2, 1) - 1;
    m.hostMid = samples_[m.midFrame].host;
    m.recordsMid = samples_[m.midFrame].records;
    for (size_t i = m.warmFrame; i < samples_.size(); ++i) {
        m.hostMost = std::max(m.hostMost, samples_[i].host);
        m.deviceMost = std::max(m.deviceMost, samples_[i].device);
    }
    return m;
}

std::string memoryLine(const BenchReport::Memory& m) {
    constexpr double kMiB = 1048576.0;
    auto growth = [](uint64_t from, uint64_t to) { return from ? 100.0 * (double(to) - double(from)) / double(from) : 0.0; };
    const double records = double(m.recordsEnd) - double(m.recordsWarm); // they grow by design
    const double hostLess = m.hostWarm ? 100.0 * (double(m.hostEnd) - double(m.hostWarm) - records) / double(m.hostWarm) : 0.0;
    const double recordsLate = double(m.recordsEnd) - double(m.recordsMid);
    const double lateLess = m.hostMid ? 100.0 * (double(m.hostEnd) - double(m.hostMid) - recordsLate) / double(m.hostMid) : 0.0;
    char line[640];
    std::snprintf(line, sizeof line,
                  "memory from frame %llu to %llu: host %.1f -> %.1f MiB (%+.2f%%, %+.2f%% less the run's %.2f MiB of "
                  "frame records; from frame %llu %+.2f%% less them; most %.1f; heap in use %.1f -> %.1f MiB, %+.2f%%), "
                  "device %.1f -> %.1f MiB (%+.2f%%, most %.1f)",
                  (unsigned long long)(m.warmFrame + 1), (unsigned long long)m.frames, double(m.hostWarm) / kMiB,
                  double(m.hostEnd) / kMiB, growth(m.hostWarm, m.hostEnd), hostLess, records / kMiB,
                  (unsigned long long)(m.midFrame + 1), lateLess, double(m.hostMost) / kMiB, double(m.heapWarm) / kMiB, double(m.heapEnd) / kMiB,
                  growth(m.heapWarm, m.heapEnd), double(m.deviceWarm) / kMiB, double(m.deviceEnd) / kMiB,
                  growth(m.deviceWarm, m.deviceEnd), double(m.deviceMost) / kMiB);
    return line;
}

namespace {
// Plays the runner's script against `session` until it ends and its updates settle (or stall, or maxFrames),
// filling the report's settle and stall fields and its captures. `images`: every frame from the first update's
// start on is kept in memory (up to a bound), and one more frame after the end, the converged image.
void playScript(Session& session, SessionRunner& runner, const BenchOptions& options, BenchReport& report,
                std::vector<Session::FrameImage>* images) {
    constexpr size_t kMaxImageBytes = size_t(768) << 20;
    size_t imageBytes = 0;
    uint64_t remaining = session.planner().remainingSamples(), stalled = 0; // frames in a row without progress
    bool keeping = false;
    MemoryTrack memory;
    for (uint64_t frame = 0;; ++frame) {
        if (options.maxFrames && frame >= options.maxFrames) break;
        if (runner.scriptFinished() && frame > 0) {
            if (!session.updating()) break;
            if (stalled >= options.stallFrames) {
                report.stalled = true;
                break;
            }
            ++report.settleFrames;
        }
        runner.pace();
        const double t = runner.advance(SteadyClock::now());
        for (std::string& path : runner.applyScript()) report.captures.push_back(std::move(path));
        if (images) {
            // from the frame after the first edit's (the first that can show the update) on
            keeping = keeping || session.updating() || !session.updates().empty();
            if (keeping && imageBytes < kMaxImageBytes) {
                session.requestImage();
                imageBytes += size_t(session.width()) * session.height() * 4;
            }
        }
        session.frame(t);
        memory.sample(session);
        // Progress: the samples still to plan changed (while any are left, every frame plans at least one job),
        // or no update runs. An update ends with the frame after its last jobs, so a healthy one never stalls.
        const uint64_t left = session.planner().remainingSamples();
        stalled = left != remaining || !session.updating() ? 0 : stalled + 1;
        remaining = left;
    }
    if (images) { // the converged image
        const double t = runner.advance(SteadyClock::now());
        session.requestImage();
        session.frame(t);
    }
    session.finish();
    if (images) *images = session.takeImages();
    report.memory = memory.summary();
}

ImageErrorRun imageErrorRun(const std::vector<Session::FrameImage>& images, const Session::FrameImage& reference,
                            const std::vector<UpdateRecord>& updates, bool filter) {
    ImageErrorRun run;
    run.filter = filter;
    double sum = 0.0;
    size_t inUpdate = 0;
    for (size_t i = 0; i < images.size(); ++i) {
        const Session::FrameImage& im = images[i];
        PRT_ASSERT(im.width == reference.width && im.height == reference.height, "frames of one size");
        double squares = 0.0;
        int largest = 0;
        for (size_t p = 0; p < im.rgba.size(); p += 4)
            for (size_t c = 0; c < 3; ++c) {
                const int d = int(im.rgba[p + c]) - int(reference.rgba[p + c]);
                squares += double(d) * d;
                largest = std::max(largest, std::abs(d));
            }
        const double rmse = std::sqrt(squares / double(std::max<size_t>(im.rgba.size() / 4 * 3, 1))) / 255.0;
        if (i + 1 == images.size()) { // its converged image
            run.finalDiff = largest / 255.0;
            break;
        }
        run.points.push_back({im.frame, im.t, rmse});
        if (!updates.empty() && im.frame >= updates[0].startFrame && im.frame <= updates[0].endFrame) {
            sum += rmse;
            ++inUpdate;
        }
    }
    run.meanRmse = inUpdate ? sum / double(inUpdate) : 0.0;
    run.truncated = !images.empty() && images.back().frame > images.front().frame + images.size() - 1;
    return run;
}
} // namespace

namespace {
// The second run of BenchOptions::imageError: the script again from `scene` (as the first run began), the
// convergence filter switched and no captures, its images' error against the first run's converged image.
ImageErrorRun switchedRun(vk::Context& ctx, Scene scene, const Probe& probe, const Script& script,
                          const std::map<std::string, Probe>& probes, const Bounds& bounds, const BenchOptions& options,
                          const Session::FrameImage& reference) {
    BenchOptions switched = options;
    switched.session.convergeFilter = !options.session.convergeFilter;
    switched.captureDir.clear();
    Session other(ctx, std::move(scene), probe, switched.session);
    SessionRunner runner(other, ScriptDriver(script, probes, bounds, std::string()),
                         RunnerOptions{switched.frameCapHz, switched.fixedStep});
    BenchReport scratch;
    std::vector<Session::FrameImage> images;
    playScript(other, runner, switched, scratch, &images);
    other.finish();
    return imageErrorRun(images, reference, other.updates(), switched.session.convergeFilter);
}
} // namespace

Result<BenchReport> playBench(vk::Context& ctx, Scene scene, const Probe& probe, const Script& script,
                              const BenchOptions& options) {
    if (Status s = checkObjects(script, scene); !s) return s.error();
    if (Status s = checkTransferLimits(ctx, uint32_t(scene.vertexCount()), options.session.settings); !s)
        return Error{scene.path + ": " + s.error().message};
    Result<std::map<std::string, Probe>> probes = loadScriptProbes(script);
    if (!probes) return probes.error();
    if (!options.captureDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(options.captureDir, ec);
        if (ec) return Error{options.captureDir + ": cannot create the capture folder: " + ec.message()};
    }

    BenchReport report = startReport(scene, script.name, ctx.deviceInfo().name, options);
    const Bounds bounds = scene.worldBounds();
    std::optional<Scene> second;
    if (options.imageError) second = scene; // the run with the filter switched starts from the same scene
    Session session(ctx, std::move(scene), probe, options.session);
    if (!options.cacheFile.empty() && !options.session.cached) {
        transfer::Result baked = session.readStartBake();
        baked.device = ctx.deviceInfo().name;
        Status st = transfer::saveCache(options.cacheFile, options.cacheKey, options.session.settings, baked,
                                        options.cacheScene);
        if (st) std::printf("cache: wrote %s\n", options.cacheFile.c_str());
        else log::warning(st.error().message);
    }
    // The bench's session time follows the clock unlimited: a stall shows in its times as it happened.
    SessionRunner runner(session, ScriptDriver(script, probes.value(), bounds, options.captureDir),
                         RunnerOptions{options.frameCapHz, options.fixedStep});
    std::vector<Session::FrameImage> images;
    playScript(session, runner, options, report, options.imageError ? &images : nullptr);
    if (session.captureError()) return *session.captureError();
    collectReport(report, session, {}, options.warmupFrames);
    if (session.updating()) {
        report.settled = false;
        report.remainingSamples = session.planner().remainingSamples();
    }
    if (options.imageError) {
        // The converged image: the last one (a frame rendered after the run settled).
        const Session::FrameImage reference = images.back();
        report.imageError.push_back(imageErrorRun(images, reference, report.updates, options.session.convergeFilter));
        report.imageError.push_back(
            switchedRun(ctx, std::move(*second), probe, script, probes.value(), bounds, options, reference));
    }
    if (options.verify && report.settled) {
        transfer::Result shown = session.readShown();
        transfer::Result reference = session.bakeReference();
        double diff = 0.0;
        for (size_t i = 0; i < shown.coefficients.size(); ++i)
            diff = std::max(diff, double(std::abs(shown.coefficients[i] - reference.coefficients[i])));
        report.finalMaxDiff = diff;
    }
    return report;
}

namespace {
void summary(json::Writer& w, std::string_view name, const FrameSummary& s) {
    w.newline().key(name).beginObject();
    w.field("count", s.count).field("median", s.median).field("p95", s.p95).field("mean", s.mean).field("max", s.max);
    w.endObject();
}

// {"radiance": ms, ...}: the passes of `mask`, in FramePass order
void passes(json::Writer& w, const std::array<double, kFramePassCount>& ms, uint32_t mask) {
    w.beginObject();
    for (uint32_t p = 0; p < kFramePassCount; ++p)
        if (mask & (1u << p)) w.field(framePassName(FramePass(p)), ms[p]);
    w.endObject();
}

// {"radiance": frames, ..., "of": frames}: how many of the summarized frames ran each pass of `s`
void passFrames(json::Writer& w, const PassSummary& s) {
    w.beginObject();
    for (uint32_t p = 0; p < kFramePassCount; ++p)
        if (s.mask & (1u << p)) w.field(framePassName(FramePass(p)), s.frames[p]);
    w.field("of", s.of).endObject();
}
} // namespace

std::string reportJson(const BenchReport& r) {
    const SessionOptions& so = r.options.session;
    json::Writer w;
    w.beginObject()
        .field("scene", r.scene)
        .field("script", r.script)
        .field("device", r.device)
        .field("version", version())
        .field("commit", commit())
        .field("objects", r.objects)
        .field("vertices", r.vertices)
        .field("triangles", r.triangles);
    w.newline()
        .field("width", so.width)
        .field("height", so.height)
        .field("samples", so.settings.samples)
        .field("bands", so.settings.bands)
        .field("seed", so.settings.seed)
        .field("target_hz", so.targetHz)
        .field("frame_cap_hz", r.options.frameCapHz)
        .field("fixed_step", r.options.fixedStep)
        .field("samples_per_frame", so.samplesPerFrame);
    w.newline().key("frames").beginArray();
    for (const FrameRecord& f : r.frames) {
        w.newline().beginObject();
        w.field("frame", f.frame)
            .field("t", f.t)
            .field("wall_ms", f.wallMs)
            .field("frame_ms", f.frameMs)
            .field("cpu_ms", f.cpuMs)
            .field("gpu_ms", f.graphicsMs + f.computeMs)
            .field("graphics_ms", f.graphicsMs)
            .field("compute_ms", f.computeMs)
            .field("updating", f.updating)
            .field("jobs", f.jobs)
            .field("samples", f.samples)
            .field("rays", f.rays)
            .field("queued", f.queued)
            .field("done", f.done)
            .field("shown", f.shownVertices)
            .key("passes");
        passes(w, f.passMs, f.passMask);
        w.endObject();
    }
    w.endArray();
    w.newline().key("updates").beginArray();
    for (const UpdateRecord& u : r.updates) {
        w.newline().beginObject();
        w.field("start", u.start)
            .field("first_visible", u.firstVisible)
            .field("end", u.end)
            .field("start_frame", u.startFrame)
            .field("first_visible_frame", u.firstVisibleFrame)
            .field("end_frame", u.endFrame)
            .field("frames_to_first_visible", u.firstVisibleFrame - u.startFrame)
            .field("frames", u.endFrame - u.startFrame)
            .field("seconds", u.end - u.start)
            .field("vertices", u.vertices)
            .field("samples", u.samples)
            .field("rays", u.rays)
            .field("edits", u.edits);
        w.endObject();
    }
    w.endArray();
    summary(w, "idle_ms", r.idle);
    summary(w, "update_ms", r.update);
    summary(w, "idle_wall_ms", r.idleWall);
    summary(w, "update_wall_ms", r.updateWall);
    summary(w, "idle_graphics_ms", r.idleGraphics);
    summary(w, "update_added_ms", r.updateAddedMs);
    summary(w, "update_frame_ratio", r.updateFrameRatio);
    w.newline().key("idle_pass_ms");
    passes(w, r.idlePasses.medianMs, r.idlePasses.mask);
    w.newline().key("update_pass_ms");
    passes(w, r.updatePasses.medianMs, r.updatePasses.mask);
    w.newline().key("idle_pass_frames");
    passFrames(w, r.idlePasses);
    w.newline().key("update_pass_frames");
    passFrames(w, r.updatePasses);
    w.newline().field("settled", r.settled).field("settle_frames", r.settleFrames).field("remaining_samples", r.remainingSamples);
    w.key("final_max_diff");
    if (r.finalMaxDiff) w.value(*r.finalMaxDiff);
    else w.null();
    w.key("captures").beginArray();
    for (const std::string& c : r.captures) w.value(c);
    w.endArray();
    w.newline().key("image_error");
    if (r.imageError.empty()) {
        w.null();
    } else {
        w.beginObject()
            .field("metric", "rmse of 8-bit sRGB values / 255 over the whole frame, against the settled frame")
            .key("runs")
            .beginArray();
        for (const ImageErrorRun& run : r.imageError) {
            w.newline().beginObject();
            w.field("filter", run.filter)
                .field("mean_rmse", run.meanRmse)
                .field("final_diff", run.finalDiff)
                .field("truncated", run.truncated)
                .key("points")
                .beginArray();
            for (const auto& p : run.points)
                w.beginObject().field("frame", p.frame).field("t", p.t).field("rmse", p.rmse).endObject();
            w.endArray().endObject();
        }
        w.endArray().endObject();
    }
    w.newline().key("memory").beginObject();
    w.field("warm_frame", r.memory.warmFrame)
        .field("frames", r.memory.frames)
        .field("host_warm_bytes", r.memory.hostWarm)
        .field("host_end_bytes", r.memory.hostEnd)
        .field("host_most_bytes", r.memory.hostMost)
        .field("heap_warm_bytes", r.memory.heapWarm)
        .field("heap_end_bytes", r.memory.heapEnd)
        .field("records_warm_bytes", r.memory.recordsWarm)
        .field("records_end_bytes", r.memory.recordsEnd)
        .field("mid_frame", r.memory.midFrame)
        .field("host_mid_bytes", r.memory.hostMid)
        .field("records_mid_bytes", r.memory.recordsMid)
        .field("device_warm_bytes", r.memory.deviceWarm)
        .field("device_end_bytes", r.memory.deviceEnd)
        .field("device_most_bytes", r.memory.deviceMost);
    w.endObject();
    w.newline().key("cost_model").beginObject();
    w.field("fixed_ms", r.cost.fixedMs)
        .field("ms_per_sample", r.cost.msPerSample)
        .field("ms_per_ray", r.cost.msPerRay)
        .field("rays_per_sample", r.raysPerSample);
    w.endObject().endObject();
    return w.text() + "\n";
}

} // namespace vkprt
