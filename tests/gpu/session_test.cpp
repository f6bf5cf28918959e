// tests/gpu/session_test.cpp: the progressive update (Session, vkprt bench's playBench) against from-scratch
// bakes of the final configuration with the same seed (1e-4 per coefficient), in the hard cases: an object
// moved away leaves no stale shadow, an object moved next to one that could not see it casts a new shadow
// there, two objects edited in quick succession, a drag, a deformation, lighting and camera edits that must
// not recompute anything; and a scripted session under synchronisation validation. Every session plans its
// update against a fixed count of samples a frame (SessionOptions::samplesPerFrame), so each test asserts on
// work done, frames and samples, which are the same on any machine under any load; only the budget test runs
// the timed budget, and asserts on its relations to the frame, not on how long anything took.
#include "gpu_fixture.h"
#include "scene_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "session/bench.h"
#include "session/script.h"
#include "session/session.h"

using namespace vkprt;
using vkprt::test::GpuTest;
using vkprt::test::kDefaultScene;
using vkprt::test::loadDefault;
using vkprt::test::objectNamed;

namespace {

constexpr uint64_t kSamplesPerFrame = 32768; // 8 chunks of 64 vertices at 64 samples

SessionOptions smallSession() {
    SessionOptions o;
    o.settings = {128, 3, 7, false}; // samples, bands, seed, fp16
    o.coarseSamples = 32;
    o.width = 64;
    o.height = 48;
    o.background = false;
    o.samplesPerFrame = kSamplesPerFrame;
    return o;
}

// Frames at a fixed 60 Hz step until the update that the edits started has finished. Bounded by progress, in
// either budget: while samples are left every frame plans some (UpdatePlanner::plan gives at least one job),
// and the frame after the last jobs shows them and ends the update.
void runUntilSettled(Session& s, double& t) {
    s.frame(t += 1.0 / 60.0); // the edits apply here
    uint64_t left = s.planner().remainingSamples();
    int idle = 0; // frames with nothing left to plan, the update still running
    for (int frame = 1; s.updating(); ++frame) {
        s.frame(t += 1.0 / 60.0);
        const uint64_t now = s.planner().remainingSamples();
        if (left > 0) ASSERT_LT(now, left) << "frame " << frame << " of the update planned nothing, " << left << " left";
        else ASSERT_LE(++idle, 1) << "the update goes on with nothing left to plan";
        left = now;
    }
    s.finish();
}

// Steps of one chunk from 0 to the full count (UpdatePlanner: the coarse step, then doubling, capped by
// maxStep), and the largest of them.
struct Steps {
    uint32_t count = 0, largest = 0;
};
Steps chunkSteps(const UpdatePlanner::Settings& p) {
    Steps st;
    for (uint32_t at = 0; at < p.samples; ++st.count) {
        const uint32_t n = std::min({at == 0 ? p.coarseSamples : std::max(p.coarseSamples, at), p.samples - at, p.maxStep});
        st.largest = std::max(st.largest, n);
        at += n;
    }
    return st;
}

// What the deterministic budget promises an update of u.samples vertex samples (SessionOptions::samplesPerFrame
// = B): it plans in frames startFrame .. endFrame - 1, each at most B samples, so at least samples / B frames;
// and each plans more than B minus one job (J, at most TRANSFER_THREADS vertices x the largest step) unless
// every incomplete chunk got its one job of the frame, which happens at most as many times as a chunk has
// steps between two edits: so at most samples / (B - J + 1) + edits x steps frames.
void expectFramesFromWork(const Session& s, const UpdateRecord& u) {
    const uint64_t b = kSamplesPerFrame, frames = u.endFrame - u.startFrame;
    const Steps st = chunkSteps(s.planner().settings());
    const uint64_t j = uint64_t(TRANSFER_THREADS) * st.largest;
    ASSERT_GT(b, j) << "the budget holds a job";
    const uint64_t least = (u.samples + b - 1) / b, most = u.samples / (b - j + 1) + uint64_t(u.edits) * st.count;
    EXPECT_GE(frames, least) << u.samples << " samples at " << b << " a frame";
    EXPECT_LE(frames, most) << u.samples << " samples at " << b << " a frame, " << st.count << " steps a chunk";
    std::printf("[ update   ] %u vertices, %llu samples, %llu frames (%llu to %llu from the work), %u edit(s)\n",
                u.vertices, (unsigned long long)u.samples, (unsigned long long)frames, (unsigned long long)least,
                (unsigned long long)most, u.edits);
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
    const UpdateRecord& u = s.updates()[0];
    EXPECT_EQ(u.edits, 1u);
    EXPECT_GT(u.vertices, 0u);
    EXPECT_EQ(u.samples, uint64_t(u.vertices) * 128) << "one edit: every vertex traced once, in full";
    expectFramesFromWork(s, u);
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
    ASSERT_EQ(s.updates().size(), 1u);
    EXPECT_EQ(s.updates()[0].samples, uint64_t(s.updates()[0].vertices) * 128);
    expectFramesFromWork(s, s.updates()[0]);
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
    const UpdateRecord& u = s.updates()[0];
    EXPECT_EQ(u.edits, 2u);
    EXPECT_GE(u.samples, uint64_t(u.vertices) * 128) << "chunks the second edit restarted are traced again";
    expectFramesFromWork(s, u);
}

// Scripted through playBench, as `vkprt bench` runs: a drag, a rotation and a deformation. Run twice: in the
// deterministic budget both runs plan the same jobs in the same frames, trace the same rays and settle in the
// same frame.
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
    std::vector<BenchReport> runs;
    for (int run = 0; run < 2; ++run) {
        Result<BenchReport> report = playBench(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)),
                                               script.value(), options);
        ASSERT_TRUE(report) << report.error().message;
        const BenchReport& r = report.value();
        EXPECT_TRUE(r.settled);
        ASSERT_TRUE(r.finalMaxDiff);
        EXPECT_LE(*r.finalMaxDiff, 1e-4);
        ASSERT_FALSE(r.updates.empty());
        uint32_t edits = 0;
        for (const UpdateRecord& u : r.updates) {
            edits += u.edits;
            EXPECT_GE(u.firstVisibleFrame, u.startFrame);
            EXPECT_LE(u.firstVisibleFrame - u.startFrame, 3u) << "the first change shows within 3 frames";
            EXPECT_GE(u.endFrame, u.firstVisibleFrame);
            EXPECT_GE(u.samples, uint64_t(u.vertices) * 128);
        }
        EXPECT_GT(edits, 3u) << "the drag's steps join the running update";
        uint64_t planned = 0;
        for (const FrameRecord& f : r.frames) {
            EXPECT_LE(f.samples, kSamplesPerFrame) << "frame " << f.frame;
            planned += f.samples;
        }
        uint64_t updateSamples = 0;
        for (const UpdateRecord& u : r.updates) updateSamples += u.samples;
        EXPECT_EQ(planned, updateSamples) << "every job belongs to an update";
        std::printf("[ run %d    ] %zu frames, %zu update(s), the last ended in frame %llu, %llu samples\n", run,
                    r.frames.size(), r.updates.size(), (unsigned long long)r.updates.back().endFrame,
                    (unsigned long long)planned);
        runs.push_back(std::move(report.value()));
    }
    const BenchReport &a = runs[0], &b = runs[1];
    ASSERT_EQ(a.frames.size(), b.frames.size()) << "the same frames until settled";
    for (size_t i = 0; i < a.frames.size(); ++i) {
        const FrameRecord &x = a.frames[i], &y = b.frames[i];
        EXPECT_EQ(x.frame, y.frame);
        EXPECT_EQ(x.jobs, y.jobs) << "frame " << x.frame;
        EXPECT_EQ(x.samples, y.samples) << "frame " << x.frame;
        EXPECT_EQ(x.rays, y.rays) << "frame " << x.frame;
        EXPECT_EQ(x.queued, y.queued) << "frame " << x.frame;
        EXPECT_EQ(x.done, y.done) << "frame " << x.frame;
    }
    ASSERT_EQ(a.updates.size(), b.updates.size());
    for (size_t i = 0; i < a.updates.size(); ++i) {
        const UpdateRecord &x = a.updates[i], &y = b.updates[i];
        EXPECT_EQ(x.startFrame, y.startFrame);
        EXPECT_EQ(x.firstVisibleFrame, y.firstVisibleFrame);
        EXPECT_EQ(x.endFrame, y.endFrame);
        EXPECT_EQ(x.vertices, y.vertices);
        EXPECT_EQ(x.samples, y.samples);
        EXPECT_EQ(x.rays, y.rays);
        EXPECT_EQ(x.edits, y.edits);
    }
    EXPECT_EQ(a.settleFrames, b.settleFrames);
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
    Result<BenchReport> report = playBench(*ctx, std::move(scene), makeConstantProbe(glm::vec3(1.0f)),
                                           script.value(), bench);
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_TRUE(report.value().settled);
    vkDeviceWaitIdle(ctx->device());
    EXPECT_EQ(ctx->validationMessageCount(), 0u);
    for (const std::string& m : ctx->validationMessages()) ADD_FAILURE() << "validation: " << m;
}

// Changing the sample count (the old shading stays meanwhile) and then the band count: each change recomputes
// every vertex progressively to exactly a fresh bake with the new settings, every vertex's samples once, in the
// frames that work takes at the fixed budget.
TEST_F(GpuTest, SessionChangesTheSampleCountAndBands) {
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), smallSession());
    const uint64_t vertices = s.inputs().vertices.size();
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
    EXPECT_EQ(s.readDisplayed(), mid.coefficients) << "and is what the convergence filter shows";
    runUntilSettled(s, t);
    EXPECT_EQ(s.transferSettings().samples, 192u);
    EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
    EXPECT_EQ(s.readDisplayed(), s.readShown().coefficients) << "settled: the filter shows the transfer itself";
    ASSERT_EQ(s.updates().size(), 1u);
    EXPECT_EQ(s.updates()[0].vertices, uint32_t(vertices));
    EXPECT_EQ(s.updates()[0].samples, vertices * 192);
    expectFramesFromWork(s, s.updates()[0]);
    transfer::Settings bands = s.transferSettings();
    bands.bands = 4;
    s.setTransferSettings(bands);
    runUntilSettled(s, t);
    transfer::Result after = s.readShown();
    EXPECT_EQ(after.bands, 4);
    EXPECT_LE(maxDiff(after, s.bakeReference()), 1e-4);
    EXPECT_EQ(s.readDisplayed(), after.coefficients) << "a new layout: the filter made anew shows the transfer too";
    ASSERT_EQ(s.updates().size(), 2u);
    EXPECT_EQ(s.updates()[1].samples, vertices * 192);
    expectFramesFromWork(s, s.updates()[1]);
    EXPECT_EQ(s.updates()[1].endFrame - s.updates()[1].startFrame, s.updates()[0].endFrame - s.updates()[0].startFrame)
        << "the same work in the same frames: the planner's choices depend on the work alone";
}

// The timed budget (SessionOptions::samplesPerFrame = 0): what the frame leaves, or, when the frame is full (here
// a margin that takes it all), the minimum share, 5% of the frame, or of the frames' real length when they run
// longer; either way the update finishes. Asserted as relations to the target and to the frames' measured
// length, so a slow or loaded machine changes the figures but not the outcome; the frames it takes depend on
// the machine, so only progress bounds them (runUntilSettled).
TEST_F(GpuTest, SessionUpdateBudgetIsWhatTheFrameLeavesOrTheMinimumShare) {
    for (bool full : {false, true}) {
        SessionOptions o = smallSession();
        o.samplesPerFrame = 0;
        // a 10 s frame, of which a 64x48 render leaves most on any machine; full: a 500 ms frame, all margin
        o.targetHz = full ? 2.0 : 0.1;
        if (full) o.marginMs = 1e6;
        const double targetMs = 1000.0 / o.targetHz;
        Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), o);
        const uint32_t cube = objectNamed(s.scene(), "Cube");
        double t = 0.0;
        for (int i = 0; i < 6; ++i) s.frame(t += 0.5); // render times measured (until then: half the frame)
        s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0.4f, 0, 0)) * s.scene().objects[cube].worldFromObject);
        s.frame(t += 0.5);
        const Session::UpdateBudget budget = s.updateBudget();
        EXPECT_EQ(budget.samples, 0u) << "the timed budget";
        EXPECT_EQ(budget.minimum, full);
        runUntilSettled(s, t);
        EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
        if (!full) {
            // the update's first frame, whose jobs' costs are guesses until a frame of it is measured: half
            EXPECT_LE(budget.ms, 0.5 * (targetMs - o.marginMs)) << "never more than half of what the frame has";
            EXPECT_GT(budget.ms, 0.25 * targetMs) << "a 64x48 frame leaves most of 10 s, and half of that";
            continue;
        }
        // 5% of the larger of the target and the frames' median length: between 5% of the shortest and of the
        // longest of the frames before the edit's
        double shortest = 1e300, longest = 0.0;
        for (const FrameRecord& f : s.takeFrames())
            if (f.frame <= s.updates().at(0).startFrame && f.wallMs > 0.0) {
                shortest = std::min(shortest, f.wallMs);
                longest = std::max(longest, f.wallMs);
            }
        ASSERT_GT(longest, 0.0);
        EXPECT_GE(budget.ms, kMinUpdateShare * std::max(targetMs, shortest) - 1e-9);
        EXPECT_LE(budget.ms, kMinUpdateShare * std::max(targetMs, longest) + 1e-9);
    }
}

// Per-pass device times: with timestamps, every finished frame (the last ones too, once finish() has waited for
// them) has its radiance, background and scene passes, the show pass while an update's estimates are copied in,
// the capture pass when it writes a PNG, all non-negative and adding up to no more than the frame's graphics
// time. On a queue without timestamps (timestampValidBits 0, here pretended) the same session runs, writes no
// timestamp, and reports no times at all, with no validation message either way.
TEST_F(GpuTest, SessionTimesEachPassOrNoneWithoutTimestamps) {
    vk::Queue& queue = context().graphicsQueue();
    const uint32_t bits = queue.timestampValidBits;
    if (bits == 0) PRT_CANNOT_RUN("the graphics queue has no timestamps");
    struct Restore {
        vk::Queue& queue;
        uint32_t bits;
        ~Restore() { queue.timestampValidBits = bits; }
    } restore{queue, bits};
    const std::string capture = testing::TempDir() + "/vkprt_pass_times.png";
    for (bool timestamps : {true, false}) {
        SCOPED_TRACE(timestamps ? "timestamps" : "no timestamps");
        queue.timestampValidBits = timestamps ? bits : 0;
        SessionOptions o = smallSession();
        o.background = true;
        std::vector<FrameRecord> frames;
        {
            Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), o);
            const uint32_t cube = objectNamed(s.scene(), "Cube");
            double t = 0.0;
            for (int i = 0; i < 3; ++i) s.frame(t += 1.0 / 60.0);
            s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, 0, 0)) * s.scene().objects[cube].worldFromObject);
            runUntilSettled(s, t);
            s.requestCapture(capture);
            s.frame(t += 1.0 / 60.0);
            s.finish();
            frames = s.takeFrames();
        }
        ASSERT_GT(frames.size(), 8u);
        size_t showing = 0, captured = 0;
        for (const FrameRecord& f : frames) {
            SCOPED_TRACE("frame " + std::to_string(f.frame));
            if (!timestamps) {
                EXPECT_EQ(f.passMask, 0u);
                EXPECT_EQ(f.graphicsMs, 0.0);
                EXPECT_EQ(f.frameMs, 0.0);
                continue;
            }
            // The background is copied in from its cache from the second frame on (the view holds still); the
            // first frame draws it with the objects.
            const uint32_t always = (f.frame > 1 ? 1u << uint32_t(FramePass::Background) : 0u) |
                                    (1u << uint32_t(FramePass::Scene));
            EXPECT_EQ(f.passMask & always, always);
            const uint32_t show = (1u << uint32_t(FramePass::Show)) | (1u << uint32_t(FramePass::Filter));
            const uint32_t radiance = 1u << uint32_t(FramePass::Radiance);
            EXPECT_EQ(f.passMask & ~(always | radiance | show | (1u << uint32_t(FramePass::Capture))), 0u);
            if (f.frame == 1) EXPECT_FALSE(f.passMask & (1u << uint32_t(FramePass::Background)));
            EXPECT_TRUE((f.passMask & show) == 0 || (f.passMask & show) == show) << "the filter follows every show";
            // The radiance pass: in the first frame, in each frame that shows new transfer, and not in the frames
            // before the move, where nothing changed.
            if (f.frame == 1 || (f.passMask & show)) EXPECT_TRUE(f.passMask & radiance);
            if (f.frame == 2 || f.frame == 3) EXPECT_FALSE(f.passMask & radiance);
            double sum = 0.0;
            for (uint32_t p = 0; p < kFramePassCount; ++p) {
                EXPECT_GE(f.passMs[p], 0.0) << framePassName(FramePass(p));
                if (!(f.passMask & (1u << p))) EXPECT_EQ(f.passMs[p], 0.0) << framePassName(FramePass(p));
                sum += f.passMs[p];
            }
            EXPECT_GT(f.graphicsMs, 0.0);
            EXPECT_LE(sum, f.graphicsMs * (1.0 + 1e-9) + 1e-9);
            showing += (f.passMask >> uint32_t(FramePass::Show)) & 1u;
            captured += (f.passMask >> uint32_t(FramePass::Capture)) & 1u;
        }
        if (timestamps) {
            EXPECT_GT(showing, 0u) << "the update's estimates were shown in some frame";
            EXPECT_EQ(captured, 1u);
        }
    }
    std::remove(capture.c_str());
}

// A progressive start: no bake before the first frame, which shows black objects (the background's colour
// aside: none here) while every vertex is queued; the frames then bake it as an update, and once it settles
// its result equals a from-scratch bake and is handed over once (the viewer's cache).
TEST_F(GpuTest, SessionProgressiveStartShowsFramesBeforeItsBakeAndEndsAsTheBake) {
    SessionOptions o = smallSession();
    o.progressiveStart = true;
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), o);
    ASSERT_TRUE(s.firstBakeRunning());
    const std::vector<float> none = s.readShown().coefficients;
    EXPECT_TRUE(std::all_of(none.begin(), none.end(), [](float c) { return c == 0.0f; })) << "nothing baked yet";
    double t = 0.0;
    s.frame(t);
    EXPECT_FALSE(s.takeFirstBake()) << "not settled";
    runUntilSettled(s, t);
    EXPECT_FALSE(s.firstBakeRunning());
    ASSERT_EQ(s.updates().size(), 1u);
    const UpdateRecord u = s.updates()[0]; // a copy: the next update grows the vector
    EXPECT_EQ(u.vertices, uint32_t(s.inputs().vertices.size())) << "every vertex, once";
    EXPECT_EQ(u.samples, uint64_t(u.vertices) * 128);
    EXPECT_GT(u.endFrame, u.startFrame + 2) << "frames went on while it baked";
    std::optional<transfer::Result> baked = s.takeFirstBake();
    ASSERT_TRUE(baked);
    EXPECT_FALSE(s.takeFirstBake()) << "handed over once";
    const transfer::Result reference = s.bakeReference();
    EXPECT_LE(maxDiff(*baked, reference), 1e-4);
    EXPECT_EQ(baked->visibility, reference.visibility);
    // what it shows now is the bake, and an edit after it updates incrementally, as after a blocking bake
    const uint32_t cube = objectNamed(s.scene(), "Cube");
    s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, 0, 0)) * s.scene().objects[cube].worldFromObject);
    runUntilSettled(s, t);
    EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
    ASSERT_EQ(s.updates().size(), 2u);
    EXPECT_LT(s.updates()[1].rays, u.rays / 2) << "the edit retraces what it can change (the bake's bits kept)";
}

// An edit while the first bake runs joins it: the session still converges to the edited scene's bake, and
// hands over no result (it is not the file's).
TEST_F(GpuTest, SessionProgressiveStartWithAnEditHandsOverNothing) {
    SessionOptions o = smallSession();
    o.progressiveStart = true;
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), o);
    double t = 0.0;
    s.frame(t += 1.0 / 60.0);
    s.frame(t += 1.0 / 60.0);
    const uint32_t cube = objectNamed(s.scene(), "Cube");
    s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 0.5f)) * s.scene().objects[cube].worldFromObject);
    runUntilSettled(s, t);
    EXPECT_FALSE(s.takeFirstBake());
    EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
}

// A cached start: the cache's bake is shown from the first frame, with no bake; its per-sample bits are not
// in the cache, so the first edit traces every ray of the chunks it changes, and still ends as a fresh bake.
TEST_F(GpuTest, SessionCachedStartShowsTheCacheAndUpdatesFromIt) {
    SessionOptions o = smallSession();
    o.progressiveStart = true; // ignored: a cache is given
    {
        Session baker(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), smallSession());
        o.cached = std::make_shared<transfer::Result>(baker.readShown());
    }
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), o);
    EXPECT_FALSE(s.firstBakeRunning());
    EXPECT_EQ(s.readShown().coefficients, o.cached->coefficients) << "shown as cached";
    double t = 0.0;
    s.frame(t);
    EXPECT_FALSE(s.updating()) << "nothing to bake";
    const uint32_t cube = objectNamed(s.scene(), "Cube");
    s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 40)) * s.scene().objects[cube].worldFromObject);
    runUntilSettled(s, t);
    EXPECT_LE(maxDiff(s.readShown(), s.bakeReference()), 1e-4);
    ASSERT_EQ(s.updates().size(), 1u);
    EXPECT_EQ(s.updates()[0].samples, uint64_t(s.updates()[0].vertices) * 128);
}
