// src/viewer/controls.cpp: mouse and keys -> camera, selection, edits, lighting and display settings.
#include "viewer/controls.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/gtc/matrix_transform.hpp>

#include "shared/frame_types.h"

namespace vkprt {

const char* const kViewerHelp =
    "vkprt view controls:\n"
    "  left drag            orbit the camera about its target\n"
    "  shift+left / middle  pan\n"
    "  right drag, wheel    zoom\n"
    "  W A S D, Q E         fly (forward, left, back, right, down, up)\n"
    "  F, C                 frame the whole scene, the selected object\n"
    "  click                select an object (click empty space: none)\n"
    "  left drag on the selection   move it on the ground plane (hold X or Z: along that axis, Y: vertically)\n"
    "  [ ]                  turn the selection about the vertical (15 degrees)\n"
    "  , .                  scale the selection down / up (10%)\n"
    "  B, shift+B           bend the selection more / less; N, shift+N: wave\n"
    "  ctrl+Z, ctrl+Y       undo, redo an edit (ctrl+shift+Z redoes too)\n"
    "  ctrl+left drag       turn the lighting about the vertical\n"
    "  R                    turn the lighting continuously (on / off)\n"
    "  L                    directional light (a disc over a dim sky) instead of the probe; ctrl+left drag\n"
    "                       then moves it; page up / down: its angular size\n"
    "  0-9                  probe: 0 the one given (or the default), 1-9 the bundled ones; drop a file to load it\n"
    "  + / -                exposure up / down (1/2 EV)\n"
    "  T                    tone curve: clamp, Reinhard, ACES\n"
    "  M                    display: albedo x transfer, transfer alone (grey), unshadowed, transfer x texture\n"
    "  G                    ambient fill (unshadowed term added): off, 0.25, 0.5, 1\n"
    "  K                    the probe as background (on / off)\n"
    "  U                    show the update: vertices being recomputed (red), their objects (amber)\n"
    "  O                    SH order shown: all, then bands 1, 2, ... (what each order adds)\n"
    "  V                    present mode: fifo, mailbox, immediate\n"
    "  P, F12               screenshot of the scene (PNG); shift+P: of the window, HUD included\n"
    "  H                    this help\n"
    "  Esc                  quit\n";

static_assert(GLFW_KEY_W == 'W' && GLFW_KEY_Z == 'Z'); // Controls::kHeldKeys

namespace camera_control {
void orbit(Camera& c, glm::dvec2 delta) {
    glm::vec3 offset = c.eye - c.target;
    float r = glm::length(offset);
    float yaw = std::atan2(offset.x, offset.z) - float(delta.x) * 0.008f;
    float pitch = std::asin(std::clamp(offset.y / r, -1.0f, 1.0f)) + float(delta.y) * 0.008f;
    pitch = std::clamp(pitch, -1.5f, 1.5f);
    c.eye = c.target + r * glm::vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
}
void pan(Camera& c, glm::dvec2 delta, float height) {
    glm::vec3 forward = glm::normalize(c.target - c.eye);
    glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
    glm::vec3 up = glm::cross(right, forward);
    float scale = glm::length(c.target - c.eye) * 2.0f * std::tan(glm::radians(c.fovYDegrees) * 0.5f) / height;
    glm::vec3 move = (-float(delta.x) * right + float(delta.y) * up) * scale;
    c.eye += move;
    c.target += move;
}
void zoom(Camera& c, double steps) {
    glm::vec3 offset = c.eye - c.target;
    c.eye = c.target + offset * float(std::pow(0.88, steps));
}
void fly(Camera& c, glm::vec3 local, float distance) {
    glm::vec3 forward = glm::normalize(c.target - c.eye);
    glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
    glm::vec3 move = (local.x * right + local.y * c.up + local.z * forward) * distance;
    c.eye += move;
    c.target += move;
}
} // namespace camera_control

namespace {
glm::mat3 turnAboutVertical(float angle) {
    return glm::mat3(glm::rotate(glm::mat4(1.0f), angle, glm::vec3(0, 1, 0)));
}
bool has(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }
} // namespace

Controls::Controls(ControlConfig config) : config_(std::move(config)) {
    state_.showHelp = config_.showHelp;
    state_.sun.on = config_.directional;
    state_.sunChanged = config_.directional;
    state_.probeName = std::filesystem::path(config_.givenProbe).filename().string();
}

Controls::Requests Controls::apply(const ControlInput& input, ControlTarget& target) {
    ControlInput in = input; // what the HUD takes is not the scene's
    if (!in.mouseFree) {
        in.events.buttonsPressed.clear();
        in.events.cursorDelta = glm::dvec2(0.0);
        in.events.scroll = 0.0;
    }
    if (!in.keysFree) in.events.keysPressed.clear();
    Requests out;
    camera_ = target.camera();
    cameraMoved_ = false;
    clicks(in, target, out);
    mouseMotion(in, target, out);
    flyKeys(in);
    for (int k : in.events.keysPressed) key(k, in, target, out);
    for (const std::string& path : in.events.dropped)
        if (target.showProbeFile(path)) state_.probeName = std::filesystem::path(path).filename().string();
    if (state_.spinLighting)
        target.setLightingRotation(turnAboutVertical(float(in.dt) * 0.5f) * target.lightingRotation());
    return out;
}

void Controls::commit(ControlTarget& target) {
    if (state_.sunChanged && state_.sun.on) {
        target.showSun(state_.sun);
        state_.probeName = "directional light";
    }
    state_.sunChanged = false;
    if (cameraMoved_) target.setCamera(fitDepthRange(camera_, config_.sceneBounds));
    cameraMoved_ = false;
}

void Controls::showGivenProbe(ControlTarget& target) {
    target.showProbe();
    state_.probeName = std::filesystem::path(config_.givenProbe).filename().string();
}

// Click: select (or start dragging the selection).
void Controls::clicks(const ControlInput& in, ControlTarget& target, Requests& out) {
    const bool plainLeft = !mod(in, GLFW_MOD_CONTROL | GLFW_MOD_SHIFT);
    for (int b : in.events.buttonsPressed) {
        if (b != GLFW_MOUSE_BUTTON_LEFT || !plainLeft) continue;
        const Ray ray = cursorRay(camera_, in.cursorPixels, in.framebuffer);
        // A press while a drag goes on: its release came earlier in this poll (a poll's presses and releases
        // lose their order), so that drag ends here, before this press begins anything.
        if (drag_) moveDrag(in, target, true, out);
        std::optional<Pick> hit = target.pick(ray);
        if (hit && state_.selected && hit->object == *state_.selected) {
            Drag d;
            d.object = hit->object;
            d.planePoint = d.last = hit->point;
            if (in.keysDown.count(GLFW_KEY_Y)) { // vertical: a plane facing the camera, about the vertical
                glm::vec3 f = camera_.target - camera_.eye;
                d.planeNormal = glm::normalize(glm::vec3(f.x, 0.0f, f.z) + glm::vec3(1e-6f, 0.0f, 0.0f));
            }
            d.start = target.objectState(hit->object);
            drag_ = d;
            out.events.push_back("drag started: " + target.objectName(d.object));
        } else {
            state_.selected = hit ? std::optional<uint32_t>(hit->object) : std::nullopt;
            out.events.push_back(state_.selected ? "selected " + target.objectName(*state_.selected)
                                                 : std::string("selection cleared"));
        }
    }
}

void Controls::mouseMotion(const ControlInput& in, ControlTarget& target, Requests& out) {
    // A release ends the drag after this frame's motion: a move and the release polled together still move.
    // A poll with a press and a release of the left button and the button held after it saw the release
    // first (the previous click's, on a slow frame): it does not end the drag that the press began.
    const bool leftHeld = in.buttonsDown.count(GLFW_MOUSE_BUTTON_LEFT) != 0;
    const bool leftReleased = has(in.events.buttonsReleased, GLFW_MOUSE_BUTTON_LEFT) &&
                              !(leftHeld && has(in.events.buttonsPressed, GLFW_MOUSE_BUTTON_LEFT));
    // The cursor's motion in a poll that also saw a button go down does not orbit, pan, zoom or turn
    // anything: part of it (all, for a click at a new place: the move there, then the press) came before the
    // press, and a click whose release came a poll later turned the camera by the jump to where it clicked.
    const glm::dvec2 motion = in.events.buttonsPressed.empty() ? in.events.cursorDelta : glm::dvec2(0.0);
    const bool left = in.mouseFree && leftHeld;
    const bool middle = in.mouseFree && in.buttonsDown.count(GLFW_MOUSE_BUTTON_MIDDLE);
    const bool right = in.mouseFree && in.buttonsDown.count(GLFW_MOUSE_BUTTON_RIGHT);
    const bool ctrl = mod(in, GLFW_MOD_CONTROL), shift = mod(in, GLFW_MOD_SHIFT);
    if (drag_ && (leftReleased || leftHeld)) {
        moveDrag(in, target, leftReleased, out);
    } else if (left && ctrl && state_.sun.on) {
        if (motion != glm::dvec2(0.0)) {
            state_.sun.azimuth -= float(motion.x) * 0.01f;
            state_.sun.elevation = std::clamp(state_.sun.elevation - float(motion.y) * 0.01f, -1.5f, 1.5f);
            state_.sunChanged = true;
        }
    } else if (left && ctrl) {
        const float angle = float(motion.x) * 0.01f;
        if (angle != 0.0f) target.setLightingRotation(turnAboutVertical(angle) * target.lightingRotation());
    } else if ((left && shift) || middle) {
        camera_control::pan(camera_, motion, float(std::max(in.framebuffer.y, 1u)));
        cameraMoved_ = motion != glm::dvec2(0.0);
    } else if (left && !drag_) {
        camera_control::orbit(camera_, motion);
        cameraMoved_ = motion != glm::dvec2(0.0);
    } else if (right) {
        camera_control::zoom(camera_, -motion.y * 0.02);
        cameraMoved_ = motion.y != 0.0;
    }
    if (in.events.scroll != 0.0) {
        camera_control::zoom(camera_, in.events.scroll);
        cameraMoved_ = true;
    }
}

// Moves the dragged object to where the cursor's ray meets the drag's plane; a release ends the drag, one edit.
void Controls::moveDrag(const ControlInput& in, ControlTarget& target, bool released, Requests& out) {
    const Ray ray = cursorRay(camera_, in.cursorPixels, in.framebuffer);
    if (std::optional<glm::vec3> p = intersectPlane(ray, drag_->planePoint, drag_->planeNormal)) {
        glm::vec3 delta = *p - drag_->last;
        if (drag_->planeNormal.y != 0.0f) delta.y = 0.0f; // the ground plane
        else delta = glm::vec3(0.0f, delta.y, 0.0f);      // vertical only
        if (in.keysDown.count(GLFW_KEY_X)) delta = glm::vec3(delta.x, 0.0f, 0.0f);
        if (in.keysDown.count(GLFW_KEY_Z)) delta = glm::vec3(0.0f, 0.0f, delta.z);
        drag_->last += delta;
        if (delta != glm::vec3(0.0f)) {
            ObjectState moved = target.objectState(drag_->object);
            moved.worldFromObject = glm::translate(glm::mat4(1.0f), delta) * moved.worldFromObject;
            target.setObjectState(drag_->object, moved);
        }
    }
    if (!released) return;
    const ObjectState end = target.objectState(drag_->object);
    state_.history.push({drag_->object, drag_->start, end});
    const glm::vec3 origin(end.worldFromObject[3]);
    char at[96];
    std::snprintf(at, sizeof at, " at (%.3f, %.3f, %.3f)", origin.x, origin.y, origin.z);
    out.events.push_back("drag ended: " + target.objectName(drag_->object) + at);
    drag_.reset();
}

void Controls::flyKeys(const ControlInput& in) {
    if (!in.keysFree) return;
    auto down = [&](int k) { return in.keysDown.count(k) != 0; };
    glm::vec3 fly(0.0f);
    if (down(GLFW_KEY_W)) fly.z += 1;
    if (down(GLFW_KEY_S)) fly.z -= 1;
    if (down(GLFW_KEY_D)) fly.x += 1;
    if (down(GLFW_KEY_A)) fly.x -= 1;
    if (down(GLFW_KEY_E)) fly.y += 1;
    if (down(GLFW_KEY_Q)) fly.y -= 1;
    if (fly == glm::vec3(0.0f)) return;
    const Bounds& b = config_.sceneBounds;
    camera_control::fly(camera_, fly, float(in.dt) * 0.5f * glm::length(b.max - b.min));
    cameraMoved_ = true;
}

void Controls::key(int key, const ControlInput& in, ControlTarget& target, Requests& out) {
    if (displayKey(key, target) || lightingKey(key, target)) return;
    const bool ctrl = mod(in, GLFW_MOD_CONTROL), shift = mod(in, GLFW_MOD_SHIFT);
    switch (key) {
    case GLFW_KEY_ESCAPE: out.quit = true; break;
    case GLFW_KEY_H:
        state_.showHelp = !state_.showHelp;
        out.helpToggled = true;
        break;
    case GLFW_KEY_Z:
    case GLFW_KEY_Y:
        if (ctrl) {
            const bool redo = key == GLFW_KEY_Y || shift;
            if (std::optional<Edit> e = redo ? state_.history.redo() : state_.history.undo())
                target.setObjectState(e->object, redo ? e->after : e->before);
        }
        break;
    case GLFW_KEY_F:
        camera_ = frameBounds(config_.sceneBounds, float(in.framebuffer.x) / float(std::max(in.framebuffer.y, 1u)),
                              camera_.fovYDegrees);
        cameraMoved_ = true;
        break;
    case GLFW_KEY_C: frameSelection(target); break;
    case GLFW_KEY_LEFT_BRACKET:
    case GLFW_KEY_RIGHT_BRACKET:
    case GLFW_KEY_COMMA:
    case GLFW_KEY_PERIOD:
    case GLFW_KEY_B:
    case GLFW_KEY_N: editSelection(key, shift, target); break;
    case GLFW_KEY_V: out.nextPresentMode = true; break;
    case GLFW_KEY_P:
    case GLFW_KEY_F12: {
        const char* kind = shift ? "vkprt-window-" : "vkprt-screenshot-";
        std::string path =
            (std::filesystem::path(config_.captureDir) / (kind + std::to_string(++screenshots_) + ".png")).string();
        (shift ? out.windowShot : out.screenshot) = std::move(path);
        break;
    }
    default:
        if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) digit(key - GLFW_KEY_0, target);
    }
}

// M G K O U T + -: what the objects show and how; true when `key` is one of them.
bool Controls::displayKey(int key, ControlTarget& target) {
    switch (key) {
    case GLFW_KEY_M:
        target.setDisplayMode(ScenePass::DisplayMode((uint32_t(target.displayMode()) + 1) % ScenePass::kDisplayModes));
        return true;
    case GLFW_KEY_G: {
        const float a = target.ambient();
        target.setAmbient(a < 0.125f ? 0.25f : a < 0.375f ? 0.5f : a < 0.75f ? 1.0f : 0.0f);
        return true;
    }
    case GLFW_KEY_K: target.setBackground(!target.background()); return true;
    case GLFW_KEY_O: {
        const int bands = target.bands(), shown = target.shownBands();
        target.setShownBands(shown == 0 ? 1 : shown + 1 >= bands ? 0 : shown + 1);
        return true;
    }
    case GLFW_KEY_U:
        target.setDisplayFlags(target.displayFlags() ? 0u : DISPLAY_FLAG_QUEUED | DISPLAY_FLAG_AFFECTED);
        return true;
    case GLFW_KEY_T: target.setToneMap(target.exposure(), (target.toneCurve() + 1) % 3); return true;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: target.setToneMap(target.exposure() + 0.5f, target.toneCurve()); return true;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: target.setToneMap(target.exposure() - 0.5f, target.toneCurve()); return true;
    default: return false;
    }
}

// R L, page up / down: the lighting; true when `key` is one of them.
bool Controls::lightingKey(int key, ControlTarget& target) {
    SunLight& sun = state_.sun;
    switch (key) {
    case GLFW_KEY_R: state_.spinLighting = !state_.spinLighting; return true;
    case GLFW_KEY_L:
        sun.on = !sun.on;
        if (sun.on) state_.sunChanged = true;
        else showGivenProbe(target);
        return true;
    case GLFW_KEY_PAGE_UP:
    case GLFW_KEY_PAGE_DOWN:
        if (sun.on) {
            sun.radiusDegrees = std::clamp(sun.radiusDegrees * (key == GLFW_KEY_PAGE_UP ? 1.25f : 0.8f), 0.27f, 45.0f);
            state_.sunChanged = true;
        }
        return true;
    default: return false;
    }
}

// [ ] , . B N: turn, scale, bend or wave the selection, one undoable edit.
void Controls::editSelection(int key, bool shift, ControlTarget& target) {
    if (!state_.selected) return;
    const uint32_t o = *state_.selected;
    ObjectState before = target.objectState(o), after = before;
    const glm::mat4& m = before.worldFromObject;
    const glm::vec3 pivot = glm::vec3(m[3]);
    if (key == GLFW_KEY_LEFT_BRACKET || key == GLFW_KEY_RIGHT_BRACKET) {
        float a = glm::radians(key == GLFW_KEY_LEFT_BRACKET ? -15.0f : 15.0f);
        after.worldFromObject = glm::translate(glm::mat4(1.0f), pivot) * glm::mat4(turnAboutVertical(a)) *
                                glm::translate(glm::mat4(1.0f), -pivot) * m;
    } else if (key == GLFW_KEY_COMMA || key == GLFW_KEY_PERIOD) {
        float f = key == GLFW_KEY_PERIOD ? 1.1f : 1.0f / 1.1f;
        after.worldFromObject = m * glm::scale(glm::mat4(1.0f), glm::vec3(f));
    } else {
        DeformKind kind = key == GLFW_KEY_B ? DeformKind::Bend : DeformKind::Wave;
        float step = (kind == DeformKind::Bend ? 0.1f : 0.05f) * (shift ? -1.0f : 1.0f);
        float amount = before.deformation.kind == kind ? before.deformation.amount : 0.0f;
        after.deformation = Deformation{kind, amount + step, before.deformation.frequency};
    }
    target.setObjectState(o, after);
    state_.history.push({o, before, after});
}

// C: the camera looks at the selection from where it is, the selection's bounds filling the view.
void Controls::frameSelection(ControlTarget& target) {
    if (!state_.selected) return;
    Bounds b = target.objectWorldBounds(*state_.selected);
    glm::vec3 dir = glm::normalize(camera_.eye - camera_.target);
    float r = 0.5f * glm::length(b.max - b.min);
    camera_.target = b.center();
    camera_.eye = camera_.target + dir * (r / std::sin(glm::radians(camera_.fovYDegrees) * 0.5f) * 1.1f);
    cameraMoved_ = true;
}

// 0: the given probe; 1-9: the bundled ones.
void Controls::digit(int k, ControlTarget& target) {
    if (k == 0) {
        showGivenProbe(target);
    } else if (size_t(k) <= config_.probes.size()) {
        const std::string& path = config_.probes[k - 1];
        if (target.showProbeFile(path)) state_.probeName = std::filesystem::path(path).filename().string();
    }
}

} // namespace vkprt
