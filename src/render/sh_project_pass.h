// src/render/sh_project_pass.h: SH projection of a light probe by compute shaders (compute/sh_project_*.comp),
// the same exact sums as the CPU's sh::projectProbe (src/scene/probe_projection.h): separable for lat-long
// probes (two dispatches), texel by texel for angular maps (two dispatches). The viewer re-projects with it
// whenever the user loads another probe.
#pragma once

#include <memory>

#include "math/sh.h"
#include "math/sh_projection.h"
#include "scene/probe.h"
#include "shared/sh_project_types.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

namespace vkprt {

class ShProjectPass {
public:
    explicit ShProjectPass(vk::Context& ctx);
    ~ShProjectPass();

    // Uploads `probe` (kept until the next upload) and projects it; blocks until the coefficients are back.
    sh::ShRgb project(const Probe& probe, int bands);
    // Projects the probe uploaded last, at another band count, without uploading it again.
    sh::ShRgb projectUploaded(int bands);

    // Device time of the last projection's dispatches, from timestamp queries (0 when unsupported).
    double lastGpuMilliseconds() const { return lastGpuMs_; }

private:
    struct Pipelines;
    vk::Context& ctx_;
    std::unique_ptr<Pipelines> p_;
    vk::Buffer texels_;
    uint32_t width_ = 0, height_ = 0;
    ProbeLayout layout_ = ProbeLayout::LatLong;
    sh::LatLongTables tables_;
    vk::Buffer rows_;
    double lastGpuMs_ = 0.0;

    struct Pass {
        VkPipeline pipeline;
        gpu::ShProjectParams params;
        uint32_t groups;
    };
    // first (probe -> partials), then second (partials [+ table] -> coefficients), timed; reads back.
    sh::ShRgb runPasses(const Pass& first, const vk::Buffer& partials, const Pass& second, const vk::Buffer* table,
                        int bands);
    sh::ShRgb projectLatLong(int bands);
    sh::ShRgb projectAngular(int bands);
};

} // namespace vkprt
