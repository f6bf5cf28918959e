// src/viewer/viewer.h: `vkprt view`, the interactive viewer: a window over a live Session. Every frame polls
// input, applies the camera and lighting controls and the script's events (the same as `vkprt bench`),
// renders through the Session (the progressive update runs beside) and copies the frame to the swapchain.
// Controls (also printed by H):
//   left drag: orbit the camera about its target; shift + left drag or middle drag: pan; right drag or the
//   wheel: zoom; W A S D (Q E down, up): fly; F: frame the whole scene;
//   ctrl + left drag: turn the lighting about the vertical; R: turn it continuously;
//   1-9: the bundled probes and the one given with --probe (0); dropping an .hdr or .exr file loads it;
//   + / -: exposure; T: tone curve (clamp, Reinhard, ACES); V: present mode (fifo, mailbox, immediate);
//   M: display mode; G: ambient fill; K: background; U: show the update; click: select; drag the selection: move it;
//   [ ] , . B N: turn, scale, bend, wave the selection; ctrl+Z / ctrl+Y: undo / redo;
//   P or F12: screenshot (PNG); H: this help; Esc: quit.
// The camera and the lighting never recompute transfer.
#pragma once

#include <string>

#include "session/session.h"

namespace vkprt {

struct ViewerOptions {
    std::string scene, probe;       // probe: "" for the default
    ProbeLayoutRequest probeLayout = ProbeLayoutRequest::Auto;
    LoadOptions load;               // --scene
    std::string cameraNode;         // --camera-node ("": the file's first perspective camera, if any)
    std::string script;             // "" for none
    std::string captureDir = ".";   // where the script's captures and screenshots go
    std::string screenshot;         // --screenshot-after writes this file (default: captureDir/screenshot.png)
    double screenshotAfter = -1.0;  // >= 0: write the screenshot at this session time, then quit
    bool exitAfterScript = false;   // quit once the script and its updates are done
    std::string report;             // write a bench-format report (frames, updates) on exit
    std::string presentMode = "fifo";
    bool hud = true;                // the heads-up display (Dear ImGui)
    bool showHelp = false;          // the controls window open from the start
    bool hudCollapsed = false;      // the HUD's panel starts folded (its title bar only)
    bool directional = false;       // start with the directional light instead of the probe
    std::string windowScreenshot;   // with --screenshot-after: also the window (HUD included) to this PNG
    double frameCapHz = 0.0;        // > 0: start frames at most this often (besides the present mode's pacing)
    double fixedStep = 0.0;         // > 0: session time advances by exactly this per frame instead of the clock
    // The bake cache folder ("": none): a bake of the scene with these settings found there is shown from the
    // first frame; else the first bake runs progressively behind the frames and is written there once it
    // settles unedited. With a script neither: the session bakes before its first frame, as bench does, so that
    // a replay's updates do the same work whatever the cache holds.
    std::string cacheDir;
    SessionOptions session;
    ScenePass::DisplayMode display = ScenePass::DisplayMode::Diffuse;
    uint32_t displayFlags = 0;      // DISPLAY_FLAG_*
    int shownBands = 0;             // Session::setShownBands (0: all)
    bool validate = false;
    bool validateSync = false; // with synchronization validation
    std::string device;
};

// Runs the viewer until the window closes (or the script / screenshot ends it). Returns the process exit
// status: 0, 2 for bad input or no display (one line on stderr), 1 for device failures or validation messages.
int runViewer(const ViewerOptions& options);

} // namespace vkprt
