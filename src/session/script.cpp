// src/session/script.cpp: reading scripts (format in script.h) into sorted events, and playing them back as
// per-frame increments.
#include "session/script.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include <glm/gtc/matrix_transform.hpp>

#include "core/check.h"
#include "core/file_io.h"
#include "core/json.h"

namespace vkprt {
namespace {

// ---- reading --------------------------------------------------------------------------------------------
// The helpers return messages relative to the event or capture; parseScript() puts "<name>: event N: " first.

struct ActionName {
    const char* key;
    EventKind kind;
};
constexpr ActionName kActions[] = {
    {"translate", EventKind::Translate}, {"rotate", EventKind::Rotate},
    {"scale", EventKind::Scale},         {"deform", EventKind::Deform},
    {"lighting_rotate", EventKind::LightingRotate}, {"probe", EventKind::Probe},
    {"camera", EventKind::Camera},       {"samples", EventKind::Samples},
};
constexpr const char* kActionList = "translate, rotate, scale, deform, lighting_rotate, probe, camera or samples";

std::optional<EventKind> actionKind(std::string_view key) {
    for (const ActionName& a : kActions)
        if (key == a.key) return a.kind;
    return std::nullopt;
}

bool takesObject(EventKind k) {
    return k == EventKind::Translate || k == EventKind::Rotate || k == EventKind::Scale || k == EventKind::Deform;
}

// A key or name for a message: quoted and escaped, cut at 40 bytes so that hostile input keeps messages short.
std::string quoted(std::string_view s) {
    return s.size() > 40 ? json::quote(s.substr(0, 40)) + "..." : json::quote(s);
}

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof text, "%g s", s);
    return text;
}

const char* kindName(const json::Value& v) {
    switch (v.kind()) {
    case json::Kind::Null: return "null";
    case json::Kind::Bool: return "true/false";
    case json::Kind::Number: return "a number";
    case json::Kind::String: return "a string";
    case json::Kind::Array: return "a list";
    case json::Kind::Object: return "an object";
    }
    return "?";
}

Result<double> numberOf(const json::Value& v, std::string_view key) {
    if (!v.isNumber()) return Error{quoted(key) + " must be a number, not " + kindName(v)};
    return v.number();
}

// A number that must fit a float (JSON numbers are doubles).
Result<float> floatOf(const json::Value& v, std::string_view key) {
    Result<double> d = numberOf(v, key);
    if (!d) return d.error();
    if (std::abs(*d) > double(std::numeric_limits<float>::max())) return Error{quoted(key) + " is out of range"};
    return float(*d);
}

// A list of exactly `n` numbers that fit floats, as doubles.
Status numbersOf(const json::Value& v, std::string_view key, size_t n, double* out) {
    const Error wrong{quoted(key) + " must be a list of " + std::to_string(n) + " numbers"};
    if (!v.isArray() || v.array().size() != n) return wrong;
    for (size_t i = 0; i < n; ++i) {
        if (!v.array()[i].isNumber()) return wrong;
        out[i] = v.array()[i].number();
        if (std::abs(out[i]) > double(std::numeric_limits<float>::max())) return Error{quoted(key) + " is out of range"};
    }
    return {};
}

Result<glm::vec3> vec3Of(const json::Value& v, std::string_view key) {
    double d[3];
    if (Status s = numbersOf(v, key, 3, d); !s) return s.error();
    return glm::vec3(float(d[0]), float(d[1]), float(d[2]));
}

// [ax, ay, az, degrees]: a unit axis and an angle.
Status axisAngleOf(const json::Value& v, std::string_view key, ScriptEvent& e) {
    double d[4];
    if (Status s = numbersOf(v, key, 4, d); !s) return s;
    const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(length > 0.0)) return Error{quoted(key) + " has a zero axis"};
    e.axis = glm::vec3(float(d[0] / length), float(d[1] / length), float(d[2] / length));
    e.angleDegrees = float(d[3]);
    return {};
}

Status scaleOf(const json::Value& v, ScriptEvent& e) {
    double d[3];
    if (v.isNumber()) {
        d[0] = d[1] = d[2] = v.number();
        if (std::abs(d[0]) > double(std::numeric_limits<float>::max())) return Error{"\"scale\" is out of range"};
    } else if (Status s = numbersOf(v, "scale", 3, d); !s) {
        return Error{"\"scale\" must be a number or a list of 3 numbers"};
    }
    for (double f : d)
        if (!(f > 0.0)) return Error{"\"scale\" factors must be positive"};
    e.scale = glm::vec3(float(d[0]), float(d[1]), float(d[2]));
    if (e.scale.x == 0.0f || e.scale.y == 0.0f || e.scale.z == 0.0f) return Error{"\"scale\" factors must be positive"};
    return {};
}

Status cameraOf(const json::Value& v, CameraKey& key) {
    if (!v.isObject()) return Error{"\"camera\" must be an object, not " + std::string(kindName(v))};
    for (const json::Member& m : v.members())
        if (m.key != "eye" && m.key != "target" && m.key != "up" && m.key != "fov")
            return Error{"unknown camera key " + quoted(m.key) + " (expected eye, target, up, fov)"};
    const json::Value* eye = v.find("eye");
    const json::Value* target = v.find("target");
    if (!eye || !target) return Error{std::string("\"camera\" needs ") + (eye ? "\"target\"" : "\"eye\"")};
    Result<glm::vec3> e = vec3Of(*eye, "eye"), t = vec3Of(*target, "target");
    if (!e) return e.error();
    if (!t) return t.error();
    key.eye = *e;
    key.target = *t;
    const glm::vec3 view = key.target - key.eye;
    if (!(glm::length(view) > 0.0f)) return Error{"\"camera\" has eye and target at the same point"};
    if (const json::Value* up = v.find("up")) {
        Result<glm::vec3> u = vec3Of(*up, "up");
        if (!u) return u.error();
        if (!(glm::length(*u) > 0.0f)) return Error{"\"up\" is a zero vector"};
        key.up = glm::normalize(*u);
        if (glm::length(glm::cross(glm::normalize(view), key.up)) < 1e-6f)
            return Error{"\"up\" is parallel to the view direction"};
        key.hasUp = true;
    }
    if (const json::Value* fov = v.find("fov")) {
        Result<float> f = floatOf(*fov, "fov");
        if (!f) return f.error();
        if (!(*f > 0.0f && *f < 180.0f)) return Error{"\"fov\" must be between 0 and 180 degrees"};
        key.fovYDegrees = *f;
        key.hasFov = true;
    }
    return {};
}

// Which action an event has, after checking that every key is known and applies to it.
Result<EventKind> actionOf(const json::Value& v, std::string& actionKey) {
    for (const json::Member& m : v.members())
        if (!actionKind(m.key) && m.key != "t" && m.key != "over" && m.key != "object" && m.key != "amount" &&
            m.key != "frequency")
            return Error{"unknown key " + quoted(m.key)};
    actionKey.clear();
    EventKind kind = EventKind::Translate;
    for (const json::Member& m : v.members()) {
        std::optional<EventKind> k = actionKind(m.key);
        if (!k) continue;
        if (!actionKey.empty())
            return Error{"two actions, " + quoted(actionKey) + " and " + quoted(m.key) + ": give each its own event"};
        actionKey = m.key;
        kind = *k;
    }
    if (actionKey.empty()) return Error{std::string("no action: give one of ") + kActionList};
    for (const json::Member& m : v.members()) {
        const std::string& key = m.key;
        bool applies = key == "t" || key == actionKey ||
                       (key == "over" && kind != EventKind::Probe && kind != EventKind::Samples) ||
                       (key == "object" && takesObject(kind)) ||
                       ((key == "amount" || key == "frequency") && kind == EventKind::Deform);
        if (!applies) return Error{quoted(key) + " does not apply to " + actionKey};
    }
    return kind;
}

// Rounding in t + over (0.1 + 0.2 > 0.3) must not reject an event that ends at the duration.
constexpr double kTimeSlack = 1e-9;

Status timesOf(const json::Value& v, double duration, ScriptEvent& e) {
    const json::Value* t = v.find("t");
    if (!t) return Error{"missing \"t\""};
    Result<double> start = numberOf(*t, "t");
    if (!start) return start.error();
    if (*start < 0.0) return Error{"\"t\" must not be negative"};
    if (*start > duration) return Error{"\"t\" is " + seconds(*start) + ", after the end (duration " + seconds(duration) + ")"};
    e.t = *start;
    if (const json::Value* over = v.find("over")) {
        Result<double> o = numberOf(*over, "over");
        if (!o) return o.error();
        if (*o < 0.0) return Error{"\"over\" must not be negative"};
        e.over = *o;
    }
    if (e.t + e.over > duration + kTimeSlack)
        return Error{"ends at " + seconds(e.t + e.over) + " (t + over), after the end (duration " + seconds(duration) + ")"};
    return {};
}

Status actionFieldsOf(const json::Value& v, const std::string& actionKey, ScriptEvent& e) {
    const json::Value& a = *v.find(actionKey);
    switch (e.kind) {
    case EventKind::Translate: {
        Result<glm::vec3> d = vec3Of(a, "translate");
        if (!d) return d.error();
        e.translation = *d;
        return {};
    }
    case EventKind::Rotate:
    case EventKind::LightingRotate: return axisAngleOf(a, actionKey, e);
    case EventKind::Scale: return scaleOf(a, e);
    case EventKind::Deform: {
        if (!a.isString()) return Error{"\"deform\" must be a string (bend or wave), not " + std::string(kindName(a))};
        Result<DeformKind> k = parseDeformKind(a.string());
        if (!k) return k.error();
        e.deform.kind = *k;
        const json::Value* amount = v.find("amount");
        if (!amount) return Error{"missing \"amount\""};
        Result<float> am = floatOf(*amount, "amount");
        if (!am) return am.error();
        e.deform.amount = *am;
        if (const json::Value* frequency = v.find("frequency")) {
            Result<float> f = floatOf(*frequency, "frequency");
            if (!f) return f.error();
            if (!(*f > 0.0f)) return Error{"\"frequency\" must be positive"};
            e.deform.frequency = *f;
        }
        return {};
    }
    case EventKind::Probe:
        if (!a.isString()) return Error{"\"probe\" must be a string (a path), not " + std::string(kindName(a))};
        if (a.string().empty()) return Error{"\"probe\" is empty"};
        e.probe = a.string();
        return {};
    case EventKind::Camera: return cameraOf(a, e.camera);
    case EventKind::Samples: {
        Result<double> n = numberOf(a, "samples");
        if (!n) return n.error();
        if (!(*n >= 1.0 && *n <= double(kMaxScriptSamples)) || *n != std::floor(*n))
            return Error{"\"samples\" must be a whole number from 1 to " + std::to_string(kMaxScriptSamples)};
        e.samples = uint32_t(*n);
        return {};
    }
    }
    return {};
}

Result<ScriptEvent> eventOf(const json::Value& v, double duration) {
    if (!v.isObject()) return Error{std::string("must be an object, not ") + kindName(v)};
    std::string actionKey;
    Result<EventKind> kind = actionOf(v, actionKey);
    if (!kind) return kind.error();
    ScriptEvent e;
    e.kind = *kind;
    if (Status s = timesOf(v, duration, e); !s) return s.error();
    if (takesObject(e.kind)) {
        const json::Value* object = v.find("object");
        if (!object) return Error{"missing \"object\""};
        if (!object->isString()) return Error{"\"object\" must be a string, not " + std::string(kindName(*object))};
        if (object->string().empty()) return Error{"\"object\" is empty"};
        e.object = object->string();
    }
    if (Status s = actionFieldsOf(v, actionKey, e); !s) return s.error();
    return e;
}

Result<Capture> captureOf(const json::Value& v, double duration) {
    if (!v.isObject()) return Error{std::string("must be an object, not ") + kindName(v)};
    for (const json::Member& m : v.members())
        if (m.key != "t" && m.key != "file") return Error{"unknown key " + quoted(m.key) + " (expected t, file)"};
    const json::Value* t = v.find("t");
    const json::Value* file = v.find("file");
    if (!t) return Error{"missing \"t\""};
    if (!file) return Error{"missing \"file\""};
    Capture c;
    Result<double> time = numberOf(*t, "t");
    if (!time) return time.error();
    if (*time < 0.0) return Error{"\"t\" must not be negative"};
    if (*time > duration) return Error{"\"t\" is " + seconds(*time) + ", after the end (duration " + seconds(duration) + ")"};
    c.t = *time;
    if (!file->isString()) return Error{"\"file\" must be a string, not " + std::string(kindName(*file))};
    if (file->string().empty()) return Error{"\"file\" is empty"};
    c.file = file->string();
    return c;
}

} // namespace

Result<Script> parseScript(std::string_view text, const std::string& nameForErrors) {
    const std::string& name = nameForErrors;
    Result<json::Value> parsed = json::parse(text);
    if (!parsed) return fileError(name, parsed.error().message);
    const json::Value& root = parsed.value();
    if (!root.isObject()) return fileError(name, std::string("a script is a JSON object, not ") + kindName(root));
    for (const json::Member& m : root.members())
        if (m.key != "duration" && m.key != "events" && m.key != "captures")
            return fileError(name, "unknown key " + quoted(m.key) + " (expected duration, events, captures)");

    Script script;
    script.name = name;
    const json::Value* duration = root.find("duration");
    if (!duration) return fileError(name, "missing \"duration\" (seconds)");
    Result<double> d = numberOf(*duration, "duration");
    if (!d) return fileError(name, d.error().message);
    if (!(*d > 0.0)) return fileError(name, "\"duration\" must be positive");
    script.duration = *d;

    if (const json::Value* events = root.find("events")) {
        if (!events->isArray()) return fileError(name, std::string("\"events\" must be a list, not ") + kindName(*events));
        for (const json::Value& v : events->array()) {
            const int number = int(script.events.size()) + 1;
            Result<ScriptEvent> e = eventOf(v, script.duration);
            if (!e) return fileError(name, "event " + std::to_string(number) + ": " + e.error().message);
            e->number = number;
            script.events.push_back(std::move(e.value()));
        }
    }
    if (const json::Value* captures = root.find("captures")) {
        if (!captures->isArray())
            return fileError(name, std::string("\"captures\" must be a list, not ") + kindName(*captures));
        for (const json::Value& v : captures->array()) {
            const std::string where = "capture " + std::to_string(script.captures.size() + 1) + ": ";
            Result<Capture> c = captureOf(v, script.duration);
            if (!c) return fileError(name, where + c.error().message);
            for (size_t i = 0; i < script.captures.size(); ++i)
                if (script.captures[i].file == c->file)
                    return fileError(name, where + quoted(c->file) + " is also written by capture " + std::to_string(i + 1));
            script.captures.push_back(std::move(c.value()));
        }
    }
    std::stable_sort(script.events.begin(), script.events.end(),
                     [](const ScriptEvent& a, const ScriptEvent& b) { return a.t < b.t; });
    std::stable_sort(script.captures.begin(), script.captures.end(),
                     [](const Capture& a, const Capture& b) { return a.t < b.t; });
    return script;
}

Result<Script> loadScript(const std::string& path) {
    Result<std::vector<uint8_t>> bytes = readFileBytes(path);
    if (!bytes) return bytes.error();
    return parseScript(std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()), path);
}

Status checkObjects(const Script& script, const Scene& scene) {
    for (const ScriptEvent& e : script.events) {
        if (!takesObject(e.kind) || scene.findObject(e.object)) continue;
        std::string known;
        for (size_t i = 0; i < scene.objects.size() && i < 8; ++i)
            known += (i ? ", " : "") + quoted(scene.objects[i].name);
        if (scene.objects.size() > 8) known += ", ...";
        return fileError(script.name, "event " + std::to_string(e.number) + ": no object " + quoted(e.object) +
                                          " in " + scene.path + " (it has " + (known.empty() ? "none" : known) + ")");
    }
    return {};
}

// ---- playing --------------------------------------------------------------------------------------------

glm::mat4 applyTransform(const FrameAction& action, const glm::mat4& worldFromObject) {
    switch (action.space) {
    case TransformSpace::World: return action.delta * worldFromObject;
    case TransformSpace::Object: return worldFromObject * action.delta;
    case TransformSpace::WorldAboutPivot: {
        const glm::vec3 pivot(worldFromObject[3]);
        return glm::translate(glm::mat4(1.0f), pivot) * action.delta * glm::translate(glm::mat4(1.0f), -pivot) *
               worldFromObject;
    }
    }
    return worldFromObject;
}

float deformAmount(float startAmount, const FrameAction& action) {
    if (action.fraction >= 1.0) return action.deform.amount;
    return float(double(startAmount) + (double(action.deform.amount) - double(startAmount)) * action.fraction);
}

Camera interpolateCamera(const Camera& start, const CameraKey& key, double fraction) {
    Camera c = start;
    const glm::vec3 upEnd = key.hasUp ? key.up : start.up;
    const float fovEnd = key.hasFov ? key.fovYDegrees : start.fovYDegrees;
    if (fraction >= 1.0) {
        c.eye = key.eye;
        c.target = key.target;
        c.up = upEnd;
        c.fovYDegrees = fovEnd;
        return c;
    }
    const float f = float(std::max(fraction, 0.0));
    c.eye = glm::mix(start.eye, key.eye, f);
    c.target = glm::mix(start.target, key.target, f);
    const glm::vec3 up = glm::mix(start.up, upEnd, f);
    c.up = glm::length(up) > 1e-6f ? glm::normalize(up) : upEnd;
    c.fovYDegrees = start.fovYDegrees + (fovEnd - start.fovYDegrees) * f;
    return c;
}

namespace {

// The share of `e` done by time t (script.h): 0 before e.t, 1 from e.t + over on, linear in between. Events
// end by the duration (parseScript allows t + over to pass it by kTimeSlack), so f is 1 there too.
double fractionAt(const ScriptEvent& e, double t, double duration) {
    if (t < e.t) return 0.0;
    if (t >= e.t + e.over || t >= duration) return 1.0;
    return (t - e.t) / e.over; // over > 0 here: e.t <= t < e.t + over
}

FrameAction actionFor(const ScriptEvent& e, double fPrevious, double fNow) {
    FrameAction a;
    a.event = e.number;
    a.object = e.object;
    const double step = fNow - fPrevious;
    switch (e.kind) {
    case EventKind::Translate:
        a.kind = ActionKind::Transform;
        a.space = TransformSpace::World;
        a.delta = glm::translate(glm::mat4(1.0f), glm::vec3(glm::dvec3(e.translation) * step));
        break;
    case EventKind::Rotate:
    case EventKind::LightingRotate:
        a.axis = e.axis;
        a.angleRadians = float(double(glm::radians(e.angleDegrees)) * step);
        if (e.kind == EventKind::LightingRotate) {
            a.kind = ActionKind::LightingRotate;
            break;
        }
        a.kind = ActionKind::Transform;
        a.space = TransformSpace::WorldAboutPivot;
        a.delta = glm::rotate(glm::mat4(1.0f), a.angleRadians, e.axis);
        break;
    case EventKind::Scale:
        a.kind = ActionKind::Transform;
        a.space = TransformSpace::Object;
        a.delta = glm::scale(glm::mat4(1.0f), glm::vec3(float(std::pow(double(e.scale.x), step)),
                                                        float(std::pow(double(e.scale.y), step)),
                                                        float(std::pow(double(e.scale.z), step))));
        break;
    case EventKind::Deform:
    case EventKind::Camera:
        a.kind = e.kind == EventKind::Deform ? ActionKind::Deform : ActionKind::Camera;
        a.deform = e.deform;
        a.camera = e.camera;
        a.fraction = fNow;
        a.firstStep = fPrevious == 0.0;
        break;
    case EventKind::Probe:
        a.kind = ActionKind::Probe;
        a.path = e.probe;
        break;
    case EventKind::Samples:
        a.kind = ActionKind::Samples;
        a.samples = e.samples;
        break;
    }
    return a;
}

} // namespace

ScriptPlayer::ScriptPlayer(const Script& script)
    : script_(script), previous_(-std::numeric_limits<double>::infinity()) {}

std::vector<FrameAction> ScriptPlayer::advance(double t) {
    PRT_ASSERT(t >= previous_, "ScriptPlayer::advance: session time went backwards (or is NaN)");
    std::vector<FrameAction> actions;
    for (const ScriptEvent& e : script_.events) {
        if (e.t > t) break; // sorted by t: none of the rest has started
        const double fPrevious = fractionAt(e, previous_, script_.duration),
                     fNow = fractionAt(e, t, script_.duration);
        if (fNow > fPrevious) actions.push_back(actionFor(e, fPrevious, fNow));
    }
    for (; nextCapture_ < script_.captures.size() && script_.captures[nextCapture_].t <= t; ++nextCapture_) {
        FrameAction a;
        a.kind = ActionKind::Capture;
        a.path = script_.captures[nextCapture_].file;
        actions.push_back(std::move(a));
    }
    previous_ = t;
    return actions;
}

} // namespace vkprt
