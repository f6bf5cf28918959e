// src/app/option_groups.h: the option groups the commands share, each declared once and bound to the fields it
// sets (cli.h). A group's defaults are its fields' values when it is declared: the engine's structs'
// initialisers (transfer::Settings for bake and render, SessionOptions for bench and view, ...), or what a
// command front sets before declaring. Fields a command does not take are null, and their options are left out.
//   device:    --device, --validate (every command), with --verbose and --help under "general"
//   scene:     --scene, --weld, --max-edge, --double-sided-sheets, --camera-node
//   probe:     --probe, --probe-layout
//   transfer:  --samples, --bands, --seed; bake and render add --fp16, --cpu, --batch
//   progress:  --progress, --quiet (bake, render)
//   image:     --width, --height, --no-background, --exposure, --tonemap
//   shading:   --display, --ambient, --shown-bands, --show-update, --converge-filter
//   lighting:  --window, --window-strength
//   update:    --coarse, --target-hz, --margin-ms, --samples-per-frame, --retrace (bench, view)
//   script:    --script, --capture, --report, --frame-cap, --fixed-step (bench, view)
#pragma once

#include <cstdint>
#include <string>

#include "app/cli.h"
#include "math/sh.h"
#include "render/renderer.h"
#include "scene/probe.h"
#include "session/session.h"
#include "transfer/bake.h"

namespace vkprt::app {

struct DeviceArgs {
    std::string device; // --device: "" picks the best
    bool validate = false;
    bool validateSync = false; // --validate-sync: validate, with synchronization validation
    bool verbose = false;
};
void deviceOptions(cli::OptionSet& set, DeviceArgs& fields);

struct ProbeArgs {
    std::string path; // "" for the bundled default probe
    ProbeLayoutRequest layout = ProbeLayoutRequest::Auto;
};
// withFile false: the command takes the probe as its positional argument (vkprt sh), so only --probe-layout.
void probeOptions(cli::OptionSet& set, ProbeArgs& fields, bool withFile = true);

void transferOptions(cli::OptionSet& set, transfer::Settings& settings);
// transferOptions, and --fp16, --cpu and --batch.
void bakeOptions(cli::OptionSet& set, transfer::BakeRequest& request);

// Whether a bake prints its progress line on stderr (app/bake_progress.h).
enum class ProgressMode { Auto, Always, Never }; // Auto: when stderr is a terminal
// --progress and --quiet; the later one given wins.
void progressOptions(cli::OptionSet& set, ProgressMode& mode);

struct ImageFields {
    uint32_t* width = nullptr;
    uint32_t* height = nullptr;
    bool* background = nullptr; // --no-background clears it
    float* exposure = nullptr;
    uint32_t* toneCurve = nullptr; // TONEMAP_*
};
void imageOptions(cli::OptionSet& set, const ImageFields& fields);

struct ShadingFields {
    ScenePass::DisplayMode* display = nullptr;
    float* ambient = nullptr;
    int* shownBands = nullptr;        // 0: all
    uint32_t* displayFlags = nullptr; // --show-update sets DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED
    bool* convergeFilter = nullptr;
};
void shadingOptions(cli::OptionSet& set, const ShadingFields& fields);

void lightingOptions(cli::OptionSet& set, sh::Window& window, double& strength);

// The progressive update's settings of a session (bench, view).
void updateOptions(cli::OptionSet& set, SessionOptions& session);

struct ScriptFields {
    std::string* script = nullptr;
    std::string* captureDir = nullptr;
    std::string* report = nullptr;
    double* frameCapHz = nullptr; // 0: no cap
    double* fixedStep = nullptr;  // 0: the clock
};
// whenNoCapture: what the help says happens without --capture ("captures skipped").
void scriptOptions(cli::OptionSet& set, const ScriptFields& fields, bool scriptRequired,
                   const std::string& whenNoCapture);

// --scene N and --weld DEG (every command that loads a scene) and, where a view starts (render, bench, view),
// --camera-node NAME.
void sceneOptions(cli::OptionSet& set, LoadOptions& load, std::string* cameraNode);

// The name of each choice's value, as the options spell it.
const char* windowName(sh::Window window);

} // namespace vkprt::app
