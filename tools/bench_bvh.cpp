// tools/bench_bvh.cpp: the BVH module's speed, as medians over repeated runs on one CPU core of this machine, in
// thread CPU time (so that other processes on a shared machine inflate the numbers less than wall time would):
//  - BLAS build triangles/s on the default scene and on a 1M-triangle UV sphere, binning all three axes and only
//    the largest one, with the SAH cost each reaches;
//  - TLAS rebuild time for 1,000 instances of the default scene's meshes (median of 101);
//  - CPU occlusion rays/s on the default scene: uniform hemisphere rays from every vertex, about its normal.
// Usage: bench_bvh [--scene FILE] [--runs N] [--sweep]. --sweep adds a table over leaf sizes and SAH costs.
// The last line of stdout is one JSON object.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bvh/bvh.h"
#include "scene/scene.h"

using namespace vkprt;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double threadSeconds() {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double secondsOf(const std::function<void()>& f) {
    double t0 = threadSeconds();
    f();
    return threadSeconds() - t0;
}

Scene uvSphereScene(int rings, int segments) {
    Mesh mesh;
    mesh.name = "uv_sphere";
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s <= segments; ++s) {
            double theta = M_PI * r / rings, phi = 2.0 * M_PI * s / segments;
            mesh.positions.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta),
                                        std::sin(theta) * std::sin(phi));
        }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            uint32_t a = r * (segments + 1) + s, b = a + segments + 1;
            mesh.indices.insert(mesh.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    computeBounds(mesh);
    Scene scene;
    scene.meshes.push_back(std::move(mesh));
    scene.objects.push_back(Object{.name = "sphere", .nodeName = "sphere"});
    return scene;
}

// 1,000 objects over the scene's meshes, randomly rotated, scaled and spread over a 40 m cube.
Scene manyInstances(const Scene& base, int count) {
    Scene scene;
    scene.meshes = base.meshes;
    std::mt19937 rng(7);
    std::normal_distribution<float> n;
    std::uniform_real_distribution<float> u(-20.0f, 20.0f), s(0.2f, 1.0f);
    for (int i = 0; i < count; ++i) {
        glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(u(rng), u(rng), u(rng)));
        m = m * glm::mat4_cast(glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng))));
        m = glm::scale(m, glm::vec3(s(rng)));
        scene.objects.push_back(Object{.name = "i" + std::to_string(i), .mesh = uint32_t(i % base.meshes.size()),
                                       .worldFromObject = m});
    }
    return scene;
}

struct ShadowRay {
    glm::vec3 o, d;
};

std::vector<ShadowRay> hemisphereRays(const Scene& scene, int perVertex) {
    std::mt19937 rng(3);
    std::normal_distribution<float> n;
    std::vector<ShadowRay> rays;
    for (const Object& object : scene.objects) {
        const Mesh& mesh = scene.meshes[object.mesh];
        glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(object.worldFromObject)));
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            glm::vec3 p(object.worldFromObject * glm::vec4(mesh.positions[v], 1.0f));
            glm::vec3 normal = glm::normalize(normalFromObject * mesh.normals[v]);
            for (int k = 0; k < perVertex; ++k) {
                glm::vec3 d = glm::normalize(glm::vec3(n(rng), n(rng), n(rng)));
                rays.push_back({p, glm::dot(d, normal) < 0.0f ? -d : d});
            }
        }
    }
    return rays;
}

struct BuildResult {
    double trianglesPerSecond;
    float sahCost;
    uint32_t nodes, depth;
};

BuildResult benchBuild(const Scene& scene, const bvh::BuildOptions& options, int runs) {
    std::vector<double> seconds;
    bvh::BvhScene last;
    double triangles = 0.0;
    for (const Mesh& mesh : scene.meshes) triangles += mesh.triangleCount();
    for (int r = 0; r < runs; ++r) {
        seconds.push_back(secondsOf([&] {
            std::vector<gpu::BvhNode> nodes;
            std::vector<gpu::BvhTriangle> tris;
            for (const Mesh& mesh : scene.meshes) bvh::buildBlas(mesh, options, 1e-5f, nodes, tris);
        }));
    }
    last = bvh::buildBvh(scene, options);
    return {triangles / median(seconds), last.stats.blasSahCost, last.stats.blasNodeCount, last.maxBlasDepth};
}

// Rays per second (and the share occluded) of occluded() over `rays`, median of `runs` passes.
std::pair<double, double> benchOcclusion(const bvh::BvhScene& bvh, const std::vector<ShadowRay>& rays, float tMin,
                                         int runs) {
    std::vector<double> seconds;
    size_t hits = 0;
    for (int r = 0; r < runs; ++r) {
        hits = 0;
        seconds.push_back(secondsOf([&] {
            for (const ShadowRay& ray : rays) hits += bvh::occluded(bvh, ray.o, ray.d, tMin, bvh::kInf);
        }));
    }
    return {rays.size() / median(seconds), double(hits) / rays.size()};
}

void sweep(const Scene& scene, const std::vector<ShadowRay>& rays, float tMin, int runs) {
    std::printf("sweep on the default scene: leaf size, traversal cost (intersection cost 1), all axes\n");
    for (uint32_t leaf : {1u, 2u, 4u, 8u})
        for (float ct : {0.5f, 1.0f, 2.0f})
            for (bool all : {true, false}) {
                bvh::BuildOptions o;
                o.maxLeafTriangles = leaf;
                o.traversalCost = ct;
                o.binAllAxes = all;
                BuildResult b = benchBuild(scene, o, runs);
                double raysPerSecond = benchOcclusion(bvh::buildBvh(scene, o), rays, tMin, std::max(1, runs / 4)).first;
                std::printf("  leaf %u  Ct %.1f  %-7s SAH %6.2f  nodes %6u  depth %2u  build %5.2f Mtri/s  "
                            "%5.2f Mrays/s\n", leaf, ct, all ? "xyz" : "largest", b.sahCost, b.nodes, b.depth,
                            b.trianglesPerSecond / 1e6, raysPerSecond / 1e6);
            }
}

} // namespace

int main(int argc, char** argv) {
    std::string path = PRT_SOURCE_DIR "/scenes/sphere_cube.gltf";
    int runs = 11;
    bool doSweep = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--scene" && i + 1 < argc) path = argv[++i];
        else if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
        else if (a == "--sweep") doSweep = true;
        else { std::fprintf(stderr, "bench_bvh: unknown option %s\n", a.c_str()); return 2; }
    }
    Result<Scene> loaded = loadScene(path);
    if (!loaded) { std::fprintf(stderr, "bench_bvh: %s\n", loaded.error().message.c_str()); return 2; }
    const Scene& scene = *loaded;
    std::printf("scene: %s, %zu objects, %zu meshes; medians of %d runs, one thread\n", path.c_str(),
                scene.objects.size(), scene.meshes.size(), runs);

    bvh::BuildOptions xyz, largest;
    largest.binAllAxes = false;
    BuildResult scXyz = benchBuild(scene, xyz, runs), scLargest = benchBuild(scene, largest, runs);
    Scene sphere = uvSphereScene(500, 1000);
    int bigRuns = std::max(3, runs / 2);
    BuildResult bigXyz = benchBuild(sphere, xyz, bigRuns), bigLargest = benchBuild(sphere, largest, bigRuns);
    std::printf("BLAS build, default scene (%zu triangles): %.2f Mtri/s, SAH %.2f (largest axis only: %.2f Mtri/s, "
                "SAH %.2f)\n", scene.triangleCount(), scXyz.trianglesPerSecond / 1e6, scXyz.sahCost,
                scLargest.trianglesPerSecond / 1e6, scLargest.sahCost);
    std::printf("BLAS build, UV sphere (%u triangles): %.2f Mtri/s, SAH %.2f, depth %u (largest axis only: %.2f "
                "Mtri/s, SAH %.2f)\n", sphere.meshes[0].triangleCount(), bigXyz.trianglesPerSecond / 1e6,
                bigXyz.sahCost, bigXyz.depth, bigLargest.trianglesPerSecond / 1e6, bigLargest.sahCost);

    Scene many = manyInstances(scene, 1000);
    bvh::BuildOptions tlasAllAxes;
    tlasAllAxes.tlasBinAllAxes = true;
    bvh::BvhScene manyBvh = bvh::buildBvh(many), manyAllAxes = bvh::buildBvh(many, tlasAllAxes);
    std::vector<double> rebuildUs, rebuildAllAxesUs;
    for (int r = 0; r < 101; ++r) {
        rebuildUs.push_back(1e6 * secondsOf([&] { bvh::rebuildTopLevel(manyBvh, many); }));
        rebuildAllAxesUs.push_back(1e6 * secondsOf([&] { bvh::rebuildTopLevel(manyAllAxes, many); }));
    }
    std::printf("TLAS rebuild, 1000 instances: %.1f us, fastest %.1f us (depth %u, SAH %.2f; all axes: %.1f us, "
                "SAH %.2f)\n", median(rebuildUs), *std::min_element(rebuildUs.begin(), rebuildUs.end()),
                manyBvh.tlasDepth, manyBvh.stats.tlasSahCost, median(rebuildAllAxesUs), manyAllAxes.stats.tlasSahCost);

    float tMin = 1e-4f * glm::length(scene.worldBounds().extent());
    std::vector<ShadowRay> rays = hemisphereRays(scene, 32);
    bvh::BvhScene bvhXyz = bvh::buildBvh(scene, xyz), bvhLargest = bvh::buildBvh(scene, largest);
    int rayRuns = std::max(3, runs / 2);
    auto [rps, share] = benchOcclusion(bvhXyz, rays, tMin, rayRuns);
    double rpsLargest = benchOcclusion(bvhLargest, rays, tMin, rayRuns).first;
    std::printf("CPU occlusion, default scene, %zu hemisphere rays from its vertices (tMin %.2g): %.2f Mrays/s, %.1f%% "
                "occluded (largest-axis BVH: %.2f Mrays/s)\n", rays.size(), tMin, rps / 1e6, 100.0 * share,
                rpsLargest / 1e6);
    if (doSweep) sweep(scene, rays, tMin, std::max(3, runs / 2));

    std::printf("{\"blas_default_tris_per_s\": %.0f, \"blas_default_sah\": %.3f, \"blas_1m_tris_per_s\": %.0f, "
                "\"blas_1m_sah\": %.3f, \"blas_1m_largest_axis_tris_per_s\": %.0f, \"blas_1m_largest_axis_sah\": %.3f, "
                "\"tlas_rebuild_1000_us\": %.1f, \"occlusion_rays_per_s\": %.0f, \"occluded_share\": %.4f}\n",
                scXyz.trianglesPerSecond, scXyz.sahCost, bigXyz.trianglesPerSecond, bigXyz.sahCost,
                bigLargest.trianglesPerSecond, bigLargest.sahCost, median(rebuildUs), rps, share);
    return 0;
}
