// src/session/runner.cpp: frame pacing, session time, the script driver and the report's assembly for the
// bench and the viewer (the report's JSON itself is session/bench.cpp's reportJson).
#include "session/runner.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>

#include "core/check.h"
#include "core/file_io.h"

namespace vkprt {

FramePacer::FramePacer(double capHz, SteadyClock::time_point start) : next_(start) {
    if (capHz > 0.0)
        period_ = std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(1.0 / capHz));
}

void FramePacer::wait() {
    if (!capped()) return;
    std::this_thread::sleep_until(next_);
    started(SteadyClock::now());
}

void FramePacer::started(SteadyClock::time_point now) { next_ = std::max(next_ + period_, now); }

SessionClock::SessionClock(double fixedStep, bool limited, SteadyClock::time_point start)
    : fixedStep_(fixedStep), limited_(limited), start_(start), last_(start) {}

double SessionClock::tick(SteadyClock::time_point now) {
    const double dt = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    if (fixedStep_ > 0.0) t_ = double(frames_) * fixedStep_;
    else if (limited_) t_ += std::min(dt, kMaxStep);
    else t_ = std::chrono::duration<double>(now - start_).count();
    ++frames_;
    return t_;
}

namespace {
uint32_t objectIndex(const Scene& scene, const std::string& name) {
    for (uint32_t i = 0; i < scene.objects.size(); ++i)
        if (scene.objects[i].name == name) return i;
    PRT_ASSERT(false, "checkObjects let an unknown object through");
    return 0;
}
} // namespace

Result<std::map<std::string, Probe>> loadScriptProbes(const Script& script) {
    std::map<std::string, Probe> probes;
    for (const ScriptEvent& e : script.events) {
        if (e.kind != EventKind::Probe || probes.count(e.probe)) continue;
        Result<Probe> p = loadProbe(e.probe);
        if (!p) return Error{script.name + ": event " + std::to_string(e.number) + ": " + p.error().message};
        probes.emplace(e.probe, std::move(p.value()));
    }
    return probes;
}

ScriptDriver::ScriptDriver(const Script& script, std::map<std::string, Probe> probes, const Bounds& sceneBounds,
                           std::string captureDir)
    : player_(script), probes_(std::move(probes)), bounds_(sceneBounds), captureDir_(std::move(captureDir)) {}

std::vector<std::string> ScriptDriver::apply(Session& session, double t) {
    std::vector<std::string> captures;
    for (const FrameAction& a : player_.advance(t)) {
        switch (a.kind) {
        case ActionKind::Transform: {
            uint32_t o = objectIndex(session.scene(), a.object);
            session.setTransform(o, applyTransform(a, session.scene().objects[o].worldFromObject));
            break;
        }
        case ActionKind::Deform: {
            uint32_t o = objectIndex(session.scene(), a.object);
            if (a.firstStep || !deformStart_.count(a.event)) deformStart_[a.event] = session.deformationAmount(o);
            Deformation d = a.deform;
            d.amount = deformAmount(deformStart_[a.event], a);
            session.setDeformation(o, d);
            break;
        }
        case ActionKind::LightingRotate: {
            glm::mat3 r(glm::rotate(glm::mat4(1.0f), a.angleRadians, a.axis));
            session.setLightingRotation(r * session.lightingRotation());
            break;
        }
        case ActionKind::Probe: session.setProbe(probes_.at(a.path)); break;
        case ActionKind::Samples: {
            transfer::Settings settings = session.transferSettings();
            settings.samples = a.samples;
            session.setTransferSettings(settings); // applied at the next frame's start (Session::frame)
            break;
        }
        case ActionKind::Camera:
            if (a.firstStep || !cameraStart_.count(a.event)) cameraStart_[a.event] = session.camera();
            session.setCamera(fitDepthRange(interpolateCamera(cameraStart_[a.event], a.camera, a.fraction), bounds_));
            break;
        case ActionKind::Capture:
            if (!captureDir_.empty()) {
                std::string path = (std::filesystem::path(captureDir_) / a.path).string();
                session.requestCapture(path);
                captures.push_back(path);
            }
            break;
        }
    }
    return captures;
}

SessionRunner::SessionRunner(Session& session, std::optional<ScriptDriver> driver, const RunnerOptions& options,
                             SteadyClock::time_point start)
    : session_(session), driver_(std::move(driver)), pacer_(options.frameCapHz, start),
      clock_(options.fixedStep, options.limitScriptStep && driver_.has_value(), start) {}

std::vector<std::string> SessionRunner::applyScript() {
    if (!driver_) return {};
    return driver_->apply(session_, clock_.t());
}

BenchReport startReport(const Scene& scene, std::string script, std::string device, const BenchOptions& options) {
    BenchReport report;
    report.scene = scene.path;
    report.objects = uint32_t(scene.objects.size());
    report.vertices = uint32_t(scene.vertexCount());
    report.triangles = uint32_t(scene.triangleCount());
    report.script = std::move(script);
    report.device = std::move(device);
    report.options = options;
    return report;
}

void collectReport(BenchReport& report, Session& session, std::vector<FrameRecord> earlier, uint32_t warmupFrames) {
    report.frames = std::move(earlier);
    for (FrameRecord& f : session.takeFrames()) report.frames.push_back(f);
    report.updates = session.updates();
    report.cost = session.costModel().costs();
    report.raysPerSample = session.costModel().raysPerSample();
    summarizeFrames(report, warmupFrames);
}

Status writeReportFile(const std::string& path, const BenchReport& report) {
    const std::string json = reportJson(report);
    return writeBytesAtomically(path, json.data(), json.size());
}

void printFrameTimes(const BenchReport& r) {
    std::printf("frame time, idle:   median %.2f ms, p95 %.2f ms (%zu frames)\n", r.idle.median, r.idle.p95,
                r.idle.count);
    std::printf("frame time, update: median %.2f ms, p95 %.2f ms (%zu frames)\n", r.update.median, r.update.p95,
                r.update.count);
}

} // namespace vkprt
