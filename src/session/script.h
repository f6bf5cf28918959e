// src/session/script.h: scripted sessions (vkprt bench, vkprt view --script): the JSON format, its reader, and
// ScriptPlayer, which turns a script into per-frame increments. Applying them to a scene is the session's job.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"
#include "render/camera.h"
#include "scene/deform.h"
#include "scene/scene.h"

namespace vkprt {

// The format, times in seconds of session time:
//   {"duration": 6.0,
//    "events": [
//      {"t": 1.0, "object": "Cube", "translate": [dx, dy, dz], "over": 0.5},   world-space offset
//      {"t": 2.0, "object": "Sphere", "rotate": [ax, ay, az, degrees]},        about the world axis through
//                                                                              the object's pivot
//      {"t": 2.5, "object": "Cube", "scale": 2 or [sx, sy, sz]},               about the pivot, object axes
//      {"t": 3.0, "object": "Floor", "deform": "bend", "amount": 0.2, "frequency": 1},   absolute target
//      {"t": 3.5, "lighting_rotate": [ax, ay, az, degrees], "over": 1.0},      environment, world space
//      {"t": 4.0, "probe": "scenes/probes/x.hdr"},                             switch the probe
//      {"t": 4.5, "camera": {"eye": [..], "target": [..], "up": [0, 1, 0], "fov": 45}, "over": 0},
//      {"t": 5.0, "samples": 256}],                                             recompute at 256 samples
//    "captures": [{"t": 5.9, "file": "after.png"}]}
// - "duration" is required and positive; "events" and "captures" may be left out.
// - Every event has "t" and exactly one action key (translate, rotate, scale, deform, lighting_rotate, probe,
//   camera, samples). "over" (default 0) spreads the action linearly across that many seconds, like a drag;
//   probe and samples events take no "over". 0 <= t and t + over <= duration. samples is a whole number from 1
//   to kMaxScriptSamples.
// - translate, rotate, scale and deform need "object", the Object's name (not empty; checkObjects() checks it
//   against a scene). A rotation axis must not be zero; scale factors must be positive. deform is "bend" or
//   "wave" ("sine"), "amount" is required, "frequency" (default 1, positive) is used by wave; the formulas are
//   in scene/deform.h. The amount is absolute: it is reached from the amount the object had when the event
//   started.
// - camera needs "eye" and "target"; without "up" or "fov" the current ones stay. The camera moves from where
//   it was when the event started to these values, linearly in eye, target, up and fov.
// - Probe paths are kept as written (relative to the working directory).
// - Unknown keys, keys that do not apply to the event's action, missing keys and wrong types are errors.
// Every error is one line: "<name>: line L, column C: what" for JSON syntax, "<name>: event N: what" or
// "<name>: capture N: what" (N counts from 1 in file order) for the rest.

enum class EventKind { Translate, Rotate, Scale, Deform, LightingRotate, Probe, Camera, Samples };

// A camera event's target. eye and target are always given.
struct CameraKey {
    glm::vec3 eye{0.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f}; // used when hasUp
    float fovYDegrees = 45.0f;       // used when hasFov
    bool hasUp = false;
    bool hasFov = false;
};

// A "samples" event's most (the CLI's --samples bound).
inline constexpr uint32_t kMaxScriptSamples = 1u << 20;

struct ScriptEvent {
    double t = 0.0;    // session time at which it starts, seconds
    double over = 0.0; // seconds it is spread across; 0: all at once
    EventKind kind = EventKind::Translate;
    int number = 0;                       // 1-based position in the file's "events", for messages
    std::string object;                   // Translate, Rotate, Scale, Deform
    glm::vec3 translation{0.0f};          // Translate: world-space offset
    glm::vec3 axis{0.0f, 1.0f, 0.0f};     // Rotate, LightingRotate: unit axis, world space
    float angleDegrees = 0.0f;            // Rotate, LightingRotate
    glm::vec3 scale{1.0f};                // Scale: factors along the object's own axes, all > 0
    Deformation deform;                   // Deform: kind, target amount, frequency
    std::string probe;                    // Probe: the path as written
    CameraKey camera;                     // Camera
    uint32_t samples = 0;                 // Samples: the sample count the transfer is recomputed at
};

struct Capture {
    double t = 0.0;
    std::string file;
};

struct Script {
    std::string name; // the file name (or nameForErrors) that messages start with
    double duration = 0.0;
    std::vector<ScriptEvent> events; // sorted by t; events with equal t keep their file order
    std::vector<Capture> captures;   // sorted by t likewise; no two write the same file
};

Result<Script> loadScript(const std::string& path);
Result<Script> parseScript(std::string_view text, const std::string& nameForErrors);

// Checks that every event's object exists in `scene`: "<script>: event N: no object "X" in <scene>".
Status checkObjects(const Script& script, const Scene& scene);

// ---- playing a script -----------------------------------------------------------------------------------

enum class ActionKind { Transform, Deform, LightingRotate, Probe, Camera, Capture, Samples };

// How a Transform action's delta combines with the object's worldFromObject (M); see applyTransform().
enum class TransformSpace {
    World,           // translate: M' = delta * M
    WorldAboutPivot, // rotate: M' = T(p) * delta * T(-p) * M, p = M's translation column at application time
    Object,          // scale: M' = M * delta (the object's own axes, about its origin, which is the pivot)
};

struct FrameAction {
    ActionKind kind = ActionKind::Transform;
    int event = 0;      // the ScriptEvent's number; 0 for captures
    std::string object; // Transform, Deform
    glm::mat4 delta{1.0f};                    // Transform: this step's increment
    TransformSpace space = TransformSpace::World;
    glm::vec3 axis{0.0f, 1.0f, 0.0f};         // LightingRotate (and Rotate, for logs): unit axis, world space
    float angleRadians = 0.0f;                // LightingRotate (and Rotate): this step's increment
    Deformation deform;                       // Deform: kind, TARGET amount, frequency
    double fraction = 0.0;                    // Deform, Camera: share of the event done after this step, (0, 1]
    bool firstStep = false;                   // Deform, Camera: the event's first action: record the start now
    CameraKey camera;                         // Camera: the target
    std::string path;                         // Probe: the probe path; Capture: the file to write
    uint32_t samples = 0;                     // Samples: the new sample count
};

// The object's new worldFromObject after a Transform action (TransformSpace says how).
glm::mat4 applyTransform(const FrameAction& action, const glm::mat4& worldFromObject);

// A Deform action's amount: start + (target - start) * fraction, exactly the target once fraction is 1.
// `startAmount` is the object's amount when the event's firstStep action came.
float deformAmount(float startAmount, const FrameAction& action);

// A Camera action's camera: eye, target, up and fov linear from `start` (the camera when the firstStep action
// came) to the key's values (up and fov stay at start's where the key has none); exactly the key's values once
// fraction is 1. up is renormalised; should it pass through zero on the way, the key's up is used. Near and far
// planes are start's (the session refits them).
Camera interpolateCamera(const Camera& start, const CameraKey& key, double fraction);

// Turns a script into the work of each frame.
//  - advance(t) covers session time (previous call's t, t]; the first call covers everything up to t, so events
//    and captures at t = 0 come with advance(0). t must not decrease (PRT_ASSERT); a repeated t returns nothing.
//  - An event's fraction done is f(t) = 0 before event.t, 1 once t >= event.t + over, and (t - event.t) / over
//    in between. An event with over == 0 fires whole on the first advance whose t >= event.t. An action comes
//    whenever f grows, and carries this step's share, f(t) - f(prev):
//      translate: delta = translation by offset * (f(t) - f(prev)), TransformSpace::World;
//      rotate:    delta = rotation about the axis (through the origin) by angle * (f(t) - f(prev)), applied about
//                 the pivot as it is when the action is applied (TransformSpace::WorldAboutPivot);
//      scale:     delta = scale by factor^(f(t) - f(prev)) per axis, TransformSpace::Object;
//      lighting:  axis and angleRadians = angle * (f(t) - f(prev)); the session composes it on the left of the
//                 environment's rotation (world space);
//      deform:    the target amount, frequency and f(t) (not a difference); firstStep on the event's first
//                 action, when the session records the object's amount to start from (deformAmount());
//      camera:    the key and f(t), firstStep likewise (interpolateCamera());
//      probe:     the path, once.
//    The increments of a drag therefore compose to the whole offset, rotation or scale however frames fall.
//  - Actions come in event order (by t, then file order), then the captures due in (prev, t], each once, in
//    order: the session captures the frame it renders after applying this step's actions.
//  - finished(t) is true once t >= duration: after advance(t) nothing is left to come.
class ScriptPlayer {
public:
    explicit ScriptPlayer(const Script& script);

    std::vector<FrameAction> advance(double t);
    bool finished(double t) const { return t >= script_.duration; }

private:
    Script script_;
    double previous_;          // the last advance's t; -infinity before the first
    size_t nextCapture_ = 0;   // captures before it have been returned
};

} // namespace vkprt
