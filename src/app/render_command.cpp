// src/app/render_command.cpp: `vkprt render`: one offscreen image of a scene.
#include "app/bake_progress.h"
#include "app/command_common.h"
#include "app/command_list.h"

#include <cstdio>
#include <optional>

#include "core/file_io.h"
#include "render/renderer.h"
#include "transfer/bake.h"

namespace vkprt::app {

const cli::Command kRenderSpec = {
    "render", "SCENE", 1, 1, "render a scene offscreen into a PNG or EXR image",
    "Renders SCENE (.gltf or .glb) offscreen, with no window: precomputed radiance transfer, i.e. soft\n"
    "shadows from the probe (sum of L_i T_i per vertex, the lighting rotated into each object's frame, times\n"
    "the base colour), with the transfer from the bake cache when it matches and baked otherwise; the probe\n"
    "is the background. --unshadowed shades with the probe's 3-band irradiance instead.\n"
    ".png output is tone-mapped (exposure, curve, sRGB); .exr output is linear HDR radiance (half float)."};

namespace {
class RenderFront final : public Front {
public:
    RenderFront() {
        request_.cacheDir = defaultCacheDir();
        bakeOptions(options_, request_);
        options_.text("--cache", "DIR", "bake cache folder: loaded when it matches the scene and settings, else written",
                      request_.cacheDir)
            .defaultText = "$XDG_CACHE_HOME/vkprt";
        options_.flag("--no-cache", "always bake, and do not write the cache", noCache_);
        sceneOptions(options_, load_, &cameraNode_);
        probeOptions(options_, probe_);
        imageOptions(options_, {&view_.width, &view_.height, &view_.background, &exposure_, &curve_});
        options_.text("--out", "FILE", "output image, .png (tone-mapped) or .exr (linear)", out_);
        options_.text("--camera", "EYE,TARGET,UP,FOV",
                      "10 numbers: eye x,y,z, target x,y,z, up x,y,z, vertical fov in degrees", camera_,
                      "--camera-node's view");
        shadingOptions(options_, {.display = &display_, .ambient = &ambient_, .shownBands = &shownBands_});
        options_.flag("--unshadowed", "shade with the probe's unshadowed 3-band irradiance instead of baked transfer "
                                      "(as --display unshadowed)",
                      unshadowed_);
        lightingOptions(options_, window_, windowStrength_);
        progressOptions(options_, progress_);
    }
    int run(const std::vector<std::string>& positional) override;

private:
    Status prepare(const std::string& scenePath);
    transfer::BakeRequest request_;
    LoadOptions load_;
    std::string cameraNode_;
    bool noCache_ = false;
    ProbeArgs probe_;
    ViewSettings view_;
    float exposure_ = 0.0f;
    uint32_t curve_ = TONEMAP_CLAMP;
    std::string out_ = "out/render.png";
    std::string camera_;
    ScenePass::DisplayMode display_ = ScenePass::DisplayMode::Diffuse;
    float ambient_ = 0.0f;
    int shownBands_ = 0;
    bool unshadowed_ = false;
    sh::Window window_ = sh::Window::Hanning; // the bundled suns ring into negative light at 4-8 bands without it
    double windowStrength_ = 1.0;
    ProgressMode progress_ = ProgressMode::Auto;
    // Loaded by prepare():
    Scene scene_;
    Probe loadedProbe_;
};

// Checks the output name, loads the scene and the probe, and frames the camera.
Status RenderFront::prepare(const std::string& scenePath) {
    std::string ext = fileExtension(out_);
    if (ext != ".png" && ext != ".exr") return Error{"--out " + out_ + ": the file name must end in .png or .exr"};
    Result<Scene> scene = loadScene(scenePath, load_);
    if (!scene) return scene.error();
    Result<Probe> probe = loadProbeArg(probe_);
    if (!probe) return probe.error();
    scene_ = std::move(scene.value());
    loadedProbe_ = std::move(probe.value());
    Bounds bounds = scene_.worldBounds();
    Result<std::optional<Camera>> file = fileCamera(scene_, cameraNode_);
    if (!file) return file.error();
    view_.camera = file->value_or(frameBounds(bounds, float(view_.width) / float(view_.height)));
    if (!camera_.empty()) {
        Result<Camera> camera = parseCamera(camera_, view_.camera);
        if (!camera) return camera.error();
        view_.camera = fitDepthRange(*camera, bounds);
    }
    if (unshadowed_) display_ = ScenePass::DisplayMode::Unshadowed;
    if (noCache_) request_.cacheDir.clear();
    request_.scenePath = scenePath;
    request_.variant = loadVariant(load_);
    return {};
}

int RenderFront::run(const std::vector<std::string>& positional) {
    applyVerbosity(device_);
    if (Status s = prepare(positional[0]); !s) return userError(s.error());
    printWarnings(scene_);
    Result<std::unique_ptr<vk::Context>> ctx = openContext(device_);
    if (!ctx) return contextError(ctx.error());
    vk::Context& context = **ctx;
    GpuScene gpuScene(context, scene_);
    ScenePass pass(context);
    pass.setProbe(loadedProbe_);
    std::optional<transfer::Baked> baked;
    vk::Buffer shown;
    pass.setDisplayMode(display_);
    pass.setAmbient(ambient_);
    pass.setShownBands(shownBands_);
    if (display_ != ScenePass::DisplayMode::Unshadowed) {
        Result<transfer::Baked> b = bakeWithProgress(&context, scene_, request_, progress_);
        if (!b) return bakeError(b.error());
        baked = std::move(b.value());
        pass.setTransfer(shownTransferView(context, *baked, request_.settings, shown));
        pass.setLightingWindow(window_, windowStrength_);
    }
    ToneMapPass toneMap(context);
    RenderedFrame frame = renderOffscreen(context, gpuScene, pass, toneMap, view_, exposure_, curve_);
    if (Status s = writeImage(out_, frame); !s) return userError(s.error());
    std::printf("wrote %s (%ux%u, %zu objects, %zu vertices, device: %s)\n", out_.c_str(), view_.width, view_.height,
                scene_.objects.size(), scene_.vertexCount(), context.deviceInfo().name.c_str());
    return context.validationMessageCount() == 0 ? kExitOk : kExitFailure;
}
} // namespace

std::unique_ptr<Front> makeRenderFront() { return std::make_unique<RenderFront>(); }

} // namespace vkprt::app
