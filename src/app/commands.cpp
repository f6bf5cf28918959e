// src/app/commands.cpp: `vkprt render`, `vkprt demo` and `vkprt devices`.
#include "app/commands.h"
#include "viewer/viewer.h"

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
namespace {

int userError(const Error& e) {
    std::fprintf(stderr, "vkprt: %s\n", e.message.c_str());
    return kExitUsage;
}

void applyVerbosity(const cli::Args& args) {
    if (args.has("--verbose")) log::setLevel(log::Level::Info);
}

Result<std::unique_ptr<vk::Context>> openContext(const cli::Args& args) {
    vk::ContextOptions options;
    options.validate = args.has("--validate");
    options.deviceSelector = args.get("--device");
    return vk::Context::create(options);
}

Result<Probe> loadProbeArg(const cli::Args& args) {
    Result<std::string> path = args.has("--probe") ? args.get("--probe") : resolveDataPath(kDefaultProbe);
    if (!path) return path.error();
    std::string layout = args.get("--probe-layout", "auto");
    ProbeLayoutRequest request = ProbeLayoutRequest::Auto;
    if (layout != "auto") {
        Result<ProbeLayout> parsed = parseProbeLayout(layout);
        if (!parsed) return parsed.error();
        request = *parsed == ProbeLayout::Angular ? ProbeLayoutRequest::Angular : ProbeLayoutRequest::LatLong;
    }
    return loadProbe(*path, request);
}

Result<ScenePass::DisplayMode> parseDisplayMode(const std::string& word) {
    if (word == "diffuse") return ScenePass::DisplayMode::Diffuse;
    if (word == "transfer") return ScenePass::DisplayMode::Transfer;
    if (word == "unshadowed") return ScenePass::DisplayMode::Unshadowed;
    if (word == "textured") return ScenePass::DisplayMode::Textured;
    return Error{"--display: '" + word + "' is not one of diffuse, transfer, unshadowed, textured"};
}

// What the objects show, as render, bench and view take it: --display, --ambient, --shown-bands (0: all).
struct ShadingArgs {
    ScenePass::DisplayMode display = ScenePass::DisplayMode::Diffuse;
    float ambient = 0.0f;
    int shownBands = 0;
};
Result<ShadingArgs> parseShadingArgs(const cli::Args& args) {
    ShadingArgs out;
    Result<ScenePass::DisplayMode> display = parseDisplayMode(args.get("--display", "diffuse"));
    if (!display) return display.error();
    out.display = *display;
    Result<double> ambient = args.getFloat("--ambient", 0.0, 0.0, 16.0);
    if (!ambient) return ambient.error();
    out.ambient = float(*ambient);
    Result<long> shown = args.getInt("--shown-bands", 0, 0, sh::kMaxBands);
    if (!shown) return shown.error();
    out.shownBands = int(*shown);
    return out;
}

// --converge-filter on|off (bench, view): SessionOptions::convergeFilter.
Result<bool> parseConvergeFilter(const cli::Args& args) {
    const std::string v = args.get("--converge-filter", "on");
    if (v == "on") return true;
    if (v == "off") return false;
    return Error{"--converge-filter: expected on or off, got \"" + v + "\""};
}

Result<uint32_t> parseToneCurve(const cli::Args& args) {
    std::string curve = args.get("--tonemap", "clamp");
    if (curve == "clamp") return TONEMAP_CLAMP;
    if (curve == "reinhard") return TONEMAP_REINHARD;
    if (curve == "aces") return TONEMAP_ACES;
    return Error{"--tonemap: '" + curve + "' is not one of clamp, reinhard, aces"};
}

Status writeImage(const std::string& path, const RenderedFrame& frame) {
    std::string ext = fileExtension(path);
    if (ext == ".exr") return writeExr(path, frame.hdr);
    return writePng(path, frame.hdr.width, frame.hdr.height, frame.rgba8.data());
}

void printWarnings(const Scene& scene) {
    for (const std::string& w : scene.warnings) log::warning(scene.path + ": " + w);
}

Result<std::pair<sh::Window, double>> parseWindow(const cli::Args& args, const char* fallback) {
    Result<double> strength = args.getFloat("--window-strength", 1.0, 0.0, 8.0);
    if (!strength) return strength.error();
    std::string name = args.get("--window", fallback);
    if (name == "none") return std::pair{sh::Window::None, *strength};
    if (name == "hanning") return std::pair{sh::Window::Hanning, *strength};
    if (name == "lanczos") return std::pair{sh::Window::Lanczos, *strength};
    return Error{"--window: '" + name + "' is not one of none, hanning, lanczos"};
}

// A bake's shown transfer for ScenePass: the device pass's own buffer when it baked on the device, else one
// uploaded from the result (a cached or CPU bake) into `upload`, which must outlive the view.
TransferView shownTransferView(vk::Context& ctx, transfer::Baked& baked, const transfer::Settings& settings,
                               vk::Buffer& upload) {
    TransferView view{nullptr, settings.bands, settings.halfPrecision, 0};
    if (baked.pass) {
        view.buffer = &baked.pass->shownTransfer();
        view.strideBytes = baked.pass->shownStrideBytes();
    } else {
        upload = transfer::uploadShownTransfer(ctx, baked.result, settings.halfPrecision);
        view.buffer = &upload;
        view.strideBytes = transfer::coefficientStride(settings.bands) * (settings.halfPrecision ? 2 : 4);
    }
    return view;
}

// ---- bake options, shared by bake and render ---------------------------------------------------------

std::string defaultCacheDir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/vkprt";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/vkprt";
    return ".vkprt-cache";
}

const std::vector<cli::Option> kBakeOptions = {
    {"--samples", "N", "sample directions per vertex, over the whole sphere (1 to 1048576)", "1024"},
    {"--bands", "B", "SH bands of the transfer, 1 to 8", "5"},
    {"--seed", "S", "seed of the per-vertex random rotations of the direction set", "1"},
    {"--fp16", "", "keep the shown transfer in fp16 instead of fp32", ""},
    {"--cpu", "", "bake with the CPU reference path instead of the Vulkan device", ""},
    {"--batch", "V", "vertices per compute dispatch", "4096"},
};

Result<transfer::BakeRequest> bakeRequest(const cli::Args& args, const std::string& cacheDir) {
    transfer::BakeRequest r;
    Result<long> samples = args.getInt("--samples", 1024, 1, 1 << 20);
    if (!samples) return samples.error();
    Result<long> bands = args.getInt("--bands", 5, 1, sh::kMaxBands);
    if (!bands) return bands.error();
    Result<long> seed = args.getInt("--seed", 1, 0, 0xFFFFFFFFL);
    if (!seed) return seed.error();
    Result<long> batch = args.getInt("--batch", 4096, 1, 1 << 24);
    if (!batch) return batch.error();
    r.settings.samples = uint32_t(*samples);
    r.settings.bands = int(*bands);
    r.settings.seed = uint32_t(*seed);
    r.settings.halfPrecision = args.has("--fp16");
    r.cpu = args.has("--cpu");
    r.batchVertices = uint32_t(*batch);
    r.scenePath = args.positional[0];
    r.cacheDir = cacheDir;
    return r;
}

// ---- bake ---------------------------------------------------------------------------------------------

std::vector<cli::Option> withBakeOptions(std::vector<cli::Option> own) {
    own.insert(own.begin(), kBakeOptions.begin(), kBakeOptions.end());
    return own;
}

const cli::Command kBakeSpec = {
    "bake", "SCENE", 1, 1, "bake every vertex's shadowed SH transfer and print a summary",
    "Builds the two-level BVH of SCENE and bakes every vertex's shadowed diffuse transfer vector\n"
    "T_i = (1/pi) integral of max(N.s,0) V(s) Y_i(s) ds with compute shaders (or the CPU reference), in the\n"
    "object's frame, with a progressive low-discrepancy direction set randomly rotated per vertex.",
    withBakeOptions({
        {"--cache", "DIR", "load the bake from DIR when it matches, else bake and save it there", "no cache"},
        {"--export-npy", "PREFIX", "write PREFIX.transfer.npy (world-space transfer) and PREFIX.positions.npy", ""},
        {"--json", "", "print the summary as one JSON object on the last line of stdout", ""},
    })};

int runBake(const cli::Args& args) {
    applyVerbosity(args);
    Result<transfer::BakeRequest> request = bakeRequest(args, args.get("--cache"));
    if (!request) return userError(request.error());
    Result<Scene> scene = loadScene(args.positional[0]);
    if (!scene) return userError(scene.error());
    printWarnings(*scene);
    std::unique_ptr<vk::Context> context;
    if (!request->cpu) {
        Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
        if (!ctx) return userError(ctx.error());
        context = std::move(ctx.value());
    }
    Result<transfer::Baked> baked = transfer::bakeScene(context.get(), *scene, *request);
    if (!baked) return userError(baked.error());
    if (args.has("--export-npy"))
        if (Status s = transfer::exportNpy(args.get("--export-npy"), *scene, baked->result); !s) return userError(s.error());
    const transfer::Result& r = baked->result;
    double samples = double(r.vertexCount) * r.samples;
    double seconds = std::max(r.seconds, 1e-9);
    std::printf("%s: %zu objects, %u vertices, %zu triangles\n", scene->path.c_str(), scene->objects.size(),
                r.vertexCount, scene->triangleCount());
    if (baked->fromCache) {
        std::printf("%s, in %.3f s\n", baked->cacheNote.c_str(), r.seconds);
    } else {
        std::printf("BVH: %.1f ms (%.2f M triangles/s)\n", baked->bvhSeconds * 1e3,
                    scene->triangleCount() / std::max(baked->bvhSeconds, 1e-9) * 1e-6);
        std::printf("bake on %s: %u samples x %d bands, %.3f s, %.2f M samples/s, %.2f M traced rays/s\n",
                    r.device.c_str(), r.samples, r.bands, r.seconds, samples / seconds * 1e-6,
                    double(r.raysTraced) / seconds * 1e-6);
        if (!baked->cacheNote.empty()) std::printf("cache: %s\n", baked->cacheNote.c_str());
    }
    if (args.has("--json")) {
        std::printf("{\"scene\": %s, \"objects\": %zu, \"vertices\": %u, \"triangles\": %zu, \"bands\": %d, "
                    "\"samples_per_vertex\": %u, \"seed\": %u, \"rays_traced\": %llu, \"bvh_build_s\": %.6f, "
                    "\"bake_s\": %.6f, \"traced_rays_per_s\": %.1f, \"samples_per_s\": %.1f, \"device\": %s, "
                    "\"from_cache\": %s, \"version\": %s, \"commit\": %s}\n",
                    json::quote(scene->path).c_str(), scene->objects.size(), r.vertexCount, scene->triangleCount(),
                    r.bands, r.samples, request->settings.seed, (unsigned long long)r.raysTraced, baked->bvhSeconds,
                    r.seconds, double(r.raysTraced) / seconds, samples / seconds, json::quote(r.device).c_str(),
                    baked->fromCache ? "true" : "false", json::quote(version()).c_str(),
                    json::quote(commit()).c_str());
    }
    return context && context->validationMessageCount() != 0 ? kExitFailure : kExitOk;
}

// ---- render -------------------------------------------------------------------------------------------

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

std::string jsonNumber(double v);

// ---- bench --------------------------------------------------------------------------------------------

const cli::Command kBenchSpec = {
    "bench", "SCENE", 1, 1, "play a scripted session headless and report frame times and update times",
    "Bakes SCENE, then renders it offscreen frame by frame while the script's timed events move, rotate, scale\n"
    "and deform objects, turn or swap the lighting and move the camera; the transfer they invalidate is\n"
    "recomputed progressively by compute batches between the frames, each frame's batch sized from GPU\n"
    "timestamps to fit the target frame time (or, with --samples-per-frame, a fixed count of samples: with\n"
    "--fixed-step and --frame-cap 0 the session's frames, samples and captures are then the same on any machine).\n"
    "Prints a summary and writes the full report (JSON) with --report; tools/plot-bench turns it into plots.\n"
    "After the script ends, frames go on until the running update has settled, as long as every frame makes\n"
    "progress; with --verify the final transfer is then compared with a from-scratch bake (exit status 1 above\n"
    "1e-4, or when the update did not settle).",
    {
        {"--script", "FILE", "the session script (JSON; see README)", "required"},
        {"--report", "FILE", "write the report here (JSON)", "none"},
        {"--frames", "N", "stop after N frames", "when the script and its updates are done"},
        {"--frame-cap", "HZ", "start frames at most HZ times a second; 0: as fast as they go", "60"},
        {"--fixed-step", "S", "advance session time by S seconds per frame instead of by the clock", "the clock"},
        {"--capture", "DIR", "write the script's captures into DIR", "captures skipped"},
        {"--verify", "", "compare the final transfer with a from-scratch bake of the final scene", ""},
        {"--image-error", "", "play the script twice, the convergence filter on and off, and report each shown "
                              "frame's RMSE against the converged image (\"image_error\")", ""},
        {"--probe", "FILE", "light probe, .exr or .hdr", kDefaultProbe},
        {"--samples", "N", "sample directions per vertex", "400"},
        {"--bands", "B", "SH bands of the transfer, 1 to 8", "5"},
        {"--seed", "S", "seed of the per-vertex rotations of the direction set", "1"},
        {"--coarse", "N", "samples of an update's first, coarse estimate per vertex", "64"},
        {"--target-hz", "HZ", "the frame rate the update's batches are sized for", "60"},
        {"--margin-ms", "MS", "of every frame, kept free of update work", "1"},
        {"--samples-per-frame", "N", "give each frame's update jobs N vertex samples instead of the time the frame "
                                     "leaves: deterministic, whatever the machine's speed", "the timed budget"},
        {"--retrace", "MODE", "which rays an update traces again: incremental (the bits' rules), no-self (the edited "
                              "object's own rays all, others by the box rules), full (every ray of every affected "
                              "vertex); for measuring what the bits save", "incremental"},
        {"--width", "W", "frame width in pixels", "1280"},
        {"--height", "H", "frame height in pixels", "720"},
        {"--no-background", "", "draw black instead of the probe behind the scene", ""},
        {"--display", "diffuse|transfer|unshadowed|textured", "what the objects show", "diffuse"},
        {"--ambient", "K", "add K x the unshadowed diffuse term (an ambient fill that lifts the shadows)", "0"},
        {"--show-update", "", "tint the vertices being recomputed and their objects", ""},
        {"--converge-filter", "on|off", "while an update converges, show its coarse estimates averaged over mesh "
                                        "neighbours (off: raw); the final image is the bake's either way", "on"},
    }};

int runBench(const cli::Args& args) {
    applyVerbosity(args);
    if (!args.has("--script")) return userError(Error{"bench: --script FILE is required"});
    Result<long> frames = args.getInt("--frames", 0, 1, 1L << 40);
    Result<double> cap = args.getFloat("--frame-cap", 60.0, 0.0, 10000.0);
    Result<double> step = args.getFloat("--fixed-step", 0.0, 1e-6, 3600.0);
    Result<long> samples = args.getInt("--samples", 400, 1, 1 << 20);
    Result<long> bands = args.getInt("--bands", 5, 1, sh::kMaxBands);
    Result<long> seed = args.getInt("--seed", 1, 0, 0xFFFFFFFFL);
    Result<long> coarse = args.getInt("--coarse", 64, 1, 1 << 20);
    Result<double> target = args.getFloat("--target-hz", 60.0, 1.0, 10000.0);
    Result<double> margin = args.getFloat("--margin-ms", 1.0, 0.0, 1000.0);
    Result<long> perFrame = args.getInt("--samples-per-frame", 0, 1, 1L << 40);
    Result<long> width = args.getInt("--width", 1280, 1, 16384);
    Result<long> height = args.getInt("--height", 720, 1, 16384);
    auto failed = [](const auto& r) -> const Error* { return r ? nullptr : &r.error(); };
    for (const Error* e : {failed(frames), failed(cap), failed(step), failed(samples), failed(bands), failed(seed),
                           failed(coarse), failed(target), failed(margin), failed(perFrame), failed(width),
                           failed(height)})
        if (e) return userError(*e);
    BenchOptions options;
    options.maxFrames = args.has("--frames") ? uint64_t(*frames) : 0;
    options.frameCapHz = *cap;
    options.fixedStep = args.has("--fixed-step") ? *step : 0.0;
    options.captureDir = args.get("--capture");
    options.verify = args.has("--verify");
    options.imageError = args.has("--image-error");
    options.session.settings = transfer::Settings{uint32_t(*samples), int(*bands), uint32_t(*seed), false};
    options.session.coarseSamples = uint32_t(*coarse);
    options.session.targetHz = *target;
    options.session.marginMs = *margin;
    options.session.samplesPerFrame = args.has("--samples-per-frame") ? uint64_t(*perFrame) : 0;
    options.session.width = uint32_t(*width);
    options.session.height = uint32_t(*height);
    options.session.background = !args.has("--no-background");
    Result<ShadingArgs> shading = parseShadingArgs(args);
    if (!shading) return userError(shading.error());
    options.session.display = shading->display;
    options.session.ambient = shading->ambient;
    options.session.displayFlags = args.has("--show-update") ? DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED : 0u;
    Result<bool> filter = parseConvergeFilter(args);
    if (!filter) return userError(filter.error());
    options.session.convergeFilter = *filter;
    const std::string retrace = args.has("--retrace") ? args.get("--retrace") : "incremental";
    if (retrace == "incremental") options.session.retrace = RetraceRule::Incremental;
    else if (retrace == "no-self") options.session.retrace = RetraceRule::NoSelfBits;
    else if (retrace == "full") options.session.retrace = RetraceRule::Full;
    else return userError(Error{"--retrace: expected incremental, no-self or full, got \"" + retrace + "\""});

    Result<Script> script = loadScript(args.get("--script"));
    if (!script) return userError(script.error());
    Result<Scene> scene = loadScene(args.positional[0]);
    if (!scene) return userError(scene.error());
    printWarnings(*scene);
    if (Status s = checkObjects(*script, *scene); !s) return userError(s.error());
    Result<Probe> probe = loadProbeArg(args);
    if (!probe) return userError(probe.error());
    Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
    if (!ctx) return userError(ctx.error());
    vk::Context& context = **ctx;
    const std::string scenePath = scene->path;
    Result<BenchReport> report = runBench(context, std::move(scene.value()), *probe, *script, options);
    if (!report) return userError(report.error());
    if (args.has("--report")) {
        std::string json = reportJson(*report);
        if (Status s = writeBytesAtomically(args.get("--report"), json.data(), json.size()); !s)
            return userError(s.error());
    }

    const BenchReport& r = *report;
    std::string pacing = options.frameCapHz > 0 ? "capped at " + jsonNumber(options.frameCapHz) + " Hz" : "uncapped";
    std::string budget = options.session.samplesPerFrame
                             ? std::to_string(options.session.samplesPerFrame) + " samples a frame for updates"
                             : "update budget timed";
    std::printf("bench %s, script %s, on %s: %zu frames, %s, %s\n", scenePath.c_str(), r.script.c_str(),
                r.device.c_str(), r.frames.size(), pacing.c_str(), budget.c_str());
    std::printf("frame time, idle:   median %.2f ms, p95 %.2f ms (%zu frames)\n", r.idle.median, r.idle.p95, r.idle.count);
    std::printf("frame time, update: median %.2f ms, p95 %.2f ms (%zu frames)\n", r.update.median, r.update.p95,
                r.update.count);
    if (r.idlePasses.mask) {
        std::string passes;
        for (uint32_t p = 0; p < kFramePassCount; ++p)
            if (r.idlePasses.mask & (1u << p)) {
                char ms[64];
                std::snprintf(ms, sizeof ms, " %.2f", r.idlePasses.medianMs[p]);
                if (r.idlePasses.frames[p] < r.idlePasses.of) // a pass that runs only when needed: how often it did
                    std::snprintf(ms, sizeof ms, " %.2f in %zu of %zu frames", r.idlePasses.medianMs[p],
                                  r.idlePasses.frames[p], r.idlePasses.of);
                passes += std::string(passes.empty() ? "" : ", ") + framePassName(FramePass(p)) + ms;
            }
        std::printf("device time, idle:  graphics %.2f ms: %s (medians, ms)\n", r.idleGraphics.median, passes.c_str());
    }
    for (size_t i = 0; i < r.updates.size(); ++i) {
        const UpdateRecord& u = r.updates[i];
        std::printf("update %zu: %u vertices, %.3f s and %llu frames from t = %.3f s, first change visible %llu "
                    "frame(s) after the edit, %.2f M samples, %.2f M rays, %u edit(s)\n",
                    i + 1, u.vertices, u.end - u.start, (unsigned long long)(u.endFrame - u.startFrame), u.start,
                    (unsigned long long)(u.firstVisibleFrame - u.startFrame), double(u.samples) * 1e-6,
                    double(u.rays) * 1e-6, u.edits);
    }
    std::string unsettled;
    if (r.stalled)
        unsettled = "the update did not settle: " + std::to_string(options.stallFrames) +
                    " frames in a row made no progress, " + std::to_string(r.remainingSamples) + " vertex samples left";
    else if (!r.settled)
        unsettled = "the update had not settled when --frames stopped the bench, " +
                    std::to_string(r.remainingSamples) + " vertex samples left";
    else if (!r.updates.empty())
        std::printf("settled %llu frame(s) after the script's end\n", (unsigned long long)r.settleFrames);
    if (!unsettled.empty()) std::printf("%s\n", unsettled.c_str());
    for (const std::string& c : r.captures) std::printf("wrote %s\n", c.c_str());
    for (const ImageErrorRun& e : r.imageError)
        std::printf("image error, convergence filter %s: mean RMSE %.5f over the first update's frames (%zu frames "
                    "kept%s), its converged frame differs from the first run's by at most %.0f/255\n",
                    e.filter ? "on " : "off", e.meanRmse, e.points.size(), e.truncated ? ", truncated" : "",
                    e.finalDiff * 255.0);
    if (args.has("--report")) std::printf("report: %s\n", args.get("--report").c_str());
    int status = context.validationMessageCount() == 0 ? kExitOk : kExitFailure;
    if (options.verify && !r.settled) { // nothing to compare: say so, and fail
        std::fprintf(stderr, "vkprt: bench --verify: %s\n", unsettled.c_str());
        status = kExitFailure;
    }
    if (r.finalMaxDiff) {
        bool ok = *r.finalMaxDiff <= 1e-4;
        std::printf("final transfer vs a from-scratch bake: max difference %.3g (%s)\n", *r.finalMaxDiff,
                    ok ? "within 1e-4" : "ABOVE 1e-4");
        if (!ok) status = kExitFailure;
    }
    return status;
}

// ---- view ---------------------------------------------------------------------------------------------

const cli::Command kViewSpec = {
    "view", "SCENE", 1, 1, "open the interactive viewer: move the camera and the lighting, replay scripts",
    "Opens a window on SCENE (baked first, 400 samples), shaded by precomputed radiance transfer with the probe\n"
    "behind it. The mouse and keys move the camera and turn or swap the lighting (H prints every control);\n"
    "--script plays the same events as `vkprt bench` (edits update progressively while the frames go on).\n"
    "Needs a display (DISPLAY or WAYLAND_DISPLAY; Xvfb will do).",
    {
        {"--probe", "FILE", "light probe, .exr or .hdr", kDefaultProbe},
        {"--script", "FILE", "play this session script (JSON; see README)", "none"},
        {"--capture", "DIR", "folder for the script's captures and the screenshots", "."},
        {"--screenshot-after", "S", "write a screenshot at S seconds of session time, then quit", "never"},
        {"--screenshot", "FILE", "the --screenshot-after file", "DIR/screenshot.png"},
        {"--exit-after-script", "", "quit once the script and the updates it started are done", ""},
        {"--report", "FILE", "write the session's frame and update report (as vkprt bench's) on exit", "none"},
        {"--present", "fifo|mailbox|immediate", "present mode (V cycles it)", "fifo"},
        {"--frame-cap", "HZ", "start frames at most HZ times a second; 0: as the present mode paces them", "0"},
        {"--fixed-step", "S", "advance session time by S seconds per frame instead of by the clock", "the clock"},
        {"--samples-per-frame", "N", "give each frame's update jobs N vertex samples instead of the time the frame "
         "leaves (as vkprt bench's)", "the time the frame leaves"},
        {"--samples", "N", "sample directions per vertex", "400"},
        {"--bands", "B", "SH bands of the transfer, 1 to 8", "5"},
        {"--seed", "S", "seed of the per-vertex rotations of the direction set", "1"},
        {"--target-hz", "HZ", "the frame rate the update's batches are sized for", "60"},
        {"--exposure", "EV", "display exposure", "0"},
        {"--tonemap", "clamp|reinhard|aces", "display tone curve", "aces"},
        {"--width", "W", "window width", "1280"},
        {"--height", "H", "window height", "720"},
        {"--no-background", "", "draw black instead of the probe behind the scene", ""},
        {"--display", "diffuse|transfer|unshadowed|textured", "what the objects show (M cycles it)", "diffuse"},
        {"--ambient", "K", "add K x the unshadowed diffuse term (an ambient fill; G cycles it)", "0"},
        {"--show-update", "", "tint the vertices being recomputed and their objects (U toggles it)", ""},
        {"--converge-filter", "on|off", "while an update converges, show its coarse estimates averaged over mesh "
                                        "neighbours (off: raw); the final image is the bake's either way", "on"},
        {"--shown-bands", "N", "shade with the lighting's bands 0..N-1 only: what each SH order adds (O cycles it)",
         "all"},
        {"--no-hud", "", "hide the heads-up display", ""},
        {"--help-window", "", "open the controls window from the start", ""},
        {"--hud-folded", "", "start with the HUD's panel folded (its title bar only)", ""},
        {"--directional", "", "start with the directional light (L toggles it)", ""},
        {"--window-screenshot", "FILE", "with --screenshot-after: also the window, HUD included", "none"},
    }};

int runView(const cli::Args& args) {
    applyVerbosity(args);
    ViewerOptions o;
    o.scene = args.positional[0];
    o.probe = args.get("--probe");
    o.script = args.get("--script");
    o.captureDir = args.get("--capture", ".");
    o.screenshot = args.get("--screenshot");
    o.exitAfterScript = args.has("--exit-after-script");
    o.report = args.get("--report");
    o.presentMode = args.get("--present", "fifo");
    o.validate = args.has("--validate");
    o.device = args.get("--device");
    Result<double> after = args.getFloat("--screenshot-after", -1.0, 0.0, 1e6);
    Result<double> cap = args.getFloat("--frame-cap", 0.0, 0.0, 10000.0);
    Result<double> step = args.getFloat("--fixed-step", 0.0, 1e-6, 3600.0);
    Result<long> perFrame = args.getInt("--samples-per-frame", 0, 1, 1L << 40);
    Result<long> samples = args.getInt("--samples", 400, 1, 1 << 20);
    Result<long> bands = args.getInt("--bands", 5, 1, sh::kMaxBands);
    Result<long> seed = args.getInt("--seed", 1, 0, 0xFFFFFFFFL);
    Result<double> target = args.getFloat("--target-hz", 60.0, 1.0, 10000.0);
    Result<double> exposure = args.getFloat("--exposure", 0.0, -64.0, 64.0);
    Result<long> width = args.getInt("--width", 1280, 1, 16384);
    Result<long> height = args.getInt("--height", 720, 1, 16384);
    cli::Args withCurve = args;
    if (!args.has("--tonemap")) withCurve.values["--tonemap"] = "aces";
    Result<uint32_t> curve = parseToneCurve(withCurve);
    auto failed = [](const auto& r) -> const Error* { return r ? nullptr : &r.error(); };
    for (const Error* e : {failed(after), failed(cap), failed(step), failed(perFrame), failed(samples), failed(bands),
                           failed(seed), failed(target), failed(exposure), failed(width), failed(height), failed(curve)})
        if (e) return userError(*e);
    o.screenshotAfter = args.has("--screenshot-after") ? *after : -1.0;
    o.frameCapHz = *cap;
    o.fixedStep = args.has("--fixed-step") ? *step : 0.0;
    o.session.samplesPerFrame = args.has("--samples-per-frame") ? uint64_t(*perFrame) : 0;
    o.session.settings = transfer::Settings{uint32_t(*samples), int(*bands), uint32_t(*seed), false};
    o.session.targetHz = *target;
    o.session.exposure = float(*exposure);
    o.session.toneCurve = *curve;
    o.session.width = uint32_t(*width);
    o.session.height = uint32_t(*height);
    o.session.background = !args.has("--no-background");
    Result<ShadingArgs> shading = parseShadingArgs(args);
    if (!shading) return userError(shading.error());
    o.display = shading->display;
    o.session.ambient = shading->ambient;
    o.shownBands = shading->shownBands;
    o.displayFlags = args.has("--show-update") ? DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED : 0u;
    Result<bool> filter = parseConvergeFilter(args);
    if (!filter) return userError(filter.error());
    o.session.convergeFilter = *filter;
    o.hud = !args.has("--no-hud");
    o.showHelp = args.has("--help-window");
    o.hudCollapsed = args.has("--hud-folded");
    o.directional = args.has("--directional");
    o.windowScreenshot = args.get("--window-screenshot");
    return runViewer(o);
}

// ---- demo ---------------------------------------------------------------------------------------------

const cli::Command kDemoSpec = {
    "demo", "", 0, 0, "the headless demo `make run` runs: the default scene under every bundled probe",
    "Bakes scenes/sphere_cube.gltf's shadowed transfer (1,024 samples, 5 bands, cached in DIR/cache) and renders\n"
    "it under the default probe (PNG and EXR) and under each bundled probe in scenes/probes/ (PNG), with soft\n"
    "shadows, into the output folder; then plays scenes/scripts/move_cube.json as `vkprt bench` does (640x360,\n"
    "60 Hz): the cube moves and its shadows update progressively; captures before and after go to\n"
    "DIR/move_cube/ and the frame-time report to DIR/move_cube.report.json.",
    {
        {"--out-dir", "DIR", "folder for the images", "out"},
        {"--width", "W", "image width in pixels", "1280"},
        {"--height", "H", "image height in pixels", "720"},
        {"--samples-per-frame", "N", "the cube move's update jobs get N vertex samples a frame (as vkprt bench's)",
         "the timed budget"},
    }};

int runDemo(const cli::Args& args) {
    applyVerbosity(args);
    std::string dir = args.get("--out-dir", "out");
    Result<long> width = args.getInt("--width", 1280, 1, 16384);
    Result<long> height = args.getInt("--height", 720, 1, 16384);
    Result<long> perFrame = args.getInt("--samples-per-frame", 0, 1, 1L << 40);
    if (!width) return userError(width.error());
    if (!height) return userError(height.error());
    if (!perFrame) return userError(perFrame.error());
    Result<std::string> scenePath = resolveDataPath(kDefaultScene);
    if (!scenePath) return userError(scenePath.error());
    Result<Scene> scene = loadScene(*scenePath);
    if (!scene) return userError(scene.error());
    printWarnings(*scene);

    Result<std::string> defaultProbe = resolveDataPath(kDefaultProbe);
    if (!defaultProbe) return userError(defaultProbe.error());
    std::vector<std::string> probes = {*defaultProbe};
    std::filesystem::path probeDir = std::filesystem::path(probes[0]).parent_path();
    std::vector<std::string> others;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(probeDir, ec)) {
        std::string ext = fileExtension(entry.path().string());
        if ((ext == ".hdr" || ext == ".exr") && entry.path() != std::filesystem::path(probes[0]))
            others.push_back(entry.path().string());
    }
    std::sort(others.begin(), others.end());
    probes.insert(probes.end(), others.begin(), others.end());

    Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
    if (!ctx) return userError(ctx.error());
    vk::Context& context = **ctx;
    transfer::BakeRequest request;
    request.scenePath = scene->path;
    request.cacheDir = dir + "/cache";
    Result<transfer::Baked> baked = transfer::bakeScene(&context, *scene, request);
    if (!baked) return userError(baked.error());
    vk::Buffer shown;
    GpuScene gpuScene(context, *scene);
    ScenePass pass(context);
    pass.setTransfer(shownTransferView(context, *baked, request.settings, shown));
    pass.setLightingWindow(sh::Window::Hanning, 1.0); // the bundled suns ring at 5 bands without it
    ToneMapPass toneMap(context);
    ViewSettings view;
    view.width = static_cast<uint32_t>(*width);
    view.height = static_cast<uint32_t>(*height);
    view.camera = frameBounds(scene->worldBounds(), float(view.width) / float(view.height));

    std::printf("vkprt demo: %s, %zu objects, %zu vertices, device: %s\n", scene->path.c_str(),
                scene->objects.size(), scene->vertexCount(), context.deviceInfo().name.c_str());
    std::printf("  transfer: %u samples x %d bands, %s\n", request.settings.samples, request.settings.bands,
                baked->fromCache ? "from the cache" : ("baked in " + std::to_string(baked->result.seconds) + " s").c_str());
    for (size_t i = 0; i < probes.size(); ++i) {
        Result<Probe> probe = loadProbe(probes[i]);
        if (!probe) return userError(probe.error());
        pass.setProbe(*probe);
        RenderedFrame frame = renderOffscreen(context, gpuScene, pass, toneMap, view, 0.0f, TONEMAP_ACES);
        std::string stem = std::filesystem::path(probes[i]).stem().string();
        std::vector<std::string> outs = {dir + "/sphere_cube_" + stem + ".png"};
        if (i == 0) outs.push_back(dir + "/sphere_cube_" + stem + ".exr");
        for (const std::string& out : outs) {
            if (Status s = writeImage(out, frame); !s) return userError(s.error());
            std::printf("  wrote %s\n", out.c_str());
        }
    }
    // The progressive update: the scripted cube move, paced at 60 Hz, its captures and frame-time report.
    Result<std::string> scriptPath = resolveDataPath("scenes/scripts/move_cube.json");
    if (!scriptPath) return userError(scriptPath.error());
    Result<Script> script = loadScript(*scriptPath);
    if (!script) return userError(script.error());
    Result<Probe> probe = loadProbe(probes[0]);
    if (!probe) return userError(probe.error());
    BenchOptions bench;
    bench.session.width = 640;
    bench.session.height = 360;
    bench.session.toneCurve = TONEMAP_ACES;
    bench.session.samplesPerFrame = args.has("--samples-per-frame") ? uint64_t(*perFrame) : 0;
    bench.captureDir = dir + "/move_cube";
    bench.verify = true;
    Result<BenchReport> report = runBench(context, *scene, *probe, *script, bench);
    if (!report) return userError(report.error());
    const std::string reportPath = dir + "/move_cube.report.json";
    const std::string json = reportJson(*report);
    if (Status s = writeBytesAtomically(reportPath, json.data(), json.size()); !s) return userError(s.error());
    std::printf("  the cube moved at t = 1 s: frame time idle %.2f ms, while updating %.2f ms (medians, 60 Hz cap);\n",
                report->idle.median, report->update.median);
    if (!report->settled)
        std::printf("  the update did not settle (%llu vertex samples left): nothing to compare with a fresh bake\n",
                    (unsigned long long)report->remainingSamples);
    else if (!report->updates.empty())
        std::printf("  update of %u vertices in %.2f s (%llu frames), first change %llu frame(s) after the edit, final "
                    "max difference from a fresh bake %.2g\n",
                    report->updates[0].vertices, report->updates[0].end - report->updates[0].start,
                    (unsigned long long)(report->updates[0].endFrame - report->updates[0].startFrame),
                    (unsigned long long)(report->updates[0].firstVisibleFrame - report->updates[0].startFrame),
                    report->finalMaxDiff.value_or(0.0));
    for (const std::string& c : report->captures) std::printf("  wrote %s\n", c.c_str());
    std::printf("  wrote %s (tools/plot-bench draws it)\n", reportPath.c_str());
    std::printf("images are in %s/\n", std::filesystem::absolute(dir).lexically_normal().string().c_str());
    return context.validationMessageCount() == 0 && report->settled ? kExitOk : kExitFailure;
}

// ---- sh -----------------------------------------------------------------------------------------------

const cli::Command kShSpec = {
    "sh", "PROBE", 1, 1, "project a light probe to SH and report its coefficients and ringing",
    "Projects PROBE (.exr or .hdr) to spherical harmonics exactly (each texel weighted by its true solid\n"
    "angle), on the device with compute shaders (or on the CPU with --cpu), optionally windows the result\n"
    "against ringing, and prints a summary, then one JSON object on the last line of stdout:\n"
    "{\"bands\": B, \"coefficients\": [[r,g,b], ... B*B entries in index order l(l+1)+m], \"min_lighting\": ...,\n"
    "\"min_irradiance\": ...}: the most negative reconstructed radiance and irradiance over the sphere.",
    {
        {"--bands", "B", "SH bands, 1 to 8 (B*B coefficients per colour)", "3"},
        {"--window", "none|hanning|lanczos", "deringing window applied to the coefficients", "none"},
        {"--window-strength", "W", "window strength: 0 none, 1 zero at the first band not kept, more cuts harder", "1"},
        {"--probe-layout", "auto|latlong|angular", "probe layout; auto takes 2:1 as lat-long, square as angular", "auto"},
        {"--cpu", "", "project on the CPU instead of the Vulkan device", ""},
    }};

std::string jsonNumber(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.9g", v);
    return buffer;
}

int runSh(const cli::Args& args) {
    applyVerbosity(args);
    Result<long> bands = args.getInt("--bands", 3, 1, sh::kMaxBands);
    if (!bands) return userError(bands.error());
    Result<std::pair<sh::Window, double>> parsedWindow = parseWindow(args, "none");
    if (!parsedWindow) return userError(parsedWindow.error());
    auto [window, strengthValue] = *parsedWindow;
    std::optional<double> strength = strengthValue;
    std::string windowName = args.get("--window", "none");
    cli::Args probeArgs = args;
    probeArgs.values["--probe"] = args.positional[0];
    Result<Probe> probe = loadProbeArg(probeArgs);
    if (!probe) return userError(probe.error());

    sh::ShRgb coefficients;
    std::string where = "CPU";
    if (args.has("--cpu")) {
        coefficients = sh::projectProbe(*probe, int(*bands));
    } else {
        Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
        if (!ctx) return userError(ctx.error());
        ShProjectPass pass(**ctx);
        coefficients = pass.project(*probe, int(*bands));
        where = (*ctx)->deviceInfo().name;
        if ((*ctx)->validationMessageCount() != 0) return kExitFailure;
    }
    coefficients = sh::applyWindow(coefficients, window, *strength);
    sh::RingingReport ring = sh::ringing(coefficients);
    std::printf("%s: %ux%u %s, %ld bands, projected on %s, window %s (strength %g)\n", probe->path.c_str(),
                probe->width, probe->height, probe->layout == ProbeLayout::Angular ? "angular map" : "lat-long",
                *bands, where.c_str(), windowName.c_str(), *strength);
    std::printf("most negative radiance %.6g, most negative irradiance %.6g\n", ring.minLighting, ring.minIrradiance);
    std::string json = "{\"bands\": " + std::to_string(*bands) + ", \"coefficients\": [";
    for (size_t i = 0; i < coefficients.c.size(); ++i) {
        const glm::vec3& c = coefficients.c[i];
        json += (i ? ", [" : "[") + jsonNumber(c.r) + ", " + jsonNumber(c.g) + ", " + jsonNumber(c.b) + "]";
    }
    json += "], \"min_lighting\": " + jsonNumber(ring.minLighting) +
            ", \"min_irradiance\": " + jsonNumber(ring.minIrradiance) + "}";
    std::printf("%s\n", json.c_str());
    return kExitOk;
}

// ---- devices ------------------------------------------------------------------------------------------

const cli::Command kDevicesSpec = {
    "devices", "", 0, 0, "list Vulkan devices and which one vkprt would pick",
    "Lists every Vulkan device with its index (for --device), type, Vulkan version and driver, and says why\n"
    "a device cannot be used when it cannot.",
    {}};

int runDevices(const cli::Args& args) {
    applyVerbosity(args);
    Result<std::vector<vk::DeviceInfo>> devices = vk::Context::listDevices();
    if (!devices) return userError(devices.error());
    for (const vk::DeviceInfo& d : *devices) {
        std::printf("%u: %s (%s, Vulkan %u.%u, %s)%s%s\n", d.index, d.name.c_str(), vk::deviceTypeName(d.type),
                    VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion), d.driver.c_str(),
                    d.unsuitableBecause.empty() ? "" : ": not usable, ", d.unsuitableBecause.c_str());
    }
    Result<std::unique_ptr<vk::Context>> ctx = openContext(args);
    if (!ctx) return userError(ctx.error());
    std::printf("vkprt uses %u: %s\n", (*ctx)->deviceInfo().index, (*ctx)->deviceInfo().name.c_str());
    return kExitOk;
}

} // namespace

const std::vector<CommandEntry>& commands() {
    static const std::vector<CommandEntry> all = {
        {kRenderSpec, runRender},
        {kBakeSpec, runBake},
        {kShSpec, runSh},
        {kBenchSpec, runBench},
        {kViewSpec, runView},
        {kDemoSpec, runDemo},
        {kDevicesSpec, runDevices},
    };
    return all;
}

std::string mainHelp() {
    std::string s =
        "vkprt: precomputed radiance transfer (soft shadows from environment light) for dynamic scenes, on Vulkan\n\n"
        "usage: vkprt COMMAND [ARGS] [options]\n       vkprt COMMAND --help\n       vkprt --version\n\ncommands:\n";
    for (const CommandEntry& c : commands()) {
        std::string left = "  " + c.spec.name;
        s += left + std::string(12 - left.size(), ' ') + c.spec.summary + "\n";
    }
    s += "\ncommon options (every command):\n";
    for (const cli::Option& o : cli::commonOptions()) {
        std::string left = "  " + o.name + (o.valueName.empty() ? "" : " " + o.valueName);
        s += left + std::string(left.size() < 28 ? 28 - left.size() : 1, ' ') + o.help + "\n";
    }
    s += "\nExit status: 0 on success, 2 for bad arguments or input files, 1 for device or internal failures.\n";
    return s;
}

int runCli(std::span<const std::string> args) {
    if (!args.empty() && args[0] == "--version") {
        std::printf("%s\n", versionLine());
        return kExitOk;
    }
    if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        if (args.size() >= 2 && args[0] == "help") {
            for (const CommandEntry& c : commands())
                if (c.spec.name == args[1]) { std::fputs(cli::commandHelp(c.spec).c_str(), stdout); return kExitOk; }
        }
        std::fputs(mainHelp().c_str(), args.empty() ? stderr : stdout);
        return args.empty() ? kExitUsage : kExitOk;
    }
    for (const CommandEntry& c : commands()) {
        if (c.spec.name != args[0]) continue;
        Result<cli::Args> parsed = cli::parse(c.spec, args.subspan(1));
        if (!parsed) return userError(parsed.error());
        if (parsed->help) {
            std::fputs(cli::commandHelp(c.spec).c_str(), stdout);
            return kExitOk;
        }
        return c.run(*parsed);
    }
    return userError(Error{"unknown command '" + args[0] + "' (see `vkprt --help`)"});
}

} // namespace vkprt::app
