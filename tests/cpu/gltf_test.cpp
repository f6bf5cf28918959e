// tests/cpu/gltf_test.cpp: glTF loading: the default scene's published counts, node hierarchies and their
// transforms, primitive kinds, computed normals, base-colour textures and texture coordinates (and the mip
// chain made of them), and one-line errors for malformed files.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "image/image_io.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "session/script.h"
#include "gltf_builder.h"

using namespace vkprt;
using vkprt::test::GltfBuilder;
namespace fs = std::filesystem;

namespace {

fs::path tempDir(const std::string& name) {
    fs::path dir = vkprt::test::scratchDir("vkprt_gltf_") / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

const std::vector<glm::vec3> kTriangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

std::string sceneRoot() { return PRT_SOURCE_DIR "/scenes/sphere_cube.gltf"; }

} // namespace

TEST(Gltf, DefaultSceneHasThePublishedVertexCounts) {
    Result<Scene> scene = loadScene(sceneRoot());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    const std::pair<const char*, size_t> expected[] = {
        {"Wall1", 1520}, {"Wall2", 1520}, {"Floor", 4784}, {"Sphere", 1090}, {"Cube", 1536}};
    ASSERT_EQ(scene->objects.size(), 5u);
    for (auto [name, count] : expected) {
        const Object* o = scene->findObject(name);
        ASSERT_NE(o, nullptr) << name;
        EXPECT_EQ(scene->meshes[o->mesh].positions.size(), count) << name;
    }
    EXPECT_EQ(scene->vertexCount(), 10450u);
    EXPECT_TRUE(scene->warnings.empty());
    // The two walls are one mesh placed twice.
    EXPECT_EQ(scene->findObject("Wall1")->mesh, scene->findObject("Wall2")->mesh);
    EXPECT_EQ(scene->meshes.size(), 4u);
}

TEST(Gltf, DefaultSceneIsLaidOutAsDesigned) {
    Scene scene = loadScene(sceneRoot()).value();
    auto worldBounds = [&](const char* name) {
        const Object* o = scene.findObject(name);
        return scene.meshes[o->mesh].bounds.transformed(o->worldFromObject);
    };
    Bounds floor = worldBounds("Floor"), wall1 = worldBounds("Wall1"), wall2 = worldBounds("Wall2");
    EXPECT_NEAR(floor.min.y, 0.0f, 1e-6f);
    EXPECT_NEAR(floor.max.y, 0.0f, 1e-6f);
    EXPECT_NEAR(wall1.min.z, -2.0f, 1e-5f); // back wall
    EXPECT_NEAR(wall1.max.z, -2.0f, 1e-5f);
    EXPECT_NEAR(wall2.min.x, -3.5f, 1e-5f); // left wall
    EXPECT_NEAR(wall2.max.x, -3.5f, 1e-5f);
    // Wall2 faces +x: its object-space +z normal is rotated onto world +x.
    glm::vec3 n = glm::mat3(scene.findObject("Wall2")->worldFromObject) * glm::vec3(0, 0, 1);
    EXPECT_NEAR(n.x, 1.0f, 1e-6f);
    // The sphere and the cube stand on the floor.
    EXPECT_NEAR(worldBounds("Sphere").min.y, 0.0f, 1e-3f);
    EXPECT_NEAR(worldBounds("Cube").min.y, 0.0f, 1e-5f);
    EXPECT_GT(scene.findObject("Sphere")->baseColor.r, 0.5f);
}

TEST(Gltf, NestedHierarchyComposesMatrixAndTrsTransforms) {
    GltfBuilder b;
    int pos = b.positions(kTriangle);
    std::string body =
        "\"meshes\":[{\"name\":\"Tri\",\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}]}],"
        "\"nodes\":["
        "{\"name\":\"Root\",\"translation\":[1,0,0],\"rotation\":[0,0.7071067811865476,0,0.7071067811865476],\"scale\":[2,2,2],\"children\":[1]},"
        "{\"name\":\"Middle\",\"matrix\":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,3,0,1],\"children\":[2]},"
        "{\"name\":\"Leaf\",\"mesh\":0,\"translation\":[0,0,1]}],"
        "\"scenes\":[{\"nodes\":[0]}],\"scene\":0";
    fs::path dir = tempDir("nested");
    writeText(dir / "nested.gltf", b.json(body));
    Result<Scene> scene = loadScene((dir / "nested.gltf").string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ASSERT_EQ(scene->objects.size(), 1u);
    const Object& leaf = scene->objects[0];
    EXPECT_EQ(leaf.name, "Leaf");
    glm::mat4 root = glm::translate(glm::mat4(1), {1, 0, 0}) * glm::rotate(glm::mat4(1), glm::radians(90.0f), {0, 1, 0}) *
                     glm::scale(glm::mat4(1), glm::vec3(2));
    glm::mat4 expected = root * glm::translate(glm::mat4(1), {0, 3, 0}) * glm::translate(glm::mat4(1), {0, 0, 1});
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(leaf.worldFromObject[c][r], expected[c][r], 1e-6f) << c << "," << r;
    // Vertex (1,0,0) of the leaf: +1 z, +3 y, then scale 2, rotate +x onto -z, translate +1 x.
    glm::vec3 p = glm::vec3(leaf.worldFromObject * glm::vec4(1, 0, 0, 1));
    EXPECT_NEAR(p.x, 1.0f + 2.0f, 1e-5f); // z = 1 becomes x = +2 after the rotation, plus 1
    EXPECT_NEAR(p.y, 6.0f, 1e-5f);
    EXPECT_NEAR(p.z, -2.0f, 1e-5f);
    EXPECT_TRUE(scene->meshes[0].normalsComputed);
    EXPECT_NEAR(scene->meshes[0].normals[0].z, 1.0f, 1e-6f);
}

TEST(Gltf, BinaryGlbLoadsLikeText) {
    GltfBuilder b;
    int pos = b.positions(kTriangle);
    int idx = b.indices({0, 1, 2});
    std::string json = b.json("\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                                  "},\"indices\":" + std::to_string(idx) + "}]}],\"nodes\":[{\"name\":\"A\",\"mesh\":0}]",
                              "x");
    // A GLB's buffer 0 has no uri: drop it.
    json.replace(json.find(",\"uri\":\"x\""), std::strlen(",\"uri\":\"x\""), "");
    while (json.size() % 4) json += ' ';
    std::vector<uint8_t> bin = b.bin;
    while (bin.size() % 4) bin.push_back(0);
    std::vector<uint8_t> glb;
    auto put32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) glb.push_back(uint8_t(v >> (8 * i))); };
    put32(0x46546C67); put32(2); put32(uint32_t(12 + 8 + json.size() + 8 + bin.size()));
    put32(uint32_t(json.size())); put32(0x4E4F534A);
    glb.insert(glb.end(), json.begin(), json.end());
    put32(uint32_t(bin.size())); put32(0x004E4942);
    glb.insert(glb.end(), bin.begin(), bin.end());
    fs::path dir = tempDir("glb");
    std::ofstream(dir / "tri.glb", std::ios::binary).write(reinterpret_cast<char*>(glb.data()), std::streamsize(glb.size()));
    Result<Scene> scene = loadScene((dir / "tri.glb").string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ASSERT_EQ(scene->objects.size(), 1u);
    EXPECT_EQ(scene->meshes[0].indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(scene->meshes[0].positions[1], glm::vec3(1, 0, 0));
}

TEST(Gltf, ExternalBufferStripsFansAndNonTrianglePrimitives) {
    GltfBuilder b;
    std::vector<glm::vec3> quad = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    int pos = b.positions(quad);
    std::string p = std::to_string(pos);
    std::string body =
        "\"meshes\":[{\"name\":\"M\",\"primitives\":["
        "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":5},"   // strip: 2 triangles
        "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":6},"   // fan: 2 triangles
        "{\"attributes\":{\"POSITION\":" + p + "},\"mode\":1}]}]," // lines: reported, skipped
        "\"materials\":[],\"nodes\":[{\"name\":\"N\",\"mesh\":0}]";
    fs::path dir = tempDir("external");
    std::ofstream(dir / "data.bin", std::ios::binary).write(reinterpret_cast<const char*>(b.bin.data()), std::streamsize(b.bin.size()));
    writeText(dir / "prims.gltf", b.json(body, "data.bin"));
    Result<Scene> scene = loadScene((dir / "prims.gltf").string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ASSERT_EQ(scene->objects.size(), 2u);
    EXPECT_EQ(scene->objects[0].name, "N/0");
    EXPECT_EQ(scene->objects[1].name, "N/1");
    EXPECT_EQ(scene->meshes[scene->objects[0].mesh].indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3}));
    EXPECT_EQ(scene->meshes[scene->objects[1].mesh].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    ASSERT_EQ(scene->warnings.size(), 1u);
    EXPECT_NE(scene->warnings[0].find("LINES"), std::string::npos);
    EXPECT_NE(scene->warnings[0].find("'N'"), std::string::npos);
    // Every strip triangle faces +z (counter-clockwise seen from +z).
    const Mesh& strip = scene->meshes[scene->objects[0].mesh];
    for (size_t t = 0; t < strip.indices.size(); t += 3) {
        glm::vec3 n = glm::cross(strip.positions[strip.indices[t + 1]] - strip.positions[strip.indices[t]],
                                 strip.positions[strip.indices[t + 2]] - strip.positions[strip.indices[t]]);
        EXPECT_GT(n.z, 0.0f);
    }
}

// A buffer URI naming a named pipe or a device is no file to read: an error naming it, not a read that blocks (a
// FIFO: tinygltf's own FileExists opens it, which waits for a writer) or never ends (/dev/zero). The 30 s wait
// only guards against the hang; on it, the test writes into the pipe so that the loader returns, and fails.
TEST(Gltf, BufferUrisNamingPipesOrDevicesAreErrorsNotHangs) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const std::string body = "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                             "}}]}],\"nodes\":[{\"mesh\":0}]";
    fs::path dir = tempDir("fifo");
    const fs::path pipe = dir / "pipe.bin";
    ASSERT_EQ(::mkfifo(pipe.c_str(), 0600), 0);
    for (const std::string& uri : {std::string("pipe.bin"), std::string("/dev/zero")}) {
        writeText(dir / "uri.gltf", b.json(body, uri));
        std::promise<Result<Scene>> done;
        std::future<Result<Scene>> result = done.get_future();
        std::thread loader([&] { done.set_value(loadScene((dir / "uri.gltf").string())); });
        if (result.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
            ADD_FAILURE() << uri << ": loading blocked";
            std::ofstream(pipe, std::ios::binary) << "unblock"; // let the loader's open return
        }
        loader.join();
        Result<Scene> scene = result.get();
        ASSERT_FALSE(scene.ok()) << uri;
        EXPECT_NE(scene.error().message.find("uri.gltf: "), std::string::npos) << scene.error().message;
        EXPECT_NE(scene.error().message.find(uri == "pipe.bin" ? "pipe.bin" : "/dev/zero"), std::string::npos)
            << scene.error().message;
        EXPECT_EQ(scene.error().message.find('\n'), std::string::npos) << scene.error().message;
    }
}

TEST(Gltf, ComputedNormalsAreAreaWeighted) {
    Mesh m;
    // Vertex 0 is shared by a large triangle facing +z (area 2) and a small one facing +x (area 0.5).
    m.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 1, 0}, {0, 0, 1}};
    m.indices = {0, 1, 2, 0, 3, 4};
    computeNormals(m);
    glm::vec3 expected = glm::normalize(glm::vec3(0.5f * 2, 0, 2.0f * 2)); // cross products: (1,0,0)*1 and (0,0,1)*4
    EXPECT_NEAR(m.normals[0].x, expected.x, 1e-6f);
    EXPECT_NEAR(m.normals[0].z, expected.z, 1e-6f);
    EXPECT_NEAR(m.normals[1].z, 1.0f, 1e-6f);
    EXPECT_NEAR(m.normals[4].x, 1.0f, 1e-6f);
}

TEST(Gltf, BaseColorFactorAndDuplicateNamesAreKept) {
    GltfBuilder b;
    int pos = b.positions(kTriangle);
    std::string body = "\"materials\":[{\"name\":\"Red\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.9,0.1,0.2,1]}}],"
                       "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) +
                       "},\"material\":0}]}],\"nodes\":[{\"name\":\"Twin\",\"mesh\":0},{\"name\":\"Twin\",\"mesh\":0}],"
                       "\"scenes\":[{\"nodes\":[0,1]}]";
    fs::path dir = tempDir("material");
    writeText(dir / "m.gltf", b.json(body));
    Scene scene = loadScene((dir / "m.gltf").string()).value();
    ASSERT_EQ(scene.objects.size(), 2u);
    EXPECT_EQ(scene.objects[0].name, "Twin");
    EXPECT_EQ(scene.objects[1].name, "Twin#1");
    EXPECT_EQ(scene.objects[0].mesh, scene.objects[1].mesh);
    EXPECT_NEAR(scene.objects[0].baseColor.r, 0.9f, 1e-6f);
    EXPECT_NEAR(scene.objects[0].baseColor.b, 0.2f, 1e-6f);
    EXPECT_EQ(scene.objects[0].material, "Red");
}

// Each malformed file gives one line that names the file, and no crash.
TEST(Gltf, MalformedFilesGiveOneLineErrors) {
    fs::path dir = tempDir("bad");
    GltfBuilder b;
    int pos = b.positions(kTriangle);
    std::string p = std::to_string(pos);
    std::string tri = "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + p + "}";
    struct Case { const char* name; std::string text; const char* expect; };
    std::vector<Case> cases = {
        {"empty.gltf", "", "empty"},
        {"garbage.gltf", "this is not json {", "malformed"},
        {"nomesh.gltf", b.json("\"nodes\":[{\"name\":\"A\"}]"), "no triangle meshes"},
        {"badindex.gltf", b.json(tri + ",\"indices\":" + std::to_string(b.indices({0, 1, 7})) + "}]}],\"nodes\":[{\"mesh\":0}]"), "past the last vertex"},
        {"cycle.gltf", b.json(tri + "}]}],\"nodes\":[{\"mesh\":0,\"children\":[1]},{\"children\":[0]}],\"scenes\":[{\"nodes\":[0]}]"), "cycle"},
        {"required.gltf", b.json(tri + "}]}],\"nodes\":[{\"mesh\":0}],\"extensionsUsed\":[\"EXT_lights_image_based\"],\"extensionsRequired\":[\"EXT_lights_image_based\"]"), "requires extension EXT_lights_image_based"},
        {"shortbin.gltf", b.json(tri + "}]}],\"nodes\":[{\"mesh\":0}]", "missing.bin"), "malformed"},
        {"badmesh.gltf", b.json("\"nodes\":[{\"mesh\":4}]"), "mesh 4"},
        {"wrong.obj", "v 0 0 0", "not a glTF file"},
    };
    // An accessor that claims more elements than its bufferView holds.
    std::string overrun = b.json(tri + "}]}],\"nodes\":[{\"mesh\":0}]");
    overrun.replace(overrun.find("\"count\":3"), 9, "\"count\":300");
    cases.push_back({"overrun.gltf", overrun, "past the end"});
    for (const Case& c : cases) {
        fs::path path = dir / c.name;
        writeText(path, c.text);
        Result<Scene> scene = loadScene(path.string());
        ASSERT_FALSE(scene.ok()) << c.name;
        const std::string& msg = scene.error().message;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    }
    Result<Scene> missing = loadScene((dir / "nope.gltf").string());
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("file not found"), std::string::npos);
}

// TEXCOORD_0 and the base-colour texture: decoded once however many objects use it, with its sampler's wrap
// modes and its mean in linear light; a missing or undecodable image, or a texture on a primitive without
// texture coordinates, is a warning and leaves the object untextured (drawn with its baseColorFactor).
TEST(Gltf, BaseColourTexturesAndTexCoordsAreRead) {
    fs::path dir = tempDir("texture");
    // 2 x 2: red, green / blue, mid grey (sRGB 188 = linear 0.5029)
    const std::vector<uint8_t> texels = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 188, 188, 188, 255};
    ASSERT_TRUE(writePng((dir / "tex.png").string(), 2, 2, texels.data()).ok());
    writeText(dir / "bad.png", "not an image at all");
    GltfBuilder b;
    const std::vector<glm::vec2> uv = {{0, 0}, {1, 0}, {0, 1}};
    std::string pos = std::to_string(b.positions(kTriangle)), tc = std::to_string(b.uvs(uv));
    auto prim = [&](int material, bool withUv) {
        return "{\"primitives\":[{\"attributes\":{\"POSITION\":" + pos + (withUv ? ",\"TEXCOORD_0\":" + tc : "") +
               "},\"material\":" + std::to_string(material) + "}]}";
    };
    auto material = [](const char* name, int texture) {
        return std::string("{\"name\":\"") + name + "\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[0.5,1,1,1],"
               "\"baseColorTexture\":{\"index\":" + std::to_string(texture) + "}}}";
    };
    std::string body =
        "\"images\":[{\"uri\":\"tex.png\"},{\"uri\":\"bad.png\"},{\"uri\":\"missing.png\"}],"
        "\"samplers\":[{\"wrapS\":33071,\"wrapT\":33648}],"
        "\"textures\":[{\"source\":0,\"sampler\":0},{\"source\":1},{\"source\":2}],"
        "\"materials\":[" + material("Tex", 0) + "," + material("Bad", 1) + "," + material("Missing", 2) +
        ",{\"name\":\"Bumpy\",\"normalTexture\":{\"index\":0},\"occlusionTexture\":{\"index\":0}},"
        "{\"name\":\"Bumpy2\",\"normalTexture\":{\"index\":0}}],"
        "\"meshes\":[" + prim(0, true) + "," + prim(1, true) + "," + prim(2, true) + "," + prim(0, false) + "],"
        "\"nodes\":[{\"name\":\"A\",\"mesh\":0},{\"name\":\"B\",\"mesh\":1},{\"name\":\"C\",\"mesh\":2},"
        "{\"name\":\"D\",\"mesh\":3},{\"name\":\"E\",\"mesh\":0}],\"scenes\":[{\"nodes\":[0,1,2,3,4]}]";
    writeText(dir / "t.gltf", b.json(body));
    Result<Scene> loaded = loadScene((dir / "t.gltf").string());
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    const Scene& scene = *loaded;
    ASSERT_EQ(scene.objects.size(), 5u);
    ASSERT_EQ(scene.textures.size(), 1u) << "one texture decoded, once";
    const Texture& t = scene.textures[0];
    EXPECT_EQ(t.width, 2u);
    EXPECT_EQ(t.height, 2u);
    EXPECT_EQ(t.rgba, texels) << "rows top first, as the file has them";
    EXPECT_EQ(t.wrapS, Texture::Wrap::ClampToEdge);
    EXPECT_EQ(t.wrapT, Texture::Wrap::MirroredRepeat);
    const float grey = std::pow((188 / 255.0f + 0.055f) / 1.055f, 2.4f);
    EXPECT_NEAR(t.meanLinear.r, (1.0f + grey) / 4.0f, 1e-5f);
    EXPECT_NEAR(t.meanLinear.b, (1.0f + grey) / 4.0f, 1e-5f);
    EXPECT_EQ(scene.objects[0].baseColorTexture, 0);
    EXPECT_EQ(scene.objects[4].baseColorTexture, 0);
    EXPECT_NEAR(scene.objects[0].baseColor.r, 0.5f, 1e-6f) << "the factor stays the factor";
    for (int o : {1, 2, 3}) EXPECT_EQ(scene.objects[o].baseColorTexture, -1) << scene.objects[o].name;
    const Mesh& mesh = scene.meshes[scene.objects[0].mesh];
    ASSERT_EQ(mesh.uvs.size(), 3u);
    EXPECT_EQ(mesh.uvs[1], glm::vec2(1, 0));
    EXPECT_EQ(mesh.uvs[2], glm::vec2(0, 1));
    EXPECT_TRUE(scene.meshes[scene.objects[3].mesh].uvs.empty());
    auto warned = [&](const std::string& what) {
        for (const std::string& w : scene.warnings)
            if (w.find(what) != std::string::npos) return true;
        return false;
    };
    EXPECT_TRUE(warned("'bad.png': not a PNG or JPEG image"));
    EXPECT_TRUE(warned("'missing.png' could not be read"));
    EXPECT_TRUE(warned("no TEXCOORD_0"));
    EXPECT_TRUE(warned("textures not used (vkprt shades diffuse with the base colour): normal (2 materials), "
                       "occlusion (1 material)"));
    for (const std::string& w : scene.warnings) EXPECT_EQ(w.find('\n'), std::string::npos) << w;
}

// KHR_texture_transform on the base colour: uv' = offset + R(rotation) (scale * uv), counter-clockwise in uv
// space as the extension's GLSL has it, and its texCoord picks the set; the extension is then no warning.
TEST(Gltf, TextureTransformIsAppliedToTheTexCoords) {
    fs::path dir = tempDir("transform");
    const std::vector<uint8_t> texel = {255, 255, 255, 255};
    ASSERT_TRUE(writePng((dir / "w.png").string(), 1, 1, texel.data()).ok());
    GltfBuilder b;
    std::string pos = std::to_string(b.positions(kTriangle));
    std::string set0 = std::to_string(b.uvs({{9, 9}, {9, 9}, {9, 9}}));
    std::string set1 = std::to_string(b.uvs({{0, 0}, {1, 0}, {0, 1}}));
    std::string body =
        "\"extensionsUsed\":[\"KHR_texture_transform\"],\"images\":[{\"uri\":\"w.png\"}],\"textures\":[{\"source\":0}],"
        "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,\"extensions\":"
        "{\"KHR_texture_transform\":{\"offset\":[0.5,0],\"scale\":[2,3],\"rotation\":1.5707963267948966,"
        "\"texCoord\":1}}}}}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + pos + ",\"TEXCOORD_0\":" + set0 +
        ",\"TEXCOORD_1\":" + set1 + "},\"material\":0}]}],\"nodes\":[{\"mesh\":0}]";
    writeText(dir / "t.gltf", b.json(body));
    Result<Scene> loaded = loadScene((dir / "t.gltf").string());
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    const std::vector<glm::vec2>& uv = loaded->meshes[0].uvs;
    ASSERT_EQ(uv.size(), 3u);
    // (0,0) -> offset; (1,0) -> scale (2,0) -> turned a quarter counter-clockwise (0,2) -> (0.5,2);
    // (0,1) -> (0,3) -> (-3,0) -> (-2.5,0)
    const glm::vec2 expected[3] = {{0.5f, 0.0f}, {0.5f, 2.0f}, {-2.5f, 0.0f}};
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(uv[i].x, expected[i].x, 1e-6f) << i;
        EXPECT_NEAR(uv[i].y, expected[i].y, 1e-6f) << i;
    }
    EXPECT_EQ(loaded->objects[0].baseColorTexture, 0);
    for (const std::string& w : loaded->warnings) EXPECT_EQ(w.find("KHR_texture_transform"), std::string::npos) << w;
}

// The bundled chess set is the textured scene: its three base-colour JPEGs (1024 x 1024) on every object.
// Sparse accessors (glTF 3.6.2.3): the elements they name are replaced, in index accessors too. (tinygltf
// refuses index accessors without a bufferView, so indices always start from one.)
TEST(Gltf, SparseAccessorsReplaceTheirElementsInIndicesAndPositions) {
    GltfBuilder b;
    const std::vector<glm::vec3> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    int pos = b.positions(quad);
    // Positions: vertex 3 moved to (0, 2, 0) by a sparse substitution.
    const uint32_t movedIndex[] = {3};
    const glm::vec3 movedValue[] = {{0, 2, 0}};
    const int mi = b.view(movedIndex, sizeof movedIndex), mv = b.view(movedValue, sizeof movedValue);
    const int sparsePos = b.accessor("{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
                                     "\"min\":[0,0,0],\"max\":[1,2,0],\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":" +
                                     std::to_string(mi) + ",\"componentType\":5125},\"values\":{\"bufferView\":" +
                                     std::to_string(mv) + "}}}");
    // Indices: a dense [0 1 2 0 1 2] with elements 4 and 5 replaced by 2 and 3: the triangles (0 1 2), (0 2 3).
    const uint16_t dense[] = {0, 1, 2, 0, 1, 2};
    const int di = b.view(dense, sizeof dense);
    const uint16_t where[] = {4, 5}, what[] = {2, 3};
    const int wi = b.view(where, sizeof where), wv = b.view(what, sizeof what);
    const std::string sparse = ",\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":" + std::to_string(wi) +
                               ",\"componentType\":5123},\"values\":{\"bufferView\":" + std::to_string(wv) + "}}";
    const int idx = b.accessor("{\"bufferView\":" + std::to_string(di) +
                               ",\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"" + sparse + "}");
    auto prim = [](int position, int indices) {
        return "{\"attributes\":{\"POSITION\":" + std::to_string(position) + "},\"indices\":" + std::to_string(indices) + "}";
    };
    std::string body = "\"meshes\":[{\"name\":\"Dense\",\"primitives\":[" + prim(pos, idx) +
                       "]},{\"name\":\"Sparse\",\"primitives\":[" + prim(sparsePos, idx) +
                       "]}],\"nodes\":[{\"name\":\"A\",\"mesh\":0},{\"name\":\"B\",\"mesh\":1}],"
                       "\"scenes\":[{\"nodes\":[0,1]}],\"scene\":0";
    fs::path dir = tempDir("sparse");
    writeText(dir / "sparse.gltf", b.json(body));
    Result<Scene> scene = loadScene((dir / "sparse.gltf").string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    const Mesh& a = scene->meshes[scene->findObject("A")->mesh];
    EXPECT_EQ(a.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    EXPECT_EQ(a.positions[3], glm::vec3(0, 1, 0));
    const Mesh& m = scene->meshes[scene->findObject("B")->mesh];
    EXPECT_EQ(m.positions[3], glm::vec3(0, 2, 0)) << "the sparse position";
    EXPECT_EQ(m.positions[2], glm::vec3(1, 1, 0));
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
    // A sparse index past the accessor's count is an error naming it.
    writeText(dir / "bad.gltf", b.json(body).replace(b.json(body).find("\"count\":2,\"indices\""), 9, "\"count\":3"));
    Result<Scene> bad = loadScene((dir / "bad.gltf").string());
    EXPECT_FALSE(bad.ok());
}

// KHR_mesh_quantization: positions as unsigned shorts scaled by the node, normals as normalized bytes; and a
// mirrored node (negative determinant) keeps its triangles facing where their normals point.
TEST(Gltf, QuantizedAttributesAndMirroredNodes) {
    GltfBuilder b;
    const uint16_t p[] = {0, 0, 0, 1000, 0, 0, 0, 1000, 0}; // x 1000 = 1 m with the node's scale 0.001
    const int pos = b.add(p, sizeof p, 3, "VEC3", 5123, ",\"min\":[0,0,0],\"max\":[1000,1000,0]");
    const int8_t n[] = {0, 0, 127, 0, 0, 127, 0, 0, 127, 0}; // +z, normalized (padded to 4 bytes per element? no: 3)
    const int nor = b.add(n, 9, 3, "VEC3", 5120, ",\"normalized\":true");
    std::string body = "\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"extensionsRequired\":[\"KHR_mesh_quantization\"],"
                       "\"meshes\":[{\"name\":\"Q\",\"primitives\":[{\"attributes\":{\"POSITION\":" +
                       std::to_string(pos) + ",\"NORMAL\":" + std::to_string(nor) + "}}]}],"
                       "\"nodes\":[{\"name\":\"Plain\",\"mesh\":0,\"scale\":[0.001,0.001,0.001]},"
                       "{\"name\":\"Mirror\",\"mesh\":0,\"scale\":[-0.001,0.001,0.001],\"translation\":[3,0,0]}],"
                       "\"scenes\":[{\"nodes\":[0,1]}],\"scene\":0";
    fs::path dir = tempDir("quantized");
    writeText(dir / "q.gltf", b.json(body));
    Result<Scene> scene = loadScene((dir / "q.gltf").string());
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    const Object* plain = scene->findObject("Plain");
    const Object* mirror = scene->findObject("Mirror");
    ASSERT_TRUE(plain && mirror);
    const Mesh& mesh = scene->meshes[plain->mesh];
    EXPECT_EQ(mesh.positions[1], glm::vec3(1000, 0, 0)); // unnormalized: the values as they are
    EXPECT_NEAR(glm::vec3(plain->worldFromObject * glm::vec4(mesh.positions[1], 1)).x, 1.0f, 1e-6f);
    EXPECT_NEAR(mesh.normals[0].z, 1.0f, 1e-6f);                                  // 127 / 127
    EXPECT_NEAR(glm::vec3(mirror->worldFromObject * glm::vec4(mesh.positions[1], 1)).x, 2.0f, 1e-6f);
    // Facing: the world normal (M^-T n) and the world triangle's winding normal agree, mirrored or not.
    for (const Object* o : {plain, mirror}) {
        const glm::mat4& m = o->worldFromObject;
        glm::vec3 a(m * glm::vec4(mesh.positions[mesh.indices[0]], 1)), c1(m * glm::vec4(mesh.positions[mesh.indices[1]], 1)),
            c2(m * glm::vec4(mesh.positions[mesh.indices[2]], 1));
        glm::vec3 winding = glm::cross(c1 - a, c2 - a);
        if (glm::determinant(glm::mat3(m)) < 0.0f) winding = -winding; // glTF: a mirror reverses the winding
        const glm::vec3 normal = glm::transpose(glm::inverse(glm::mat3(m))) * mesh.normals[0];
        EXPECT_GT(glm::dot(winding, normal), 0.0f) << o->name;
    }
}

// A file with two scenes and camera nodes: --scene picks the node tree (the default scene otherwise), its camera
// nodes are listed with their world transforms and lenses (an orthographic one with a warning), and a scene the
// file does not have is an error that says how many it has.
TEST(Gltf, ScenesAndCameraNodes) {
    GltfBuilder b;
    int pos = b.positions(kTriangle);
    std::string body =
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}]}],"
        "\"cameras\":[{\"type\":\"perspective\",\"perspective\":{\"yfov\":0.5,\"znear\":0.1,\"zfar\":50}},"
        "{\"type\":\"orthographic\",\"orthographic\":{\"xmag\":1,\"ymag\":1,\"znear\":0.1,\"zfar\":10}}],"
        "\"nodes\":[{\"name\":\"One\",\"mesh\":0},{\"name\":\"Two\",\"mesh\":0,\"translation\":[5,0,0]},"
        "{\"name\":\"Rig\",\"translation\":[0,1,0],\"children\":[3]},"
        "{\"name\":\"Lens\",\"camera\":0,\"translation\":[0,0,4]},{\"name\":\"Flat\",\"camera\":1}],"
        "\"scenes\":[{\"nodes\":[0,4]},{\"nodes\":[1,2]}],\"scene\":0";
    fs::path dir = tempDir("scenes");
    writeText(dir / "two.gltf", b.json(body));
    const std::string path = (dir / "two.gltf").string();
    Result<Scene> first = loadScene(path);
    ASSERT_TRUE(first.ok()) << first.error().message;
    ASSERT_EQ(first->objects.size(), 1u);
    EXPECT_EQ(first->objects[0].name, "One");
    ASSERT_EQ(first->cameras.size(), 1u);
    EXPECT_FALSE(first->cameras[0].perspective);
    bool warned = false;
    for (const std::string& w : first->warnings) warned |= w.find("'Flat' is orthographic") != std::string::npos;
    EXPECT_TRUE(warned);
    Result<Scene> second = loadScene(path, {1});
    ASSERT_TRUE(second.ok()) << second.error().message;
    ASSERT_EQ(second->objects.size(), 1u);
    EXPECT_EQ(second->objects[0].name, "Two");
    ASSERT_EQ(second->cameras.size(), 1u);
    const SceneCamera& lens = second->cameras[0];
    EXPECT_EQ(lens.name, "Lens");
    EXPECT_TRUE(lens.perspective);
    EXPECT_FLOAT_EQ(lens.yfovRadians, 0.5f);
    EXPECT_FLOAT_EQ(lens.znear, 0.1f);
    EXPECT_EQ(glm::vec3(lens.worldFromCamera[3]), glm::vec3(0, 1, 4)); // the rig's and its own translation
    Result<Scene> none = loadScene(path, {2});
    ASSERT_FALSE(none.ok());
    EXPECT_NE(none.error().message.find("has 2 scene(s)"), std::string::npos) << none.error().message;
}

// The chessboard scene (tools/make_chess_board.py): the thesis's scale, the chess set's objects, and its two
// scripts name objects it has.
TEST(Gltf, ChessboardSceneHasTheThesisScaleAndItsScriptsFit) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/chess/chess.gltf");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    EXPECT_EQ(scene->objects.size(), 37u);
    EXPECT_EQ(scene->vertexCount(), 143778u);
    EXPECT_EQ(scene->meshes[scene->findObject("board")->mesh].positions.size(), 96154u);
    EXPECT_EQ(scene->textures.size(), 3u) << "the textures are read from ../chess_set/";
    for (const char* script : {"chess_knight.json", "chess_queen.json"}) {
        Result<Script> s = loadScript(std::string(PRT_SOURCE_DIR "/scenes/scripts/") + script);
        ASSERT_TRUE(s.ok()) << s.error().message;
        EXPECT_TRUE(checkObjects(*s, *scene).ok()) << script;
    }
}

TEST(Gltf, ChessSetHasItsTextures) {
    Result<Scene> loaded = loadScene(PRT_SOURCE_DIR "/scenes/chess_set/chess_set.gltf");
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    ASSERT_EQ(loaded->textures.size(), 3u);
    for (const Texture& t : loaded->textures) {
        EXPECT_EQ(t.width, 1024u);
        EXPECT_EQ(t.height, 1024u);
        EXPECT_EQ(t.rgba.size(), 1024u * 1024u * 4u);
    }
    for (const Object& o : loaded->objects) {
        EXPECT_GE(o.baseColorTexture, 0) << o.name;
        EXPECT_EQ(loaded->meshes[o.mesh].uvs.size(), loaded->meshes[o.mesh].positions.size()) << o.name;
    }
    EXPECT_TRUE(loaded->warnings.empty()) << loaded->warnings.front();
}

// Each mip level is the 2 x 2 box of the one above in linear light (not in sRGB), down to 1 x 1; odd sizes
// clamp at the edge; levels skipped (a texture above the device's size limit) are left out.
TEST(Gltf, TextureMipChainAveragesInLinearLight) {
    Texture t;
    t.width = 3;
    t.height = 2;
    t.rgba = {255, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255, 0,
              255, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255, 0};
    uint32_t levels = 0;
    std::vector<uint8_t> chain = srgbMipChain(t, 0, levels);
    ASSERT_EQ(levels, 2u); // 3x2, 1x1
    ASSERT_EQ(chain.size(), (6u + 1u) * 4u);
    EXPECT_TRUE(std::equal(t.rgba.begin(), t.rgba.end(), chain.begin())) << "level 0 is the texture";
    // level 1 = the 2x2 box of the first two columns: red and black -> linear 0.5 red -> sRGB 188
    EXPECT_EQ(chain[24], 188);
    EXPECT_EQ(chain[25], 0);
    EXPECT_EQ(chain[27], 255);
    chain = srgbMipChain(t, 1, levels);
    EXPECT_EQ(levels, 1u);
    EXPECT_EQ(chain.size(), 4u);
    EXPECT_EQ(chain[0], 188);
    // a uniform texture stays the same code at every level, whatever the code (decode, average, encode)
    Texture u;
    u.width = u.height = 2;
    for (int v = 0; v < 256; ++v) {
        u.rgba.assign(16, uint8_t(v));
        chain = srgbMipChain(u, 0, levels);
        ASSERT_EQ(chain.size(), 20u);
        for (int c = 16; c < 20; ++c) ASSERT_EQ(chain[c], v) << "code " << v;
    }
}
