// src/app/view_command.cpp: `vkprt view`: the options of the interactive viewer (src/viewer/).
#include "app/command_common.h"
#include "app/command_list.h"
#include "viewer/viewer.h"

#include <string>

namespace vkprt::app {

const cli::Command kViewSpec = {
    "view", "SCENE", 1, 1, "open the interactive viewer: move the camera and the lighting, replay scripts",
    "Opens a window on SCENE at once, shaded by precomputed radiance transfer with the probe behind it: its bake\n"
    "(at --samples) comes from the bake cache when it holds one for this scene and these settings, else runs\n"
    "progressively behind the frames (coarse everywhere first, then refined; the HUD shows its progress) and\n"
    "is written to the cache once it settles. The mouse and keys move the camera and turn or swap the lighting\n"
    "(H prints every control); --script plays the same events as `vkprt bench` (it bakes before the first frame\n"
    "and leaves the cache alone, as bench does; edits update progressively while the frames go on).\n"
    "Needs a display (DISPLAY or WAYLAND_DISPLAY; Xvfb will do)."};

namespace {
class ViewFront final : public Front {
public:
    ViewFront() {
        // The defaults: ViewerOptions and its SessionOptions.
        ViewerOptions& o = viewer_;
        SessionOptions& s = o.session;
        scriptOptions(options_, {&o.script, &o.captureDir, &o.report, &o.frameCapHz, &o.fixedStep}, false, ".");
        options_.flag("--exit-after-script",
                      "quit once the script (if any), the updates it started and the first bake are done",
                      o.exitAfterScript);
        options_.group("viewer");
        options_.number("--screenshot-after", "S", "write a screenshot at S seconds of session time, then quit",
                        o.screenshotAfter, 0.0, 1e6)
            .defaultText = "never";
        options_.text("--screenshot", "FILE", "the --screenshot-after file", o.screenshot, "DIR/screenshot.png");
        options_.text("--window-screenshot", "FILE", "with --screenshot-after: also the window, HUD included",
                      o.windowScreenshot, "none");
        options_.choice("--present", "present mode (V cycles it)", o.presentMode,
                        {{"fifo", std::string("fifo")}, {"mailbox", std::string("mailbox")},
                         {"immediate", std::string("immediate")}});
        options_.flag("--no-hud", "hide the heads-up display", o.hud, false);
        o.cacheDir = defaultCacheDir();
        options_.text("--cache", "DIR", "the bake cache folder: load the bake from it, or save it there once baked",
                      o.cacheDir, "$XDG_CACHE_HOME/vkprt, else ~/.cache/vkprt");
        options_.flag("--no-cache", "neither load nor save the bake cache", noCache_);
        options_.flag("--help-window", "open the controls window from the start", o.showHelp);
        options_.flag("--hud-folded", "start with the HUD's panel folded (its title bar only)", o.hudCollapsed);
        options_.flag("--directional", "start with the directional light (L toggles it)", o.directional);
        sceneOptions(options_, o.load, &o.cameraNode);
        probeOptions(options_, probe_);
        transferOptions(options_, s.settings);
        updateOptions(options_, s);
        imageOptions(options_, {&s.width, &s.height, &s.background, &s.exposure, &s.toneCurve});
        shadingOptions(options_, {&o.display, &s.ambient, &o.shownBands, &o.displayFlags, &s.convergeFilter});
        lightingOptions(options_, s.window, s.windowStrength);
    }
    int run(const std::vector<std::string>& positional) override {
        applyVerbosity(device_);
        viewer_.scene = positional[0];
        viewer_.probe = probe_.path;
        viewer_.probeLayout = probe_.layout;
        viewer_.validate = device_.validate || device_.validateSync;
        viewer_.validateSync = device_.validateSync;
        viewer_.device = device_.device;
        if (noCache_) viewer_.cacheDir.clear();
        return runViewer(viewer_);
    }

private:
    ViewerOptions viewer_;
    ProbeArgs probe_;
    bool noCache_ = false;
};
} // namespace

std::unique_ptr<Front> makeViewFront() { return std::make_unique<ViewFront>(); }

} // namespace vkprt::app
