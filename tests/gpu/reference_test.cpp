// tests/gpu/reference_test.cpp: the device bake against the independent reference tracer
// (tests/reference/reference_tracer.h: Embree, world-space triangles, the contact policy from its written
// definition, its own frames, quaternions and SH), vertex by vertex, on the default scene and on scenes built for
// the hard cases (tests/reference/hard_scenes.h); and the progressive estimates: after k of N samples a
// bake's estimate is the reference's k-sample estimate of the same directions, and an update's (the totals plus
// the change, TRANSFER_TRACE_BOX and _UNLESS_SELF) is S + (N/k) D with S and D from the reference's answers of
// the configurations before and after the move.
//
// Tolerance: both trace the same rays, so they may differ only where a ray's answer depends on rounding: it
// touches a triangle's edge, meets a surface at the limit of the contact band or leaves along the horizon. The
// reference marks those rays ambiguous (reference_tracer.h) and allows each coefficient the sum of their terms,
// plus 1e-4 for float sums; every vertex must agree within that, and fewer than 0.5% of the rays may be
// ambiguous. One vertex in a thousand may still differ: a ray that grazes a surface it starts on (a floor
// vertex at a wall's foot, leaving almost parallel to the wall) starts on that surface's plane in float, however
// far back it is moved, and there Embree makes no promise (1 ray in 1.3 million on the default scene).
#include "gpu_fixture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>

#include "reference/cutout_scene.h"
#include "reference/hard_scenes.h"
#include "reference/reference_tracer.h"
#include "core/npy.h"
#include "transfer/bake.h"
#include "transfer/transfer_pass.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {

reference::Estimator estimatorOf(const transfer::Settings& settings, const transfer::Inputs& inputs) {
    return {settings.samples, settings.bands, settings.seed, inputs.epsilon};
}

struct Agreement {
    uint32_t vertices = 0, disagreeing = 0, worstVertex = 0;
    double worst = 0.0;            // the largest excess over the allowance
    double meanDcDevice = 0.0, meanDcReference = 0.0, meanDcAllowance = 0.0;
};

// Compares the device's estimates (fp32, [vertex * bands^2 + i]) with the reference's, coefficient by
// coefficient, allowing for the reference's ambiguous rays (`allowance`, same layout) and float sums (1e-4).
Agreement compare(const std::vector<float>& device, const std::vector<double>& ref, const std::vector<double>& allowance,
                  int bands) {
    const int n = bands * bands;
    Agreement a;
    a.vertices = uint32_t(ref.size() / n);
    EXPECT_EQ(device.size(), ref.size());
    if (device.size() != ref.size()) return a;
    for (uint32_t v = 0; v < a.vertices; ++v) {
        double excess = 0.0;
        for (int i = 0; i < n; ++i) {
            const size_t k = size_t(v) * n + i;
            excess = std::max(excess, std::abs(double(device[k]) - ref[k]) - allowance[k] - 1e-4);
        }
        if (excess > 0.0) ++a.disagreeing;
        if (excess > a.worst) {
            a.worst = excess;
            a.worstVertex = v;
        }
        a.meanDcDevice += device[size_t(v) * n];
        a.meanDcReference += ref[size_t(v) * n];
        a.meanDcAllowance += allowance[size_t(v) * n];
    }
    a.meanDcDevice /= a.vertices;
    a.meanDcReference /= a.vertices;
    a.meanDcAllowance /= a.vertices;
    return a;
}

void expectAgreement(const Agreement& a, const std::string& what) {
    EXPECT_LE(a.disagreeing, a.vertices / 1000) << what << ": " << a.disagreeing << " of " << a.vertices
                                 << " vertices differ from the reference (worst: vertex " << a.worstVertex << ", by "
                                 << a.worst << " beyond its allowance)";
    EXPECT_NEAR(a.meanDcDevice, a.meanDcReference, a.meanDcAllowance + 1e-5) << what << ": mean DC coefficient";
}

// The 64-vertex jobs over every vertex, one object at a time, with the mode and boxes given per object.
std::vector<gpu::TransferJob> jobsFor(const transfer::Inputs& inputs, uint32_t first, uint32_t end,
                                      const std::function<gpu::TransferJob(uint32_t object)>& shape) {
    std::vector<gpu::TransferJob> jobs;
    for (uint32_t o = 0; o < inputs.objects.size(); ++o) {
        const uint32_t begin = inputs.objects[o].info.x, count = inputs.objects[o].info.y;
        for (uint32_t v = begin; v < begin + count; v += TRANSFER_THREADS) {
            gpu::TransferJob job = shape(o);
            job.firstVertex = v;
            job.vertexCount = std::min<uint32_t>(TRANSFER_THREADS, begin + count - v);
            job.firstSample = first;
            job.sampleEnd = end;
            jobs.push_back(job);
        }
    }
    return jobs;
}

// Runs one dispatch of `jobs` and shows their estimates; returns the shown transfer.
transfer::Result runJobs(vk::Context& ctx, TransferPass& pass, const std::vector<gpu::TransferJob>& jobs) {
    ctx.runOnce([&](VkCommandBuffer cmd) {
        pass.recordJobs(cmd, 0, jobs);
        pass.recordStatistics(cmd, 0);
        pass.recordShow(cmd, 0, jobs);
    });
    TransferPass::Statistics stats = pass.readStatistics(0);
    EXPECT_FALSE(stats.loopBudgetExceeded) << "use fewer samples per dispatch";
    return pass.readBack();
}

void bakeAndCompare(vk::Context& ctx, const Scene& scene, const transfer::Settings& settings, const std::string& what) {
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass pass(ctx, bvh, inputs, settings);
    transfer::Result device = pass.bake(1024);
    ASSERT_FALSE(device.loopBudgetExceeded);
    reference::Sums ref = reference::trace(scene, estimatorOf(settings, inputs), 0, settings.samples);
    std::printf("%s: %llu rays, %llu of them ambiguous\n", what.c_str(), (unsigned long long)ref.rays,
                (unsigned long long)ref.ambiguousRays);
    expectAgreement(compare(device.coefficients, ref.estimate(settings.samples), ref.allowance(settings.samples),
                            settings.bands), what);
    {
        const std::vector<double> allow = ref.allowance(settings.samples);
        const int n = settings.bands * settings.bands;
        uint32_t sharp = 0;
        for (uint32_t v = 0; v < ref.vertexCount; ++v) sharp += allow[size_t(v) * n] < 0.005;
        std::printf("%s: %u of %u vertices with a DC allowance under 0.005\n", what.c_str(), sharp, ref.vertexCount);
        // The scenes put many vertices exactly on the lines where surfaces meet, whose rays touch edges at t = 0;
        // most must still be compared sharply.
        EXPECT_GE(sharp, ref.vertexCount * 6 / 10) << what << ": the comparison would mean little";
    }
    // The same rays above the horizon (a cosine that rounds to the other side of 0 may differ).
    EXPECT_NEAR(double(device.raysTraced), double(ref.rays), 1e-4 * double(ref.rays)) << what;
    // The visibility sets: an object the device's rays found may block some ray; an object that alone blocks a
    // ray for certain was found.
    for (uint32_t a = 0; a < scene.objects.size(); ++a)
        for (uint32_t b = 0; b < scene.objects.size(); ++b) {
            const std::string pair = what + ": " + scene.objects[a].name + " and " + scene.objects[b].name;
            if (device.sees(a, b)) EXPECT_TRUE(ref.mayHit[a][b]) << pair;
            if (ref.sees[a][b]) EXPECT_TRUE(device.sees(a, b)) << pair;
        }
}

glm::vec4 corner(const Bounds& b, float pad, bool max) {
    return glm::vec4(max ? b.max + pad : b.min - pad, 0.0f);
}

Bounds worldBounds(const Scene& scene, uint32_t object) {
    const Object& o = scene.objects[object];
    Bounds b;
    for (const glm::vec3& p : scene.meshes[o.mesh].positions) b.extend(glm::vec3(o.worldFromObject * glm::vec4(p, 1)));
    return b;
}

} // namespace

TEST_F(GpuTest, DeviceBakeEqualsTheReferenceOnTheDefaultScene) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    bakeAndCompare(context(), *scene, {256, 4, 7, false}, "default scene");
}

TEST_F(GpuTest, DeviceBakeEqualsTheReferenceOnABoxOnAFloor) {
    bakeAndCompare(context(), test::boxOnFloor(), {256, 4, 3, false}, "box on a floor");
}

TEST_F(GpuTest, DeviceBakeEqualsTheReferenceOnAWallOnAFloor) {
    bakeAndCompare(context(), test::wallOnFloor(), {256, 4, 5, false}, "wall on a floor");
}

TEST_F(GpuTest, DeviceBakeEqualsTheReferenceInAClosedRoomWithAWindow) {
    bakeAndCompare(context(), test::roomWithWindow(), {256, 4, 11, false}, "room with a window");
}

TEST_F(GpuTest, DeviceBakeEqualsTheReferenceOnAThinPanelAndAMirroredBox) {
    bakeAndCompare(context(), test::panelAndMirror(), {256, 5, 13, false}, "panel and mirrored box");
}

// An open-topped room with a shelf board set flush against a side panel, its edge vertices' averaged normals
// leaning into the panel: the device equals the reference (the contact rule's depth test included), and those
// vertices, whose ray origins lie inside the panel, are dark, as a tracer with no contact rule finds them; under
// the rule without the depth test (front faces only within the band) they saw out through the panel's faces.
TEST_F(GpuTest, DeviceBakeEqualsTheReferenceOnAShelfSetIntoAPanelInAnOpenRoom) {
    const Scene scene = test::shelfInOpenRoom();
    const transfer::Settings settings{256, 4, 17, false};
    bakeAndCompare(context(), scene, settings, "shelf in an open room");
    const std::vector<uint32_t> junction = test::shelfJunction(scene);
    ASSERT_EQ(junction.size(), 7u);
    const transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass pass(context(), bvh::buildBvh(scene), inputs, settings);
    const transfer::Result device = pass.bake(1024);
    reference::Estimator est = estimatorOf(settings, inputs);
    est.ambiguity = false;
    est.policy = reference::Policy::Free;
    const std::vector<double> free = reference::trace(scene, est, 0, settings.samples).estimate(settings.samples);
    est.policy = reference::Policy::FrontOnly;
    const std::vector<double> frontOnly = reference::trace(scene, est, 0, settings.samples).estimate(settings.samples);
    const int n = settings.bands * settings.bands;
    const double l0 = 2.0 * std::sqrt(3.14159265358979); // constant radiance 1: the value is L_0 T_0
    double shown = 0.0, plain = 0.0, before = 0.0;
    for (uint32_t v : junction) {
        shown += l0 * device.coefficients[size_t(v) * n] / double(junction.size());
        plain += l0 * free[size_t(v) * n] / double(junction.size());
        before += l0 * frontOnly[size_t(v) * n] / double(junction.size());
    }
    std::printf("shelf junction: device %.3f, no contact rule %.3f, front faces only %.3f\n", shown, plain, before);
    EXPECT_LT(shown, 0.05) << "the junction's origins are inside the panel";
    EXPECT_NEAR(shown, plain, 0.02);
    EXPECT_GT(before, shown + 0.15) << "the scene does not show what the depth test changes";
}

// After k of N samples every vertex's estimate is the reference's k-sample estimate of the same directions,
// (4/k) times the sum over the first k; and the mean over vertices is an unbiased estimate of the full bake's.
TEST_F(GpuTest, PartialBakeEstimatesAreTheReferenceKSampleEstimates) {
    const Scene scene = test::panelAndMirror();
    const transfer::Settings settings{256, 4, 17, false};
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    const reference::Estimator est = estimatorOf(settings, inputs);
    const reference::Sums full = reference::trace(scene, est, 0, settings.samples);
    TransferPass pass(context(), bvh, inputs, settings);
    auto all = [](uint32_t) { return gpu::TransferJob{0, 0, 0, 0, TRANSFER_TRACE_ALL}; };
    uint32_t done = 0;
    for (uint32_t k : {8u, 32u, 100u, 256u}) {
        transfer::Result shown = runJobs(context(), pass, jobsFor(inputs, done, k, all));
        done = k;
        const reference::Sums prefix = reference::trace(scene, est, 0, k);
        const std::string what = "after " + std::to_string(k) + " of 256 samples";
        expectAgreement(compare(shown.coefficients, prefix.estimate(k), prefix.allowance(k), settings.bands), what);
        // Unbiased: the k-sample estimates' mean over vertices is the full bake's, within 4 standard errors. The
        // independent draws are the rotations, one per chunk of TRANSFER_ROTATION_CHUNK vertices of an object: the
        // standard error is that of the chunks' mean differences.
        const int n = settings.bands * settings.bands;
        const std::vector<double> reference = full.estimate(settings.samples);
        std::vector<double> chunkSum;
        std::vector<uint32_t> chunkCount;
        for (const gpu::TransferObject& o : inputs.objects)
            for (uint32_t local = 0; local < o.info.y; ++local) {
                const uint32_t v = o.info.x + local;
                if (local % TRANSFER_ROTATION_CHUNK == 0) {
                    chunkSum.push_back(0.0);
                    chunkCount.push_back(0);
                }
                chunkSum.back() += shown.coefficients[size_t(v) * n] - reference[size_t(v) * n];
                ++chunkCount.back();
            }
        double mean = 0.0, square = 0.0;
        for (size_t c = 0; c < chunkSum.size(); ++c) {
            const double d = chunkSum[c] / chunkCount[c];
            mean += d;
            square += d * d;
        }
        mean /= double(chunkSum.size());
        const double sd = std::sqrt(std::max(square / double(chunkSum.size()) - mean * mean, 0.0));
        EXPECT_LE(std::abs(mean), 4.0 * sd / std::sqrt(double(chunkSum.size())) + 1e-6) << what;
    }
}

// A move: the cube of the box-on-floor scene slides 0.35 m. The update's jobs (the cube's own vertices
// TRANSFER_TRACE_UNLESS_SELF, the floor's TRANSFER_TRACE_BOX with the boxes it left and entered) after k of N
// samples show S + (N/k) D, where S is the sum over all N samples before the move and D the change over the
// first k, both from the reference's answers of the two configurations; after N, the full bake of the new one.
TEST_F(GpuTest, UpdateEstimatesAreTheTotalsPlusTheExtrapolatedChange) {
    Scene before = test::boxOnFloor();
    const transfer::Settings settings{192, 3, 23, false};
    bvh::BvhScene bvh = bvh::buildBvh(before);
    transfer::Inputs inputs = transfer::prepareInputs(before, settings);
    TransferPass pass(context(), bvh, inputs, settings);
    transfer::Result baked = pass.bake(1024);
    const reference::Estimator est = estimatorOf(settings, inputs);
    const reference::Sums old = reference::trace(before, est, 0, settings.samples);
    expectAgreement(compare(baked.coefficients, old.estimate(settings.samples), old.allowance(settings.samples),
                            settings.bands), "before the move");

    Scene after = before;
    const uint32_t cube = 1;
    after.objects[cube].worldFromObject = glm::translate(glm::mat4(1), {0.35f, 0.3f, -0.2f}) *
                                          glm::rotate(glm::mat4(1), 0.3f, glm::vec3(0, 1, 0));
    bvh::rebuildTopLevel(bvh, after);
    transfer::updateInputs(after, settings, {cube}, inputs);
    pass.uploadTopLevel(bvh);
    pass.uploadInputs(inputs);
    const float pad = 2.0f * transfer::contactBand(inputs);
    const Bounds oldBox = worldBounds(before, cube), newBox = worldBounds(after, cube);
    auto update = [&](uint32_t object) {
        gpu::TransferJob job{0, 0, 0, 0, object == cube ? TRANSFER_TRACE_UNLESS_SELF : TRANSFER_TRACE_BOX};
        job.oldMin = corner(oldBox, pad, false);
        job.oldMax = corner(oldBox, pad, true);
        job.newMin = corner(newBox, pad, false);
        job.newMax = corner(newBox, pad, true);
        return job;
    };
    const reference::Sums now = reference::trace(after, est, 0, settings.samples);
    const int n = settings.bands * settings.bands;
    const double N = settings.samples;
    uint32_t done = 0;
    for (uint32_t k : {16u, 64u, 192u}) {
        transfer::Result shown = runJobs(context(), pass, jobsFor(inputs, done, k, update));
        done = k;
        const reference::Sums oldPrefix = reference::trace(before, est, 0, k);
        const reference::Sums newPrefix = reference::trace(after, est, 0, k);
        std::vector<double> expected(old.sums.size()), allowance(old.sums.size());
        for (size_t i = 0; i < expected.size(); ++i) {
            expected[i] = 4.0 / N * (old.sums[i] + N / k * (newPrefix.sums[i] - oldPrefix.sums[i]));
            allowance[i] = 4.0 / N * (old.slack[i] + N / k * (newPrefix.slack[i] + oldPrefix.slack[i]));
        }
        const std::string what = "update after " + std::to_string(k) + " of 192 samples";
        expectAgreement(compare(shown.coefficients, expected, allowance, settings.bands), what);
        if (k == settings.samples) {
            expectAgreement(compare(shown.coefficients, now.estimate(settings.samples), now.allowance(settings.samples),
                                    settings.bands),
                            "update at the full count against the reference bake after the move");
        } else {
            // The update must have changed something where the cube left and entered, and the extrapolation must
            // matter: S + (N/k) D is not S + D.
            double change = 0.0;
            for (size_t i = 0; i < expected.size(); i += n)
                change = std::max(change, std::abs(newPrefix.sums[i] - oldPrefix.sums[i]) * 4.0 / k);
            EXPECT_GT(change, 0.05) << what << ": the move changes the floor's transfer";
        }
    }
}

// The world-space export (`vkprt bake --export-npy`): each vertex's transfer turned into world space is the
// reference's estimate with the SH of the world directions, on objects turned about tilted axes and mirrored.
TEST_F(GpuTest, WorldSpaceExportIsTheReferenceWorldSpaceTransfer) {
    const Scene scene = test::panelAndMirror();
    const transfer::Settings settings{256, 4, 29, false};
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass pass(context(), bvh, inputs, settings);
    transfer::Result device = pass.bake(1024);
    const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("vkprt_export_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string prefix = (dir / "panel").string();
    ASSERT_TRUE(transfer::exportNpy(prefix, scene, device).ok());
    Result<NpyArray> world = readNpyFloat32(prefix + ".transfer.npy");
    std::filesystem::remove_all(dir);
    ASSERT_TRUE(world.ok()) << world.error().message;
    reference::Estimator est = estimatorOf(settings, inputs);
    est.worldSpace = true;
    const reference::Sums ref = reference::trace(scene, est, 0, settings.samples);
    expectAgreement(compare(world->data, ref.estimate(settings.samples), ref.allowance(settings.samples), settings.bands),
                    "world-space export");
    // And it is not the frame-space transfer: the objects are turned, so the two differ.
    est.worldSpace = false;
    const std::vector<double> frame = reference::trace(scene, est, 0, settings.samples).estimate(settings.samples);
    double differ = 0.0;
    for (size_t i = 0; i < frame.size(); ++i) differ = std::max(differ, std::abs(frame[i] - double(world->data[i])));
    EXPECT_GT(differ, 0.1);
}

// Cut-outs (alphaMode MASK): a quad with a checker of alpha 0 and 255 over a floor. The device bake equals the
// reference (an Embree filter with its own alpha test) and the CPU bake (the same alpha test as the device's,
// shared/alpha_mask.h) vertex by vertex; the floor under the clear cells sees the sky, under the opaque ones not;
// and with the file's material OPAQUE the shadow is solid.
TEST_F(GpuTest, DeviceBakeEqualsTheReferenceAndTheCpuThroughACutOut) {
    const std::filesystem::path dir =
        std::filesystem::path(::testing::TempDir()) / ("vkprt_cutout_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const transfer::Settings settings{256, 3, 19, false};
    const double l0 = 2.0 * std::sqrt(3.14159265358979); // constant radiance 1: the value is L_0 T_0
    const int n = settings.bands * settings.bands;
    for (const std::string variant : {"MASK", "MASK x COLOR_0 alpha", "OPAQUE"}) {
        const bool vertexAlpha = variant != "MASK" && variant != "OPAQUE";
        const std::string mode = variant == "OPAQUE" ? "OPAQUE" : "MASK";
        Result<Scene> scene = loadScene(test::writeCutoutScene(dir, mode, vertexAlpha), test::cutoutLoadOptions());
        ASSERT_TRUE(scene.ok()) << scene.error().message;
        if (mode == "MASK") bakeAndCompare(context(), *scene, settings, variant.c_str());
        const bvh::BvhScene bvh = bvh::buildBvh(*scene);
        const transfer::Inputs inputs = transfer::prepareInputs(*scene, settings);
        TransferPass pass(context(), bvh, inputs, settings);
        const transfer::Result device = pass.bake(1024);
        const transfer::Result cpu = transfer::bakeCpu(inputs, bvh, settings, 2);
        ASSERT_EQ(device.coefficients.size(), cpu.coefficients.size());
        size_t differ = 0;
        for (size_t i = 0; i < cpu.coefficients.size(); ++i)
            differ += std::abs(device.coefficients[i] - cpu.coefficients[i]) > 1e-4f;
        EXPECT_EQ(differ, 0u) << variant << ": device and CPU bakes differ";
        double opaqueMax = 0.0, clearMin = 1e9;
        int cells = 0;
        for (const test::CellVertex& v : test::cutoutCellVertices(*scene, vertexAlpha)) {
            const double value = l0 * device.coefficients[size_t(v.vertex) * n];
            if (v.opaque) opaqueMax = std::max(opaqueMax, value);
            else clearMin = std::min(clearMin, value);
            ++cells;
        }
        EXPECT_EQ(cells, 16);
        std::printf("%s: floor under opaque cells at most %.3f, under clear cells at least %.3f\n", variant.c_str(),
                    opaqueMax, clearMin);
        if (mode == "MASK") {
            EXPECT_GT(clearMin, 0.5) << "a clear cell's floor sees the sky above it";
            EXPECT_LT(opaqueMax, 0.4) << "an opaque cell shades the floor under it";
        } else {
            EXPECT_LT(std::max(opaqueMax, clearMin), 0.25) << "a solid quad shades every cell (the outer cells' "
                                                              "floor sees some sky past its edges)";
        }
    }
    std::filesystem::remove_all(dir);
}

// Mirrored nodes as authored: every node of the sample building (../shared/data; skipped without it) has a
// negative scale in each axis (a mirror, det < 0). Its triangles face where their normals point once wound the
// other way round (glTF's rule; wound as stored, almost none would), and the device bake of the file equals the
// reference's vertex by vertex (the reference winds and frames mirrored objects by its own code). No file there
// uses KHR_mesh_quantization; Gltf.QuantizedAttributesAndMirroredNodes covers it on a generated file.
TEST_F(GpuTest, DeviceBakeEqualsTheReferenceOnTheSampleBuildingsMirroredNodes) {
    const std::filesystem::path file =
        std::filesystem::path(PRT_SHARED_DATA_DIR) / "scenes" / "sample_building" / "subpass_scene_opaque.gltf";
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent (../shared/data is not here)";
    Result<Scene> scene = loadScene(file.string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    // Facing: per triangle, the world winding normal (reversed under a mirror) against the world vertex normals.
    uint32_t mirroredObjects = 0;
    size_t facing = 0, facingAsStored = 0, triangles = 0;
    for (const Object& o : scene->objects) {
        const glm::mat3 m(o.worldFromObject);
        const bool mirrored = glm::determinant(m) < 0.0f;
        mirroredObjects += mirrored;
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(m));
        const Mesh& mesh = scene->meshes[o.mesh];
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            glm::vec3 p[3], n(0.0f);
            for (int k = 0; k < 3; ++k) {
                p[k] = glm::vec3(o.worldFromObject * glm::vec4(mesh.positions[mesh.indices[t + k]], 1.0f));
                n += normalMatrix * mesh.normals[mesh.indices[t + k]];
            }
            const glm::vec3 winding = glm::cross(p[1] - p[0], p[2] - p[0]);
            if (glm::length(winding) == 0.0f || glm::length(n) < 1e-6f) continue;
            ++triangles;
            const bool along = glm::dot(winding, n) > 0.0f;
            facing += mirrored ? !along : along;
            facingAsStored += along;
        }
    }
    ASSERT_EQ(mirroredObjects, scene->objects.size()) << "the file is not the one this test was written for";
    ASSERT_GT(triangles, 1000u);
    std::printf("sample building: %u objects, all mirrored; of %zu triangles %.4f face their normals (%.4f wound as "
                "stored)\n", mirroredObjects, triangles, double(facing) / triangles, double(facingAsStored) / triangles);
    EXPECT_GT(double(facing) / triangles, 0.99);
    EXPECT_LT(double(facingAsStored) / triangles, 0.01);
    bakeAndCompare(context(), *scene, {32, 3, 23, false}, "sample building");
}
