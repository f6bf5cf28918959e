// tests/gpu/transfer_test.cpp: the shadowed-transfer bake on the device against analytic values (an
// unoccluded plane, a plane under a square occluder), against the CPU reference (every vertex of the default
// scene), under instance transforms, with progressive sample ranges and fp16, and its visibility sets.
#include "gpu_fixture.h"

#include <cmath>
#include <numbers>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "../cpu/reference_data.h"
#include "scene_helpers.h"
#include "math/sh.h"
#include "math/sh_rotation.h"
#include "transfer/transfer_pass.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {
constexpr double kPi = std::numbers::pi;

// A square grid of `n` x `n` vertices, half-size `half`, at height y, facing `up` (+y or -y).
Mesh grid(int n, float half, float y, bool up) {
    Mesh m;
    m.name = "grid";
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            float u = -half + 2 * half * i / (n - 1), w = -half + 2 * half * j / (n - 1);
            m.positions.push_back({u, y, w});
            m.normals.push_back({0, up ? 1.0f : -1.0f, 0});
        }
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
            if (up) m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
            else m.indices.insert(m.indices.end(), {a, b, c, b, d, c});
        }
    computeBounds(m);
    return m;
}

Scene sceneOf(std::vector<Mesh> meshes) {
    Scene s;
    for (uint32_t i = 0; i < meshes.size(); ++i) {
        s.meshes.push_back(std::move(meshes[i]));
        Object o;
        o.name = "object" + std::to_string(i);
        o.mesh = i;
        s.objects.push_back(o);
    }
    return s;
}

transfer::Result bakeOnGpu(vk::Context& ctx, const Scene& scene, const transfer::Settings& settings,
                           transfer::Inputs* inputsOut = nullptr) {
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass pass(ctx, bvh, inputs, settings);
    transfer::Result r = pass.bake(1024);
    if (inputsOut) *inputsOut = std::move(inputs);
    return r;
}

double constantLight(const float* t) { return 2.0 * std::sqrt(kPi) * t[0]; } // L = projectConstant(1)

// Form factor from a point to a parallel rectangle X = a/h by Y = b/h with the point below one corner.
double cornerFormFactor(double x, double y) {
    double sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
    return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2 * kPi);
}
} // namespace

TEST_F(GpuTest, UnoccludedPlaneMatchesTheExactTransfer) {
    Scene scene = sceneOf({grid(5, 1.0f, 0.0f, true)});
    transfer::Settings settings{4096, 8, 3, false};
    transfer::Result r = bakeOnGpu(context(), scene, settings);
    test::ShReference ref = test::loadShReference();
    const std::vector<double>* exact = nullptr;
    for (const auto& [normal, t] : ref.unoccludedTransfer)
        if (glm::length(normal - glm::dvec3(0, 1, 0)) < 1e-9) exact = &t;
    ASSERT_NE(exact, nullptr) << "the reference has the +y normal";
    for (uint32_t v = 0; v < r.vertexCount; ++v) {
        for (int i = 0; i < 64; ++i) ASSERT_NEAR(r.vertex(v)[i], (*exact)[i], 0.01) << "vertex " << v << " T" << i;
        EXPECT_NEAR(constantLight(r.vertex(v)), 1.0, 0.005) << "vertex " << v;
    }
    // Every direction above the horizon is traced, about half of them; none is blocked.
    double traced = double(r.raysTraced) / (double(r.vertexCount) * settings.samples);
    EXPECT_GT(traced, 0.47);
    EXPECT_LT(traced, 0.53);
    EXPECT_FALSE(r.sees(0, 0));
}

// A point under the centre of a square occluder of half-size a at height h loses the form factor
// 4 F(a/h, a/h) of its cosine-weighted hemisphere; the constant-light value is 1 minus that.
TEST_F(GpuTest, SquareOccluderBlocksTheAnalyticFraction) {
    const float a = 1.0f, h = 1.0f;
    Scene scene = sceneOf({grid(3, 0.01f, 0.0f, true), grid(2, a, h, false)});
    transfer::Settings settings{16384, 3, 5, false};
    transfer::Result r = bakeOnGpu(context(), scene, settings);
    double expected = 1.0 - 4.0 * cornerFormFactor(a / h, a / h);
    for (uint32_t v = 0; v < 9; ++v) EXPECT_NEAR(constantLight(r.vertex(v)), expected, 0.01) << "vertex " << v;
    EXPECT_TRUE(r.sees(0, 1)); // the receiver's rays hit the occluder
    EXPECT_FALSE(r.sees(0, 0));
}

namespace {
// The same rays traced, and every coefficient equal to float rounding (the worst one named).
void expectSameBake(const transfer::Result& gpu, const transfer::Result& cpu) {
    EXPECT_EQ(gpu.raysTraced, cpu.raysTraced);
    ASSERT_EQ(gpu.coefficients.size(), cpu.coefficients.size());
    const int n = cpu.bands * cpu.bands;
    size_t worst = 0;
    for (size_t i = 0; i < cpu.coefficients.size(); ++i)
        if (std::abs(gpu.coefficients[i] - cpu.coefficients[i]) > std::abs(gpu.coefficients[worst] - cpu.coefficients[worst]))
            worst = i;
    EXPECT_NEAR(gpu.coefficients[worst], cpu.coefficients[worst], 1e-4f)
        << "vertex " << worst / n << " coefficient " << worst % n;
}
} // namespace

// The device and the CPU reference trace the same rays through the same BVH with bit-identical triangle
// tests: every coefficient of every vertex of the default scene agrees to float rounding.
TEST_F(GpuTest, DeviceBakeEqualsTheCpuReferenceOnTheDefaultScene) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    transfer::Settings settings{256, 5, 7, false};
    transfer::Inputs inputs;
    transfer::Result gpu = bakeOnGpu(context(), *scene, settings, &inputs);
    bvh::BvhScene bvh = bvh::buildBvh(*scene);
    transfer::Result cpu = transfer::bakeCpu(inputs, bvh, settings);
    expectSameBake(gpu, cpu);
}

// The same with leaves as large as a stack entry holds (7 triangles, 7 instances: the five objects of the default
// scene in two top-level leaves): the traversal's in-leaf steps (the rest of a leaf waiting while an instance is
// entered, the next triangle of a leaf) agree with the CPU's, which tests whole leaves at once.
TEST_F(GpuTest, DeviceBakeEqualsTheCpuReferenceWithTheLargestLeaves) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    bvh::BuildOptions options;
    options.maxLeafTriangles = 7;
    options.maxLeafInstances = 7;
    options.traversalCost = 1000.0f; // a node costs more than any leaf: leaves grow to their limits
    bvh::BvhScene bvh = bvh::buildBvh(*scene, options);
    ASSERT_LE(bvh.stats.tlasLeafCount, 2u) << "the five objects in at most two top-level leaves";
    transfer::Settings settings{64, 3, 5, false};
    transfer::Inputs inputs = transfer::prepareInputs(*scene, settings);
    TransferPass pass(context(), bvh, inputs, settings);
    transfer::Result gpu = pass.bake(4096);
    transfer::Result cpu = transfer::bakeCpu(inputs, bvh, settings);
    expectSameBake(gpu, cpu);
    EXPECT_EQ(gpu.visibility, cpu.visibility); // the same visit order names the same blockers
}

// Jobs over successive sample ranges, mixed in one dispatch, give the full bake; fp16 output is the fp32 one
// rounded.
TEST_F(GpuTest, ProgressiveSampleRangesAndFp16MatchTheFullBake) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    transfer::Settings settings{192, 4, 2, false};
    bvh::BvhScene bvh = bvh::buildBvh(*scene);
    transfer::Inputs inputs = transfer::prepareInputs(*scene, settings);
    TransferPass full(context(), bvh, inputs, settings);
    transfer::Result reference = full.bake(4096);
    // Three "frames" of jobs over mixed sample ranges: even 64-vertex chunks go 0-32-100-192, odd ones
    // 0-32-192; each frame's outputs land in alternating slots and are shown by copies.
    TransferPass steps(context(), bvh, inputs, settings);
    const uint32_t n = uint32_t(inputs.vertices.size());
    std::vector<std::vector<gpu::TransferJob>> frames(3);
    for (uint32_t first = 0, chunk = 0; first < n; first += TRANSFER_THREADS, ++chunk) {
        uint32_t count = std::min<uint32_t>(TRANSFER_THREADS, n - first);
        frames[0].push_back({first, count, 0, 32, TRANSFER_TRACE_ALL});
        if (chunk % 2 == 0) {
            frames[1].push_back({first, count, 32, 100, TRANSFER_TRACE_ALL});
            frames[2].push_back({first, count, 100, 192, TRANSFER_TRACE_ALL});
        } else {
            frames[1].push_back({first, count, 32, 192, TRANSFER_TRACE_ALL});
        }
    }
    uint64_t rays = 0;
    for (uint32_t f = 0; f < frames.size(); ++f) {
        context().runOnce([&](VkCommandBuffer cmd) {
            steps.recordJobs(cmd, f % 2, frames[f]);
            steps.recordStatistics(cmd, f % 2);
            steps.recordShow(cmd, f % 2, frames[f]);
        });
        TransferPass::Statistics stats = steps.readStatistics(f % 2);
        EXPECT_FALSE(stats.loopBudgetExceeded);
        rays += stats.rays;
        // Each job's own count, what the planner prices its chunk's next step by: they add up to the frame's
        // rays (frame 2 reuses frame 0's slot: its counts start at 0 again).
        ASSERT_EQ(stats.jobRays.size(), frames[f].size());
        uint64_t perJob = 0;
        for (uint32_t r : stats.jobRays) perJob += r;
        EXPECT_EQ(perJob, stats.rays) << "frame " << f;
        if (f == 0) { // after the first frame, the shown transfer holds the 32-sample estimates
            transfer::Result coarse = steps.readBack();
            double diff = 0.0;
            for (size_t i = 0; i < reference.coefficients.size(); ++i)
                diff = std::max(diff, double(std::abs(coarse.coefficients[i] - reference.coefficients[i])));
            EXPECT_GT(diff, 1e-3) << "32 samples should differ from 192";
        }
    }
    transfer::Result progressive = steps.readBack();
    for (size_t i = 0; i < reference.coefficients.size(); ++i)
        ASSERT_NEAR(progressive.coefficients[i], reference.coefficients[i], 1e-5f) << i;
    EXPECT_EQ(rays, reference.raysTraced);
    transfer::Settings half = settings;
    half.halfPrecision = true;
    TransferPass fp16(context(), bvh, inputs, half);
    transfer::Result rounded = fp16.bake(4096);
    for (size_t i = 0; i < reference.coefficients.size(); ++i)
        ASSERT_NEAR(rounded.coefficients[i], reference.coefficients[i], std::abs(reference.coefficients[i]) * 1e-3f + 1e-6f) << i;
}

// Moving an object by a transform gives, in world space, what baking the moved geometry gives: the same
// estimator over other random directions, so equal within sampling noise (a rigid move changes nothing but
// the directions' frame).
TEST_F(GpuTest, TransformedInstanceMatchesPreTransformedGeometry) {
    glm::mat4 m = glm::translate(glm::mat4(1), {0.3f, 0.2f, -0.1f}) * glm::rotate(glm::mat4(1), 0.7f, glm::normalize(glm::vec3(1, 2, 3)));
    Mesh box = grid(9, 0.6f, 0.0f, true);
    Scene moved = sceneOf({grid(17, 2.0f, -0.8f, true), box});
    moved.objects[1].worldFromObject = m;
    Mesh pre = box;
    for (size_t i = 0; i < pre.positions.size(); ++i) {
        pre.positions[i] = glm::vec3(m * glm::vec4(pre.positions[i], 1));
        pre.normals[i] = glm::normalize(glm::mat3(m) * pre.normals[i]);
    }
    computeBounds(pre);
    Scene baked = sceneOf({grid(17, 2.0f, -0.8f, true), pre});
    transfer::Settings settings{4096, 3, 9, false};
    transfer::Result a = bakeOnGpu(context(), moved, settings), b = bakeOnGpu(context(), baked, settings);
    sh::ShRotation toWorld = sh::ShRotation::fromMatrix(transfer::frameRotation(m), 3);
    double sumSq = 0, sum = 0;
    size_t count = 0;
    for (uint32_t v = 0; v < a.vertexCount; ++v) {
        float world[9];
        if (v >= 17 * 17) toWorld.apply(a.vertex(v), world);
        else std::copy(a.vertex(v), a.vertex(v) + 9, world);
        for (int i = 0; i < 9; ++i) {
            double d = world[i] - b.vertex(v)[i];
            sum += d;
            sumSq += d * d;
            ++count;
        }
    }
    EXPECT_LT(std::sqrt(sumSq / count), 0.01) << "RMS difference";
    EXPECT_LT(std::abs(sum / count), 0.002) << "mean difference";
}

// What the default scene's geometry implies: the floor sees everything, the walls each other and the floor,
// the sphere the floor, the cube the floor and both walls; no object is convex enough to shadow itself.
TEST_F(GpuTest, DefaultSceneVisibilitySetsFollowItsGeometry) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    transfer::Result r = bakeOnGpu(context(), *scene, transfer::Settings{256, 3, 1, false});
    auto id = [&](const char* name) { return uint32_t(scene->findObject(name) - scene->objects.data()); };
    uint32_t wall1 = id("Wall1"), wall2 = id("Wall2"), floor = id("Floor"), sphere = id("Sphere"), cube = id("Cube");
    for (uint32_t o : {wall1, wall2, sphere, cube}) EXPECT_TRUE(r.sees(floor, o)) << o;
    EXPECT_TRUE(r.sees(wall1, wall2));
    EXPECT_TRUE(r.sees(wall2, wall1));
    EXPECT_TRUE(r.sees(wall1, floor));
    EXPECT_TRUE(r.sees(wall2, floor));
    EXPECT_TRUE(r.sees(wall1, cube));
    EXPECT_TRUE(r.sees(wall2, cube));
    EXPECT_TRUE(r.sees(sphere, floor));
    for (uint32_t o : {floor, wall1, wall2}) EXPECT_TRUE(r.sees(cube, o)) << o;
    for (uint32_t o : {wall1, wall2, floor, sphere, cube}) EXPECT_FALSE(r.sees(o, o)) << o;
}

namespace {

// A stratified set: one jittered point per cell of an n x n grid over (u, v), mapped to the sphere by the
// area-preserving z = 1 - 2u, phi = 2 pi v.
std::vector<glm::vec4> stratifiedDirections(uint32_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(0.0, 1.0);
    std::vector<glm::vec4> out;
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = 0; j < n; ++j) {
            double u = (i + jitter(rng)) / n, v = (j + jitter(rng)) / n;
            double z = 1 - 2 * u, r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * v;
            out.push_back(glm::vec4(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z), 0.0f));
        }
    return out;
}

std::vector<double> constantLightValues(vk::Context& ctx, const bvh::BvhScene& bvh, const transfer::Inputs& inputs,
                                        const transfer::Settings& settings) {
    TransferPass pass(ctx, bvh, inputs, settings);
    transfer::Result r = pass.bake(4096);
    std::vector<double> out;
    for (uint32_t v = 0; v < r.vertexCount; ++v) out.push_back(constantLight(r.vertex(v)));
    return out;
}
} // namespace

// The estimator is unbiased and at least as good as the usual alternative: against a 65,536-sample bake of
// the default scene (every 40th vertex, to keep the test short), a 1,024-sample bake's constant-light values
// have a mean signed error under 0.002, and an RMSE no larger than that of a stratified 32 x 32 set randomly
// rotated per vertex with the same count.
TEST_F(GpuTest, EstimatorIsUnbiasedAndBeatsARotatedStratifiedSet) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    bvh::BvhScene bvh = bvh::buildBvh(*scene);
    transfer::Settings reference{65536, 1, 11, false}, coarse{1024, 1, 11, false};
    transfer::Inputs all = transfer::prepareInputs(*scene, reference);
    transfer::Inputs inputs = test::subset(all, 40);
    std::vector<double> truth = constantLightValues(context(), bvh, inputs, reference);
    inputs.directions = transfer::baseDirections(1024); // what a 1,024-sample bake uses (not a prefix of 65,536)
    std::vector<double> ours = constantLightValues(context(), bvh, inputs, coarse);
    inputs.directions = stratifiedDirections(32, 5);
    std::vector<double> stratified = constantLightValues(context(), bvh, inputs, coarse);
    double bias = 0, mseOurs = 0, mseStratified = 0;
    for (size_t v = 0; v < truth.size(); ++v) {
        bias += ours[v] - truth[v];
        mseOurs += (ours[v] - truth[v]) * (ours[v] - truth[v]);
        mseStratified += (stratified[v] - truth[v]) * (stratified[v] - truth[v]);
    }
    bias /= double(truth.size());
    double rmseOurs = std::sqrt(mseOurs / truth.size()), rmseStratified = std::sqrt(mseStratified / truth.size());
    std::printf("1,024 samples vs 65,536 over %zu vertices: mean signed error %.5f; RMSE %.5f (baseDirections, "
                "rotated per vertex) vs %.5f (stratified 32x32, rotated per vertex)\n",
                truth.size(), bias, rmseOurs, rmseStratified);
    EXPECT_LT(std::abs(bias), 0.002);
    EXPECT_LE(rmseOurs, rmseStratified);
}
