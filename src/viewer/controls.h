// src/viewer/controls.h: the viewer's input mapped to camera, selection, edit and lighting actions, testable
// without a window or a device: Controls reads one poll's input as plain data (ControlInput, which the viewer
// fills from its Window) and acts through ControlTarget (the Session in the viewer, a fake in tests). Requests
// that are the frame loop's business (quit, screenshots, the present mode, printing) come back as Requests.
//  - Per frame: apply() with the poll's input, then the HUD panel may change state(), then commit() sends the
//    camera and the directional light (once, whatever changed them) to the target.
//  - Key codes, buttons and modifiers are GLFW's (GLFW_KEY_*, GLFW_MOUSE_BUTTON_*, GLFW_MOD_*).
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/camera.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "viewer/interaction.h"
#include "viewer/window.h"

namespace vkprt {

// The controls, as H prints (without a HUD) or shows them.
extern const char* const kViewerHelp;

// One poll of the window: its events, and the keys, buttons and modifiers held at the poll.
struct ControlInput {
    InputEvents events;
    std::set<int> keysDown;          // of Controls::kHeldKeys (the others are not consulted)
    std::set<int> buttonsDown;
    int modifiers = 0;               // GLFW_MOD_* held
    glm::dvec2 cursorPixels{0.0};    // framebuffer pixels, y down
    glm::uvec2 framebuffer{1, 1};    // pixels; zero while minimised
    double dt = 0.0;                 // seconds since the last frame (flying, turning the lighting)
    bool mouseFree = true, keysFree = true; // false: the HUD takes the mouse / the keyboard this poll
};

// The directional light (L): a disc over a dim sky, angles in radians.
struct SunLight {
    bool on = false;
    float azimuth = 0.8f, elevation = 0.9f, radiusDegrees = 4.0f, sky = 0.05f, irradiance = 3.14159265f;
};

// What the controls act on: the viewer's Session (viewer.cpp), or a fake.
class ControlTarget {
public:
    virtual ~ControlTarget() = default;
    virtual std::optional<Pick> pick(const Ray& ray) const = 0;
    virtual uint32_t objectCount() const = 0;
    virtual std::string objectName(uint32_t object) const = 0;
    virtual Bounds objectWorldBounds(uint32_t object) const = 0;
    virtual ObjectState objectState(uint32_t object) const = 0;
    virtual void setObjectState(uint32_t object, const ObjectState& state) = 0; // sets only what differs
    virtual Camera camera() const = 0;
    virtual void setCamera(const Camera& camera) = 0;
    virtual glm::mat3 lightingRotation() const = 0;
    virtual void setLightingRotation(const glm::mat3& worldFromProbe) = 0;
    virtual void showProbe() = 0;                                  // the one given with --probe (or the default)
    virtual bool showProbeFile(const std::string& path) = 0;      // false: not loaded (said on stderr)
    virtual void showSun(const SunLight& sun) = 0;
    virtual ScenePass::DisplayMode displayMode() const = 0;
    virtual void setDisplayMode(ScenePass::DisplayMode mode) = 0;
    virtual float ambient() const = 0;
    virtual void setAmbient(float strength) = 0;
    virtual bool background() const = 0;
    virtual void setBackground(bool on) = 0;
    virtual uint32_t displayFlags() const = 0;
    virtual void setDisplayFlags(uint32_t flags) = 0;
    virtual int bands() const = 0;      // of the transfer
    virtual int shownBands() const = 0; // 0: all
    virtual void setShownBands(int bands) = 0;
    virtual float exposure() const = 0;
    virtual uint32_t toneCurve() const = 0;
    virtual void setToneMap(float exposure, uint32_t curve) = 0;
};

// Orbit, pan, zoom and fly on a look-at camera; up stays the world's +y.
namespace camera_control {
void orbit(Camera& c, glm::dvec2 delta);            // delta: cursor motion
void pan(Camera& c, glm::dvec2 delta, float height); // height: of the framebuffer, pixels
void zoom(Camera& c, double steps);                  // > 0: closer
void fly(Camera& c, glm::vec3 local, float distance); // local: right, up, forward
} // namespace camera_control

// The state the HUD panel shows and edits beside the controls.
struct ControlState {
    std::optional<uint32_t> selected;
    EditHistory history;
    SunLight sun;
    bool sunChanged = false;  // commit() sends the light
    bool spinLighting = false;
    bool showHelp = false;
    std::string probeName;    // the lighting's file name, or "directional light"
};

struct ControlConfig {
    Bounds sceneBounds;                 // the scene's at load: fly speed, F, the depth range
    std::string givenProbe;             // path of the probe given with --probe (0)
    std::vector<std::string> probes;    // the bundled probes (1-9)
    std::string captureDir = ".";       // where screenshots go
    bool showHelp = false, directional = false;
};

class Controls {
public:
    // Keys whose held state apply() reads (ControlInput::keysDown).
    static constexpr int kHeldKeys[] = {'W', 'A', 'S', 'D', 'Q', 'E', 'X', 'Y', 'Z'};

    // Requests to the frame loop from one apply().
    struct Requests {
        bool quit = false;
        bool helpToggled = false;               // H: without a HUD, the viewer prints the help
        bool nextPresentMode = false;           // V
        std::optional<std::string> screenshot;  // P: the scene to this PNG
        std::optional<std::string> windowShot;  // shift+P: the window, HUD included
        std::vector<std::string> events;        // lines for printEvent (viewer.cpp), in order
    };

    explicit Controls(ControlConfig config);
    Requests apply(const ControlInput& input, ControlTarget& target);
    void commit(ControlTarget& target);
    void showGivenProbe(ControlTarget& target); // also what the HUD's "directional light" off does
    ControlState& state() { return state_; }
    const ControlState& state() const { return state_; }
    bool dragging() const { return drag_.has_value(); }

private:
    struct Drag {
        uint32_t object = 0;
        glm::vec3 planePoint{0.0f}, planeNormal{0.0f, 1.0f, 0.0f}, last{0.0f};
        ObjectState start;
    };
    bool mod(const ControlInput& in, int mods) const { return (in.modifiers & mods) != 0; }
    void clicks(const ControlInput& in, ControlTarget& target, Requests& out);
    void mouseMotion(const ControlInput& in, ControlTarget& target, Requests& out);
    void moveDrag(const ControlInput& in, ControlTarget& target, bool released, Requests& out);
    void flyKeys(const ControlInput& in);
    void key(int key, const ControlInput& in, ControlTarget& target, Requests& out);
    bool displayKey(int key, ControlTarget& target);
    bool lightingKey(int key, ControlTarget& target);
    void editSelection(int key, bool shift, ControlTarget& target);
    void frameSelection(ControlTarget& target);
    void digit(int k, ControlTarget& target);

    ControlConfig config_;
    ControlState state_;
    std::optional<Drag> drag_;
    Camera camera_;          // this frame's camera, sent by commit() when moved
    bool cameraMoved_ = false;
    int screenshots_ = 0;    // numbers the screenshot files
};

} // namespace vkprt
