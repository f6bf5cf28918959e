// tests/cpu/controls_test.cpp: the viewer's controls without a window or a device: one poll's input at a time
// into Controls, acting on a fake target: orbit, pan, zoom, fly and framing; clicks that select and drags that
// move the selection (one undoable edit); the HUD taking the mouse or the keyboard; the display, lighting and
// selection keys; and the requests for the frame loop (quit, screenshots, the present mode, help).
#include <gtest/gtest.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/gtc/matrix_transform.hpp>

#include "shared/frame_types.h"
#include "viewer/controls.h"

using namespace vkprt;

namespace {
// Records what the controls do; objects are boxes, pick() returns `pickResult`.
class FakeTarget : public ControlTarget {
public:
    struct Obj {
        std::string name;
        ObjectState state;
    };
    std::vector<Obj> objects{{"Floor", {}}, {"Cube", {glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.5f, 0)), {}}}};
    std::optional<Pick> pickResult;
    Camera cam;
    int cameraSets = 0;
    glm::mat3 rotation{1.0f};
    int givenProbeShown = 0;
    std::vector<std::string> probeFiles;
    std::optional<SunLight> sun;
    ScenePass::DisplayMode mode = ScenePass::DisplayMode::Diffuse;
    float ambientStrength = 0.0f, exposureEv = 0.0f;
    bool backgroundOn = true;
    uint32_t flags = 0, curve = 0;
    int shown = 0;

    FakeTarget() {
        cam.eye = {0, 2, 5};
        cam.target = {0, 0, 0};
    }
    std::optional<Pick> pick(const Ray&) const override { return pickResult; }
    uint32_t objectCount() const override { return uint32_t(objects.size()); }
    std::string objectName(uint32_t o) const override { return objects.at(o).name; }
    Bounds objectWorldBounds(uint32_t o) const override {
        Bounds b;
        const glm::vec3 c(objects.at(o).state.worldFromObject[3]);
        b.extend(c - glm::vec3(0.5f));
        b.extend(c + glm::vec3(0.5f));
        return b;
    }
    ObjectState objectState(uint32_t o) const override { return objects.at(o).state; }
    void setObjectState(uint32_t o, const ObjectState& s) override { objects.at(o).state = s; }
    Camera camera() const override { return cam; }
    void setCamera(const Camera& c) override {
        cam = c;
        ++cameraSets;
    }
    glm::mat3 lightingRotation() const override { return rotation; }
    void setLightingRotation(const glm::mat3& r) override { rotation = r; }
    void showProbe() override { ++givenProbeShown; }
    bool showProbeFile(const std::string& path) override {
        probeFiles.push_back(path);
        return path.find("missing") == std::string::npos;
    }
    void showSun(const SunLight& s) override { sun = s; }
    ScenePass::DisplayMode displayMode() const override { return mode; }
    void setDisplayMode(ScenePass::DisplayMode m) override { mode = m; }
    float ambient() const override { return ambientStrength; }
    void setAmbient(float a) override { ambientStrength = a; }
    bool background() const override { return backgroundOn; }
    void setBackground(bool on) override { backgroundOn = on; }
    uint32_t displayFlags() const override { return flags; }
    void setDisplayFlags(uint32_t f) override { flags = f; }
    int bands() const override { return 3; }
    int shownBands() const override { return shown; }
    void setShownBands(int b) override { shown = b; }
    float exposure() const override { return exposureEv; }
    uint32_t toneCurve() const override { return curve; }
    void setToneMap(float e, uint32_t c) override {
        exposureEv = e;
        curve = c;
    }
};

Bounds sceneBounds() {
    Bounds b;
    b.extend({-2, 0, -2});
    b.extend({2, 1, 2});
    return b;
}

ControlConfig config() {
    ControlConfig c;
    c.sceneBounds = sceneBounds();
    c.givenProbe = "/data/probes/given.hdr";
    c.probes = {"/data/probes/a.hdr", "/data/probes/missing.hdr"};
    c.captureDir = "/shots";
    return c;
}

ControlInput poll() {
    ControlInput in;
    in.framebuffer = {640, 360};
    in.cursorPixels = {320, 180};
    in.dt = 0.1;
    return in;
}

ControlInput keyPress(int key, int modifiers = 0) {
    ControlInput in = poll();
    in.events.keysPressed = {key};
    in.modifiers = modifiers;
    return in;
}

// One frame: apply, then commit (as the viewer does around its HUD panel).
Controls::Requests frame(Controls& controls, FakeTarget& target, const ControlInput& in) {
    Controls::Requests r = controls.apply(in, target);
    controls.commit(target);
    return r;
}

ControlInput leftDrag(glm::dvec2 delta, int modifiers = 0) {
    ControlInput in = poll();
    in.buttonsDown = {GLFW_MOUSE_BUTTON_LEFT};
    in.events.cursorDelta = delta;
    in.modifiers = modifiers;
    return in;
}

void expectNear(glm::vec3 a, glm::vec3 b, float eps = 1e-4f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}
} // namespace

TEST(ControlsTest, LeftDragOrbitsAboutTheTarget) {
    FakeTarget t;
    Controls c(config());
    const Camera before = t.cam;
    frame(c, t, leftDrag({100, 0}));
    ASSERT_EQ(t.cameraSets, 1);
    expectNear(t.cam.target, before.target);
    EXPECT_NEAR(glm::length(t.cam.eye - t.cam.target), glm::length(before.eye - before.target), 1e-4f);
    EXPECT_NEAR(t.cam.eye.y, before.eye.y, 1e-4f); // horizontal motion: yaw only
    // yaw by -100 * 0.008 rad about +y: from +z towards -x
    const float yaw = std::atan2(t.cam.eye.x, t.cam.eye.z);
    EXPECT_NEAR(yaw, -0.8f, 1e-4f);
    EXPECT_GT(t.cam.farPlane, t.cam.nearPlane); // the depth range fitted to the scene
}

TEST(ControlsTest, ShiftDragAndMiddleDragPan) {
    for (bool middle : {false, true}) {
        FakeTarget t;
        Controls c(config());
        const Camera before = t.cam;
        ControlInput in = middle ? poll() : leftDrag({40, 0}, GLFW_MOD_SHIFT);
        if (middle) {
            in.buttonsDown = {GLFW_MOUSE_BUTTON_MIDDLE};
            in.events.cursorDelta = {40, 0};
        }
        frame(c, t, in);
        ASSERT_EQ(t.cameraSets, 1);
        const glm::vec3 moved = t.cam.target - before.target;
        expectNear(t.cam.eye - before.eye, moved); // eye and target move together
        EXPECT_LT(moved.x, 0.0f); // dragging right moves the view left
        EXPECT_NEAR(moved.y, 0.0f, 1e-5f);
    }
}

TEST(ControlsTest, WheelAndRightDragZoom) {
    FakeTarget t;
    Controls c(config());
    const float d0 = glm::length(t.cam.eye - t.cam.target);
    ControlInput in = poll();
    in.events.scroll = 2.0;
    frame(c, t, in);
    EXPECT_NEAR(glm::length(t.cam.eye - t.cam.target), d0 * 0.88f * 0.88f, 1e-4f);
    const float d1 = glm::length(t.cam.eye - t.cam.target);
    in = poll();
    in.buttonsDown = {GLFW_MOUSE_BUTTON_RIGHT};
    in.events.cursorDelta = {0, -50}; // up: closer
    frame(c, t, in);
    EXPECT_NEAR(glm::length(t.cam.eye - t.cam.target), d1 * std::pow(0.88f, 1.0f), 1e-4f);
}

TEST(ControlsTest, FlyingMovesEyeAndTargetByTheSceneSizePerSecond) {
    FakeTarget t;
    Controls c(config());
    const Camera before = t.cam;
    ControlInput in = poll();
    in.keysDown = {GLFW_KEY_W};
    frame(c, t, in);
    const float distance = 0.1f * 0.5f * glm::length(sceneBounds().max - sceneBounds().min);
    const glm::vec3 forward = glm::normalize(before.target - before.eye);
    expectNear(t.cam.eye, before.eye + forward * distance);
    expectNear(t.cam.target, before.target + forward * distance);
    in.keysFree = false; // the HUD has the keyboard
    const Camera now = t.cam;
    frame(c, t, in);
    expectNear(t.cam.eye, now.eye);
}

TEST(ControlsTest, MotionInThePollOfAClickDoesNotTurnTheCamera) {
    FakeTarget t;
    Controls c(config());
    ControlInput in = leftDrag({200, 50});
    in.events.buttonsPressed = {GLFW_MOUSE_BUTTON_LEFT};
    const Controls::Requests r = frame(c, t, in);
    EXPECT_EQ(t.cameraSets, 0);
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_EQ(r.events[0], "selection cleared");
}

TEST(ControlsTest, ClickSelectsThenADragOfTheSelectionMovesItOnTheGround) {
    FakeTarget t;
    t.cam.eye = {0, 5, 0.001f}; // looking down at the ground plane
    Controls c(config());
    ControlInput click = poll();
    click.events.buttonsPressed = {GLFW_MOUSE_BUTTON_LEFT};
    click.buttonsDown = {GLFW_MOUSE_BUTTON_LEFT};
    t.pickResult = Pick{1, glm::vec3(0, 0.5f, 0)};
    Controls::Requests r = frame(c, t, click);
    ASSERT_EQ(r.events, std::vector<std::string>{"selected Cube"});
    ASSERT_EQ(c.state().selected, std::optional<uint32_t>(1));
    EXPECT_FALSE(c.dragging());

    const glm::mat4 start = t.objects[1].state.worldFromObject;
    r = frame(c, t, click); // a press on the selection starts a drag
    ASSERT_EQ(r.events, std::vector<std::string>{"drag started: Cube"});
    EXPECT_TRUE(c.dragging());

    ControlInput release = poll();
    release.cursorPixels = {420, 180}; // right of the centre: +x on the ground
    release.events.buttonsReleased = {GLFW_MOUSE_BUTTON_LEFT};
    r = frame(c, t, release);
    EXPECT_FALSE(c.dragging());
    const glm::vec3 origin(t.objects[1].state.worldFromObject[3]);
    EXPECT_GT(origin.x, 0.1f);
    EXPECT_NEAR(origin.y, 0.5f, 1e-6f); // the ground plane: no vertical motion
    ASSERT_EQ(r.events.size(), 1u);
    char want[96];
    std::snprintf(want, sizeof want, "drag ended: Cube at (%.3f, %.3f, %.3f)", origin.x, origin.y, origin.z);
    EXPECT_EQ(r.events[0], want);
    EXPECT_EQ(t.cameraSets, 0); // dragging never orbits
    EXPECT_EQ(c.state().history.undoable(), 1u);

    frame(c, t, keyPress(GLFW_KEY_Z, GLFW_MOD_CONTROL)); // undo
    EXPECT_EQ(t.objects[1].state.worldFromObject, start);
    frame(c, t, keyPress(GLFW_KEY_Y, GLFW_MOD_CONTROL)); // redo
    expectNear(glm::vec3(t.objects[1].state.worldFromObject[3]), origin);
}

// A slow frame polls the select click's release with the next press: the button is held after the poll, so
// the release came first and the drag that press begins goes on (the viewer test's flake of 2026-12-21: the
// drag ended where it began before the cursor moved). A release, then a press during a drag: that drag ends,
// one edit, and the press begins the next.
TEST(ControlsTest, AReleaseBeforeAPressInOnePollDoesNotEndTheDragThePressBegins) {
    FakeTarget t;
    t.cam.eye = {0, 5, 0.001f};
    Controls c(config());
    t.pickResult = Pick{1, glm::vec3(0, 0.5f, 0)};
    ControlInput press = poll();
    press.events.buttonsPressed = {GLFW_MOUSE_BUTTON_LEFT};
    press.buttonsDown = {GLFW_MOUSE_BUTTON_LEFT};
    ASSERT_EQ(frame(c, t, press).events, std::vector<std::string>{"selected Cube"});

    ControlInput both = press;
    both.events.buttonsReleased = {GLFW_MOUSE_BUTTON_LEFT};
    Controls::Requests r = frame(c, t, both);
    ASSERT_EQ(r.events, std::vector<std::string>{"drag started: Cube"});
    EXPECT_TRUE(c.dragging());

    ControlInput held = poll();
    held.cursorPixels = {420, 180};
    held.buttonsDown = {GLFW_MOUSE_BUTTON_LEFT};
    frame(c, t, held);
    const float moved = t.objects[1].state.worldFromObject[3].x;
    EXPECT_GT(moved, 0.1f);

    both.cursorPixels = held.cursorPixels;
    t.pickResult = Pick{1, glm::vec3(t.objects[1].state.worldFromObject[3])}; // under the cursor now
    r = frame(c, t, both); // released, pressed again on the cube at its new place
    ASSERT_EQ(r.events.size(), 2u);
    EXPECT_EQ(r.events[0].rfind("drag ended: Cube at (", 0), 0u) << r.events[0];
    EXPECT_EQ(r.events[1], "drag started: Cube");
    EXPECT_EQ(c.state().history.undoable(), 1u);
    EXPECT_FLOAT_EQ(t.objects[1].state.worldFromObject[3].x, moved);

    ControlInput click = press; // a press and its release in one poll, the button up after it: a click
    click.buttonsDown.clear();
    click.events.buttonsReleased = {GLFW_MOUSE_BUTTON_LEFT};
    frame(c, t, held);
    ControlInput release = poll();
    release.cursorPixels = held.cursorPixels;
    release.events.buttonsReleased = {GLFW_MOUSE_BUTTON_LEFT};
    frame(c, t, release);
    EXPECT_FALSE(c.dragging());
    r = frame(c, t, click);
    ASSERT_EQ(r.events.size(), 2u);
    EXPECT_EQ(r.events[0], "drag started: Cube");
    EXPECT_EQ(r.events[1].rfind("drag ended: Cube at (", 0), 0u) << r.events[1];
    EXPECT_FALSE(c.dragging());
}

TEST(ControlsTest, ClickingEmptySpaceClearsTheSelection) {
    FakeTarget t;
    Controls c(config());
    c.state().selected = 1;
    ControlInput click = poll();
    click.events.buttonsPressed = {GLFW_MOUSE_BUTTON_LEFT};
    EXPECT_EQ(frame(c, t, click).events, std::vector<std::string>{"selection cleared"});
    EXPECT_FALSE(c.state().selected);
    click.modifiers = GLFW_MOD_CONTROL; // ctrl+click turns the lighting instead: no picking
    t.pickResult = Pick{1, glm::vec3(0)};
    EXPECT_TRUE(frame(c, t, click).events.empty());
    EXPECT_FALSE(c.state().selected);
}

TEST(ControlsTest, TheHudTakingTheMouseOrKeyboardLeavesTheScene) {
    FakeTarget t;
    Controls c(config());
    ControlInput in = leftDrag({100, 0});
    in.events.buttonsPressed = {GLFW_MOUSE_BUTTON_LEFT};
    in.events.scroll = 1.0;
    in.events.keysPressed = {GLFW_KEY_M};
    in.mouseFree = false;
    in.keysFree = false;
    const Controls::Requests r = frame(c, t, in);
    EXPECT_TRUE(r.events.empty());
    EXPECT_EQ(t.cameraSets, 0);
    EXPECT_EQ(t.mode, ScenePass::DisplayMode::Diffuse);
}

TEST(ControlsTest, CtrlDragTurnsTheLightingAboutTheVertical) {
    FakeTarget t;
    Controls c(config());
    frame(c, t, leftDrag({50, 0}, GLFW_MOD_CONTROL));
    EXPECT_EQ(t.cameraSets, 0);
    const glm::mat3 want = glm::mat3(glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(0, 1, 0)));
    for (int i = 0; i < 3; ++i) expectNear(t.rotation[i], want[i], 1e-6f);
}

TEST(ControlsTest, DisplayKeysCycleTheirSettings) {
    FakeTarget t;
    Controls c(config());
    for (uint32_t i = 1; i <= ScenePass::kDisplayModes; ++i) {
        frame(c, t, keyPress(GLFW_KEY_M));
        EXPECT_EQ(uint32_t(t.mode), i % ScenePass::kDisplayModes);
    }
    for (float want : {0.25f, 0.5f, 1.0f, 0.0f}) {
        frame(c, t, keyPress(GLFW_KEY_G));
        EXPECT_EQ(t.ambientStrength, want);
    }
    frame(c, t, keyPress(GLFW_KEY_K));
    EXPECT_FALSE(t.backgroundOn);
    for (int want : {1, 2, 0}) { // three bands: all, then 1, 2
        frame(c, t, keyPress(GLFW_KEY_O));
        EXPECT_EQ(t.shown, want);
    }
    frame(c, t, keyPress(GLFW_KEY_U));
    EXPECT_EQ(t.flags, DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED);
    frame(c, t, keyPress(GLFW_KEY_U));
    EXPECT_EQ(t.flags, 0u);
    for (uint32_t want : {1u, 2u, 0u}) {
        frame(c, t, keyPress(GLFW_KEY_T));
        EXPECT_EQ(t.curve, want);
    }
    frame(c, t, keyPress(GLFW_KEY_EQUAL));
    frame(c, t, keyPress(GLFW_KEY_KP_ADD));
    frame(c, t, keyPress(GLFW_KEY_MINUS));
    EXPECT_EQ(t.exposureEv, 0.5f);
    EXPECT_EQ(t.cameraSets, 0);
}

TEST(ControlsTest, SelectionKeysTurnScaleBendAndWaveOneEditEach) {
    FakeTarget t;
    Controls c(config());
    frame(c, t, keyPress(GLFW_KEY_RIGHT_BRACKET)); // nothing selected: nothing happens
    EXPECT_EQ(c.state().history.undoable(), 0u);
    c.state().selected = 1;
    const glm::vec3 pivot(t.objects[1].state.worldFromObject[3]);
    frame(c, t, keyPress(GLFW_KEY_RIGHT_BRACKET));
    const glm::mat4 m = t.objects[1].state.worldFromObject;
    expectNear(glm::vec3(m[3]), pivot); // about its own origin
    expectNear(glm::vec3(m * glm::vec4(1, 0, 0, 0)), glm::vec3(std::cos(glm::radians(15.0f)), 0,
                                                               -std::sin(glm::radians(15.0f))));
    frame(c, t, keyPress(GLFW_KEY_PERIOD));
    EXPECT_NEAR(glm::length(glm::vec3(t.objects[1].state.worldFromObject[0])), 1.1f, 1e-5f);
    frame(c, t, keyPress(GLFW_KEY_B));
    frame(c, t, keyPress(GLFW_KEY_B));
    frame(c, t, keyPress(GLFW_KEY_B, GLFW_MOD_SHIFT));
    EXPECT_EQ(t.objects[1].state.deformation.kind, DeformKind::Bend);
    EXPECT_NEAR(t.objects[1].state.deformation.amount, 0.1f, 1e-6f);
    frame(c, t, keyPress(GLFW_KEY_N)); // a wave replaces the bend
    EXPECT_EQ(t.objects[1].state.deformation.kind, DeformKind::Wave);
    EXPECT_NEAR(t.objects[1].state.deformation.amount, 0.05f, 1e-6f);
    EXPECT_EQ(c.state().history.undoable(), 6u);
    for (int i = 0; i < 6; ++i) frame(c, t, keyPress(GLFW_KEY_Z, GLFW_MOD_CONTROL));
    EXPECT_EQ(t.objects[1].state, (ObjectState{glm::translate(glm::mat4(1.0f), pivot), {}}));
    frame(c, t, keyPress(GLFW_KEY_Z, GLFW_MOD_CONTROL | GLFW_MOD_SHIFT)); // ctrl+shift+Z redoes
    EXPECT_EQ(c.state().history.redoable(), 5u);
}

TEST(ControlsTest, FramingKeysAimTheCamera) {
    FakeTarget t;
    Controls c(config());
    frame(c, t, keyPress(GLFW_KEY_C)); // nothing selected
    EXPECT_EQ(t.cameraSets, 0);
    frame(c, t, keyPress(GLFW_KEY_F));
    const Camera want = fitDepthRange(frameBounds(sceneBounds(), 640.0f / 360.0f, 45.0f), sceneBounds());
    expectNear(t.cam.eye, want.eye);
    expectNear(t.cam.target, want.target);
    c.state().selected = 1;
    frame(c, t, keyPress(GLFW_KEY_C));
    expectNear(t.cam.target, glm::vec3(0, 0.5f, 0));
}

TEST(ControlsTest, LightingKeysSwitchTheDirectionalLightAndProbes) {
    FakeTarget t;
    Controls c(config());
    EXPECT_EQ(c.state().probeName, "given.hdr");
    frame(c, t, keyPress(GLFW_KEY_L));
    ASSERT_TRUE(t.sun);
    EXPECT_EQ(c.state().probeName, "directional light");
    frame(c, t, keyPress(GLFW_KEY_PAGE_UP));
    EXPECT_NEAR(t.sun->radiusDegrees, 5.0f, 1e-5f);
    frame(c, t, leftDrag({10, 0}, GLFW_MOD_CONTROL)); // with the light on, ctrl+drag moves it
    EXPECT_NEAR(t.sun->azimuth, 0.8f - 0.1f, 1e-6f);
    EXPECT_EQ(t.rotation, glm::mat3(1.0f));
    frame(c, t, keyPress(GLFW_KEY_L));
    EXPECT_EQ(t.givenProbeShown, 1);
    EXPECT_EQ(c.state().probeName, "given.hdr");
    frame(c, t, keyPress(GLFW_KEY_1));
    EXPECT_EQ(c.state().probeName, "a.hdr");
    frame(c, t, keyPress(GLFW_KEY_2)); // not loaded: the name stays
    EXPECT_EQ(t.probeFiles, (std::vector<std::string>{"/data/probes/a.hdr", "/data/probes/missing.hdr"}));
    EXPECT_EQ(c.state().probeName, "a.hdr");
    frame(c, t, keyPress(GLFW_KEY_3)); // no third bundled probe
    EXPECT_EQ(t.probeFiles.size(), 2u);
    frame(c, t, keyPress(GLFW_KEY_0));
    EXPECT_EQ(t.givenProbeShown, 2);
    ControlInput drop = poll();
    drop.events.dropped = {"/elsewhere/dropped.exr"};
    frame(c, t, drop);
    EXPECT_EQ(c.state().probeName, "dropped.exr");
}

TEST(ControlsTest, SpinningTurnsTheLightingEachFrame) {
    FakeTarget t;
    Controls c(config());
    frame(c, t, keyPress(GLFW_KEY_R));
    EXPECT_TRUE(c.state().spinLighting);
    const glm::mat3 want = glm::mat3(glm::rotate(glm::mat4(1.0f), 0.05f, glm::vec3(0, 1, 0))); // dt 0.1 s
    for (int i = 0; i < 3; ++i) expectNear(t.rotation[i], want[i], 1e-6f);
}

TEST(ControlsTest, RequestsForTheFrameLoop) {
    FakeTarget t;
    Controls c(config());
    EXPECT_TRUE(frame(c, t, keyPress(GLFW_KEY_ESCAPE)).quit);
    EXPECT_TRUE(frame(c, t, keyPress(GLFW_KEY_V)).nextPresentMode);
    Controls::Requests r = frame(c, t, keyPress(GLFW_KEY_P));
    EXPECT_EQ(r.screenshot, std::optional<std::string>("/shots/vkprt-screenshot-1.png"));
    EXPECT_FALSE(r.windowShot);
    r = frame(c, t, keyPress(GLFW_KEY_P, GLFW_MOD_SHIFT));
    EXPECT_EQ(r.windowShot, std::optional<std::string>("/shots/vkprt-window-2.png"));
    EXPECT_FALSE(r.screenshot);
    EXPECT_EQ(frame(c, t, keyPress(GLFW_KEY_F12)).screenshot, std::optional<std::string>("/shots/vkprt-screenshot-3.png"));
    EXPECT_FALSE(c.state().showHelp);
    r = frame(c, t, keyPress(GLFW_KEY_H));
    EXPECT_TRUE(r.helpToggled);
    EXPECT_TRUE(c.state().showHelp);
    r = frame(c, t, keyPress(GLFW_KEY_A)); // a fly key pressed: no request
    EXPECT_FALSE(r.quit || r.nextPresentMode || r.helpToggled || r.screenshot || r.windowShot);
}
