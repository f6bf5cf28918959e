// src/transfer/transfer_cpu.cpp: the reference bake on the CPU: the estimator of transfer_types.h over the
// flattened BVH with the shared intersection code, so that it answers every ray exactly as the GPU does.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "bvh/bvh.h"
#include "core/check.h"
#include "shared/sh_basis.h"
#include "transfer/transfer.h"

namespace vkprt::transfer {

namespace {
struct Worker {
    const Inputs& in;
    const bvh::BvhScene& bvh;
    const Settings& settings;
    Result& out;
    std::vector<std::atomic<uint32_t>>& visibility;
    std::atomic<uint64_t>& rays;

    void vertex(uint32_t v) {
        const gpu::TransferVertex& tv = in.vertices[v];
        uint32_t object = glm::floatBitsToUint(tv.origin.w);
        const gpu::TransferObject& to = in.objects[object];
        const int n = settings.bands * settings.bands;
        float sum[SH_MAX_COEFFS] = {};
        uint64_t traced = 0;
        uint32_t lastHit = ~0u;
        for (uint32_t j = 0; j < settings.samples; ++j) {
            const gpu::TransferSample sample = gpu::transferSample(tv, to, glm::vec3(in.directions[j]));
            if (!(sample.c > 0.0f)) continue;
            ++traced;
            uint32_t hit = 0;
            if (bvh::occluded(bvh, glm::vec3(tv.origin), sample.d, contactBand(in), std::numeric_limits<float>::infinity(), &hit,
                              object)) {
                if (hit != lastHit) {
                    visibility[size_t(object) * in.visibilityWords + hit / 32].fetch_or(1u << (hit % 32));
                    lastHit = hit;
                }
                continue;
            }
            gpu::ShBasis y = gpu::shEvaluate(sample.s, settings.bands);
            for (int i = 0; i < n; ++i) sum[i] += sample.c * y.v[i];
        }
        const float scale = gpu::transferWeight(settings.samples);
        for (int i = 0; i < n; ++i) out.coefficients[size_t(v) * n + i] = sum[i] * scale;
        rays.fetch_add(traced, std::memory_order_relaxed);
    }
};
} // namespace

Result bakeCpu(const Inputs& in, const bvh::BvhScene& bvh, const Settings& settings, unsigned threads,
               const BakeProgressFn& progress) {
    PRT_ASSERT(in.directions.size() >= settings.samples, "the direction set is shorter than the sample count");
    auto start = std::chrono::steady_clock::now();
    Result out;
    out.bands = settings.bands;
    out.samples = settings.samples;
    out.vertexCount = uint32_t(in.vertices.size());
    out.coefficients.assign(size_t(out.vertexCount) * settings.bands * settings.bands, 0.0f);
    out.visibilityWords = in.visibilityWords;
    std::vector<std::atomic<uint32_t>> visibility(in.objects.size() * in.visibilityWords);
    std::atomic<uint64_t> rays{0}, doneVertices{0};
    std::atomic<uint32_t> next{0};
    std::atomic<bool> stop{false};
    Worker worker{in, bvh, settings, out, visibility, rays};
    if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
    std::mutex mutex;
    std::condition_variable finished;
    unsigned running = threads; // guarded by mutex
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back([&] {
            for (uint32_t v; !stop.load(std::memory_order_relaxed) && (v = next.fetch_add(64)) < out.vertexCount;) {
                const uint32_t end = std::min(v + 64, out.vertexCount);
                for (uint32_t k = v; k < end; ++k) worker.vertex(k);
                doneVertices.fetch_add(end - v, std::memory_order_relaxed);
            }
            std::lock_guard<std::mutex> lock(mutex);
            if (--running == 0) finished.notify_one();
        });
    auto now = [&] {
        return BakeProgress{doneVertices.load() * settings.samples, uint64_t(out.vertexCount) * settings.samples,
                            rays.load(), std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
    };
    if (progress) { // the callback runs here, on the caller's thread, while the workers bake
        std::unique_lock<std::mutex> lock(mutex);
        while (!finished.wait_for(lock, std::chrono::milliseconds(250), [&] { return running == 0; })) {
            lock.unlock();
            if (!stop && !progress(now())) stop = true; // then only the blocks under way finish, unreported
            lock.lock();
        }
    }
    for (std::thread& t : pool) t.join();
    out.raysTraced = rays.load();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.device = "CPU reference (" + std::to_string(threads) + " threads)";
    if (doneVertices.load() < out.vertexCount) {
        out.stopped = true;
        out.coefficients.clear();
        return out;
    }
    out.visibility.resize(visibility.size());
    for (size_t i = 0; i < visibility.size(); ++i) out.visibility[i] = visibility[i].load();
    if (progress) progress(now());
    return out;
}

} // namespace vkprt::transfer
