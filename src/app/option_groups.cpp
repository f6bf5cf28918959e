// src/app/option_groups.cpp: the shared option groups (option_groups.h).
#include "app/option_groups.h"

#include "core/paths.h"
#include "shared/frame_types.h"

namespace vkprt::app {

void deviceOptions(cli::OptionSet& set, DeviceArgs& f) {
    set.group("device");
    set.text("--device", "INDEX|NAME", "Vulkan device: an index from `vkprt devices` or part of its name", f.device,
             "best: discrete GPU, then integrated, then CPU");
    set.flag("--validate", "enable VK_LAYER_KHRONOS_validation; any message makes the exit status 1", f.validate);
    set.flag("--validate-sync", "--validate with its synchronization validation too (much slower)", f.validateSync);
    set.group("general");
    set.flag("--verbose", "print progress and device information", f.verbose);
    // The parser takes -h and --help itself; this entry is for the help text.
    set.add({"--help", "", "show this help", "", [](const std::string&) -> Status { return {}; }});
}

void sceneOptions(cli::OptionSet& set, LoadOptions& load, std::string* cameraNode) {
    set.group("scene");
    set.number("--scene", "N", "the glTF scene of the file to load, numbered from 0", load.scene, 0, 1 << 20)
        .defaultText = "the file's default scene";
    set.number("--weld", "DEG", "weld vertices at the same position and texture coordinate whose normals lie within "
                                "DEG degrees (hard edges beyond it stay hard): fewer vertices to bake",
               load.weldDegrees, 0.0f, 180.0f)
        .defaultText = "no welding";
    set.number("--max-edge", "F", "split triangle edges longer than F times the scene's diagonal (after --weld), so "
                                  "that large receivers show the shadows cast on them",
               load.maxEdge, 0.0f, 1.0f)
        .defaultText = "no refinement";
    set.flag("--double-sided-sheets", "bake and show each open double-sided surface as two sheets, so that its back "
                                      "has transfer (and shadows) of its own; without it the back shows the front's",
             load.doubleSidedSheets);
    if (cameraNode)
        set.text("--camera-node", "NAME", "start from the view of the file's camera node NAME", *cameraNode,
                 "the file's first perspective camera, else a view that frames the scene");
}

void probeOptions(cli::OptionSet& set, ProbeArgs& f, bool withFile) {
    set.group("probe");
    if (withFile) set.text("--probe", "FILE", "light probe, .exr or .hdr, lat-long or angular map", f.path, paths::kDefaultProbe);
    set.choice("--probe-layout", "probe layout; auto takes 2:1 as lat-long, square as angular", f.layout,
               {{"auto", ProbeLayoutRequest::Auto}, {"latlong", ProbeLayoutRequest::LatLong},
                {"angular", ProbeLayoutRequest::Angular}});
}

void transferOptions(cli::OptionSet& set, transfer::Settings& s) {
    set.group("transfer");
    set.number("--samples", "N", "sample directions per vertex, over the whole sphere", s.samples, 1u, 1u << 20);
    set.number("--bands", "B", "SH bands of the transfer (B*B coefficients per colour)", s.bands, 1, sh::kMaxBands);
    set.number("--seed", "S", "seed of the per-vertex random rotations of the direction set", s.seed, 0u, 0xFFFFFFFFu);
}

void bakeOptions(cli::OptionSet& set, transfer::BakeRequest& r) {
    transferOptions(set, r.settings);
    set.flag("--fp16", "keep the shown transfer in fp16 instead of fp32", r.settings.halfPrecision);
    set.flag("--cpu", "bake with the CPU reference path instead of the Vulkan device", r.cpu);
    set.number("--batch", "V", "vertices per compute dispatch", r.batchVertices, 1u, 1u << 24);
}

void progressOptions(cli::OptionSet& set, ProgressMode& mode) {
    set.group("progress");
    auto setTo = [&mode](ProgressMode m) {
        return [&mode, m](const std::string&) -> Status {
            mode = m;
            return {};
        };
    };
    set.add({"--progress", "", "print the bake's progress line on stderr even when stderr is not a terminal", "",
             setTo(ProgressMode::Always)});
    set.add({"--quiet", "", "no progress line (by default there is one while a bake runs, when stderr is a terminal)",
             "", setTo(ProgressMode::Never)});
}

void imageOptions(cli::OptionSet& set, const ImageFields& f) {
    set.group("image");
    if (f.width) set.number("--width", "W", "image width in pixels", *f.width, 1u, 16384u);
    if (f.height) set.number("--height", "H", "image height in pixels", *f.height, 1u, 16384u);
    if (f.background) set.flag("--no-background", "draw black instead of the probe behind the scene", *f.background, false);
    if (f.exposure)
        set.number("--exposure", "EV", "exposure in stops (radiance is multiplied by 2^EV) before the tone curve",
                   *f.exposure, -64.0f, 64.0f);
    if (f.toneCurve)
        set.choice("--tonemap", "tone curve, applied after the exposure", *f.toneCurve,
                   {{"clamp", uint32_t(TONEMAP_CLAMP)}, {"reinhard", uint32_t(TONEMAP_REINHARD)},
                    {"aces", uint32_t(TONEMAP_ACES)}});
}

void shadingOptions(cli::OptionSet& set, const ShadingFields& f) {
    using Mode = ScenePass::DisplayMode;
    set.group("shading");
    if (f.display)
        set.choice("--display", "what the objects show: albedo x transfer, transfer alone (grey), the probe's "
                                "unshadowed irradiance, transfer x the base-colour texture",
                   *f.display,
                   {{"diffuse", Mode::Diffuse}, {"transfer", Mode::Transfer}, {"unshadowed", Mode::Unshadowed},
                    {"textured", Mode::Textured}});
    if (f.ambient)
        set.number("--ambient", "K", "add K x the unshadowed diffuse term (an ambient fill that lifts the shadows)",
                   *f.ambient, 0.0f, 16.0f);
    if (f.shownBands)
        set.number("--shown-bands", "N", "shade with the lighting's bands 0..N-1 only: what each SH order adds",
                   *f.shownBands, 0, sh::kMaxBands)
            .defaultText = *f.shownBands == 0 ? "all" : std::to_string(*f.shownBands);
    if (f.displayFlags) {
        uint32_t* flags = f.displayFlags;
        set.add({"--show-update", "", "tint the vertices being recomputed and their objects", "",
                 [flags](const std::string&) -> Status {
                     *flags |= DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED;
                     return {};
                 }});
    }
    if (f.convergeFilter)
        set.choice("--converge-filter", "while an update converges, show its coarse estimates averaged over mesh "
                                        "neighbours (off: raw); the final image is the bake's either way",
                   *f.convergeFilter, {{"on", true}, {"off", false}});
}

const char* windowName(sh::Window window) {
    switch (window) {
    case sh::Window::None: return "none";
    case sh::Window::Hanning: return "hanning";
    case sh::Window::Lanczos: return "lanczos";
    }
    return "none";
}

void lightingOptions(cli::OptionSet& set, sh::Window& window, double& strength) {
    set.group("lighting");
    set.choice("--window", "deringing window on the lighting's SH coefficients: without it hard suns ring into "
                           "negative light",
               window,
               {{windowName(sh::Window::None), sh::Window::None}, {windowName(sh::Window::Hanning), sh::Window::Hanning},
                {windowName(sh::Window::Lanczos), sh::Window::Lanczos}});
    set.number("--window-strength", "W", "window strength: 0 none, 1 zero at the first band not kept, more cuts harder",
               strength, 0.0, 8.0);
}

void updateOptions(cli::OptionSet& set, SessionOptions& s) {
    set.group("update");
    set.number("--coarse", "N", "samples of an update's first, coarse estimate per vertex", s.coarseSamples, 1u, 1u << 20);
    set.number("--target-hz", "HZ", "the frame rate the update's batches are sized for", s.targetHz, 1.0, 10000.0);
    set.number("--margin-ms", "MS", "of every frame, kept free of update work", s.marginMs, 0.0, 1000.0);
    set.number("--samples-per-frame", "N", "give each frame's update jobs N vertex samples instead of the time the "
                                           "frame leaves: deterministic, whatever the machine's speed",
               s.samplesPerFrame, uint64_t(1), uint64_t(1) << 40)
        .defaultText = s.samplesPerFrame ? std::to_string(s.samplesPerFrame) : "the timed budget";
    set.choice("--retrace", "which rays an update traces again: incremental (the bits' rules), no-self (the edited "
                            "object's own rays all, others by the box rules), full (every ray of every affected "
                            "vertex); for measuring what the bits save",
               s.retrace,
               {{"incremental", RetraceRule::Incremental}, {"no-self", RetraceRule::NoSelfBits},
                {"full", RetraceRule::Full}});
}

void scriptOptions(cli::OptionSet& set, const ScriptFields& f, bool scriptRequired, const std::string& whenNoCapture) {
    set.group("script");
    if (f.script)
        set.text("--script", "FILE", scriptRequired ? "the session script (JSON; see README), required"
                                                    : "play this session script (JSON; see README)",
                 *f.script, scriptRequired ? "" : "none");
    if (f.captureDir)
        set.text("--capture", "DIR", "where the script's captures (and the viewer's screenshots) go", *f.captureDir,
                 whenNoCapture);
    if (f.report)
        set.text("--report", "FILE", "write the session's frame and update report here (JSON)", *f.report, "none");
    if (f.frameCapHz)
        set.number("--frame-cap", "HZ", "start frames at most HZ times a second; 0: no cap", *f.frameCapHz, 0.0, 10000.0);
    if (f.fixedStep)
        set.number("--fixed-step", "S", "advance session time by S seconds per frame instead of by the clock",
                   *f.fixedStep, 1e-6, 3600.0)
            .defaultText = *f.fixedStep > 0.0 ? cli::formatDefault(*f.fixedStep) : "the clock";
}

} // namespace vkprt::app
