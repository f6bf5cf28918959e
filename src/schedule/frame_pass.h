// src/schedule/frame_pass.h: the passes of a frame's graphics submission, as its per-pass GPU timestamps name
// them (Scheduler::endPass, the bench report's "passes", the viewer's HUD). Recording code ends each pass with a
// PassMarker call; a pass's time runs from the end of the pass before it (or the submission's start) to its own
// end, so the small uploads and barriers recorded ahead of a pass count as part of it.
#pragma once

#include <cstdint>
#include <functional>

namespace vkprt {

enum class FramePass : uint32_t {
    Show,       // copies of the last finished update jobs' estimates into the shown transfer
    Filter,     // the convergence filter over the shown chunks' neighbourhoods (render/converge_filter.h)
    Radiance,   // the lighting upload and compute/prt_radiance.comp (radiance per vertex)
    Background, // the probe behind the scene: its cached copy rendered when the view changed, copied in
    Scene,      // the depth clear and the objects' draws (tone-mapped by their fragment shaders)
    Capture,    // the copy of a frame into a PNG's readback buffer
    Present,    // a window: the copy into the swapchain image
    Hud,        // a window: the overlay drawn over it (and a window screenshot's copy)
};
constexpr uint32_t kFramePassCount = 8;

constexpr const char* framePassName(FramePass pass) {
    constexpr const char* kNames[kFramePassCount] = {"show",  "filter",  "radiance", "background",
                                                     "scene", "capture", "present",  "hud"};
    return kNames[uint32_t(pass)];
}

// Ends a pass: called by the code that records a frame, after the pass's last command. Empty: not timed.
using PassMarker = std::function<void(FramePass)>;

} // namespace vkprt
