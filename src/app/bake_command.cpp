// src/app/bake_command.cpp: `vkprt bake`: the bake of a scene, its summary, JSON, cache and export.
#include "app/bake_progress.h"
#include "app/command_common.h"
#include "app/command_list.h"

#include <algorithm>
#include <cstdio>

#include "core/json.h"
#include "core/version.h"
#include "transfer/bake.h"

namespace vkprt::app {

const cli::Command kBakeSpec = {
    "bake", "SCENE", 1, 1, "bake every vertex's shadowed SH transfer and print a summary",
    "Builds the two-level BVH of SCENE and bakes every vertex's shadowed diffuse transfer vector\n"
    "T_i = (1/pi) integral of max(N.s,0) V(s) Y_i(s) ds with compute shaders (or the CPU reference), in the\n"
    "object's frame, with a progressive low-discrepancy direction set randomly rotated per vertex."};

namespace {
class BakeFront final : public Front {
public:
    BakeFront() {
        bakeOptions(options_, request_); // the defaults: transfer::Settings and BakeRequest
        sceneOptions(options_, load_, nullptr);
        options_.group("output");
        options_.text("--cache", "DIR", "load the bake from DIR when it matches, else bake and save it there",
                      request_.cacheDir, "no cache");
        options_.text("--export-npy", "PREFIX",
                      "write PREFIX.transfer.npy (world-space transfer) and PREFIX.positions.npy", exportNpy_);
        options_.flag("--json", "print the summary as one JSON object on the last line of stdout", json_);
        progressOptions(options_, progress_);
    }
    int run(const std::vector<std::string>& positional) override;

private:
    void printSummary(const Scene& scene, const transfer::Baked& baked) const;
    transfer::BakeRequest request_;
    LoadOptions load_;
    std::string exportNpy_;
    bool json_ = false;
    ProgressMode progress_ = ProgressMode::Auto;
};

int BakeFront::run(const std::vector<std::string>& positional) {
    applyVerbosity(device_);
    request_.scenePath = positional[0];
    request_.variant = loadVariant(load_);
    Result<Scene> scene = loadScene(positional[0], load_);
    if (!scene) return userError(scene.error());
    printWarnings(*scene);
    std::unique_ptr<vk::Context> context;
    if (!request_.cpu) {
        Result<std::unique_ptr<vk::Context>> ctx = openContext(device_);
        if (!ctx) return contextError(ctx.error());
        context = std::move(ctx.value());
    }
    Result<transfer::Baked> baked = bakeWithProgress(context.get(), *scene, request_, progress_);
    if (!baked) return bakeError(baked.error());
    if (!exportNpy_.empty())
        if (Status s = transfer::exportNpy(exportNpy_, *scene, baked->result); !s) return userError(s.error());
    printSummary(*scene, *baked);
    return context && context->validationMessageCount() != 0 ? kExitFailure : kExitOk;
}

void BakeFront::printSummary(const Scene& scene, const transfer::Baked& baked) const {
    const transfer::Result& r = baked.result;
    double samples = double(r.vertexCount) * r.samples;
    double seconds = std::max(r.seconds, 1e-9);
    std::printf("%s: %zu objects, %u vertices, %zu triangles\n", scene.path.c_str(), scene.objects.size(),
                r.vertexCount, scene.triangleCount());
    if (baked.fromCache) {
        std::printf("%s, in %.3f s\n", baked.cacheNote.c_str(), r.seconds);
    } else {
        std::printf("BVH: %.1f ms (%.2f M triangles/s)\n", baked.bvhSeconds * 1e3,
                    scene.triangleCount() / std::max(baked.bvhSeconds, 1e-9) * 1e-6);
        std::printf("bake on %s: %u samples x %d bands, %.3f s, %.2f M samples/s, %.2f M traced rays/s\n",
                    r.device.c_str(), r.samples, r.bands, r.seconds, samples / seconds * 1e-6,
                    double(r.raysTraced) / seconds * 1e-6);
        if (!baked.cacheNote.empty()) std::printf("cache: %s\n", baked.cacheNote.c_str());
    }
    if (!json_) return;
    json::Writer w;
    w.beginObject()
        .field("scene", scene.path)
        .field("objects", scene.objects.size())
        .field("vertices", r.vertexCount)
        .field("triangles", scene.triangleCount())
        .field("bands", r.bands)
        .field("samples_per_vertex", r.samples)
        .field("seed", request_.settings.seed)
        .field("rays_traced", r.raysTraced)
        .field("bvh_build_s", baked.bvhSeconds)
        .field("bake_s", r.seconds)
        .field("traced_rays_per_s", double(r.raysTraced) / seconds)
        .field("samples_per_s", samples / seconds)
        .field("device", r.device)
        .field("from_cache", baked.fromCache)
        .field("resumed", baked.resumed)
        .field("version", version())
        .field("commit", commit())
        .endObject();
    std::printf("%s\n", w.text().c_str());
}
} // namespace

std::unique_ptr<Front> makeBakeFront() { return std::make_unique<BakeFront>(); }

} // namespace vkprt::app
