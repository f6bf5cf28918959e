// src/app/view_command.cpp: `vkprt view`: the options of the interactive viewer (src/viewer/).
#include "app/command_common.h"
#include "app/command_list.h"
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

} // namespace vkprt::app
