// tests/cpu/gltf_authored_test.cpp: glTF as tools export it, on small generated files: vertex colours (COLOR_0)
// through loading, welding and refinement; double-sided materials split into two sheets; Draco and meshopt
// compressed primitives decoded to the mesh the uncompressed file gives, and malformed ones refused in one line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <draco/compression/encode.h>
#include <meshoptimizer.h>

#include "gltf_builder.h"
#include "scene/scene.h"
#include "transfer/bake.h"

using namespace vkprt;
using vkprt::test::GltfBuilder;
namespace fs = std::filesystem;

namespace {

fs::path writeGltf(const std::string& name, const std::string& text) {
    const fs::path& dir = vkprt::test::scratchDir("vkprt_authored_");
    fs::path path = dir / (name + ".gltf");
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

// A unit quad in the xy plane facing +z: 4 vertices, 2 triangles.
const std::vector<glm::vec3> kQuad = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
const std::vector<uint16_t> kQuadIndices = {0, 1, 2, 2, 1, 3};

std::string oneMesh(const std::string& attributes, int indices, const std::string& material = "") {
    return "\"meshes\":[{\"name\":\"M\",\"primitives\":[{\"attributes\":{" + attributes +
           "},\"indices\":" + std::to_string(indices) + (material.empty() ? "" : ",\"material\":0") + "}]}]," +
           (material.empty() ? "" : "\"materials\":[" + material + "],") +
           "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0";
}

} // namespace

// COLOR_0 in each allowed encoding: VEC3 normalized unsigned bytes (alpha 1), VEC4 normalized unsigned shorts,
// VEC4 floats (clamped to [0, 1]); a non-normalized integer one is an error naming the attribute.
TEST(GltfAuthored, VertexColoursAreReadInEveryAllowedEncoding) {
    GltfBuilder b;
    const int pos = b.positions(kQuad), idx = b.indices(kQuadIndices);
    const uint8_t bytes[12] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 51, 102, 153};
    const int ub = b.add(bytes, sizeof bytes, 4, "VEC3", 5121, ",\"normalized\":true");
    const uint16_t shorts[16] = {65535, 0, 0, 65535, 0, 32768, 0, 65535, 0, 0, 65535, 0, 13107, 26214, 39321, 65535};
    const int us = b.add(shorts, sizeof shorts, 4, "VEC4", 5123, ",\"normalized\":true");
    const int fl = b.colors({{0.25f, 0.5f, 0.75f, 1.0f}, {2.0f, -1.0f, 0.5f, 0.5f}, {1, 1, 1, 1}, {0, 0, 0, 1}});
    const int raw = b.add(bytes, sizeof bytes, 4, "VEC3", 5121); // not normalized
    auto load = [&](int color) {
        return loadScene(writeGltf("colors" + std::to_string(color),
                                   b.json(oneMesh("\"POSITION\":" + std::to_string(pos) +
                                                      ",\"COLOR_0\":" + std::to_string(color),
                                                  idx))));
    };
    Result<Scene> s = load(ub);
    ASSERT_TRUE(s.ok()) << s.error().message;
    const std::vector<glm::vec4>& c = s->meshes[0].colors;
    ASSERT_EQ(c.size(), 4u);
    EXPECT_EQ(c[0], glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(c[2], glm::vec4(0, 0, 1, 1));
    EXPECT_NEAR(c[3].g, 0.4f, 1e-6f);
    EXPECT_TRUE(s->warnings.empty());
    s = load(us);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_NEAR(s->meshes[0].colors[1].g, 32768.0f / 65535.0f, 1e-6f);
    EXPECT_NEAR(s->meshes[0].colors[3].r, 0.2f, 1e-6f);
    s = load(fl);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->meshes[0].colors[0], glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
    EXPECT_EQ(s->meshes[0].colors[1], glm::vec4(1.0f, 0.0f, 0.5f, 0.5f)) << "clamped to [0, 1]";
    s = load(raw);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("COLOR_0"), std::string::npos) << s.error().message;
    EXPECT_EQ(s.error().message.find('\n'), std::string::npos);
}

// Welding never merges vertices of different colours (a colour seam stays a seam), and does merge equal ones;
// refinement gives a midpoint the mean of its edge's two colours.
TEST(GltfAuthored, WeldingAndRefinementCarryVertexColours) {
    Mesh m;
    // two triangles sharing an edge, with that edge's vertices duplicated: (1, 0) and (0, 1) twice each
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.normals.assign(6, glm::vec3(0, 0, 1));
    m.indices = {0, 1, 2, 3, 4, 5};
    const glm::vec4 red(1, 0, 0, 1), blue(0, 0, 1, 1);
    m.colors = {red, red, red, red, blue, blue}; // (1, 0) equal twice, (0, 1) red and blue
    Mesh welded = m;
    EXPECT_EQ(weldVertices(welded, 30.0f), 1u) << "only the pair of equal colours merges";
    ASSERT_EQ(welded.colors.size(), welded.positions.size());
    for (size_t i = 0; i < welded.positions.size(); ++i)
        if (welded.positions[i] == glm::vec3(0, 1, 0)) EXPECT_TRUE(welded.colors[i] == red || welded.colors[i] == blue);

    Mesh r;
    r.positions = {{0, 0, 0}, {4, 0, 0}, {0, 1, 0}};
    r.normals.assign(3, glm::vec3(0, 0, 1));
    r.indices = {0, 1, 2};
    r.colors = {red, blue, red};
    refineMesh(r, 2.5f); // the 4-long edge (and the hypotenuse) split once
    ASSERT_EQ(r.colors.size(), r.positions.size());
    bool found = false;
    for (size_t i = 3; i < r.positions.size(); ++i)
        if (r.positions[i] == glm::vec3(2, 0, 0)) {
            EXPECT_EQ(r.colors[i], glm::vec4(0.5f, 0.0f, 0.5f, 1.0f));
            found = true;
        }
    EXPECT_TRUE(found) << "the long edge's midpoint";
}

namespace {

// A small mesh to compress: a 5 x 4 grid of vertices (12 quads, 24 triangles) with uneven heights, and a colour
// per vertex (normalized unsigned bytes, to check that decoded attributes keep their accessor's type).
struct Grid {
    std::vector<glm::vec3> positions;
    std::vector<uint8_t> colors; // RGBA per vertex
    std::vector<uint32_t> indices;
};

Grid makeGrid() {
    Grid g;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) {
            g.positions.push_back(glm::vec3(0.25f * x, 0.3f * y, 0.01f * float((x * 7 + y * 3) % 5)));
            g.colors.insert(g.colors.end(), {uint8_t(x * 60), uint8_t(y * 80), uint8_t(200 - x * 10), 255});
        }
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) {
            const uint32_t a = uint32_t(y * 5 + x), b = a + 1, c = a + 5, d = a + 6;
            g.indices.insert(g.indices.end(), {a, b, c, c, b, d});
        }
    return g;
}

// The grid as an uncompressed file, the reference the compressed ones must decode to.
Scene loadPlainGrid(const Grid& g) {
    GltfBuilder b;
    const int pos = b.positions(g.positions);
    const int col = b.add(g.colors.data(), g.colors.size(), g.positions.size(), "VEC4", 5121, ",\"normalized\":true");
    const int idx = b.add(g.indices.data(), g.indices.size() * 4, g.indices.size(), "SCALAR", 5125);
    return loadScene(writeGltf("grid_plain", b.json(oneMesh("\"POSITION\":" + std::to_string(pos) +
                                                              ",\"COLOR_0\":" + std::to_string(col),
                                                          idx))))
        .value();
}

// The document's body with `primitive` (JSON) as its mesh's one primitive; `extension` in extensionsUsed and
// extensionsRequired.
std::string compressedBody(const std::string& primitive, const std::string& extension) {
    return "\"extensionsUsed\":[\"" + extension + "\"],\"extensionsRequired\":[\"" + extension +
           "\"],\"meshes\":[{\"name\":\"M\",\"primitives\":[" + primitive +
           "]}],\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0";
}

std::string compressedFile(const GltfBuilder& b, const std::string& primitive, const std::string& extension,
                           const std::string& moreBuffers = "") {
    return b.json(compressedBody(primitive, extension), "", moreBuffers);
}

// The grid Draco-compressed (positions quantized to 14 bits); `sequential` keeps the point and face order.
std::vector<uint8_t> dracoGrid(const Grid& g, bool sequential, int& positionId, int& colorId) {
    draco::Mesh mesh;
    mesh.set_num_points(uint32_t(g.positions.size()));
    draco::GeometryAttribute pa, ca;
    pa.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
    ca.Init(draco::GeometryAttribute::COLOR, nullptr, 4, draco::DT_UINT8, true, 4, 0);
    const int p = mesh.AddAttribute(pa, true, uint32_t(g.positions.size()));
    const int c = mesh.AddAttribute(ca, true, uint32_t(g.positions.size()));
    for (uint32_t i = 0; i < g.positions.size(); ++i) {
        mesh.attribute(p)->SetAttributeValue(draco::AttributeValueIndex(i), &g.positions[i]);
        mesh.attribute(c)->SetAttributeValue(draco::AttributeValueIndex(i), &g.colors[4 * i]);
    }
    for (size_t t = 0; t < g.indices.size(); t += 3)
        mesh.AddFace({draco::PointIndex(g.indices[t]), draco::PointIndex(g.indices[t + 1]),
                      draco::PointIndex(g.indices[t + 2])});
    positionId = int(mesh.attribute(p)->unique_id());
    colorId = int(mesh.attribute(c)->unique_id());
    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
    encoder.SetEncodingMethod(sequential ? draco::MESH_SEQUENTIAL_ENCODING : draco::MESH_EDGEBREAKER_ENCODING);
    draco::EncoderBuffer out;
    EXPECT_TRUE(encoder.EncodeMeshToBuffer(mesh, &out).ok());
    return std::vector<uint8_t>(out.data(), out.data() + out.size());
}

std::string dracoPrimitive(GltfBuilder& b, const std::vector<uint8_t>& stream, size_t points, size_t indexCount,
                           int positionId, int colorId) {
    const int view = b.view(stream.data(), stream.size());
    const int pos = b.accessor("{\"componentType\":5126,\"count\":" + std::to_string(points) + ",\"type\":\"VEC3\"}");
    const int col = b.accessor("{\"componentType\":5121,\"normalized\":true,\"count\":" + std::to_string(points) +
                               ",\"type\":\"VEC4\"}");
    const int idx = b.accessor("{\"componentType\":5125,\"count\":" + std::to_string(indexCount) + ",\"type\":\"SCALAR\"}");
    return "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"COLOR_0\":" + std::to_string(col) +
           "},\"indices\":" + std::to_string(idx) + ",\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":" +
           std::to_string(view) + ",\"attributes\":{\"POSITION\":" + std::to_string(positionId) +
           ",\"COLOR_0\":" + std::to_string(colorId) + "}}}}";
}

// Each triangle as its three corners' (position, colour), rotated to start at its smallest corner (the
// winding kept), positions rounded to a grid coarser than the quantization; sorted.
std::vector<std::array<float, 21>> triangleSet(const Mesh& m) {
    std::vector<std::array<float, 21>> out;
    auto corner = [&](uint32_t v) {
        std::array<float, 7> k{};
        for (int i = 0; i < 3; ++i) k[size_t(i)] = std::round(m.positions[v][i] * 1000.0f) / 1000.0f;
        for (int i = 0; i < 4; ++i) k[size_t(3 + i)] = m.colors[v][i];
        return k;
    };
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        std::array<std::array<float, 7>, 3> c = {corner(m.indices[t]), corner(m.indices[t + 1]), corner(m.indices[t + 2])};
        const int first = c[1] < c[0] && c[1] < c[2] ? 1 : c[2] < c[0] && c[2] < c[1] ? 2 : 0;
        std::array<float, 21> key{};
        for (int k = 0; k < 3; ++k) std::copy(c[size_t((first + k) % 3)].begin(), c[size_t((first + k) % 3)].end(), key.begin() + 7 * k);
        out.push_back(key);
    }
    std::sort(out.begin(), out.end());
    return out;
}

// Each triangle's corners rotated to start at its smallest index (winding kept), triangles in their order.
std::vector<uint32_t> rotatedToSmallest(std::vector<uint32_t> idx) {
    for (size_t t = 0; t + 2 < idx.size(); t += 3)
        while (idx[t] > idx[t + 1] || idx[t] > idx[t + 2]) std::rotate(idx.begin() + std::ptrdiff_t(t),
                                                                        idx.begin() + std::ptrdiff_t(t + 1),
                                                                        idx.begin() + std::ptrdiff_t(t + 3));
    return idx;
}

} // namespace

// A Draco-compressed primitive decodes to the mesh its uncompressed twin gives: with sequential encoding the
// same indices and colours exactly and positions within the 14-bit quantization; with edgebreaker (which
// reorders vertices) the same triangles, winding included.
TEST(GltfAuthored, DracoPrimitivesDecodeToTheUncompressedMesh) {
    const Grid g = makeGrid();
    const Scene plain = loadPlainGrid(g);
    const Mesh& want = plain.meshes[0];
    const float step = 0.9f / float((1 << 14) - 1); // the grid's largest extent over the quantization's steps
    for (bool sequential : {true, false}) {
        int positionId = -1, colorId = -1;
        const std::vector<uint8_t> stream = dracoGrid(g, sequential, positionId, colorId);
        GltfBuilder b;
        const std::string prim = dracoPrimitive(b, stream, g.positions.size(), g.indices.size(), positionId, colorId);
        Result<Scene> s = loadScene(writeGltf(sequential ? "draco_seq" : "draco_eb",
                                              compressedFile(b, prim, "KHR_draco_mesh_compression")).string());
        ASSERT_TRUE(s.ok()) << s.error().message;
        EXPECT_TRUE(s->warnings.empty()) << s->warnings.front();
        const Mesh& got = s->meshes[0];
        ASSERT_EQ(got.positions.size(), want.positions.size());
        ASSERT_EQ(got.indices.size(), want.indices.size());
        if (sequential) {
            EXPECT_EQ(got.indices, want.indices);
            EXPECT_EQ(got.colors, want.colors);
            for (size_t i = 0; i < got.positions.size(); ++i)
                for (int k = 0; k < 3; ++k) EXPECT_NEAR(got.positions[i][k], want.positions[i][k], step) << i;
        } else {
            EXPECT_EQ(triangleSet(got), triangleSet(want));
        }
    }
}

// An EXT_meshopt_compression file (positions as ATTRIBUTES, indices as TRIANGLES, compressed into buffer 0 with
// a fallback buffer that has no data), as .gltf and as .glb, decodes to the uncompressed mesh exactly.
TEST(GltfAuthored, MeshoptBufferViewsDecodeToTheUncompressedMesh) {
    const Grid g = makeGrid();
    const Scene plain = loadPlainGrid(g);
    for (bool binary : {false, true}) {
        GltfBuilder b;
        std::vector<uint8_t> vertices(meshopt_encodeVertexBufferBound(g.positions.size(), 12));
        vertices.resize(meshopt_encodeVertexBuffer(vertices.data(), vertices.size(), g.positions.data(),
                                                   g.positions.size(), 12));
        std::vector<uint8_t> indices(meshopt_encodeIndexBufferBound(g.indices.size(), g.positions.size()));
        indices.resize(meshopt_encodeIndexBuffer(indices.data(), indices.size(), g.indices.data(), g.indices.size()));
        std::vector<uint8_t> colors = g.colors;
        std::vector<uint8_t> colorStream(meshopt_encodeVertexBufferBound(g.positions.size(), 4));
        colorStream.resize(meshopt_encodeVertexBuffer(colorStream.data(), colorStream.size(), colors.data(),
                                                      g.positions.size(), 4));
        size_t fallbackBytes = 0;
        auto meshoptView = [&](const std::vector<uint8_t>& stream, size_t count, int stride, const char* mode) {
            const size_t offset = (b.bin.size() + 3) / 4 * 4;
            b.view(stream.data(), stream.size()); // the compressed bytes in buffer 0 (their own view unused)
            const size_t bytes = count * size_t(stride);
            const int v = b.viewJson("{\"buffer\":1,\"byteOffset\":" + std::to_string(fallbackBytes) +
                                     ",\"byteLength\":" + std::to_string(bytes) +
                                     ",\"extensions\":{\"EXT_meshopt_compression\":{\"buffer\":0,\"byteOffset\":" +
                                     std::to_string(offset) + ",\"byteLength\":" + std::to_string(stream.size()) +
                                     ",\"byteStride\":" + std::to_string(stride) + ",\"count\":" + std::to_string(count) +
                                     ",\"mode\":\"" + mode + "\"}}}");
            fallbackBytes += (bytes + 3) / 4 * 4;
            return v;
        };
        const int pv = meshoptView(vertices, g.positions.size(), 12, "ATTRIBUTES");
        const int cv = meshoptView(colorStream, g.positions.size(), 4, "ATTRIBUTES");
        const int iv = meshoptView(indices, g.indices.size(), 4, "TRIANGLES");
        const int pos = b.accessor("{\"bufferView\":" + std::to_string(pv) + ",\"componentType\":5126,\"count\":" +
                                   std::to_string(g.positions.size()) + ",\"type\":\"VEC3\"}");
        const int col = b.accessor("{\"bufferView\":" + std::to_string(cv) +
                                   ",\"componentType\":5121,\"normalized\":true,\"count\":" +
                                   std::to_string(g.positions.size()) + ",\"type\":\"VEC4\"}");
        const int idx = b.accessor("{\"bufferView\":" + std::to_string(iv) + ",\"componentType\":5125,\"count\":" +
                                   std::to_string(g.indices.size()) + ",\"type\":\"SCALAR\"}");
        const std::string prim = "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + ",\"COLOR_0\":" +
                                 std::to_string(col) + "},\"indices\":" + std::to_string(idx) + "}";
        const std::string fallback = ",{\"byteLength\":" + std::to_string(fallbackBytes) +
                                     ",\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}}";
        fs::path path;
        if (binary) {
            std::vector<uint8_t> glb = b.glb(compressedBody(prim, "EXT_meshopt_compression"), fallback);
            path = writeGltf("meshopt_glb", "").replace_extension(".glb");
            std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
        } else {
            path = writeGltf("meshopt", compressedFile(b, prim, "EXT_meshopt_compression", fallback));
        }
        Result<Scene> s = loadScene(path.string());
        ASSERT_TRUE(s.ok()) << s.error().message;
        const Mesh& got = s->meshes[0];
        EXPECT_EQ(got.positions, plain.meshes[0].positions) << (binary ? "glb" : "gltf");
        EXPECT_EQ(rotatedToSmallest(got.indices), rotatedToSmallest(plain.meshes[0].indices))
            << "the same triangles in the same order (meshopt may rotate a triangle's corners)";
        EXPECT_EQ(got.colors, plain.meshes[0].colors);
    }
}

// Malformed compressed data is an error in one line that names the file and the problem, never a crash: a
// Draco stream of garbage or cut short, and a meshopt view that claims more vertices than its data holds or an
// unknown mode.
TEST(GltfAuthored, MalformedCompressedDataIsAOneLineError) {
    const Grid g = makeGrid();
    int positionId = -1, colorId = -1;
    std::vector<uint8_t> stream = dracoGrid(g, false, positionId, colorId);
    auto expectError = [](const fs::path& path, const std::string& what) {
        Result<Scene> s = loadScene(path.string());
        ASSERT_FALSE(s.ok()) << what;
        const std::string& m = s.error().message;
        EXPECT_NE(m.find(path.filename().string()), std::string::npos) << m;
        EXPECT_NE(m.find(what), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    };
    for (size_t cut : {stream.size() / 2, size_t(3)}) {
        GltfBuilder b;
        std::vector<uint8_t> shortStream(stream.begin(), stream.begin() + std::ptrdiff_t(cut));
        const std::string prim = dracoPrimitive(b, shortStream, g.positions.size(), g.indices.size(), positionId, colorId);
        expectError(writeGltf("draco_cut" + std::to_string(cut), compressedFile(b, prim, "KHR_draco_mesh_compression")),
                    "Draco stream does not decode");
    }
    {
        GltfBuilder b;
        std::vector<uint8_t> garbage(200);
        for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = uint8_t(i * 37 + 11);
        const std::string prim = dracoPrimitive(b, garbage, g.positions.size(), g.indices.size(), positionId, colorId);
        expectError(writeGltf("draco_garbage", compressedFile(b, prim, "KHR_draco_mesh_compression")),
                    "Draco stream does not decode");
    }
    std::vector<uint8_t> vertices(meshopt_encodeVertexBufferBound(g.positions.size(), 12));
    vertices.resize(meshopt_encodeVertexBuffer(vertices.data(), vertices.size(), g.positions.data(), g.positions.size(), 12));
    for (const auto& [count, mode, what] :
         {std::tuple<size_t, std::string, std::string>{g.positions.size() * 4, "ATTRIBUTES", "does not decode"},
          {g.positions.size(), "VERTICES", "unknown mode"}}) {
        GltfBuilder b;
        b.view(vertices.data(), vertices.size());
        const int v = b.viewJson("{\"buffer\":1,\"byteLength\":" + std::to_string(count * 12) +
                                 ",\"extensions\":{\"EXT_meshopt_compression\":{\"buffer\":0,\"byteLength\":" +
                                 std::to_string(vertices.size()) + ",\"byteStride\":12,\"count\":" +
                                 std::to_string(count) + ",\"mode\":\"" + mode + "\"}}}");
        const int pos = b.accessor("{\"bufferView\":" + std::to_string(v) + ",\"componentType\":5126,\"count\":" +
                                   std::to_string(count) + ",\"type\":\"VEC3\"}");
        const std::string prim = "{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}";
        const std::string fallback = ",{\"byteLength\":" + std::to_string(count * 12) +
                                     ",\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}}";
        expectError(writeGltf("meshopt_bad_" + mode, compressedFile(b, prim, "EXT_meshopt_compression", fallback)), what);
    }
}

// doubleSided is read per primitive; --double-sided-sheets splits an open double-sided mesh into two sheets (the
// back one's normals negated, winding reversed, kBackSheetOffset of the diagonal behind, colours copied) and
// leaves single-sided meshes and closed double-sided solids as they are; the cache file names the variant.
TEST(GltfAuthored, DoubleSidedMeshesSplitIntoTwoSheetsOnRequest) {
    GltfBuilder b;
    const int pos = b.positions(kQuad), idx = b.indices(kQuadIndices);
    const int col = b.colors({{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 1, 1}});
    // a closed cube (8 corners, 12 triangles facing out)
    const std::vector<glm::vec3> cube = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                         {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
    const std::vector<uint16_t> cubeIdx = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                           2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    const int cubePos = b.positions(cube), cubeInd = b.indices(cubeIdx);
    auto prim = [](int p, int i, int material, int color) {
        return "{\"attributes\":{\"POSITION\":" + std::to_string(p) +
               (color >= 0 ? ",\"COLOR_0\":" + std::to_string(color) : "") + "},\"indices\":" + std::to_string(i) +
               ",\"material\":" + std::to_string(material) + "}";
    };
    const std::string body =
        "\"materials\":[{\"doubleSided\":true},{}],\"meshes\":[{\"name\":\"Double\",\"primitives\":[" +
        prim(pos, idx, 0, col) + "]},{\"name\":\"Single\",\"primitives\":[" + prim(pos, idx, 1, -1) +
        "]},{\"name\":\"Box\",\"primitives\":[" + prim(cubePos, cubeInd, 0, -1) +
        "]}],\"nodes\":[{\"mesh\":0,\"name\":\"D\"},{\"mesh\":1,\"name\":\"S\",\"translation\":[3,0,0]},"
        "{\"mesh\":2,\"name\":\"B\",\"translation\":[0,3,0],\"scale\":[2,2,2]}],\"scenes\":[{\"nodes\":[0,1,2]}]";
    const fs::path path = writeGltf("double_sided", b.json(body));
    Result<Scene> plain = loadScene(path.string());
    ASSERT_TRUE(plain.ok()) << plain.error().message;
    EXPECT_TRUE(plain->meshes[0].doubleSided);
    EXPECT_FALSE(plain->meshes[1].doubleSided);
    EXPECT_TRUE(plain->meshes[2].doubleSided);
    EXPECT_EQ(plain->vertexCount(), 4u + 4u + 8u) << "one sheet each without the option";
    LoadOptions options;
    options.doubleSidedSheets = true;
    Result<Scene> split = loadScene(path.string(), options);
    ASSERT_TRUE(split.ok()) << split.error().message;
    const Mesh& d = split->meshes[0];
    ASSERT_EQ(d.positions.size(), 8u);
    ASSERT_EQ(d.indices.size(), 12u);
    EXPECT_TRUE(d.backSheet);
    const float offset = kBackSheetOffset * glm::length(split->worldBounds().extent());
    for (size_t v = 0; v < 4; ++v) {
        EXPECT_EQ(d.normals[v + 4], -d.normals[v]);
        EXPECT_NEAR(glm::distance(d.positions[v + 4], d.positions[v] - offset * d.normals[v]), 0.0f, 1e-6f);
        EXPECT_EQ(d.colors[v + 4], d.colors[v]);
    }
    for (size_t t = 0; t < 2; ++t) { // the back triangle faces the other way
        auto faceNormal = [&](size_t at) {
            const glm::vec3 a = d.positions[d.indices[at]], bb = d.positions[d.indices[at + 1]],
                            c = d.positions[d.indices[at + 2]];
            return glm::normalize(glm::cross(bb - a, c - a));
        };
        EXPECT_NEAR(glm::dot(faceNormal(3 * t), faceNormal(6 + 3 * t)), -1.0f, 1e-6f);
        EXPECT_GT(glm::dot(faceNormal(6 + 3 * t), d.normals[4]), 0.99f) << "the back sheet's normals follow it";
    }
    EXPECT_EQ(split->meshes[1].positions.size(), 4u) << "single-sided: one sheet";
    EXPECT_EQ(split->meshes[2].positions.size(), 8u) << "a closed double-sided solid: its back faces are inside";
    EXPECT_EQ(loadVariant(options), ".sheets");
}

// The two sheets of an isolated double-sided quad see the whole sky each, the back sheet as the front, equal to
// the single sheet's values within the estimator's noise (neither shadows the other); a card under the quad
// shadows only the back sheet.
TEST(GltfAuthored, DoubleSidedSheetsAreUnshadowedByEachOther) {
    GltfBuilder b;
    std::vector<glm::vec3> grid; // 3 x 3 vertices, so that some have the quad all around them
    std::vector<uint16_t> gridIndices;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) grid.push_back(glm::vec3(0.5f * x, 0.5f * y, 0.0f));
    for (uint16_t y = 0; y < 2; ++y)
        for (uint16_t x = 0; x < 2; ++x) {
            const uint16_t a = uint16_t(y * 3 + x), c = uint16_t(a + 3);
            gridIndices.insert(gridIndices.end(), {a, uint16_t(a + 1), c, c, uint16_t(a + 1), uint16_t(c + 1)});
        }
    const int pos = b.positions(grid), idx = b.indices(gridIndices), cardIdx = b.indices(kQuadIndices);
    const std::vector<glm::vec3> box = {{-1.0f, -1.0f, -0.5f}, {2.0f, -1.0f, -0.5f}, {-1.0f, 2.0f, -0.5f},
                                        {2.0f, 2.0f, -0.5f}}; // a larger card under the quad, facing it
    const int boxPos = b.positions(box);
    auto file = [&](bool withCard) {
        std::string nodes = withCard ? "[0,1]" : "[0]";
        return b.json("\"materials\":[{\"doubleSided\":true}],\"meshes\":[{\"primitives\":[{\"attributes\":{"
                      "\"POSITION\":" + std::to_string(pos) + "},\"indices\":" + std::to_string(idx) +
                      ",\"material\":0}]},{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(boxPos) +
                      "},\"indices\":" + std::to_string(cardIdx) + "}]}],\"nodes\":[{\"mesh\":0},{\"mesh\":1}],"
                      "\"scenes\":[{\"nodes\":" + nodes + "}]");
    };
    LoadOptions sheets;
    sheets.doubleSidedSheets = true;
    const Scene one = loadScene(writeGltf("sheets_one", file(false)).string()).value();
    const Scene two = loadScene(writeGltf("sheets_two", file(false)).string(), sheets).value();
    const Scene card = loadScene(writeGltf("sheets_card", file(true)).string(), sheets).value();
    ASSERT_EQ(two.meshes[0].positions.size(), 18u);
    transfer::BakeRequest request;
    request.settings = {1024, 1, 1, false};
    request.cpu = true;
    const transfer::Result a = transfer::bakeScene(nullptr, one, request).value().result;
    const transfer::Result s = transfer::bakeScene(nullptr, two, request).value().result;
    const transfer::Result c = transfer::bakeScene(nullptr, card, request).value().result;
    const float open = a.coefficients[4]; // the unshadowed value (the same for every vertex of the quad)
    ASSERT_GT(open, 0.1f);
    for (uint32_t v = 0; v < 18; ++v)
        EXPECT_NEAR(s.coefficients[v], open, 0.03f * open) << (v < 9 ? "front" : "back") << " vertex " << v % 9;
    for (uint32_t v = 0; v < 9; ++v) {
        EXPECT_NEAR(c.coefficients[v], open, 0.03f * open) << "the card is behind the front sheet";
        EXPECT_LT(c.coefficients[9 + v], 0.9f * open) << "the card shadows the back sheet";
    }
}
