// tests/cpu/bake_test.cpp: whole-scene bakes through bakeScene on the CPU reference path: the cache is used
// when it matches and rebuilt when it is corrupt or stale, and the world-space export is what it promises.
#include <gtest/gtest.h>

#include <fstream>

#include <glm/gtc/matrix_transform.hpp>

#include "core/npy.h"
#include "math/sh.h"
#include "temp_dir_test.h"
#include "transfer/bake.h"

using namespace vkprt;
using BakeTest = test::TempDirTest;

namespace {
Scene tiltedPlane(const glm::mat4& worldFromObject) {
    Mesh m;
    m.name = "plane";
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            m.positions.push_back({i - 1.0f, 0.0f, j - 1.0f});
            m.normals.push_back({0, 1, 0});
        }
    for (uint32_t j = 0; j < 2; ++j)
        for (uint32_t i = 0; i < 2; ++i) {
            uint32_t a = j * 3 + i, b = a + 1, c = a + 3, d = c + 1;
            m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
    computeBounds(m);
    Scene s;
    s.path = "tilted.gltf";
    s.meshes.push_back(m);
    Object o;
    o.name = "Plane";
    o.worldFromObject = worldFromObject;
    s.objects.push_back(o);
    return s;
}
} // namespace

TEST_F(BakeTest, CacheIsLoadedWhenItMatchesAndRebuiltWhenCorrupt) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    transfer::BakeRequest request;
    request.settings = {32, 3, 4, false};
    request.scenePath = scene->path;
    request.cacheDir = path("cache");
    request.cpu = true;
    Result<transfer::Baked> first = transfer::bakeScene(nullptr, *scene, request);
    ASSERT_TRUE(first.ok()) << first.error().message;
    EXPECT_FALSE(first->fromCache);
    ASSERT_FALSE(first->cacheFile.empty());

    Result<transfer::Baked> second = transfer::bakeScene(nullptr, *scene, request);
    ASSERT_TRUE(second.ok());
    EXPECT_TRUE(second->fromCache);
    ASSERT_EQ(second->result.coefficients.size(), first->result.coefficients.size());
    for (size_t i = 0; i < first->result.coefficients.size(); ++i) // fp16 in the file
        ASSERT_NEAR(second->result.coefficients[i], first->result.coefficients[i],
                    std::abs(first->result.coefficients[i]) * 1e-3f + 1e-6f);
    EXPECT_EQ(second->result.visibility, first->result.visibility);

    { // flip one byte in the middle of the coefficients
        std::fstream f(first->cacheFile, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(1000);
        char c;
        f.read(&c, 1);
        f.seekp(1000);
        c ^= 0x20;
        f.write(&c, 1);
    }
    Result<transfer::Baked> third = transfer::bakeScene(nullptr, *scene, request);
    ASSERT_TRUE(third.ok());
    EXPECT_FALSE(third->fromCache);
    EXPECT_NE(third->cacheNote.find("corrupt"), std::string::npos) << third->cacheNote;
    EXPECT_EQ(third->result.coefficients, first->result.coefficients) << "the same bake again";
    Result<transfer::Baked> fourth = transfer::bakeScene(nullptr, *scene, request);
    ASSERT_TRUE(fourth.ok());
    EXPECT_TRUE(fourth->fromCache) << "the rebuilt cache is whole";

    request.settings.seed = 5; // other settings: another file, baked afresh
    Result<transfer::Baked> other = transfer::bakeScene(nullptr, *scene, request);
    ASSERT_TRUE(other.ok());
    EXPECT_FALSE(other->fromCache);
    EXPECT_NE(other->cacheFile, first->cacheFile);
}

// An unoccluded plane tilted by its transform: its exported (world-space) transfer is the exact unoccluded
// vector of its world normal, and the positions file holds world positions and normals.
TEST_F(BakeTest, ExportedTransferIsInWorldSpace) {
    glm::mat4 m = glm::translate(glm::mat4(1), {1, 2, 3}) * glm::rotate(glm::mat4(1), 0.9f, glm::normalize(glm::vec3(1, 0, 1)));
    Scene scene = tiltedPlane(m);
    transfer::BakeRequest request;
    request.settings = {8192, 4, 2, false};
    request.cpu = true;
    Result<transfer::Baked> baked = transfer::bakeScene(nullptr, scene, request);
    ASSERT_TRUE(baked.ok());
    ASSERT_TRUE(transfer::exportNpy(path("out/tilted"), scene, baked->result).ok());
    Result<NpyArray> t = readNpyFloat32(path("out/tilted.transfer.npy"));
    Result<NpyArray> p = readNpyFloat32(path("out/tilted.positions.npy"));
    ASSERT_TRUE(t.ok()) << t.error().message;
    ASSERT_TRUE(p.ok()) << p.error().message;
    ASSERT_EQ(t->shape, (std::vector<uint64_t>{9, 16}));
    ASSERT_EQ(p->shape, (std::vector<uint64_t>{9, 6}));
    glm::vec3 worldNormal = glm::normalize(glm::mat3(m) * glm::vec3(0, 1, 0));
    float exact[16];
    sh::unoccludedTransfer(worldNormal, 4, exact);
    for (int v = 0; v < 9; ++v) {
        for (int i = 0; i < 16; ++i) EXPECT_NEAR(t->data[v * 16 + i], exact[i], 0.01f) << "vertex " << v << " T" << i;
        glm::vec3 world = glm::vec3(m * glm::vec4(scene.meshes[0].positions[v], 1));
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(p->data[v * 6 + k], world[k], 1e-5f);
            EXPECT_NEAR(p->data[v * 6 + 3 + k], worldNormal[k], 1e-6f);
        }
    }
}

// The CPU reference reports progress while it runs and once at the end (done == total); a callback that
// returns false stops it, and bakeScene then fails with one line and writes no cache.
TEST_F(BakeTest, CpuBakeReportsProgressAndStopsWhenAsked) {
    transfer::BakeRequest request;
    request.settings = {64, 3, 2, false};
    request.cpu = true;
    std::vector<transfer::BakeProgress> calls;
    request.progress = [&](const transfer::BakeProgress& p) {
        calls.push_back(p);
        return true;
    };
    Scene plane = tiltedPlane(glm::mat4(1.0f));
    ASSERT_TRUE(transfer::bakeScene(nullptr, plane, request).ok());
    ASSERT_FALSE(calls.empty());
    EXPECT_EQ(calls.back().doneVertexSamples, 9u * 64u);
    EXPECT_EQ(calls.back().totalVertexSamples, 9u * 64u);

    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    request.settings = {16384, 3, 2, false}; // minutes of work: the first report comes long before the end
    request.scenePath = scene->path;
    request.cacheDir = path("cache");
    calls.clear();
    request.progress = [&](const transfer::BakeProgress& p) {
        calls.push_back(p);
        return false;
    };
    Result<transfer::Baked> stopped = transfer::bakeScene(nullptr, *scene, request);
    ASSERT_FALSE(stopped.ok());
    EXPECT_NE(stopped.error().message.find(scene->path + ": bake interrupted at "), std::string::npos)
        << stopped.error().message;
    EXPECT_EQ(calls.size(), 1u) << "no report after the stop";
    EXPECT_LT(calls.back().doneVertexSamples, calls.back().totalVertexSamples);
    EXPECT_FALSE(std::filesystem::exists(path("cache")) && !std::filesystem::is_empty(path("cache")))
        << "a stopped bake wrote into the cache folder";
}
