// src/app/sh_command.cpp: `vkprt sh`: a probe's SH projection, CPU and GPU, and its ringing.
#include "app/command_common.h"
#include "app/command_list.h"

#include <cstdio>
#include <string>

#include "core/json.h"
#include "core/version.h"
#include "math/sh_projection.h"
#include "render/sh_project_pass.h"
#include "scene/probe_projection.h"

namespace vkprt::app {

const cli::Command kShSpec = {
    "sh", "PROBE", 1, 1, "project a light probe to SH and report its coefficients and ringing",
    "Projects PROBE (.exr or .hdr) to spherical harmonics exactly (each texel weighted by its true solid\n"
    "angle), on the device with compute shaders (or on the CPU with --cpu), optionally windows the result\n"
    "against ringing, and prints a summary, then one JSON object on the last line of stdout:\n"
    "{\"bands\": B, \"coefficients\": [[r,g,b], ... B*B entries in index order l(l+1)+m], \"min_lighting\": ...,\n"
    "\"min_irradiance\": ..., \"device\", \"version\", \"commit\"}: the most negative reconstructed radiance and irradiance\n"
    "over the sphere, where it was projected (CPU or the device's name) and which vkprt did it."};

namespace {
class ShFront final : public Front {
public:
    ShFront() {
        options_.group("projection");
        options_.number("--bands", "B", "SH bands (B*B coefficients per colour)", bands_, 1, sh::kMaxBands);
        options_.flag("--cpu", "project on the CPU instead of the Vulkan device", cpu_);
        lightingOptions(options_, window_, strength_);
        probeOptions(options_, probe_, false);
    }
    int run(const std::vector<std::string>& positional) override;

private:
    int bands_ = 3;
    bool cpu_ = false;
    sh::Window window_ = sh::Window::None; // the raw projection unless asked
    double strength_ = 1.0;
    ProbeArgs probe_;
};

int ShFront::run(const std::vector<std::string>& positional) {
    applyVerbosity(device_);
    probe_.path = positional[0];
    Result<Probe> probe = loadProbeArg(probe_);
    if (!probe) return userError(probe.error());

    sh::ShRgb coefficients;
    std::string where = "CPU";
    if (cpu_) {
        coefficients = sh::projectProbe(*probe, bands_);
    } else {
        Result<std::unique_ptr<vk::Context>> ctx = openContext(device_);
        if (!ctx) return contextError(ctx.error());
        ShProjectPass pass(**ctx);
        coefficients = pass.project(*probe, bands_);
        where = (*ctx)->deviceInfo().name;
        if ((*ctx)->validationMessageCount() != 0) return kExitFailure;
    }
    coefficients = sh::applyWindow(coefficients, window_, strength_);
    sh::RingingReport ring = sh::ringing(coefficients);
    std::printf("%s: %ux%u %s, %d bands, projected on %s, window %s (strength %g)\n", probe->path.c_str(),
                probe->width, probe->height, probe->layout == ProbeLayout::Angular ? "angular map" : "lat-long",
                bands_, where.c_str(), windowName(window_), strength_);
    std::printf("most negative radiance %.6g, most negative irradiance %.6g\n", ring.minLighting, ring.minIrradiance);
    json::Writer w;
    w.beginObject().field("probe", probe->path).field("bands", bands_).key("coefficients").beginArray();
    for (const glm::vec3& c : coefficients.c) w.beginArray().value(double(c.r)).value(double(c.g)).value(double(c.b)).endArray();
    w.endArray()
        .field("min_lighting", double(ring.minLighting))
        .field("min_irradiance", double(ring.minIrradiance))
        .field("device", where)
        .field("version", version())
        .field("commit", commit())
        .endObject();
    std::printf("%s\n", w.text().c_str());
    return kExitOk;
}

} // namespace

std::unique_ptr<Front> makeShFront() { return std::make_unique<ShFront>(); }

} // namespace vkprt::app
