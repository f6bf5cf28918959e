// src/transfer/bake.h: a whole-scene bake as the CLI and the renderer ask for it: the BVH, the cache (load
// it when it matches, write it after baking), the bake itself on the device or the CPU reference, and the
// world-space export. The viewer's progressive update drives TransferPass batch by batch instead.
#pragma once

#include <memory>
#include <string>

#include "bvh/bvh.h"
#include "core/error.h"
#include "transfer/transfer.h"
#include "transfer/transfer_pass.h"

namespace vkprt::transfer {

struct BakeRequest {
    Settings settings;
    std::string scenePath;     // names the cache file
    std::string variant;       // loadVariant of how the scene was loaded: added to the cache file's name
    std::string cacheDir;      // empty: no cache
    bool cpu = false;          // the CPU reference instead of the device
    uint32_t batchVertices = 4096;
    double chunkSeconds = 1.0; // device time per submit (TransferPass::BakeOptions)
    uint32_t maxChunkJobs = 0; // 0: no cap on the jobs per submit (tests set small caps)
    BakeProgressFn progress;   // as the bake goes on (not when the cache is loaded); false stops it
};

struct Baked {
    Result result;
    bvh::BvhScene bvh;
    double bvhSeconds = 0.0;
    std::string cacheFile;      // empty without a cache
    std::string cacheNote;      // what happened to the cache, one line ("loaded", "written", "stale: ...")
    bool fromCache = false;
    bool resumed = false;       // the bake went on from a partial bake (a stopped one) beside the cache file
    std::unique_ptr<TransferPass> pass; // set when baked on the device: its shownTransfer() is ready to shade
};

// `ctx` may be null only with request.cpu. A cache that is stale or corrupt is reported (cacheNote, and a
// warning) and rebuilt; one that cannot be written is a warning too. A bake that request.progress stopped is an
// Error ("SCENE: bake interrupted at 42% ...") and writes nothing: a cache file already there stays as it was.
vkprt::Result<Baked> bakeScene(vk::Context* ctx, const Scene& scene, const BakeRequest& request);

// The shown-transfer layout (coefficientStride per vertex, fp32 or fp16) filled from a Result, for shading a
// cached or CPU bake.
vk::Buffer uploadShownTransfer(vk::Context& ctx, const Result& result, bool halfPrecision,
                               VkBufferUsageFlags extraUsage = 0);

// World-space export: PREFIX.transfer.npy (float32, vertices x bands^2, each vertex's transfer rotated into
// world space, so that sum L_i T_i with world lighting is its shaded value) and PREFIX.positions.npy
// (float32, vertices x 6: world position, world unit normal), vertices in the bake's global order.
Status exportNpy(const std::string& prefix, const Scene& scene, const Result& result);

} // namespace vkprt::transfer
