// tools/bench_sh.cpp: the SH core's speed targets, as medians over repeated runs on this machine:
//  - projection of a 2048x1024 lat-long probe to 5 and 8 bands: device dispatch time (timestamps), device
//    end-to-end time (upload, dispatch, readback) and the CPU path;
//  - rotation of RGB lighting into 1,000 objects' spaces, 25 and 64 coefficients: the per-frame fast path
//    (rotateRgbMany) and building + applying the exact matrices (ShRotation).
// Usage: bench_sh [--device INDEX|NAME] [--probe FILE] [--runs N]. The last line of stdout is one JSON object.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "app/commands.h"
#include "core/paths.h"
#include "math/sh_projection.h"
#include "scene/probe_projection.h"
#include "math/sh_rotation.h"
#include "render/sh_project_pass.h"

using namespace vkprt;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double millisecondsOf(const std::function<void()>& f) {
    auto t0 = Clock::now();
    f();
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The probe upsampled to 2048x1024 by nearest texel (the content does not change the cost).
Probe upsample(const Probe& p) {
    Probe out = makeConstantProbe(glm::vec3(0.0f), 2048, 1024);
    for (uint32_t y = 0; y < out.height; ++y)
        for (uint32_t x = 0; x < out.width; ++x) {
            glm::vec3 v = p.texel(x * p.width / out.width, y * p.height / out.height);
            for (int k = 0; k < 3; ++k) out.rgb[3 * (size_t(y) * out.width + x) + k] = v[k];
        }
    return out;
}

std::vector<glm::mat3> randomRotations(size_t count) {
    std::mt19937 rng(1);
    std::normal_distribution<float> n;
    std::vector<glm::mat3> out;
    for (size_t i = 0; i < count; ++i)
        out.push_back(glm::mat3_cast(glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)))));
    return out;
}

} // namespace

int main(int argc, char** argv) {
    std::string device, probePath;
    int runs = 11;
    for (int i = 1; i + 1 < argc; i += 2) {
        std::string a = argv[i];
        if (a == "--device") device = argv[i + 1];
        else if (a == "--probe") probePath = argv[i + 1];
        else if (a == "--runs") runs = std::max(1, std::atoi(argv[i + 1]));
        else { std::fprintf(stderr, "bench_sh: unknown option %s\n", a.c_str()); return 2; }
    }
    if (probePath.empty()) {
        Result<std::string> bundled = paths::resolveDataPath(paths::kDefaultProbe);
        if (!bundled) { std::fprintf(stderr, "bench_sh: %s\n", bundled.error().message.c_str()); return 2; }
        probePath = *bundled;
    }
    Result<Probe> loaded = loadProbe(probePath);
    if (!loaded) { std::fprintf(stderr, "bench_sh: %s\n", loaded.error().message.c_str()); return 2; }
    Probe probe = upsample(*loaded);
    vk::ContextOptions options;
    options.deviceSelector = device;
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create(options);
    if (!ctx) { std::fprintf(stderr, "bench_sh: %s\n", ctx.error().message.c_str()); return 2; }
    ShProjectPass pass(**ctx);
    std::printf("device: %s (%s)\n", (*ctx)->deviceInfo().name.c_str(), (*ctx)->deviceInfo().driver.c_str());
    std::printf("probe: %s upsampled to 2048x1024; medians of %d runs\n", probePath.c_str(), runs);

    std::string json = "{\"device\": \"" + (*ctx)->deviceInfo().name + "\"";
    for (int bands : {5, 8}) {
        std::vector<double> gpu, endToEnd, cpu;
        pass.project(probe, bands); // warm-up: pipelines, tables
        for (int r = 0; r < runs; ++r) {
            endToEnd.push_back(millisecondsOf([&] { pass.project(probe, bands); }));
            pass.projectUploaded(bands);
            gpu.push_back(pass.lastGpuMilliseconds());
        }
        for (int r = 0; r < std::max(3, runs / 3); ++r)
            cpu.push_back(millisecondsOf([&] { sh::projectProbe(probe, bands); }));
        std::printf("projection 2048x1024, %d bands: device dispatches %.2f ms, device with upload and readback "
                    "%.2f ms, CPU %.1f ms\n", bands, median(gpu), median(endToEnd), median(cpu));
        std::string b = std::to_string(bands);
        json += ", \"project_" + b + "_gpu_ms\": " + std::to_string(median(gpu)) + ", \"project_" + b +
                "_gpu_end_to_end_ms\": " + std::to_string(median(endToEnd)) + ", \"project_" + b +
                "_cpu_ms\": " + std::to_string(median(cpu));
    }

    std::vector<glm::mat3> rotations = randomRotations(1000);
    for (int bands : {5, 8}) {
        int n = bands * bands;
        std::vector<glm::vec3> in(n, glm::vec3(1.0f)), out(rotations.size() * n);
        std::vector<double> fast, matrix;
        for (int r = 0; r < std::max(21, runs); ++r) {
            fast.push_back(millisecondsOf([&] { sh::rotateRgbMany(rotations, bands, in.data(), out.data()); }));
            matrix.push_back(millisecondsOf([&] {
                for (size_t k = 0; k < rotations.size(); ++k)
                    sh::ShRotation::fromMatrix(rotations[k], bands).applyRgb(in.data(), &out[k * n]);
            }));
        }
        std::printf("rotation, 1000 objects x RGB x %d coefficients: fast path %.3f ms, exact matrices %.3f ms (one core)\n",
                    n, median(fast), median(matrix));
        std::string c = std::to_string(n);
        json += ", \"rotate_1000x" + c + "_fast_ms\": " + std::to_string(median(fast)) + ", \"rotate_1000x" + c +
                "_matrix_ms\": " + std::to_string(median(matrix));
    }
    std::printf("%s}\n", json.c_str());
    return 0;
}
