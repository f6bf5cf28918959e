// tests/fuzz/fuzz_script.cpp: the session-script reader (parseScript, session/script.h) and its player, as
// `vkprt bench --script FILE` meets a file: the script is parsed, checked against the default scene's objects,
// and played through at frame steps of 1/60 s (at most 600 of them, then the end).
// Promises checked: every error is one line starting with the script's name; a parsed script keeps the rules
// script.h states (positive finite duration, events and captures sorted, 0 <= t, t + over <= duration, unit
// rotation axes, positive scales, samples in [1, kMaxScriptSamples]); playing it gives finite increments and
// fractions in (0, 1], and a translation's steps add up to its offset.
#include <algorithm>
#include <map>
#include <string_view>

#include "fuzz_common.h"
#include "session/script.h"

using namespace vkprt;

namespace {

const Scene& defaultScene() {
    static const Scene scene = [] {
        Result<Scene> s = loadScene(std::string(PRT_SOURCE_DIR) + "/scenes/sphere_cube.gltf");
        fuzz::require(bool(s), "the default scene does not load");
        return std::move(*s);
    }();
    return scene;
}

bool finiteMatrix(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

void checkScript(const Script& s) {
    using fuzz::require;
    require(std::isfinite(s.duration) && s.duration > 0.0, "a duration not positive and finite");
    for (size_t i = 0; i < s.events.size(); ++i) {
        const ScriptEvent& e = s.events[i];
        require(i == 0 || s.events[i - 1].t <= e.t, "events not sorted by t");
        require(e.t >= 0.0 && e.over >= 0.0 && e.t + e.over <= s.duration, "an event outside [0, duration]");
        if (e.kind == EventKind::Rotate || e.kind == EventKind::LightingRotate)
            require(std::abs(glm::length(e.axis) - 1.0f) < 1e-4f, "a rotation axis not of unit length");
        if (e.kind == EventKind::Scale)
            require(e.scale.x > 0.0f && e.scale.y > 0.0f && e.scale.z > 0.0f, "a scale factor not positive");
        if (e.kind == EventKind::Samples)
            require(e.samples >= 1 && e.samples <= kMaxScriptSamples, "a sample count out of range");
        if (e.kind == EventKind::Translate || e.kind == EventKind::Rotate || e.kind == EventKind::Scale ||
            e.kind == EventKind::Deform)
            require(!e.object.empty(), "an object event without an object");
    }
    for (size_t i = 1; i < s.captures.size(); ++i) require(s.captures[i - 1].t <= s.captures[i].t, "captures not sorted");
}

void play(const Script& s) {
    using fuzz::require;
    ScriptPlayer player(s);
    std::map<int, glm::vec3> moved; // translate events: the sum of their steps
    const int steps = int(std::min(600.0, std::ceil(s.duration * 60.0)));
    for (int i = 0; i <= steps; ++i) {
        const double t = i == steps ? s.duration : i / 60.0;
        for (const FrameAction& a : player.advance(t)) {
            require(finiteMatrix(a.delta) && std::isfinite(a.angleRadians), "an increment not finite");
            if (a.kind == ActionKind::Deform || a.kind == ActionKind::Camera)
                require(a.fraction > 0.0 && a.fraction <= 1.0, "a fraction outside (0, 1]");
            if (a.kind == ActionKind::Transform && a.space == TransformSpace::World)
                moved[a.event] += glm::vec3(a.delta[3]);
        }
    }
    require(player.finished(s.duration), "the player not finished at the duration");
    for (const ScriptEvent& e : s.events) {
        if (e.kind != EventKind::Translate || !std::isfinite(glm::length(e.translation))) continue;
        const glm::vec3 sum = moved[e.number];
        const float scale = std::max(1.0f, glm::length(e.translation));
        require(glm::length(sum - e.translation) <= 1e-3f * scale, "a translation's steps do not add up to it");
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name = "fuzz.json";
    Result<Script> script = parseScript(std::string_view(reinterpret_cast<const char*>(data), size), name);
    if (!script) {
        fuzz::note(script.error().message);
        fuzz::requireOneLine(script.error(), name + ": ");
        return 0;
    }
    fuzz::note("parsed: " + std::to_string(script->events.size()) + " events");
    checkScript(*script);
    if (Status s = checkObjects(*script, defaultScene()); !s) fuzz::requireOneLine(s.error(), name + ": ");
    play(*script);
    return 0;
}
