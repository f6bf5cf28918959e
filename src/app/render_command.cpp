// src/app/render_command.cpp: `vkprt render`: one offscreen image of a scene.
#include "app/command_common.h"
#include "app/command_list.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <memory>
#include <optional>

#include "core/check.h"
#include "core/file_io.h"
#include "core/log.h"
#include "core/json.h"
#include "core/paths.h"
#include "core/version.h"
#include "math/sh_projection.h"
#include "scene/probe_projection.h"
#include "render/renderer.h"
#include "render/sh_project_pass.h"
#include "session/bench.h"
#include "transfer/bake.h"
#include "vk/context.h"

namespace vkprt::app {
using paths::kDefaultProbe;
using paths::kDefaultScene;
using paths::resolveDataPath;

const cli::Command kRenderSpec = {
    "render", "SCENE", 1, 1, "render a scene offscreen into a PNG or EXR image",
    "Renders SCENE (.gltf or .glb) offscreen, with no window: precomputed radiance transfer, i.e. soft\n"
    "shadows from the probe (sum of L_i T_i per vertex, the lighting rotated into each object's frame, times\n"
    "the base colour), with the transfer from the bake cache when it matches and baked otherwise; the probe\n"
    "is the background. --unshadowed shades with the probe's 3-band irradiance instead.\n"
    ".png output is tone-mapped (exposure, curve, sRGB); .exr output is linear HDR radiance (half float).",
    withBakeOptions({
        {"--probe", "FILE", "light probe, .exr or .hdr, lat-long or angular map", kDefaultProbe},
        {"--probe-layout", "auto|latlong|angular", "probe layout; auto takes 2:1 as lat-long, square as angular", "auto"},
        {"--out", "FILE", "output image, .png (tone-mapped) or .exr (linear)", "out/render.png"},
        {"--width", "W", "image width in pixels", "1280"},
        {"--height", "H", "image height in pixels", "720"},
        {"--camera", "EYE,TARGET,UP,FOV", "10 numbers: eye x,y,z, target x,y,z, up x,y,z, vertical fov in degrees",
         "frames the whole scene"},
        {"--exposure", "EV", "exposure in stops for .png output (radiance is multiplied by 2^EV)", "0"},
        {"--tonemap", "clamp|reinhard|aces", "tone curve for .png output, applied after exposure", "clamp"},
        {"--no-background", "", "draw black instead of the probe behind the scene", ""},
        {"--unshadowed", "", "shade with the probe's unshadowed 3-band irradiance instead of baked transfer", ""},
        {"--display", "diffuse|transfer|unshadowed|textured", "what the objects show: albedo x transfer, transfer "
         "alone (grey), unshadowed (as --unshadowed), transfer x the base-colour texture", "diffuse"},
        {"--ambient", "K", "add K x the unshadowed diffuse term (an ambient fill that lifts the shadows)", "0"},
        {"--shown-bands", "N", "shade with the lighting's bands 0..N-1 only: what each SH order adds", "all"},
        {"--window", "none|hanning|lanczos", "deringing window on the lighting: without it hard suns ring into negative light", "hanning"},
        {"--window-strength", "W", "window strength: 0 none, 1 zero at the first band not kept", "1"},
        {"--cache", "DIR", "bake cache folder: loaded when it matches the scene and settings, else written", "$XDG_CACHE_HOME/vkprt"},
        {"--no-cache", "", "always bake, and do not write the cache", ""},
    })};

struct RenderJob {
    Scene scene;
    Probe probe;
    ViewSettings view;
    float exposure = 0.0f;
    uint32_t curve = TONEMAP_CLAMP;
    ShadingArgs shading;
    std::string out;
};

Result<RenderJob> renderJob(const cli::Args& args) {
    RenderJob job;
    Result<long> width = args.getInt("--width", 1280, 1, 16384);
    if (!width) return width.error();
    Result<long> height = args.getInt("--height", 720, 1, 16384);
    if (!height) return height.error();
    Result<double> exposure = args.getFloat("--exposure", 0.0, -64.0, 64.0);
    if (!exposure) return exposure.error();
    Result<uint32_t> curve = parseToneCurve(args);
    if (!curve) return curve.error();
    job.out = args.get("--out", "out/render.png");
    std::string ext = fileExtension(job.out);
    if (ext != ".png" && ext != ".exr") return Error{"--out " + job.out + ": the file name must end in .png or .exr"};

    Result<Scene> scene = loadScene(args.positional[0]);
    if (!scene) return scene.error();
    Result<Probe> probe = loadProbeArg(args);
    if (!probe) return probe.error();
    job.scene = std::move(scene.value());
    job.probe = std::move(probe.value());
    job.view.width = static_cast<uint32_t>(*width);
    job.view.height = static_cast<uint32_t>(*height);
    float aspect = float(job.view.width) / float(job.view.height);
    Bounds bounds = job.scene.worldBounds();
    job.view.camera = frameBounds(bounds, aspect);
    if (args.has("--camera")) {
        Result<Camera> camera = parseCamera(args.get("--camera"), job.view.camera);
        if (!camera) return camera.error();
        job.view.camera = fitDepthRange(*camera, bounds);
    }
    job.view.background = !args.has("--no-background");
    job.exposure = static_cast<float>(*exposure);
    job.curve = *curve;
    Result<ShadingArgs> shading = parseShadingArgs(args);
    if (!shading) return shading.error();
    job.shading = *shading;
    if (args.has("--unshadowed")) job.shading.display = ScenePass::DisplayMode::Unshadowed;
    return job;
}

int runRender(const cli::Args& args) {
    applyVerbosity(args);
    Result<RenderJob> job = renderJob(args);
    if (!job) return userError(job.error());
    printWarnings(job->scene);
    Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
    if (!ctx) return userError(ctx.error());
    vk::Context& context = **ctx;
    GpuScene gpuScene(context, job->scene);
    ScenePass pass(context);
    pass.setProbe(job->probe);
    std::optional<transfer::Baked> baked;
    vk::Buffer shown;
    pass.setDisplayMode(job->shading.display);
    pass.setAmbient(job->shading.ambient);
    pass.setShownBands(job->shading.shownBands);
    if (job->shading.display != ScenePass::DisplayMode::Unshadowed) {
        Result<transfer::BakeRequest> request =
            bakeRequest(args, args.has("--no-cache") ? "" : args.get("--cache", defaultCacheDir()));
        if (!request) return userError(request.error());
        Result<transfer::Baked> b = transfer::bakeScene(&context, job->scene, *request);
        if (!b) return userError(b.error());
        baked = std::move(b.value());
        pass.setTransfer(shownTransferView(context, *baked, request->settings, shown));
        Result<std::pair<sh::Window, double>> window = parseWindow(args, "hanning");
        if (!window) return userError(window.error());
        pass.setLightingWindow(window->first, window->second);
    }
    ToneMapPass toneMap(context);
    RenderedFrame frame = renderOffscreen(context, gpuScene, pass, toneMap, job->view, job->exposure, job->curve);
    if (Status s = writeImage(job->out, frame); !s) return userError(s.error());
    std::printf("wrote %s (%ux%u, %zu objects, %zu vertices, device: %s)\n", job->out.c_str(), job->view.width,
                job->view.height, job->scene.objects.size(), job->scene.vertexCount(),
                context.deviceInfo().name.c_str());
    return context.validationMessageCount() == 0 ? kExitOk : kExitFailure;
}


} // namespace vkprt::app
