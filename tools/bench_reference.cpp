// tools/bench_reference.cpp: the benchmarks' yardstick: the independent reference tracer (Embree,
// tests/reference/reference_tracer.h) tracing vkprt's estimator on a scene, and its traced rays per second. Run
// in the same session as a vkprt figure, it tells a slow machine from a slow change. Never part of vkprt itself.
//
// Usage: bench_reference SCENE [--samples N] [--bands B] [--seed S] [--threads T] [--runs R]
// Prints one line per run and, last, one JSON object with the median.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "reference/reference_tracer.h"
#include "transfer/transfer.h"

using namespace vkprt;

int main(int argc, char** argv) {
    if (argc < 2 || argv[1][0] == '-') {
        std::fprintf(stderr, "usage: bench_reference SCENE [--samples N] [--bands B] [--seed S] [--threads T] [--runs R]\n");
        return 2;
    }
    const std::string path = argv[1];
    reference::Estimator est;
    est.samples = 400;
    est.bands = 5;
    est.ambiguity = false;
    est.threads = 0;
    int runs = 3;
    for (int i = 2; i < argc; ++i) {
        auto value = [&](const char* name) -> long {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "bench_reference: %s needs a value\n", name);
                std::exit(2);
            }
            char* end = nullptr;
            long v = std::strtol(argv[++i], &end, 10);
            if (*end || v < 0 || v > 1000000) {
                std::fprintf(stderr, "bench_reference: %s: '%s' is not a count\n", name, argv[i]);
                std::exit(2);
            }
            return v;
        };
        if (!std::strcmp(argv[i], "--samples")) est.samples = uint32_t(std::max(1L, value("--samples")));
        else if (!std::strcmp(argv[i], "--bands")) est.bands = int(std::clamp(value("--bands"), 1L, 8L));
        else if (!std::strcmp(argv[i], "--seed")) est.seed = uint32_t(value("--seed"));
        else if (!std::strcmp(argv[i], "--threads")) est.threads = unsigned(value("--threads"));
        else if (!std::strcmp(argv[i], "--runs")) runs = int(std::max(1L, value("--runs")));
        else {
            std::fprintf(stderr, "bench_reference: unknown option '%s'\n", argv[i]);
            return 2;
        }
    }
    Result<Scene> scene = loadScene(path);
    if (!scene) {
        std::fprintf(stderr, "%s\n", scene.error().message.c_str());
        return 2;
    }
    transfer::Settings settings{est.samples, est.bands, est.seed, false};
    est.epsilon = transfer::prepareInputs(*scene, settings).epsilon;
    std::vector<double> rates;
    uint64_t rays = 0;
    for (int r = 0; r < runs; ++r) {
        reference::Sums sums = reference::trace(*scene, est, 0, est.samples);
        rays = sums.rays;
        rates.push_back(double(sums.rays) / sums.seconds);
        std::printf("Embree reference, %s: %llu rays in %.3f s, %.2f M rays/s\n", path.c_str(),
                    (unsigned long long)sums.rays, sums.seconds, rates.back() / 1e6);
    }
    std::sort(rates.begin(), rates.end());
    std::printf("{\"scene\": \"%s\", \"samples\": %u, \"bands\": %d, \"rays\": %llu, \"runs\": %d, "
                "\"traced_rays_per_s\": %.0f}\n",
                path.c_str(), est.samples, est.bands, (unsigned long long)rays, runs, rates[rates.size() / 2]);
    return 0;
}
