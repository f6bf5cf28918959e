// tools/bench_embree.cpp: the benchmarks' ray-tracing yardstick. Plain Embree 3 (Debian libembree-dev) traces
// vkprt's estimator on a scene as a fast CPU tracer would: one world-space scene of every object's triangles,
// built at high quality; per vertex its rotated directions (transfer::baseDirections, vertexRotation), those
// below the horizon skipped, the rest traced as one stream of occlusion rays (rtcOccluded1M) from the
// offset origin, tnear 0; the unoccluded ones add max(N.s, 0) Y_i(s) to the vertex's SH sums. No contact policy
// (an occlusion filter would cost Embree most of its speed: tests/reference does that, for correctness); the
// rays are the same, so its rays/s is what the hardware gives a well-built CPU tracer. Run in the same session
// as a vkprt figure, it tells a slow machine from a slow change. Never part of vkprt itself.
//
// Usage: bench_embree SCENE [--samples N] [--bands B] [--seed S] [--threads T] [--runs R] [--coherent]
// --coherent: every vertex uses the unrotated directions (the most coherent rays: an upper bound).
// Prints one line per run and, last, one JSON object with the median.
#include <embree3/rtcore.h>

#include <algorithm>
#include <limits>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "shared/sh_basis.h"
#include "transfer/transfer.h"

using namespace vkprt;

namespace {

struct Options {
    uint32_t samples = 400;
    int bands = 5;
    uint32_t seed = 1;
    unsigned threads = 0;
    int runs = 3;
    bool coherent = false;
};

} // namespace

int main(int argc, char** argv) {
    const char* usage = "usage: bench_embree SCENE [--samples N] [--bands B] [--seed S] [--threads T] [--runs R] [--coherent]\n";
    if (argc < 2 || argv[1][0] == '-') {
        std::fputs(usage, stderr);
        return 2;
    }
    const std::string path = argv[1];
    Options opt;
    for (int i = 2; i < argc; ++i) {
        auto value = [&](const char* name) -> long {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "bench_embree: %s needs a value\n", name);
                std::exit(2);
            }
            char* end = nullptr;
            long v = std::strtol(argv[++i], &end, 10);
            if (*end || v < 0 || v > 1000000) {
                std::fprintf(stderr, "bench_embree: %s: '%s' is not a count\n", name, argv[i]);
                std::exit(2);
            }
            return v;
        };
        if (!std::strcmp(argv[i], "--samples")) opt.samples = uint32_t(std::max(1L, value("--samples")));
        else if (!std::strcmp(argv[i], "--bands")) opt.bands = int(std::clamp(value("--bands"), 1L, 8L));
        else if (!std::strcmp(argv[i], "--seed")) opt.seed = uint32_t(value("--seed"));
        else if (!std::strcmp(argv[i], "--threads")) opt.threads = unsigned(value("--threads"));
        else if (!std::strcmp(argv[i], "--runs")) opt.runs = int(std::max(1L, value("--runs")));
        else if (!std::strcmp(argv[i], "--coherent")) opt.coherent = true;
        else {
            std::fprintf(stderr, "bench_embree: unknown option '%s'\n%s", argv[i], usage);
            return 2;
        }
    }
    Result<Scene> scene = loadScene(path);
    if (!scene) {
        std::fprintf(stderr, "%s\n", scene.error().message.c_str());
        return 2;
    }
    const unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
    transfer::Settings settings{opt.samples, opt.bands, opt.seed, false};
    const transfer::Inputs in = transfer::prepareInputs(*scene, settings);

    std::string config = "threads=" + std::to_string(threads);
    RTCDevice device = rtcNewDevice(config.c_str());
    RTCScene rs = rtcNewScene(device);
    rtcSetSceneBuildQuality(rs, RTC_BUILD_QUALITY_HIGH);
    for (const Object& o : scene->objects) {
        const Mesh& mesh = scene->meshes[o.mesh];
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.positions.size()));
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            glm::vec3 p = glm::vec3(o.worldFromObject * glm::vec4(mesh.positions[v], 1.0f));
            vb[3 * v] = p.x, vb[3 * v + 1] = p.y, vb[3 * v + 2] = p.z;
        }
        auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), mesh.triangleCount()));
        std::copy(mesh.indices.begin(), mesh.indices.end(), ib);
        rtcCommitGeometry(g);
        rtcAttachGeometry(rs, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(rs);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) {
        std::fprintf(stderr, "bench_embree: %s: Embree could not build the scene\n", path.c_str());
        return 1;
    }

    const int coeffs = opt.bands * opt.bands;
    const uint32_t vertexCount = uint32_t(in.vertices.size());
    std::vector<double> rates;
    uint64_t rays = 0;
    double checksum = 0.0;
    for (int run = 0; run < opt.runs; ++run) {
        std::atomic<uint32_t> next{0};
        std::vector<uint64_t> traced(threads, 0);
        std::vector<double> sums(threads, 0.0);
        auto work = [&](unsigned t) {
            std::vector<RTCRay> batch(opt.samples);
            std::vector<glm::vec3> dirs(opt.samples);
            std::vector<float> cosines(opt.samples);
            std::vector<float> acc(static_cast<size_t>(coeffs));
            RTCIntersectContext context;
            for (uint32_t v; (v = next.fetch_add(16)) < vertexCount;) {
                for (uint32_t w = v; w < std::min(v + 16u, vertexCount); ++w) {
                    const gpu::TransferVertex& tv = in.vertices[w];
                    const gpu::TransferObject& to = in.objects[glm::floatBitsToUint(tv.origin.w)];
                    glm::mat3 worldFromFrame = glm::transpose(
                        glm::mat3(glm::vec3(to.worldFromFrame0), glm::vec3(to.worldFromFrame1), glm::vec3(to.worldFromFrame2)));
                    uint32_t n = 0;
                    for (uint32_t j = 0; j < opt.samples; ++j) {
                        glm::vec3 b(in.directions[j]);
                        glm::vec3 s = opt.coherent ? b : gpu::rotateByQuaternion(tv.rotation, b);
                        float c = glm::dot(glm::vec3(tv.normal), s);
                        if (c <= 0.0f) continue;
                        glm::vec3 d = worldFromFrame * s;
                        RTCRay& r = batch[n];
                        r.org_x = tv.origin.x, r.org_y = tv.origin.y, r.org_z = tv.origin.z;
                        r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
                        r.tnear = 0.0f, r.tfar = std::numeric_limits<float>::infinity();
                        r.time = 0.0f, r.mask = 0xFFFFFFFFu, r.id = j, r.flags = 0;
                        dirs[n] = s;
                        cosines[n] = c;
                        ++n;
                    }
                    rtcInitIntersectContext(&context);
                    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                    rtcOccluded1M(rs, &context, batch.data(), n, sizeof(RTCRay));
                    std::fill(acc.begin(), acc.end(), 0.0f);
                    for (uint32_t k = 0; k < n; ++k) {
                        if (batch[k].tfar < 0.0f) continue; // occluded
                        gpu::ShBasis y = gpu::shEvaluate(dirs[k], opt.bands);
                        for (int i = 0; i < coeffs; ++i) acc[size_t(i)] += cosines[k] * y.v[i];
                    }
                    traced[t] += n;
                    sums[t] += acc[0];
                }
            }
        };
        auto start = std::chrono::steady_clock::now();
        std::vector<std::thread> pool;
        for (unsigned t = 0; t < threads; ++t) pool.emplace_back(work, t);
        for (auto& th : pool) th.join();
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        rays = 0;
        checksum = 0.0;
        for (unsigned t = 0; t < threads; ++t) rays += traced[t], checksum += sums[t];
        rates.push_back(double(rays) / seconds);
        std::printf("Embree 3 (%u threads%s), %s: %llu rays in %.3f s, %.2f M rays/s\n", threads,
                    opt.coherent ? ", unrotated directions" : "", path.c_str(), (unsigned long long)rays, seconds,
                    rates.back() / 1e6);
    }
    rtcReleaseScene(rs);
    rtcReleaseDevice(device);
    std::sort(rates.begin(), rates.end());
    std::printf("{\"scene\": \"%s\", \"samples\": %u, \"bands\": %d, \"threads\": %u, \"coherent\": %s, \"rays\": %llu, "
                "\"runs\": %d, \"mean_dc\": %.6g, \"traced_rays_per_s\": %.0f}\n",
                path.c_str(), opt.samples, opt.bands, threads, opt.coherent ? "true" : "false",
                (unsigned long long)rays, opt.runs, checksum * 4.0 / opt.samples / std::max(1u, vertexCount),
                rates[rates.size() / 2]);
    return 0;
}
