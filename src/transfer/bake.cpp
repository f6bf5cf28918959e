// src/transfer/bake.cpp: BVH, cache, bake and export for one scene.
#include "transfer/bake.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <glm/gtc/packing.hpp>

#include "core/check.h"
#include "core/log.h"
#include "core/npy.h"
#include "math/sh_rotation.h"
#include "transfer/cache.h"

namespace vkprt::transfer {

namespace {
std::string millions(uint64_t n) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f M", double(n) * 1e-6);
    return text;
}

// The one line a stopped bake reports (`partial`: what became of its finished part, "" without a cache).
Error interrupted(const BakeRequest& request, const std::string& cacheFile, const BakeProgress& last,
                  const std::string& partial) {
    const double share = last.totalVertexSamples ? double(last.doneVertexSamples) / double(last.totalVertexSamples) : 0.0;
    char percent[16];
    std::snprintf(percent, sizeof percent, "%d%%", int(share * 100.0));
    return Error{request.scenePath + ": bake interrupted at " + percent + " (" + millions(last.doneVertexSamples) +
                 " of " + millions(last.totalVertexSamples) + " vertex samples)" +
                 (cacheFile.empty() ? "" : "; the cache was not written") + partial};
}
} // namespace

vkprt::Result<Baked> bakeScene(vk::Context* ctx, const Scene& scene, const BakeRequest& request) {
    PRT_ASSERT(ctx || request.cpu, "a device bake needs a Vulkan context");
    Baked out;
    uint64_t key = 0;
    if (!request.cacheDir.empty()) {
        CacheLookup found = lookUpCache(request.cacheDir, scene, request.scenePath, request.settings, request.variant);
        key = found.key;
        out.cacheFile = found.file;
        CacheLoad& load = found.load;
        switch (load.state) {
        case CacheState::Loaded:
            out.result = std::move(load.result);
            out.fromCache = true;
            out.cacheNote = "loaded " + out.cacheFile + " (baked by " + load.writer + " on " + load.device + ")";
            return out;
        case CacheState::Missing: out.cacheNote = "no cache yet"; break;
        case CacheState::Stale:
        case CacheState::Corrupt:
            log::warning(load.message);
            out.cacheNote = load.message;
            break;
        }
    }

    auto t0 = std::chrono::steady_clock::now();
    out.bvh = bvh::buildBvh(scene);
    out.bvhSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Inputs inputs = prepareInputs(scene, request.settings);
    BakeProgress last;
    BakeProgressFn progress;
    if (request.progress)
        progress = [&](const BakeProgress& p) {
            last = p;
            return request.progress(p);
        };
    if (request.cpu) {
        out.result = bakeCpu(inputs, out.bvh, request.settings, 0, progress);
    } else {
        // No per-sample bits (nothing here updates): any sample count fits the device's buffer range.
        out.pass = std::make_unique<TransferPass>(*ctx, out.bvh, inputs, request.settings, TransferPass::SampleBits::None);
        TransferPass::BakeOptions options{.batchVertices = request.batchVertices, .chunkSeconds = request.chunkSeconds,
                                          .maxChunkJobs = request.maxChunkJobs, .progress = progress};
        // With a cache: a partial bake beside it (one that Ctrl-C stopped) is resumed, and a stopped bake leaves one.
        const std::string partial = out.cacheFile.empty() ? "" : partialBakePath(out.cacheFile);
        const uint32_t vertices = uint32_t(scene.vertexCount()), objects = uint32_t(scene.objects.size());
        const BakeStateShape shape = out.pass->bakeStateShape();
        PartialLoad resume;
        BakeState stopped;
        if (!partial.empty()) {
            resume = loadPartialBake(partial, key, request.settings, vertices, objects, shape);
            if (resume.state == CacheState::Loaded) {
                options.resume = &resume.bake;
                log::info(resume.message);
                const double total = double(vertices) * request.settings.samples;
                out.cacheNote += "; resumed " + partial + " (stopped at " +
                                 std::to_string(int(100.0 * double(resume.bake.doneVertexSamples) / total)) + "%)";
            } else if (!resume.message.empty()) {
                log::warning(resume.message);
            }
            options.stoppedState = &stopped;
        }
        out.result = out.pass->bake(options);
        if (out.result.stopped) {
            std::string kept;
            if (!partial.empty()) {
                Status saved = savePartialBake(partial, key, request.settings, vertices, objects, shape, stopped,
                                               request.scenePath);
                kept = saved ? "; its finished part is in " + partial + ", where the next bake resumes"
                             : "; its finished part was not kept (" + saved.error().message + ")";
            }
            return interrupted(request, out.cacheFile, last, kept);
        }
        out.resumed = options.resume != nullptr;
    }
    if (out.result.stopped) return interrupted(request, out.cacheFile, last, "");
    if (!out.cacheFile.empty()) {
        // A cache that cannot be written costs the next run a bake, nothing more: a warning, not a failure.
        Status s = saveCache(out.cacheFile, key, request.settings, out.result, request.scenePath);
        if (!s) log::warning(s.error().message);
        if (s) { // the partial bake, resumed or stale, is of no more use
            std::error_code ec;
            std::filesystem::remove(partialBakePath(out.cacheFile), ec);
        }
        out.cacheNote += (out.cacheNote.empty() ? "" : "; ") + (s ? "wrote " + out.cacheFile : s.error().message);
    }
    return out;
}

vk::Buffer uploadShownTransfer(vk::Context& ctx, const Result& result, bool halfPrecision,
                               VkBufferUsageFlags extraUsage) {
    const uint32_t n = uint32_t(result.bands * result.bands), stride = coefficientStride(result.bands);
    const size_t bytes = size_t(result.vertexCount) * stride * (halfPrecision ? 2 : 4);
    const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                     VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT | // renderer.h's TransferView
                                     extraUsage;
    return vk::uploadBuffer(ctx, bytes, usage,
                            "shown transfer", [&](void* mapped) {
                                std::memset(mapped, 0, bytes);
                                for (uint32_t v = 0; v < result.vertexCount; ++v)
                                    for (uint32_t i = 0; i < n; ++i) {
                                        float value = result.coefficients[size_t(v) * n + i];
                                        size_t at = size_t(v) * stride + i;
                                        if (halfPrecision)
                                            static_cast<uint16_t*>(mapped)[at] = glm::packHalf1x16(value);
                                        else
                                            static_cast<float*>(mapped)[at] = value;
                                    }
                            });
}

Status exportNpy(const std::string& prefix, const Scene& scene, const Result& result) {
    const int n = result.bands * result.bands;
    std::vector<float> transferWorld(size_t(result.vertexCount) * n), positions(size_t(result.vertexCount) * 6);
    uint32_t v = 0;
    for (const Object& o : scene.objects) {
        const Mesh& mesh = scene.meshes[o.mesh];
        // T_world(w) = T_frame(R^-1 w): the rotation rule of sh_rotation.h with R = worldFromFrame.
        sh::ShRotation toWorld = sh::ShRotation::fromMatrix(frameRotation(o.worldFromObject), result.bands);
        glm::mat3 normalWorld = normalWorldFromObject(o.worldFromObject);
        for (size_t k = 0; k < mesh.positions.size(); ++k, ++v) {
            toWorld.apply(result.vertex(v), &transferWorld[size_t(v) * n]);
            glm::vec3 p = glm::vec3(o.worldFromObject * glm::vec4(mesh.positions[k], 1.0f));
            glm::vec3 nw = glm::normalize(normalWorld * mesh.normals[k]);
            float* row = &positions[size_t(v) * 6];
            row[0] = p.x, row[1] = p.y, row[2] = p.z, row[3] = nw.x, row[4] = nw.y, row[5] = nw.z;
        }
    }
    PRT_ASSERT(v == result.vertexCount, "the export walks the bake's vertices");
    if (Status s = writeNpyFloat32(prefix + ".transfer.npy", transferWorld.data(), {result.vertexCount, uint64_t(n)}); !s)
        return s;
    return writeNpyFloat32(prefix + ".positions.npy", positions.data(), {result.vertexCount, 6});
}

} // namespace vkprt::transfer
