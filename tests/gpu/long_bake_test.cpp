// tests/gpu/long_bake_test.cpp: offline bakes in chunks (TransferPass::bake, transfer::bakeScene): however the
// work is cut into submits the result is the same bit for bit; the progress callback sees every chunk; a chunked
// bake outlasts the Context's per-wait timeout; lavapipe's loop-budget restart still ends in the same result;
// and a stopped bake writes no cache, leaving the one already there as it was.
#include "gpu_fixture.h"
#include "scene_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <glm/gtc/matrix_transform.hpp>
#include <unistd.h>

#include "transfer/bake.h"
#include "transfer/cache.h"
#include "transfer/transfer_pass.h"

using namespace vkprt;
using vkprt::test::GpuTest;

namespace {
using test::loadDefault;

// Bit for bit: the same coefficients, rays and visibility sets.
void expectIdentical(const transfer::Result& a, const transfer::Result& b) {
    ASSERT_EQ(a.coefficients.size(), b.coefficients.size());
    EXPECT_EQ(std::memcmp(a.coefficients.data(), b.coefficients.data(), a.coefficients.size() * sizeof(float)), 0)
        << "the coefficients differ";
    EXPECT_EQ(a.raysTraced, b.raysTraced);
    EXPECT_EQ(a.visibility, b.visibility);
}

// The calls a progress callback saw.
struct ProgressLog {
    std::vector<transfer::BakeProgress> calls;
    transfer::BakeProgressFn callback() {
        return [this](const transfer::BakeProgress& p) {
            calls.push_back(p);
            return true;
        };
    }
};

// The 64-vertex jobs of a scene's bake (jobs never span objects).
uint64_t jobCount(const Scene& scene) {
    uint64_t jobs = 0;
    for (const Object& o : scene.objects) jobs += (scene.meshes[o.mesh].positions.size() + 63) / 64;
    return jobs;
}

std::string fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
} // namespace

// One submit against chunks of 5 jobs (a chunk ends inside a dispatch's job group and inside a sample range):
// bit for bit the same; the callback is called once a chunk with growing counts that end at the total; and with
// the Context's per-wait timeout at a quarter of the one-submit bake, the chunked bake still completes.
TEST_F(GpuTest, ChunkedBakeEqualsOneSubmitAndOutlastsTheWaitTimeout) {
    const Scene scene = loadDefault();
    const transfer::Settings settings{1024, 5, 3, false};
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass pass(context(), bvh, inputs, settings);
    TransferPass::BakeOptions whole;
    whole.chunkSeconds = std::numeric_limits<double>::infinity();
    ProgressLog wholeLog;
    whole.progress = wholeLog.callback();
    const transfer::Result once = pass.bake(whole);
    ASSERT_FALSE(once.loopBudgetExceeded);
    EXPECT_EQ(wholeLog.calls.size(), 1u) << "an infinite chunk target: one submit";

    const uint64_t ranges = (settings.samples + pass.samplesPerDispatch() - 1) / pass.samplesPerDispatch();
    const uint64_t items = ranges * jobCount(scene), chunkJobs = 5;
    const uint64_t savedTimeout = context().waitTimeoutNs;
    const double timeoutSeconds = std::max(once.seconds / 4.0, 0.05);
    context().waitTimeoutNs = uint64_t(timeoutSeconds * 1e9);
    TransferPass::BakeOptions chunked;
    chunked.maxChunkJobs = uint32_t(chunkJobs);
    ProgressLog log;
    chunked.progress = log.callback();
    const transfer::Result pieces = pass.bake(chunked);
    context().waitTimeoutNs = savedTimeout;

    ASSERT_FALSE(pieces.stopped);
    expectIdentical(pieces, once);
    ASSERT_GE(log.calls.size(), (items + chunkJobs - 1) / chunkJobs) << "one call a chunk";
    const uint64_t total = uint64_t(pieces.vertexCount) * settings.samples;
    for (size_t i = 0; i < log.calls.size(); ++i) {
        EXPECT_EQ(log.calls[i].totalVertexSamples, total);
        const uint64_t before = i ? log.calls[i - 1].doneVertexSamples : 0;
        EXPECT_GT(log.calls[i].doneVertexSamples, before) << "call " << i;
        EXPECT_LE(log.calls[i].doneVertexSamples - before, chunkJobs * 64 * pass.samplesPerDispatch()) << "call " << i;
        if (i == 0) continue;
        EXPECT_GE(log.calls[i].raysTraced, log.calls[i - 1].raysTraced) << "call " << i;
        EXPECT_GE(log.calls[i].seconds, log.calls[i - 1].seconds) << "call " << i;
    }
    EXPECT_EQ(log.calls.back().doneVertexSamples, total);
    EXPECT_EQ(log.calls.back().raysTraced, pieces.raysTraced);
    std::printf("one submit: %.3f s; %zu chunks of %llu jobs with a %.3f s wait timeout: %.3f s\n", once.seconds,
                log.calls.size(), (unsigned long long)chunkJobs, timeoutSeconds, pieces.seconds);
    if (timeoutSeconds < once.seconds) // not on a device fast enough that 50 ms holds the whole bake
        EXPECT_GT(pieces.seconds, timeoutSeconds) << "the chunked bake ran longer than any one wait may";

    // Chunks sized by time (the default target) give the same bits too.
    const transfer::Result timed = pass.bake(TransferPass::BakeOptions{});
    expectIdentical(timed, once);
}

// On lavapipe 16,384 samples in one dispatch overrun the shader's loop budget (2,048 fit, on every 40th vertex of
// the default scene): the chunked bake finds out after a chunk, halves the samples per dispatch and starts again
// (the progress count starting over) until they fit, and ends with the bits of a one-submit bake at the final
// samples per dispatch. Elsewhere nothing overruns and the two bakes are simply equal.
TEST_F(GpuTest, LoopBudgetRestartEndsInTheSameResult) {
    const Scene scene = loadDefault();
    const transfer::Settings settings{16384, 3, 5, false};
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    const transfer::Inputs inputs = test::subset(transfer::prepareInputs(scene, settings), 40);
    TransferPass restarting(context(), bvh, inputs, settings);
    restarting.setSamplesPerDispatch(settings.samples);
    TransferPass::BakeOptions chunked;
    chunked.maxChunkJobs = 16;
    ProgressLog log;
    chunked.progress = log.callback();
    const transfer::Result r = restarting.bake(chunked);
    ASSERT_FALSE(r.loopBudgetExceeded);
    const uint32_t fitted = restarting.samplesPerDispatch();
    std::printf("samples per dispatch: %u -> %u\n", settings.samples, fitted);

    TransferPass reference(context(), bvh, inputs, settings);
    reference.setSamplesPerDispatch(fitted);
    TransferPass::BakeOptions whole;
    whole.chunkSeconds = std::numeric_limits<double>::infinity();
    expectIdentical(r, reference.bake(whole));
    // Each pass's counts grow; a restart starts them over (when the failed pass had got past its first chunk).
    size_t restarts = 0;
    for (size_t i = 1; i < log.calls.size(); ++i)
        restarts += log.calls[i].doneVertexSamples <= log.calls[i - 1].doneVertexSamples;
    EXPECT_LE(restarts, size_t(std::log2(settings.samples / fitted) + 0.5));
    EXPECT_EQ(log.calls.back().doneVertexSamples, uint64_t(r.vertexCount) * settings.samples);
    if (context().deviceInfo().name.find("llvmpipe") != std::string::npos)
        EXPECT_LT(fitted, settings.samples) << "lavapipe's loop budget should not hold 16,384 samples";
}

// A bake that its progress callback stops after two chunks is an Error naming the interruption; it writes no
// cache, so the cache of the scene before the edit stays byte for byte as it was, with no temporary file beside
// it (only the partial bake), and still loads for that scene.
TEST_F(GpuTest, StoppedBakeLeavesTheCacheAsItWas) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("vkprt_stopped_bake_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    Scene scene = loadDefault();
    transfer::BakeRequest request;
    request.settings = {256, 3, 1, false};
    request.scenePath = scene.path;
    request.cacheDir = dir.string();
    Result<transfer::Baked> first = transfer::bakeScene(&context(), scene, request);
    ASSERT_TRUE(first) << first.error().message;
    const std::string cacheFile = first->cacheFile, before = fileBytes(cacheFile);
    ASSERT_FALSE(before.empty());

    Scene moved = scene; // the same file name, a stale key: a bake would rewrite the same cache file
    glm::mat4& sphere = moved.objects[test::objectNamed(moved, "Sphere")].worldFromObject;
    sphere = glm::translate(glm::mat4(1.0f), {0.1f, 0.0f, 0.0f}) * sphere;
    int calls = 0;
    request.maxChunkJobs = 8;
    request.progress = [&](const transfer::BakeProgress& p) {
        EXPECT_LT(p.doneVertexSamples, p.totalVertexSamples) << "the bake went on after it was stopped";
        return ++calls < 2;
    };
    Result<transfer::Baked> stopped = transfer::bakeScene(&context(), moved, request);
    ASSERT_FALSE(stopped) << "the bake was not stopped";
    EXPECT_NE(stopped.error().message.find("bake interrupted at "), std::string::npos) << stopped.error().message;
    EXPECT_NE(stopped.error().message.find("the cache was not written"), std::string::npos) << stopped.error().message;
    EXPECT_EQ(calls, 2);
    EXPECT_EQ(fileBytes(cacheFile), before) << "the stopped bake changed the cache";
    // beside it only the stopped bake's finished part (for the next bake of the edited scene to resume)
    EXPECT_TRUE(std::filesystem::exists(transfer::partialBakePath(cacheFile)));
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 2)
        << "files other than the cache and the partial bake were left in its folder";

    request.progress = nullptr;
    Result<transfer::Baked> again = transfer::bakeScene(&context(), scene, request);
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_TRUE(again->fromCache) << again->cacheNote;
    std::filesystem::remove_all(dir);
}

// A bake stopped between chunks and resumed from its state (in a new pass, as a new process would) ends with
// the uninterrupted bake's bits, stopped inside the first sample range or a later one; its progress goes on
// from where it stopped.
TEST_F(GpuTest, StoppedBakeResumesToTheUninterruptedResult) {
    const Scene scene = loadDefault();
    const transfer::Settings settings{768, 4, 5, false};
    const bvh::BvhScene bvh = bvh::buildBvh(scene);
    const transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass whole(context(), bvh, inputs, settings, TransferPass::SampleBits::None);
    TransferPass::BakeOptions chunked;
    chunked.chunkSeconds = std::numeric_limits<double>::infinity(); // chunks of exactly 40 jobs, whatever the speed
    chunked.maxChunkJobs = 40;
    const transfer::Result once = whole.bake(chunked);
    const uint64_t total = uint64_t(once.vertexCount) * settings.samples;
    const uint64_t ranges = (settings.samples + whole.samplesPerDispatch() - 1) / whole.samplesPerDispatch();
    const int chunks = int(ranges * whole.bakeStateShape().jobCount / 40); // whole chunks of 40 jobs
    ASSERT_GE(chunks, 3);
    for (int stopAfter : {2, chunks - 1}) { // in the first sample range, and in the last (lavapipe: the third)
        TransferPass first(context(), bvh, inputs, settings, TransferPass::SampleBits::None);
        transfer::BakeState state;
        TransferPass::BakeOptions stopping = chunked;
        int calls = 0;
        stopping.progress = [&](const transfer::BakeProgress&) { return ++calls < stopAfter; };
        stopping.stoppedState = &state;
        const transfer::Result stopped = first.bake(stopping);
        ASSERT_TRUE(stopped.stopped);
        EXPECT_EQ(state.nextItem, uint64_t(stopAfter) * 40);
        EXPECT_EQ(state.samplesPerDispatch, first.samplesPerDispatch());
        EXPECT_GT(state.doneVertexSamples, 0u);
        EXPECT_LT(state.doneVertexSamples, total);
        EXPECT_GT(state.seconds, 0.0);
        const transfer::BakeStateShape shape = first.bakeStateShape();
        EXPECT_EQ(state.sums.size(), shape.sumWords);
        EXPECT_EQ(state.outputs.size(), shape.outputWords);

        TransferPass second(context(), bvh, inputs, settings, TransferPass::SampleBits::None);
        TransferPass::BakeOptions resuming = chunked;
        resuming.resume = &state;
        std::vector<transfer::BakeProgress> calls2;
        resuming.progress = [&](const transfer::BakeProgress& p) {
            calls2.push_back(p);
            return true;
        };
        const transfer::Result resumed = second.bake(resuming);
        ASSERT_FALSE(resumed.stopped);
        expectIdentical(resumed, once);
        ASSERT_FALSE(calls2.empty());
        EXPECT_GT(calls2.front().doneVertexSamples, state.doneVertexSamples) << "the progress went on from the stop";
        EXPECT_GE(calls2.front().seconds, state.seconds);
        EXPECT_EQ(calls2.back().doneVertexSamples, total);
        EXPECT_GE(resumed.seconds, state.seconds);
    }
}

// With a cache folder: a stopped bake writes its finished part beside the cache file (which stays as it was), the
// next bake of the same scene and settings resumes it and writes the cache of the uninterrupted bake, and removes
// the partial file; a partial bake of other settings is reported stale and baked over.
TEST_F(GpuTest, BakeSceneResumesAStoppedBakeFromItsPartialFile) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("vkprt_resume_bake_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    const Scene scene = loadDefault();
    transfer::BakeRequest request;
    request.settings = {512, 3, 4, false};
    request.scenePath = scene.path;
    request.maxChunkJobs = 16;
    Result<transfer::Baked> plain = transfer::bakeScene(&context(), scene, request); // no cache: the reference
    ASSERT_TRUE(plain) << plain.error().message;

    request.cacheDir = dir.string();
    int calls = 0;
    request.progress = [&](const transfer::BakeProgress&) { return ++calls < 5; };
    Result<transfer::Baked> stopped = transfer::bakeScene(&context(), scene, request);
    ASSERT_FALSE(stopped);
    const std::string cacheFile = transfer::cachePath(dir.string(), scene.path, request.settings);
    const std::string partial = transfer::partialBakePath(cacheFile);
    EXPECT_NE(stopped.error().message.find("its finished part is in " + partial + ", where the next bake resumes"),
              std::string::npos)
        << stopped.error().message;
    EXPECT_FALSE(std::filesystem::exists(cacheFile));
    ASSERT_TRUE(std::filesystem::exists(partial));
    const transfer::CacheFileInfo info = transfer::inspectPartialBake(partial);
    EXPECT_EQ(info.kind, transfer::CacheFileKind::Sound) << info.problem;
    EXPECT_TRUE(info.partial);
    EXPECT_GT(info.doneFraction, 0.0);
    EXPECT_LT(info.doneFraction, 1.0);
    EXPECT_EQ(info.scene, transfer::cacheScenePath(scene.path));

    // Other settings: not this bake's partial file (a stale one is reported, and left until that bake ends).
    transfer::BakeRequest other = request;
    other.settings.seed = 5;
    other.progress = nullptr;
    std::filesystem::copy_file(partial, transfer::partialBakePath(transfer::cachePath(dir.string(), scene.path, other.settings)));
    Result<transfer::Baked> otherBake = transfer::bakeScene(&context(), scene, other);
    ASSERT_TRUE(otherBake) << otherBake.error().message;
    EXPECT_FALSE(otherBake->resumed);
    EXPECT_FALSE(std::filesystem::exists(transfer::partialBakePath(otherBake->cacheFile)));

    request.progress = nullptr;
    Result<transfer::Baked> resumed = transfer::bakeScene(&context(), scene, request);
    ASSERT_TRUE(resumed) << resumed.error().message;
    EXPECT_TRUE(resumed->resumed);
    EXPECT_NE(resumed->cacheNote.find("resumed " + partial), std::string::npos) << resumed->cacheNote;
    expectIdentical(resumed->result, plain->result);
    EXPECT_FALSE(std::filesystem::exists(partial)) << "the partial bake outlived the cache it became";
    Result<transfer::Baked> loaded = transfer::bakeScene(&context(), scene, request);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_TRUE(loaded->fromCache);
    std::filesystem::remove_all(dir);
}

// The offline bake keeps no per-sample bits (nothing it does reads them): a pass without them bakes the same
// result bit for bit as one with them, in a one-word bits buffer; and bakeScene takes the chessboard at 65,536
// samples, four times the samples its bits would have room for in a storage buffer on lavapipe (a bake of
// 10^10 vertex samples: the test stops it after its first chunk; `vkprt bake` runs it to the end).
TEST_F(GpuTest, OfflineBakeKeepsNoSampleBitsSoItsSampleCountHasNoBufferLimit) {
    const Scene scene = loadDefault();
    const transfer::Settings settings{512, 4, 9, false};
    const bvh::BvhScene bvh = bvh::buildBvh(scene);
    const transfer::Inputs inputs = transfer::prepareInputs(scene, settings);
    TransferPass kept(context(), bvh, inputs, settings);
    TransferPass none(context(), bvh, inputs, settings, TransferPass::SampleBits::None);
    EXPECT_TRUE(kept.keepsSampleBits());
    EXPECT_FALSE(none.keepsSampleBits());
    EXPECT_EQ(kept.sampleBitsBytes(), uint64_t(inputs.vertices.size()) * 2 * (512 / 32) * 4);
    EXPECT_EQ(none.sampleBitsBytes(), 4u);
    TransferPass::BakeOptions chunked;
    chunked.maxChunkJobs = 16;
    expectIdentical(none.bake(chunked), kept.bake(chunked));

    Result<Scene> chess = loadScene(PRT_SOURCE_DIR "/scenes/chess/chess.gltf");
    ASSERT_TRUE(chess.ok()) << chess.error().message;
    transfer::BakeRequest request;
    request.settings = {65536, 3, 1, false};
    request.scenePath = chess->path;
    request.maxChunkJobs = 4;
    Status limit = checkTransferLimits(context(), uint32_t(chess->vertexCount()), request.settings);
    if (limit) GTEST_SKIP() << "this device's storage buffers would hold the bits too";
    int calls = 0;
    uint64_t done = 0;
    request.progress = [&](const transfer::BakeProgress& p) {
        done = p.doneVertexSamples;
        return ++calls < 1;
    };
    Result<transfer::Baked> baked = transfer::bakeScene(&context(), *chess, request);
    ASSERT_FALSE(baked);
    EXPECT_NE(baked.error().message.find("bake interrupted at "), std::string::npos)
        << "not refused by the bits' limit (" << limit.error().message << "), but " << baked.error().message;
    EXPECT_EQ(calls, 1);
    EXPECT_GT(done, 0u);
}

// A chunked bake (chunks that end inside dispatch groups and sample ranges) under synchronisation validation: the
// barriers between chunks and around the counters' readback leave no hazard.
TEST(GpuSyncValidation, ChunkedBakeReportsNothing) {
    std::string whyNot;
    std::unique_ptr<vk::Context> ctx = test::openTestContext(true, whyNot);
    if (!ctx) PRT_CANNOT_RUN("no Vulkan device with validation: " << whyNot);
    const Scene scene = loadDefault();
    const transfer::Settings settings{512, 3, 2, false};
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    const transfer::Inputs inputs = test::subset(transfer::prepareInputs(scene, settings), 8);
    TransferPass pass(*ctx, bvh, inputs, settings);
    TransferPass::BakeOptions chunked;
    chunked.maxChunkJobs = 3;
    const transfer::Result r = pass.bake(chunked);
    EXPECT_FALSE(r.stopped);
    vkDeviceWaitIdle(ctx->device());
    EXPECT_EQ(ctx->validationMessageCount(), 0u);
    for (const std::string& m : ctx->validationMessages()) ADD_FAILURE() << "validation: " << m;
}
