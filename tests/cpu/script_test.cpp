// tests/cpu/script_test.cpp: src/session/script.h: the script format (a full example and every kind of error)
// and ScriptPlayer's increments: drags sum to the whole change at any frame times, instant events and captures
// fire once, simultaneous events keep file order.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <glm/gtc/matrix_transform.hpp>

#include "core/json.h"
#include "session/script.h"
#include "temp_dir_test.h"

using namespace vkprt;

namespace {

const char* kExample = R"({"duration": 6.0,
 "events": [
   {"t": 4.5, "camera": {"eye": [0, 2, 8], "target": [0, 0, 0], "up": [0, 2, 0], "fov": 50}, "over": 0},
   {"t": 1.0, "object": "Cube", "translate": [1, 0, -2], "over": 0.5},
   {"t": 2.0, "object": "Sphere", "rotate": [0, 2, 0, 90], "over": 0},
   {"t": 2.5, "object": "Cube", "scale": 2},
   {"t": 2.5, "object": "Cube", "scale": [1, 2, 0.5]},
   {"t": 3.0, "object": "Floor", "deform": "bend", "amount": 0.2, "frequency": 1, "over": 0},
   {"t": 3.2, "object": "Floor", "deform": "sine", "amount": -0.1},
   {"t": 3.5, "lighting_rotate": [0, 0, 1, 30], "over": 1.0},
   {"t": 4.0, "probe": "scenes/probes/x.hdr"},
   {"t": 4.6, "camera": {"eye": [1, 1, 1], "target": [0, 0.5, 0]}, "over": 1.4}
 ],
 "captures": [{"t": 5.9, "file": "after.png"}, {"t": 0, "file": "before.png"}]})";

Script parsed(std::string_view text) {
    Result<Script> r = parseScript(text, "s.json");
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? r.value() : Script{};
}

std::string errorOf(std::string_view text) {
    Result<Script> r = parseScript(text, "s.json");
    return r.ok() ? "(parsed)" : r.error().message;
}

// A script whose second event is `event`, so that messages must say "event 2".
std::string withEvent(const std::string& event) {
    return R"({"duration": 6, "events": [{"t": 0, "probe": "a.hdr"}, )" + event + "]}";
}

std::string withCaptures(const std::string& captures) {
    return R"({"duration": 6, "captures": [)" + captures + "]}";
}

} // namespace

TEST(Script, ParsesTheFullExample) {
    const Script s = parsed(kExample);
    EXPECT_EQ(s.name, "s.json");
    EXPECT_EQ(s.duration, 6.0);
    ASSERT_EQ(s.events.size(), 10u);
    std::vector<int> numbers;
    for (const ScriptEvent& e : s.events) numbers.push_back(e.number);
    EXPECT_EQ(numbers, (std::vector<int>{2, 3, 4, 5, 6, 7, 8, 9, 1, 10})); // by t, ties in file order

    const ScriptEvent& move = s.events[0];
    EXPECT_EQ(move.kind, EventKind::Translate);
    EXPECT_EQ(move.object, "Cube");
    EXPECT_EQ(move.t, 1.0);
    EXPECT_EQ(move.over, 0.5);
    EXPECT_EQ(move.translation, glm::vec3(1, 0, -2));

    const ScriptEvent& turn = s.events[1];
    EXPECT_EQ(turn.kind, EventKind::Rotate);
    EXPECT_EQ(turn.axis, glm::vec3(0, 1, 0)); // normalised
    EXPECT_EQ(turn.angleDegrees, 90.0f);
    EXPECT_EQ(turn.over, 0.0);

    EXPECT_EQ(s.events[2].kind, EventKind::Scale);
    EXPECT_EQ(s.events[2].scale, glm::vec3(2.0f));
    EXPECT_EQ(s.events[3].scale, glm::vec3(1, 2, 0.5f));

    const ScriptEvent& bend = s.events[4];
    EXPECT_EQ(bend.kind, EventKind::Deform);
    EXPECT_EQ(bend.object, "Floor");
    EXPECT_EQ(bend.deform.kind, DeformKind::Bend);
    EXPECT_EQ(bend.deform.amount, 0.2f);
    EXPECT_EQ(bend.deform.frequency, 1.0f);
    EXPECT_EQ(s.events[5].deform.kind, DeformKind::Wave); // "sine"
    EXPECT_EQ(s.events[5].deform.amount, -0.1f);
    EXPECT_EQ(s.events[5].deform.frequency, 1.0f); // the default

    const ScriptEvent& light = s.events[6];
    EXPECT_EQ(light.kind, EventKind::LightingRotate);
    EXPECT_TRUE(light.object.empty());
    EXPECT_EQ(light.axis, glm::vec3(0, 0, 1));
    EXPECT_EQ(light.angleDegrees, 30.0f);
    EXPECT_EQ(light.over, 1.0);

    EXPECT_EQ(s.events[7].kind, EventKind::Probe);
    EXPECT_EQ(s.events[7].probe, "scenes/probes/x.hdr"); // as written

    const ScriptEvent& cam = s.events[8];
    EXPECT_EQ(cam.kind, EventKind::Camera);
    EXPECT_EQ(cam.camera.eye, glm::vec3(0, 2, 8));
    EXPECT_EQ(cam.camera.target, glm::vec3(0, 0, 0));
    EXPECT_TRUE(cam.camera.hasUp);
    EXPECT_EQ(cam.camera.up, glm::vec3(0, 1, 0)); // normalised
    EXPECT_TRUE(cam.camera.hasFov);
    EXPECT_EQ(cam.camera.fovYDegrees, 50.0f);
    EXPECT_FALSE(s.events[9].camera.hasUp);
    EXPECT_FALSE(s.events[9].camera.hasFov);

    ASSERT_EQ(s.captures.size(), 2u);
    EXPECT_EQ(s.captures[0].file, "before.png"); // sorted by t
    EXPECT_EQ(s.captures[0].t, 0.0);
    EXPECT_EQ(s.captures[1].file, "after.png");
    EXPECT_EQ(s.captures[1].t, 5.9);
}

TEST(Script, EventsAndCapturesMayBeLeftOut) {
    const Script s = parsed(R"({"duration": 2})");
    EXPECT_TRUE(s.events.empty());
    EXPECT_TRUE(s.captures.empty());
    // Rounding in t + over must not reject an event that ends at the duration: 0.1 + 0.2 > 0.3 in doubles.
    EXPECT_EQ(parsed(R"({"duration": 0.3, "events": [{"t": 0.1, "over": 0.2, "lighting_rotate": [0, 1, 0, 9]}]})")
                  .events.size(),
              1u);
}

TEST(Script, EveryErrorIsOneLineNamingTheEvent) {
    struct Case {
        std::string text, message;
    };
    const std::string move = R"("object": "A", "translate": [1, 0, 0])";
    const Case cases[] = {
        // The document
        {"{\"duration\": 6,\n \"events\": [}", "s.json: line 2, column 13: expected a value, found '}'"},
        {"[]", "s.json: a script is a JSON object, not a list"},
        {"{}", "s.json: missing \"duration\" (seconds)"},
        {R"({"duration": "6"})", "s.json: \"duration\" must be a number, not a string"},
        {R"({"duration": 0})", "s.json: \"duration\" must be positive"},
        {R"({"duration": 6, "event": []})", "s.json: unknown key \"event\" (expected duration, events, captures)"},
        {R"({"duration": 6, "events": {}})", "s.json: \"events\" must be a list, not an object"},
        {R"({"duration": 6, "captures": 1})", "s.json: \"captures\" must be a list, not a number"},
        // Keys and actions
        {withEvent("5"), "s.json: event 2: must be an object, not a number"},
        {withEvent(R"({"t": 1, "object": "A", "tranlsate": [1, 0, 0]})"), "s.json: event 2: unknown key \"tranlsate\""},
        {withEvent(R"({"t": 1})"),
         "s.json: event 2: no action: give one of translate, rotate, scale, deform, lighting_rotate, probe, camera or "
         "samples"},
        {withEvent(R"({"t": 1, "object": "A", "translate": [1, 0, 0], "rotate": [0, 1, 0, 5]})"),
         "s.json: event 2: two actions, \"translate\" and \"rotate\": give each its own event"},
        {withEvent(R"({"t": 1, "lighting_rotate": [0, 1, 0, 10], "object": "A"})"),
         "s.json: event 2: \"object\" does not apply to lighting_rotate"},
        {withEvent(R"({"t": 1, "amount": 1, )" + move + "}"), "s.json: event 2: \"amount\" does not apply to translate"},
        {withEvent(R"({"t": 1, "probe": "x.hdr", "over": 1})"), "s.json: event 2: \"over\" does not apply to probe"},
        // Times
        {withEvent("{" + move + "}"), "s.json: event 2: missing \"t\""},
        {withEvent(R"({"t": "1", )" + move + "}"), "s.json: event 2: \"t\" must be a number, not a string"},
        {withEvent(R"({"t": -1, )" + move + "}"), "s.json: event 2: \"t\" must not be negative"},
        {withEvent(R"({"t": 7, )" + move + "}"), "s.json: event 2: \"t\" is 7 s, after the end (duration 6 s)"},
        {withEvent(R"({"t": 1, "over": -1, )" + move + "}"), "s.json: event 2: \"over\" must not be negative"},
        {withEvent(R"({"t": 5, "over": 2, )" + move + "}"),
         "s.json: event 2: ends at 7 s (t + over), after the end (duration 6 s)"},
        // Objects and transforms
        {withEvent(R"({"t": 1, "translate": [1, 0, 0]})"), "s.json: event 2: missing \"object\""},
        {withEvent(R"({"t": 1, "object": "", "translate": [1, 0, 0]})"), "s.json: event 2: \"object\" is empty"},
        {withEvent(R"({"t": 1, "object": 3, "translate": [1, 0, 0]})"),
         "s.json: event 2: \"object\" must be a string, not a number"},
        {withEvent(R"({"t": 1, "object": "A", "translate": [1, 0]})"),
         "s.json: event 2: \"translate\" must be a list of 3 numbers"},
        {withEvent(R"({"t": 1, "object": "A", "translate": [1, "0", 0]})"),
         "s.json: event 2: \"translate\" must be a list of 3 numbers"},
        {withEvent(R"({"t": 1, "object": "A", "translate": [1e300, 0, 0]})"),
         "s.json: event 2: \"translate\" is out of range"},
        {withEvent(R"({"t": 1, "object": "A", "rotate": [0, 0, 0, 45]})"), "s.json: event 2: \"rotate\" has a zero axis"},
        {withEvent(R"({"t": 1, "object": "A", "rotate": [0, 1, 0]})"),
         "s.json: event 2: \"rotate\" must be a list of 4 numbers"},
        {withEvent(R"({"t": 1, "object": "A", "scale": 0})"), "s.json: event 2: \"scale\" factors must be positive"},
        {withEvent(R"({"t": 1, "object": "A", "scale": [1, -1, 1]})"),
         "s.json: event 2: \"scale\" factors must be positive"},
        {withEvent(R"({"t": 1, "object": "A", "scale": "2"})"),
         "s.json: event 2: \"scale\" must be a number or a list of 3 numbers"},
        // Deformations
        {withEvent(R"({"t": 1, "object": "A", "deform": "twist", "amount": 1})"),
         "s.json: event 2: unknown deformation \"twist\" (use bend or wave)"},
        {withEvent(R"({"t": 1, "object": "A", "deform": 1, "amount": 1})"),
         "s.json: event 2: \"deform\" must be a string (bend or wave), not a number"},
        {withEvent(R"({"t": 1, "object": "A", "deform": "bend"})"), "s.json: event 2: missing \"amount\""},
        {withEvent(R"({"t": 1, "object": "A", "deform": "bend", "amount": 1e39})"),
         "s.json: event 2: \"amount\" is out of range"},
        {withEvent(R"({"t": 1, "object": "A", "deform": "wave", "amount": 1, "frequency": 0})"),
         "s.json: event 2: \"frequency\" must be positive"},
        // Probes, lighting, cameras
        {withEvent(R"({"t": 1, "probe": ""})"), "s.json: event 2: \"probe\" is empty"},
        {withEvent(R"({"t": 1, "probe": ["x.hdr"]})"), "s.json: event 2: \"probe\" must be a string (a path), not a list"},
        {withEvent(R"({"t": 1, "lighting_rotate": [0, 0, 0, 1]})"), "s.json: event 2: \"lighting_rotate\" has a zero axis"},
        {withEvent(R"({"t": 1, "camera": [0, 0, 1]})"), "s.json: event 2: \"camera\" must be an object, not a list"},
        {withEvent(R"({"t": 1, "camera": {"eye": [0, 0, 1]}})"), "s.json: event 2: \"camera\" needs \"target\""},
        {withEvent(R"({"t": 1, "camera": {"eye": [0, 0, 1], "target": [0, 0, 0], "fovy": 40}})"),
         "s.json: event 2: unknown camera key \"fovy\" (expected eye, target, up, fov)"},
        {withEvent(R"({"t": 1, "camera": {"eye": [1, 1, 1], "target": [1, 1, 1]}})"),
         "s.json: event 2: \"camera\" has eye and target at the same point"},
        {withEvent(R"({"t": 1, "camera": {"eye": [0, 5, 0], "target": [0, 0, 0], "up": [0, 1, 0]}})"),
         "s.json: event 2: \"up\" is parallel to the view direction"},
        {withEvent(R"({"t": 1, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 0]}})"),
         "s.json: event 2: \"up\" is a zero vector"},
        {withEvent(R"({"t": 1, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov": 180}})"),
         "s.json: event 2: \"fov\" must be between 0 and 180 degrees"},
        // Captures
        {withCaptures(R"({"t": 1})"), "s.json: capture 1: missing \"file\""},
        {withCaptures(R"({"file": "a.png"})"), "s.json: capture 1: missing \"t\""},
        {withCaptures(R"({"t": 7, "file": "a.png"})"), "s.json: capture 1: \"t\" is 7 s, after the end (duration 6 s)"},
        {withCaptures(R"({"t": 1, "file": ""})"), "s.json: capture 1: \"file\" is empty"},
        {withCaptures(R"({"t": 1, "file": "a.png", "over": 1})"),
         "s.json: capture 1: unknown key \"over\" (expected t, file)"},
        {withCaptures(R"({"t": 1, "file": "a.png"}, {"t": 2, "file": "a.png"})"),
         "s.json: capture 2: \"a.png\" is also written by capture 1"},
        // Keys are quoted and cut short, so that even hostile names keep the message on one line.
        {withEvent("{\"t\": 1, \"a\\nb\": 1}"), "s.json: event 2: unknown key \"a\\nb\""},
        {withEvent(R"({"t": 1, ")" + std::string(100, 'k') + R"(": 1})"),
         "s.json: event 2: unknown key \"" + std::string(40, 'k') + "\"..."},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.text);
        const std::string message = errorOf(c.text);
        EXPECT_EQ(message, c.message);
        EXPECT_EQ(message.find('\n'), std::string::npos);
    }
}

TEST(Script, TruncatedScriptsNeverCrash) {
    const std::string text = kExample;
    for (size_t n = 0; n < text.size(); ++n) {
        Result<Script> r = parseScript(std::string_view(text).substr(0, n), "s.json");
        ASSERT_FALSE(r.ok()) << n;
        EXPECT_EQ(r.error().message.rfind("s.json: line ", 0), 0u) << r.error().message;
    }
}

using ScriptFileTest = test::TempDirTest;

TEST_F(ScriptFileTest, LoadsScriptFilesAndNamesThemInErrors) {
    const std::string file = path("script.json");
    {
        std::ofstream out(file);
        out << kExample;
    }
    Result<Script> s = loadScript(file);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->name, file);
    EXPECT_EQ(s->events.size(), 10u);
    {
        std::ofstream out(file);
        out << R"({"duration": 1, "events": [{"t": 2, "probe": "x.hdr"}]})";
    }
    EXPECT_EQ(loadScript(file).error().message, file + ": event 1: \"t\" is 2 s, after the end (duration 1 s)");
    EXPECT_EQ(loadScript(path("missing.json")).error().message, path("missing.json") + ": file not found");
}

TEST(Script, ChecksObjectsAgainstTheScene) {
    Scene scene;
    scene.path = "scenes/x.gltf";
    scene.objects.resize(2);
    scene.objects[0].name = "Cube";
    scene.objects[1].name = "Floor";
    Script s = parsed(R"({"duration": 5, "events": [
        {"t": 0, "object": "Cube", "translate": [1, 0, 0]},
        {"t": 1, "lighting_rotate": [0, 1, 0, 10]},
        {"t": 2, "object": "Sphere", "scale": 2}]})");
    Status status = checkObjects(s, scene);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().message,
              "s.json: event 3: no object \"Sphere\" in scenes/x.gltf (it has \"Cube\", \"Floor\")");
    scene.objects[1].name = "Sphere";
    EXPECT_TRUE(checkObjects(s, scene).ok());
}

// ---- the player -------------------------------------------------------------------------------------------

namespace {

// Uneven frame times from 0 past `end`: steps between 1 ms and 0.3 s from a fixed LCG.
std::vector<double> unevenTimes(double end) {
    std::vector<double> times{0.0};
    uint32_t state = 12345;
    while (times.back() < end) {
        state = state * 1664525u + 1013904223u;
        times.push_back(times.back() + 0.001 + 0.299 * double(state >> 8) / double(1u << 24));
    }
    return times;
}

void expectMatNear(const glm::mat4& a, const glm::mat4& b, float tolerance) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], tolerance) << "column " << c << " row " << r;
}

} // namespace

TEST(ScriptPlayer, DragIncrementsComposeToTheWholeChange) {
    const Script s = parsed(R"({"duration": 6, "events": [
        {"t": 1.0, "object": "A", "translate": [3, -1, 2], "over": 1.5},
        {"t": 0.5, "object": "B", "rotate": [0, 1, 0, 90], "over": 2},
        {"t": 2.0, "object": "C", "scale": [2, 0.5, 3], "over": 1},
        {"t": 1.2, "lighting_rotate": [1, 0, 0, 120], "over": 1}]})");
    glm::mat4 a = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3));
    glm::mat4 b = glm::translate(glm::mat4(1.0f), glm::vec3(2, 0, 0));
    glm::mat4 c = glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0)) * glm::rotate(glm::mat4(1.0f), 1.0f, glm::vec3(0, 0, 1));
    const glm::mat4 c0 = c;
    double lightingRadians = 0.0;
    int transformActions = 0;
    ScriptPlayer player(s);
    for (double t : unevenTimes(6.5)) {
        for (const FrameAction& act : player.advance(t)) {
            if (act.kind == ActionKind::LightingRotate) {
                EXPECT_EQ(act.axis, glm::vec3(1, 0, 0));
                lightingRadians += act.angleRadians;
                continue;
            }
            ASSERT_EQ(act.kind, ActionKind::Transform);
            ++transformActions;
            glm::mat4& m = act.object == "A" ? a : act.object == "B" ? b : c;
            m = applyTransform(act, m);
        }
    }
    EXPECT_GT(transformActions, 10); // spread across frames, not one jump
    expectMatNear(a, glm::translate(glm::mat4(1.0f), glm::vec3(4, 1, 5)), 1e-5f);
    // Rotated about its own pivot: it stays at (2, 0, 0) and turns by 90 degrees about y.
    expectMatNear(b, glm::translate(glm::mat4(1.0f), glm::vec3(2, 0, 0)) *
                         glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 1, 0)), 1e-5f);
    expectMatNear(c, c0 * glm::scale(glm::mat4(1.0f), glm::vec3(2, 0.5f, 3)), 1e-5f);
    EXPECT_NEAR(lightingRadians, glm::radians(120.0), 1e-5);
    EXPECT_TRUE(player.advance(7.0).empty());
}

TEST(ScriptPlayer, RotationsTurnAboutThePivotWhereItIsWhenApplied) {
    FrameAction turn;
    turn.space = TransformSpace::WorldAboutPivot;
    turn.delta = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1));
    const glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(5, 0, 0));
    const glm::mat4 turned = applyTransform(turn, m);
    EXPECT_NEAR(turned[3].x, 5.0f, 1e-6f); // the pivot stays
    EXPECT_NEAR(turned[3].y, 0.0f, 1e-6f);
    EXPECT_NEAR(turned[0].y, 1.0f, 1e-6f); // the object's x axis now points along world +y
    FrameAction grow;
    grow.space = TransformSpace::Object;
    grow.delta = glm::scale(glm::mat4(1.0f), glm::vec3(2, 1, 1));
    const glm::mat4 grown = applyTransform(grow, turned);
    EXPECT_NEAR(grown[0].y, 2.0f, 1e-6f); // along the object's own (turned) x axis
    EXPECT_NEAR(grown[3].x, 5.0f, 1e-6f); // about the pivot
}

TEST(ScriptPlayer, InstantEventsFireOnce) {
    const Script s = parsed(R"({"duration": 4, "events": [
        {"t": 0, "object": "A", "translate": [0, 1, 0]},
        {"t": 1, "probe": "p.hdr"},
        {"t": 2, "object": "B", "rotate": [0, 1, 0, 45]}]})");
    ScriptPlayer player(s);
    std::vector<FrameAction> first = player.advance(0.0); // the first call covers t = 0
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(first[0].object, "A");
    expectMatNear(first[0].delta, glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0)), 0.0f);
    EXPECT_TRUE(player.advance(0.0).empty()); // a repeated t
    EXPECT_TRUE(player.advance(0.99).empty());
    std::vector<FrameAction> probe = player.advance(1.0); // t >= event.t
    ASSERT_EQ(probe.size(), 1u);
    EXPECT_EQ(probe[0].kind, ActionKind::Probe);
    EXPECT_EQ(probe[0].path, "p.hdr");
    EXPECT_EQ(probe[0].event, 2);
    EXPECT_TRUE(player.advance(1.5).empty());
    std::vector<FrameAction> turn = player.advance(3.5); // a long frame still gives the whole turn, once
    ASSERT_EQ(turn.size(), 1u);
    EXPECT_NEAR(turn[0].angleRadians, glm::radians(45.0f), 1e-7f);
    EXPECT_TRUE(player.advance(4.0).empty());
}

// "samples": an instant event that recomputes the transfer at another sample count; whole numbers 1 to 2^20 only.
TEST(Script, SamplesEventsSetTheSampleCount) {
    const Script s = parsed(R"({"duration": 2, "events": [{"t": 0.5, "samples": 128}]})");
    ASSERT_EQ(s.events.size(), 1u);
    EXPECT_EQ(s.events[0].kind, EventKind::Samples);
    EXPECT_EQ(s.events[0].samples, 128u);
    ScriptPlayer player(s);
    EXPECT_TRUE(player.advance(0.4).empty());
    std::vector<FrameAction> a = player.advance(0.6);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].kind, ActionKind::Samples);
    EXPECT_EQ(a[0].samples, 128u);
    EXPECT_TRUE(player.advance(1.0).empty()) << "once";
    EXPECT_EQ(errorOf(withEvent(R"({"t": 1, "samples": 0})")),
              "s.json: event 2: \"samples\" must be a whole number from 1 to 1048576");
    EXPECT_EQ(errorOf(withEvent(R"({"t": 1, "samples": 1.5})")),
              "s.json: event 2: \"samples\" must be a whole number from 1 to 1048576");
    EXPECT_EQ(errorOf(withEvent(R"({"t": 1, "samples": 2000000})")),
              "s.json: event 2: \"samples\" must be a whole number from 1 to 1048576");
    EXPECT_EQ(errorOf(withEvent(R"({"t": 1, "samples": 64, "over": 1})")),
              "s.json: event 2: \"over\" does not apply to samples");
}

TEST(ScriptPlayer, SimultaneousEventsKeepFileOrder) {
    const Script s = parsed(R"({"duration": 4, "events": [
        {"t": 2, "object": "X", "translate": [1, 0, 0]},
        {"t": 2, "probe": "p.hdr"},
        {"t": 2, "object": "X", "rotate": [0, 1, 0, 90]},
        {"t": 1, "object": "Y", "scale": 2},
        {"t": 2, "lighting_rotate": [0, 1, 0, 10]}]})");
    ScriptPlayer player(s);
    std::vector<int> order;
    for (const FrameAction& a : player.advance(3.0)) order.push_back(a.event);
    EXPECT_EQ(order, (std::vector<int>{4, 1, 2, 3, 5}));
}

TEST(ScriptPlayer, CapturesFireOnceAfterTheStepsActions) {
    const Script s = parsed(R"({"duration": 6, "events": [{"t": 2, "probe": "p.hdr"}],
        "captures": [{"t": 6, "file": "end.png"}, {"t": 2, "file": "b.png"}, {"t": 0, "file": "start.png"},
                     {"t": 2, "file": "c.png"}]})");
    ScriptPlayer player(s);
    auto files = [](const std::vector<FrameAction>& actions) {
        std::vector<std::string> out;
        for (const FrameAction& a : actions) out.push_back(a.kind == ActionKind::Capture ? a.path : "(action)");
        return out;
    };
    EXPECT_EQ(files(player.advance(0.0)), (std::vector<std::string>{"start.png"}));
    EXPECT_TRUE(player.advance(1.999).empty());
    EXPECT_EQ(files(player.advance(2.0)), (std::vector<std::string>{"(action)", "b.png", "c.png"}));
    EXPECT_TRUE(player.advance(2.0).empty());
    EXPECT_FALSE(player.finished(5.999));
    EXPECT_TRUE(player.advance(5.999).empty());
    EXPECT_EQ(files(player.advance(6.5)), (std::vector<std::string>{"end.png"}));
    EXPECT_TRUE(player.finished(6.0));
    EXPECT_TRUE(player.advance(7.0).empty());
}

TEST(ScriptPlayer, DeformReportsTargetAndFraction) {
    const Script s = parsed(R"({"duration": 6, "events": [
        {"t": 1, "object": "F", "deform": "wave", "amount": 0.3, "frequency": 2, "over": 2},
        {"t": 5, "object": "F", "deform": "bend", "amount": 0}]})");
    ScriptPlayer player(s);
    EXPECT_TRUE(player.advance(0.0).empty());
    EXPECT_TRUE(player.advance(1.0).empty()); // f is still 0 at the start of a drag
    const float start = 0.1f;
    std::vector<FrameAction> a = player.advance(1.5);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].kind, ActionKind::Deform);
    EXPECT_EQ(a[0].object, "F");
    EXPECT_EQ(a[0].deform.kind, DeformKind::Wave);
    EXPECT_EQ(a[0].deform.amount, 0.3f);
    EXPECT_EQ(a[0].deform.frequency, 2.0f);
    EXPECT_DOUBLE_EQ(a[0].fraction, 0.25);
    EXPECT_TRUE(a[0].firstStep);
    EXPECT_NEAR(deformAmount(start, a[0]), 0.15f, 1e-7f);
    a = player.advance(2.5);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_DOUBLE_EQ(a[0].fraction, 0.75);
    EXPECT_FALSE(a[0].firstStep);
    a = player.advance(4.0);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].fraction, 1.0);
    EXPECT_EQ(deformAmount(start, a[0]), 0.3f); // exactly the target
    a = player.advance(5.0);                    // instant: one action, first and last
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].deform.kind, DeformKind::Bend);
    EXPECT_TRUE(a[0].firstStep);
    EXPECT_EQ(a[0].fraction, 1.0);
    EXPECT_EQ(deformAmount(0.3f, a[0]), 0.0f); // back to exactly 0: the rest shape
    EXPECT_TRUE(player.advance(6.0).empty());
}

TEST(ScriptPlayer, CameraMovesFromWhereItWas) {
    const Script s = parsed(R"({"duration": 4, "events": [
        {"t": 1, "camera": {"eye": [0, 0, 10], "target": [0, 1, 0], "fov": 30}, "over": 2}]})");
    ScriptPlayer player(s);
    Camera start;
    start.eye = {4, 0, 0};
    start.target = {0, 0, 0};
    start.up = {0, 1, 0};
    start.fovYDegrees = 60;
    start.nearPlane = 0.5f;
    std::vector<FrameAction> a = player.advance(2.0);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_EQ(a[0].kind, ActionKind::Camera);
    EXPECT_TRUE(a[0].firstStep);
    EXPECT_DOUBLE_EQ(a[0].fraction, 0.5);
    Camera mid = interpolateCamera(start, a[0].camera, a[0].fraction);
    EXPECT_NEAR(glm::length(mid.eye - glm::vec3(2, 0, 5)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(mid.target - glm::vec3(0, 0.5f, 0)), 0.0f, 1e-6f);
    EXPECT_EQ(mid.up, glm::vec3(0, 1, 0)); // not in the key: kept
    EXPECT_NEAR(mid.fovYDegrees, 45.0f, 1e-5f);
    EXPECT_EQ(mid.nearPlane, 0.5f);
    a = player.advance(3.5);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_FALSE(a[0].firstStep);
    Camera end = interpolateCamera(start, a[0].camera, a[0].fraction);
    EXPECT_EQ(end.eye, glm::vec3(0, 0, 10));
    EXPECT_EQ(end.target, glm::vec3(0, 1, 0));
    EXPECT_EQ(end.fovYDegrees, 30.0f);
    // An up vector flipping on the way never degenerates to zero.
    CameraKey flip{.eye = {0, 0, 10}, .target = {0, 0, 0}, .up = {0, -1, 0}, .hasUp = true};
    Camera half = interpolateCamera(start, flip, 0.5);
    EXPECT_NEAR(glm::length(half.up), 1.0f, 1e-6f);
}
