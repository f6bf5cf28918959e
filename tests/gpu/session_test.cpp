// tests/gpu/session_test.cpp: the progressive update (Session, vkprt bench's runBench) against from-scratch
// bakes of the final configuration with the same seed (1e-4 per coefficient), in the hard cases: an object
// moved away leaves no stale shadow, an object moved next to one that could not see it casts a new shadow
// there, two objects edited in quick succession, a drag, a deformation, lighting and camera edits that must
// not recompute anything; and a scripted session under synchronisation validation.
#include "gpu_fixture.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "session/bench.h"
#include "session/script.h"
#include "session/session.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {

const std::string kDefaultScene = std::string(PRT_SOURCE_DIR) + "/scenes/sphere_cube.gltf";

SessionOptions smallSession() {
    SessionOptions o;
    o.settings = {128, 3, 7, false}; // samples, bands, seed, fp16
    o.coarseSamples = 32;
    o.width = 64;
    o.height = 48;
    o.background = false;
    return o;
}

Scene loadDefault() {
    Result<Scene> s = loadScene(kDefaultScene);
    if (!s) throw std::runtime_error(s.error().message);
    return std::move(s.value());
}

uint32_t objectNamed(const Scene& scene, const std::string& name) {
    for (uint32_t i = 0; i < scene.objects.size(); ++i)
        if (scene.objects[i].name == name) return i;
    throw std::runtime_error("no object " + name);
}

// Frames at a fixed 60 Hz step until the update that the edits started has finished (at most `maxFrames`).
void runUntilSettled(Session& s, double& t, int maxFrames = 3000) {
    s.frame(t += 1.0 / 60.0); // the edits apply here
    for (int i = 0; i < maxFrames && s.updating(); ++i) s.frame(t += 1.0 / 60.0);
    ASSERT_FALSE(s.updating()) << "the update did not finish within " << maxFrames << " frames";
    s.finish();
}

double maxDiff(const transfer::Result& a, const transfer::Result& b) {
    EXPECT_EQ(a.coefficients.size(), b.coefficients.size());
    double d = 0.0;
    for (size_t i = 0; i < a.coefficients.size() && i < b.coefficients.size(); ++i)
        d = std::max(d, double(std::abs(a.coefficients[i] - b.coefficients[i])));
    return d;
}

// The mean DC coefficient (unshadowed: 1/sqrt(pi) * ... ; what the eye reads as brightness) of the vertices of
// `object` whose world position lies within `radius` of `centre` in x and z.
double meanDcNear(const Session& s, const transfer::Result& r, uint32_t object, glm::vec2 centre, float radius,
                  uint32_t* count = nullptr) {
    const Scene& scene = s.scene();
    const Object& o = scene.objects[object];
    const Mesh& m = scene.meshes[o.mesh];
    const uint32_t first = s.inputs().objects[object].info.x;
    const int coeffs = r.bands * r.bands;
    double sum = 0.0;
    uint32_t n = 0;
    for (uint32_t v = 0; v < m.positions.size(); ++v) {
        glm::vec3 p = glm::vec3(o.worldFromObject * glm::vec4(m.positions[v], 1.0f));
        if (glm::length(glm::vec2(p.x, p.z) - centre) > radius) continue;
        sum += r.coefficients[size_t(first + v) * coeffs];
        ++n;
    }
    if (count) *count = n;
    return n ? sum / n : 0.0;
}

bool sees(const transfer::Result& r, uint32_t object, uint32_t other) {
    return (r.visibility[object * r.visibilityWords + other / 32] >> (other % 32)) & 1u;
}

Mesh grid(int n, float half, glm::vec3 centre) { // facing +y
    Mesh m;
    m.name = "grid";
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            float u = -half + 2 * half * i / (n - 1), w = -half + 2 * half * j / (n - 1);
            m.positions.push_back(centre + glm::vec3(u, 0.0f, w));
            m.normals.push_back({0, 1, 0});
        }
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
            m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
    computeBounds(m);
    return m;
}

Mesh box(float half) { // a closed cube, flat-shaded (24 vertices), centred at the origin
    Mesh m;
    m.name = "box";
    const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; ++a)
        for (float sign : {1.0f, -1.0f}) {
            glm::vec3 n = axes[a] * sign, u = axes[(a + 1) % 3], w = axes[(a + 2) % 3] * sign;
            uint32_t base = uint32_t(m.positions.size());
            for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
                m.positions.push_back(half * (n + c.x * u + c.y * w));
                m.normals.push_back(n);
            }
            m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    computeBounds(m);
    return m;
}

} // namespace

// The cube goes far away: the floor under where it stood brightens, and every vertex equals a fresh bake.
TEST_F(GpuTest, SessionMoveAwayLeavesNoStaleShadow) {
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), smallSession());
    const uint32_t cube = objectNamed(s.scene(), "Cube"), floor = objectNamed(s.scene(), "Floor");
    const glm::vec3 at = glm::vec3(s.scene().objects[cube].worldFromObject[3]);
    transfer::Result before = s.readShown();
    uint32_t under = 0;
    const double dcBefore = meanDcNear(s, before, floor, {at.x, at.z}, 0.45f, &under);
    ASSERT_GT(under, 10u) << "floor vertices under the cube";

    double t = 0.0;
    s.frame(t);
    s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 40)) * s.scene().objects[cube].worldFromObject);
    runUntilSettled(s, t);
    transfer::Result after = s.readShown();
    EXPECT_GT(meanDcNear(s, after, floor, {at.x, at.z}, 0.45f), 1.3 * dcBefore) << "the old shadow is gone";
    EXPECT_LE(maxDiff(after, s.bakeReference()), 1e-4);
    ASSERT_EQ(s.updates().size(), 1u);
    EXPECT_EQ(s.updates()[0].edits, 1u);
    EXPECT_GT(s.updates()[0].vertices, 0u);
}

// A box under the pad's horizon cannot be seen by it; moved onto the pad it shadows it, although the pad
// was in no visibility set of the box.
TEST_F(GpuTest, SessionMoveNextToObjectThatCouldNotSeeIt) {
    Scene scene;
    scene.meshes = {grid(17, 1.0f, {0, 0, 0}), box(0.25f), grid(9, 0.5f, {0, 0, 0})};
    const char* names[] = {"Pad", "Box", "Far"};
    const glm::vec3 places[] = {{0, 0, 0}, {0, -3, 0}, {6, 0, 0}};
    for (uint32_t i = 0; i < 3; ++i) {
        Object o;
        o.name = names[i];
        o.mesh = i;
        o.worldFromObject = glm::translate(glm::mat4(1.0f), places[i]);
        scene.objects.push_back(o);
    }
    Session s(context(), std::move(scene), makeConstantProbe(glm::vec3(1.0f)), smallSession());
    transfer::Result before = s.readShown();
    ASSERT_FALSE(sees(before, 0, 1)) << "the pad cannot see the box below it";
    const double dcBefore = meanDcNear(s, before, 0, {0, 0}, 0.35f);

    double t = 0.0;
    s.frame(t);
    s.setTransform(1, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.3f, 0)));
    runUntilSettled(s, t);
    transfer::Result after = s.readShown();
    EXPECT_LT(meanDcNear(s, after, 0, {0, 0}, 0.35f), 0.8 * dcBefore) << "the pad is shadowed now";
    EXPECT_TRUE(sees(after, 0, 1));
    EXPECT_LE(maxDiff(after, s.bakeReference()), 1e-4);
}

// Two objects moved in consecutive frames, the second while the first's update runs: one update, both edits.
TEST_F(GpuTest, SessionTwoObjectsInQuickSuccession) {
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), smallSession());
    const uint32_t cube = objectNamed(s.scene(), "Cube"), sphere = objectNamed(s.scene(), "Sphere");
    double t = 0.0;
    s.frame(t);
    s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(1.5f, 0, 0.5f)) * s.scene().objects[cube].worldFromObject);
    s.frame(t += 1.0 / 60.0);
    s.frame(t += 1.0 / 60.0);
    ASSERT_TRUE(s.updating());
    const Session::ObjectProgress early = s.updateObjectProgress();
    EXPECT_GE(early.queued, 2u) << "the cube and what it shadows";
    EXPECT_LE(early.queued, uint32_t(s.scene().objects.size()));
    EXPECT_LT(early.done, early.queued) << "two frames in, not every object is recomputed";
    s.setTransform(sphere, glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f, 0, -0.6f)) *
                               s.scene().objects[sphere].worldFromObject);
    runUntilSettled(s, t);
    EXPECT_EQ(s.updateObjectProgress().queued, 0u) << "no update runs";
    EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
    ASSERT_EQ(s.updates().size(), 1u);
    EXPECT_EQ(s.updates()[0].edits, 2u);
}

// Scripted through runBench, as `vkprt bench` runs: a drag, a rotation and a deformation.
TEST_F(GpuTest, SessionScriptedDragRotateDeformMatchesBake) {
    Result<Script> script = parseScript(R"({"duration": 1.0, "events": [
        {"t": 0.1, "object": "Cube", "translate": [0.8, 0, 0.4], "over": 0.3},
        {"t": 0.2, "object": "Sphere", "rotate": [0, 1, 0, 40]},
        {"t": 0.5, "object": "Floor", "deform": "bend", "amount": 0.25}]})",
                                        "drag.json");
    ASSERT_TRUE(script) << script.error().message;
    BenchOptions options;
    options.session = smallSession();
    options.frameCapHz = 0.0;
    options.fixedStep = 1.0 / 60.0;
    options.verify = true;
    Result<BenchReport> report = runBench(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)),
                                          script.value(), options);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_TRUE(report.value().settled);
    ASSERT_TRUE(report.value().finalMaxDiff);
    EXPECT_LE(*report.value().finalMaxDiff, 1e-4);
    ASSERT_FALSE(report.value().updates.empty());
    uint32_t edits = 0;
    for (const UpdateRecord& u : report.value().updates) {
        edits += u.edits;
        EXPECT_GE(u.firstVisibleFrame, u.startFrame);
        EXPECT_LE(u.firstVisibleFrame - u.startFrame, 3u) << "the first change shows within 3 frames";
        EXPECT_GE(u.endFrame, u.firstVisibleFrame);
    }
    EXPECT_GT(edits, 3u) << "the drag's steps join the running update";
}

// Turning the lighting or moving the camera changes the picture, never the transfer.
TEST_F(GpuTest, SessionLightingAndCameraDoNotRecompute) {
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), smallSession());
    transfer::Result before = s.readShown();
    double t = 0.0;
    s.frame(t);
    s.setLightingRotation(glm::mat3(glm::rotate(glm::mat4(1.0f), 1.0f, glm::vec3(0, 1, 0))));
    Camera c = s.camera();
    c.eye += glm::vec3(0.5f, 0.2f, 0.0f);
    s.setCamera(c);
    for (int i = 0; i < 5; ++i) s.frame(t += 1.0 / 60.0);
    EXPECT_FALSE(s.updating());
    s.finish();
    EXPECT_TRUE(s.updates().empty());
    EXPECT_EQ(maxDiff(s.readShown(), before), 0.0);
}

// A scripted session with every kind of edit under synchronisation validation: no hazard reported.
TEST(GpuSyncValidation, ScriptedSessionReportsNothing) {
    std::string whyNot;
    std::unique_ptr<vk::Context> ctx = test::openTestContext(true, whyNot);
    if (!ctx) PRT_CANNOT_RUN("no Vulkan device with validation: " << whyNot);
    const std::string probe = std::string(PRT_SOURCE_DIR) + "/scenes/probes/lebombo_1k.hdr";
    Result<Script> script = parseScript(R"({"duration": 0.5, "events": [
        {"t": 0.05, "object": "Cube", "translate": [0.5, 0, 0.2], "over": 0.1},
        {"t": 0.1, "object": "Floor", "deform": "wave", "amount": 0.05},
        {"t": 0.15, "lighting_rotate": [0, 1, 0, 30]},
        {"t": 0.2, "camera": {"eye": [3, 2, 4], "target": [0, 0, 0]}},
        {"t": 0.25, "probe": ")" + probe + R"("},
        {"t": 0.3, "object": "Sphere", "scale": 1.2}]})",
                                        "sync.json");
    ASSERT_TRUE(script) << script.error().message;
    BenchOptions bench;
    bench.session = smallSession();
    bench.session.background = true;
    // drawn textured, with the ambient fill: the floor gets a checker texture, and its deformation rebuilds the
    // drawn geometry while the textures stay
    bench.session.display = ScenePass::DisplayMode::Textured;
    bench.session.ambient = 0.25f;
    bench.frameCapHz = 0.0;
    bench.fixedStep = 1.0 / 60.0;
    Scene scene = loadDefault();
    Texture checker;
    checker.width = checker.height = 4;
    for (uint32_t i = 0; i < 16; ++i) {
        const uint8_t v = ((i % 4) + (i / 4)) % 2 ? 230 : 40;
        checker.rgba.insert(checker.rgba.end(), {v, v, v, 255});
    }
    scene.textures.push_back(checker);
    for (Object& o : scene.objects)
        if (o.name == "Floor") {
            o.baseColorTexture = 0;
            Mesh& floor = scene.meshes[o.mesh];
            for (const glm::vec3& p : floor.positions) floor.uvs.push_back(glm::vec2(p.x, p.z) * 0.5f);
        }
    Result<BenchReport> report = runBench(*ctx, std::move(scene), makeConstantProbe(glm::vec3(1.0f)),
                                          script.value(), bench);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_TRUE(report.value().settled);
    vkDeviceWaitIdle(ctx->device());
    EXPECT_EQ(ctx->validationMessageCount(), 0u);
    for (const std::string& m : ctx->validationMessages()) ADD_FAILURE() << "validation: " << m;
}

// Changing the sample count (the old shading stays meanwhile) and then the band count: each change recomputes
// every vertex progressively to exactly a fresh bake with the new settings.
TEST_F(GpuTest, SessionChangesTheSampleCountAndBands) {
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), smallSession());
    double t = 0.0;
    s.frame(t);
    transfer::Settings more = s.transferSettings();
    more.samples = 192;
    s.setTransferSettings(more);
    s.frame(t += 1.0 / 60.0);
    ASSERT_TRUE(s.updating());
    transfer::Result mid = s.readShown();
    double shownMax = 0.0;
    for (float c : mid.coefficients) shownMax = std::max(shownMax, double(std::abs(c)));
    EXPECT_GT(shownMax, 0.1) << "the old transfer stays on screen meanwhile";
    runUntilSettled(s, t);
    EXPECT_EQ(s.transferSettings().samples, 192u);
    EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
    transfer::Settings bands = s.transferSettings();
    bands.bands = 4;
    s.setTransferSettings(bands);
    runUntilSettled(s, t);
    transfer::Result after = s.readShown();
    EXPECT_EQ(after.bands, 4);
    EXPECT_LE(maxDiff(after, s.bakeReference()), 1e-4);
    ASSERT_EQ(s.updates().size(), 2u);
    EXPECT_EQ(s.updates()[0].vertices, uint32_t(s.inputs().vertices.size()));
}

// The update's budget: what the frame leaves (a slow 2 Hz target leaves plenty), or, when the frame is full
// (here a margin that takes it all), the minimum share, 5% of the frame; either way the update finishes.
TEST_F(GpuTest, SessionUpdateBudgetIsWhatTheFrameLeavesOrTheMinimumShare) {
    for (bool full : {false, true}) {
        SessionOptions o = smallSession();
        o.targetHz = 2.0;
        if (full) o.marginMs = 1e6;
        Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), o);
        const uint32_t cube = objectNamed(s.scene(), "Cube");
        double t = 0.0;
        for (int i = 0; i < 6; ++i) s.frame(t += 0.5); // render times measured (until then: half the frame)
        s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0.4f, 0, 0)) * s.scene().objects[cube].worldFromObject);
        s.frame(t += 0.5);
        EXPECT_EQ(s.updateBudget().minimum, full);
        if (full) EXPECT_NEAR(s.updateBudget().ms, 0.05 * 500.0, 1e-9) << "5% of the 500 ms frame";
        else EXPECT_GT(s.updateBudget().ms, 0.5 * 500.0) << "a 64x48 frame leaves most of 500 ms";
        runUntilSettled(s, t);
        EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
    }
}
