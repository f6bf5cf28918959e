// tests/fuzz/make_seeds.cpp: writes the crafted seeds of the fuzz targets into DIR/<target>/ (tests/fuzz/corpus
// holds the committed output): small files that each reach one feature of the reader, so that the fuzzer starts
// from every branch worth mutating. The bundled scenes, probes and scripts are seeds too (tools/fuzz adds them).
//   build/fuzz/make_fuzz_seeds tests/fuzz/corpus
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <draco/compression/encode.h>
#include <meshoptimizer.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include "gltf_builder.h"
#include "image/image_io.h"
#include "transfer/cache.h"

namespace fs = std::filesystem;
using namespace vkprt;
using vkprt::test::GltfBuilder;

namespace {

fs::path root;

void put(const std::string& target, const std::string& name, const void* data, size_t size) {
    fs::create_directories(root / target);
    std::ofstream out(root / target / name, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), std::streamsize(size));
    if (!out) {
        std::fprintf(stderr, "make_fuzz_seeds: cannot write %s\n", (root / target / name).c_str());
        std::exit(1);
    }
}
void put(const std::string& target, const std::string& name, const std::string& text) {
    put(target, name, text.data(), text.size());
}
std::vector<uint8_t> readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::vector<glm::vec3> kQuad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const std::vector<uint16_t> kQuadIndices = {0, 1, 2, 0, 2, 3};

std::string oneMesh(const std::string& primitive, const std::string& more = "") {
    return "\"meshes\":[{\"name\":\"M\",\"primitives\":[" + primitive +
           "]}],\"nodes\":[{\"name\":\"N\",\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0" + more;
}

void gltfSeeds() {
    { // a plain quad: positions, normals, uvs, indices; as .gltf and .glb
        GltfBuilder b;
        const std::vector<glm::vec3> normals(4, glm::vec3(0, 0, 1));
        const int p = b.positions(kQuad), n = b.add(normals.data(), 48, 4, "VEC3", 5126);
        const int t = b.uvs({{0, 0}, {1, 0}, {1, 1}, {0, 1}}), i = b.indices(kQuadIndices);
        const std::string prim = "{\"attributes\":{\"POSITION\":" + std::to_string(p) + ",\"NORMAL\":" +
                                 std::to_string(n) + ",\"TEXCOORD_0\":" + std::to_string(t) + "},\"indices\":" +
                                 std::to_string(i) + "}";
        put("gltf", "quad.gltf", b.json(oneMesh(prim)));
        const std::vector<uint8_t> glb = b.glb(oneMesh(prim));
        put("gltf", "quad.glb", glb.data(), glb.size());
    }
    { // a textured cut-out with vertex colours, double-sided, KHR_texture_transform, a PNG in a data URI
        GltfBuilder b;
        const int p = b.positions(kQuad), t = b.uvs({{0, 0}, {1, 0}, {1, 1}, {0, 1}}), i = b.indices(kQuadIndices);
        const int c = b.colors({{1, 1, 1, 1}, {1, 0, 0, 0.2f}, {0, 1, 0, 1}, {0, 0, 1, 0.7f}});
        const uint8_t texels[2 * 2 * 4] = {255, 255, 255, 255, 0, 0, 0, 0, 0, 0, 0, 0, 255, 0, 0, 255};
        const fs::path png = fs::temp_directory_path() / "make_fuzz_seeds.png";
        if (!writePng(png.string(), 2, 2, texels)) std::exit(1);
        const std::string pngUri = "data:image/png;base64," + test::base64(readAll(png));
        fs::remove(png);
        const std::string prim = "{\"attributes\":{\"POSITION\":" + std::to_string(p) + ",\"TEXCOORD_0\":" +
                                 std::to_string(t) + ",\"COLOR_0\":" + std::to_string(c) + "},\"indices\":" +
                                 std::to_string(i) + ",\"material\":0}";
        put("gltf", "cutout.gltf",
            b.json(oneMesh(prim,
                           ",\"extensionsUsed\":[\"KHR_texture_transform\"],\"materials\":[{\"name\":\"Leaf\","
                           "\"alphaMode\":\"MASK\",\"alphaCutoff\":0.4,\"doubleSided\":true,\"pbrMetallicRoughness\":{"
                           "\"baseColorFactor\":[1,0.5,0.5,0.9],\"baseColorTexture\":{\"index\":0,\"extensions\":{"
                           "\"KHR_texture_transform\":{\"offset\":[0.5,0],\"rotation\":0.3,\"scale\":[2,2]}}}}}],"
                           "\"textures\":[{\"source\":0,\"sampler\":0}],\"samplers\":[{\"wrapS\":33648,"
                           "\"wrapT\":33071}],\"images\":[{\"uri\":\"" + pngUri + "\"}]")));
    }
    { // sparse positions and indices
        GltfBuilder b;
        const int pos = b.positions(kQuad);
        const uint32_t movedIndex[] = {3};
        const glm::vec3 movedValue[] = {{0, 2, 0}};
        const int mi = b.view(movedIndex, sizeof movedIndex), mv = b.view(movedValue, sizeof movedValue);
        const int sparsePos = b.accessor(
            "{\"bufferView\":" + std::to_string(0) + ",\"componentType\":5126,\"count\":4,\"type\":\"VEC3\","
            "\"min\":[0,0,0],\"max\":[1,2,0],\"sparse\":{\"count\":1,\"indices\":{\"bufferView\":" +
            std::to_string(mi) + ",\"componentType\":5125},\"values\":{\"bufferView\":" + std::to_string(mv) + "}}}");
        const uint16_t dense[] = {0, 1, 2, 0, 1, 2}, where[] = {4, 5}, what[] = {2, 3};
        const int di = b.view(dense, sizeof dense), wi = b.view(where, sizeof where), wv = b.view(what, sizeof what);
        const int idx = b.accessor("{\"bufferView\":" + std::to_string(di) +
                                   ",\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\",\"sparse\":{\"count\":2,"
                                   "\"indices\":{\"bufferView\":" + std::to_string(wi) +
                                   ",\"componentType\":5123},\"values\":{\"bufferView\":" + std::to_string(wv) + "}}}");
        (void)pos;
        put("gltf", "sparse.gltf",
            b.json(oneMesh("{\"attributes\":{\"POSITION\":" + std::to_string(sparsePos) + "},\"indices\":" +
                           std::to_string(idx) + "}")));
    }
    { // KHR_mesh_quantization: normalized short positions, byte normals; a triangle strip
        GltfBuilder b;
        const int16_t q[] = {0, 0, 0, 0, 32767, 0, 0, 0, 0, 32767, 0, 0, 32767, 32767, 0, 0};
        const int8_t n[] = {0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0};
        const int p = b.add(q, sizeof q, 4, "VEC3", 5122, ",\"normalized\":true,\"byteStride\":8");
        const int nn = b.add(n, sizeof n, 4, "VEC3", 5120, ",\"normalized\":true");
        put("gltf", "quantized.gltf",
            b.json(oneMesh("{\"mode\":5,\"attributes\":{\"POSITION\":" + std::to_string(p) + ",\"NORMAL\":" +
                               std::to_string(nn) + "}}",
                           ",\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"extensionsRequired\":["
                           "\"KHR_mesh_quantization\"]")));
    }
    { // two scenes, a camera, a node tree with a matrix, a mirroring scale and a shared mesh
        GltfBuilder b;
        const int p = b.positions(kQuad), i = b.indices(kQuadIndices);
        put("gltf", "scenes.gltf",
            b.json("\"meshes\":[{\"name\":\"M\",\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(p) +
                   "},\"indices\":" + std::to_string(i) + "}]}],\"cameras\":[{\"type\":\"perspective\","
                   "\"perspective\":{\"yfov\":0.7,\"znear\":0.1,\"aspectRatio\":1.5}}],\"nodes\":["
                   "{\"name\":\"Root\",\"children\":[1,2],\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,1,0,1]},"
                   "{\"name\":\"A\",\"mesh\":0,\"scale\":[-1,1,1]},"
                   "{\"name\":\"B\",\"mesh\":0,\"rotation\":[0,0.7071068,0,0.7071068],\"translation\":[2,0,0]},"
                   "{\"name\":\"Cam\",\"camera\":0,\"translation\":[0,1,5]},{\"name\":\"Other\",\"mesh\":0}],"
                   "\"scenes\":[{\"nodes\":[0,3]},{\"nodes\":[4]}],\"scene\":0"));
    }
    // A grid for the compressed meshes.
    std::vector<glm::vec3> grid;
    std::vector<uint32_t> gridIndices;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) grid.push_back({float(x), float(y), 0.1f * float(x * y)});
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 2; ++x) {
            const uint32_t v = y * 3 + x;
            gridIndices.insert(gridIndices.end(), {v, v + 1, v + 4, v, v + 4, v + 3});
        }
    { // KHR_draco_mesh_compression
        draco::Mesh mesh;
        mesh.set_num_points(uint32_t(grid.size()));
        draco::GeometryAttribute pa;
        pa.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
        const int a = mesh.AddAttribute(pa, true, uint32_t(grid.size()));
        for (uint32_t i = 0; i < grid.size(); ++i)
            mesh.attribute(a)->SetAttributeValue(draco::AttributeValueIndex(i), &grid[i]);
        for (size_t t = 0; t < gridIndices.size(); t += 3)
            mesh.AddFace({draco::PointIndex(gridIndices[t]), draco::PointIndex(gridIndices[t + 1]),
                          draco::PointIndex(gridIndices[t + 2])});
        draco::Encoder encoder;
        encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
        draco::EncoderBuffer out;
        if (!encoder.EncodeMeshToBuffer(mesh, &out).ok()) std::exit(1);
        GltfBuilder b;
        const int view = b.view(out.data(), out.size());
        const int pos = b.accessor("{\"componentType\":5126,\"count\":" + std::to_string(grid.size()) + ",\"type\":\"VEC3\"}");
        const int idx = b.accessor("{\"componentType\":5125,\"count\":" + std::to_string(gridIndices.size()) +
                                   ",\"type\":\"SCALAR\"}");
        put("gltf", "draco.gltf",
            b.json(oneMesh("{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "},\"indices\":" + std::to_string(idx) +
                               ",\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":" + std::to_string(view) +
                               ",\"attributes\":{\"POSITION\":" + std::to_string(mesh.attribute(a)->unique_id()) + "}}}}",
                           ",\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],\"extensionsRequired\":["
                           "\"KHR_draco_mesh_compression\"]")));
    }
    { // EXT_meshopt_compression, with a fallback buffer that has no data
        GltfBuilder b;
        std::vector<uint8_t> vertices(meshopt_encodeVertexBufferBound(grid.size(), 12));
        vertices.resize(meshopt_encodeVertexBuffer(vertices.data(), vertices.size(), grid.data(), grid.size(), 12));
        std::vector<uint8_t> indices(meshopt_encodeIndexBufferBound(gridIndices.size(), grid.size()));
        indices.resize(meshopt_encodeIndexBuffer(indices.data(), indices.size(), gridIndices.data(), gridIndices.size()));
        size_t fallback = 0;
        auto view = [&](const std::vector<uint8_t>& stream, size_t count, int stride, const char* mode) {
            const size_t offset = (b.bin.size() + 3) / 4 * 4;
            b.view(stream.data(), stream.size());
            const size_t bytes = count * size_t(stride);
            const int v = b.viewJson("{\"buffer\":1,\"byteOffset\":" + std::to_string(fallback) + ",\"byteLength\":" +
                                     std::to_string(bytes) + ",\"extensions\":{\"EXT_meshopt_compression\":{\"buffer\":0,"
                                     "\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" +
                                     std::to_string(stream.size()) + ",\"byteStride\":" + std::to_string(stride) +
                                     ",\"count\":" + std::to_string(count) + ",\"mode\":\"" + mode + "\"}}}");
            fallback += (bytes + 3) / 4 * 4;
            return v;
        };
        const int pv = view(vertices, grid.size(), 12, "ATTRIBUTES"), iv = view(indices, gridIndices.size(), 4, "TRIANGLES");
        const int pos = b.accessor("{\"bufferView\":" + std::to_string(pv) + ",\"componentType\":5126,\"count\":" +
                                   std::to_string(grid.size()) + ",\"type\":\"VEC3\"}");
        const int idx = b.accessor("{\"bufferView\":" + std::to_string(iv) + ",\"componentType\":5125,\"count\":" +
                                   std::to_string(gridIndices.size()) + ",\"type\":\"SCALAR\"}");
        const std::string body =
            oneMesh("{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "},\"indices\":" + std::to_string(idx) + "}",
                    ",\"extensionsUsed\":[\"EXT_meshopt_compression\"],\"extensionsRequired\":["
                    "\"EXT_meshopt_compression\"]");
        const std::string more = ",{\"byteLength\":" + std::to_string(fallback) +
                                 ",\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}}";
        put("gltf", "meshopt.gltf", b.json(body, "", more));
        const std::vector<uint8_t> glb = b.glb(body, more);
        put("gltf", "meshopt.glb", glb.data(), glb.size());
    }
}

void probeSeeds() {
    auto pattern = [](uint32_t w, uint32_t h) {
        std::vector<float> rgb(size_t(w) * h * 3);
        for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = float((i * 37) % 101) / 10.0f;
        return rgb;
    };
    const fs::path tmp = fs::temp_directory_path();
    struct Size { uint32_t w, h; const char* name; };
    for (Size s : {Size{16, 8, "latlong_rle.hdr"}, Size{4, 2, "latlong_flat.hdr"}, Size{8, 8, "angular.hdr"}}) {
        const std::vector<float> rgb = pattern(s.w, s.h);
        const fs::path p = tmp / s.name;
        if (!writeHdr(p.string(), s.w, s.h, rgb.data())) std::exit(1);
        const std::vector<uint8_t> bytes = readAll(p);
        put("hdr", s.name, bytes.data(), bytes.size());
        fs::remove(p);
    }
    // A hand-written header: the other RGBE magic, an EXPOSURE line, a flat scanline.
    std::string flat = "#?RGBE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n-Y 1 +X 2\n";
    flat += std::string("\x80\x40\x20\x81\x10\x20\x40\x82", 8);
    put("hdr", "rgbe_header.hdr", flat);

    for (bool half : {true, false}) {
        ImageRgba32f image{16, 8, {}};
        const std::vector<float> rgb = pattern(16, 8);
        for (size_t i = 0; i < 16 * 8; ++i)
            image.rgba.insert(image.rgba.end(), {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 1.0f});
        const fs::path p = tmp / "make_fuzz_seeds.exr";
        if (!writeExr(p.string(), image, half)) std::exit(1);
        const std::vector<uint8_t> bytes = readAll(p);
        put("exr", half ? "rgba_half.exr" : "rgba_float.exr", bytes.data(), bytes.size());
        fs::remove(p);
    }
    { // Y only, uncompressed, float, 8 x 8 (an angular map)
        const fs::path p = tmp / "make_fuzz_seeds_y.exr";
        Imf::Header header(8, 8);
        header.compression() = Imf::NO_COMPRESSION;
        header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
        std::vector<float> y(64);
        for (size_t i = 0; i < y.size(); ++i) y[i] = float(i) / 8.0f;
        Imf::FrameBuffer fb;
        fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(y.data()), sizeof(float), 8 * sizeof(float)));
        {
            Imf::OutputFile file(p.c_str(), header);
            file.setFrameBuffer(fb);
            file.writePixels(8);
        }
        const std::vector<uint8_t> bytes = readAll(p);
        put("exr", "y_float.exr", bytes.data(), bytes.size());
        fs::remove(p);
    }
    { // tiled, half RGB, RLE, 8 x 4 in 4 x 4 tiles
        const fs::path p = tmp / "make_fuzz_seeds_tiled.exr";
        Imf::Header header(8, 4);
        header.compression() = Imf::RLE_COMPRESSION;
        header.setTileDescription(Imf::TileDescription(4, 4, Imf::ONE_LEVEL));
        for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::HALF));
        std::vector<half> px(8 * 4 * 3);
        for (size_t i = 0; i < px.size(); ++i) px[i] = half(float(i % 7) * 0.5f);
        Imf::FrameBuffer fb;
        for (int c = 0; c < 3; ++c)
            fb.insert(std::string(1, "RGB"[c]),
                      Imf::Slice(Imf::HALF, reinterpret_cast<char*>(px.data() + c), 3 * sizeof(half), 8 * 3 * sizeof(half)));
        {
            Imf::TiledOutputFile file(p.c_str(), header);
            file.setFrameBuffer(fb);
            file.writeTiles(0, file.numXTiles() - 1, 0, file.numYTiles() - 1);
        }
        const std::vector<uint8_t> bytes = readAll(p);
        put("exr", "tiled_half.exr", bytes.data(), bytes.size());
        fs::remove(p);
    }
}

void cacheSeeds() {
    const fs::path tmp = fs::temp_directory_path();
    transfer::Settings settings{.samples = 16, .bands = 2, .seed = 3, .halfPrecision = false};
    transfer::Result r;
    r.bands = 2;
    r.samples = 16;
    r.vertexCount = 3;
    r.coefficients = {0.5f, 0.1f, -0.2f, 0.3f, 0.4f, 0.0f, 0.25f, -0.125f, 1.0f, 0.0f, 0.0f, 0.0f};
    r.visibilityWords = 1;
    r.visibility = {1u, 3u};
    r.raysTraced = 30;
    r.seconds = 0.5;
    r.device = "make_fuzz_seeds";
    const fs::path p = tmp / "make_fuzz_seeds.prtcache";
    if (!transfer::saveCache(p.string(), 0x0123456789abcdefull, settings, r, "/scenes/two objects.gltf")) std::exit(1);
    std::vector<uint8_t> bytes = readAll(p);
    put("cache", "cache.prtcache", bytes.data(), bytes.size());
    // The same with no scene path recorded (fp16 shown transfer).
    settings.halfPrecision = true;
    if (!transfer::saveCache(p.string(), 42, settings, r, "")) std::exit(1);
    bytes = readAll(p);
    put("cache", "cache_noscene_fp16.prtcache", bytes.data(), bytes.size());
    fs::remove(p);

    transfer::BakeStateShape shape{.sumWords = 24, .outputWords = 12, .visibilityWords = 2, .counterWords = 3,
                                   .jobCount = 1};
    transfer::BakeState state;
    state.samplesPerDispatch = 8;
    state.nextItem = 1;
    state.doneVertexSamples = 24;
    state.seconds = 0.25;
    for (uint32_t i = 0; i < 24; ++i) state.sums.push_back(0x3f800000u + i);
    state.outputs.assign(12, 0x3e800000u);
    state.visibility = {1u, 3u};
    state.counters = {24u, 20u, 0u};
    const fs::path q = tmp / "make_fuzz_seeds.prtcache.partial";
    if (!transfer::savePartialBake(q.string(), 7, settings, 3, 2, shape, state, "scene.glb")) std::exit(1);
    bytes = readAll(q);
    put("cache", "partial.prtcache.partial", bytes.data(), bytes.size());
    fs::remove(q);
}

void scriptSeeds() {
    put("script", "every_action.json",
        "{\"duration\": 4.0, \"events\": ["
        "{\"t\": 0.0, \"object\": \"Cube\", \"translate\": [0.5, 0, -0.25], \"over\": 1.0},"
        "{\"t\": 0.5, \"object\": \"Sphere\", \"rotate\": [0, 1, 0, 90], \"over\": 0.5},"
        "{\"t\": 1.0, \"object\": \"Cube\", \"scale\": [1, 2, 0.5], \"over\": 0.25},"
        "{\"t\": 1.0, \"object\": \"Cube\", \"scale\": 1.5},"
        "{\"t\": 1.5, \"object\": \"Floor\", \"deform\": \"bend\", \"amount\": 0.2},"
        "{\"t\": 1.6, \"object\": \"Floor\", \"deform\": \"wave\", \"amount\": 0.1, \"frequency\": 2, \"over\": 0.5},"
        "{\"t\": 2.0, \"lighting_rotate\": [1, 0, 0, 45], \"over\": 1.0},"
        "{\"t\": 2.5, \"probe\": \"scenes/probes/lebombo_1k.hdr\"},"
        "{\"t\": 3.0, \"camera\": {\"eye\": [0, 2, 6], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"fov\": 50}, "
        "\"over\": 0.5},"
        "{\"t\": 3.5, \"samples\": 128}],"
        "\"captures\": [{\"t\": 0.0, \"file\": \"a.png\"}, {\"t\": 3.9, \"file\": \"b.png\"}]}\n");
    put("script", "minimal.json", "{\"duration\": 1}");
    put("script", "escapes.json",
        "{\"duration\": 1e0, \"events\": [{\"t\": 0, \"object\": \"Cu\\u0062e\", \"translate\": [1E-2, -0.0, 2.5e+1]}],"
        " \"captures\": [{\"t\": 1, \"file\": \"out \\\"x\\\"\\\\y.png\"}]}");
}

void cliSeeds() {
    auto line = [](std::initializer_list<const char*> args) {
        std::string s;
        for (const char* a : args) {
            if (!s.empty()) s += '\0';
            s += a;
        }
        return s;
    };
    put("cli", "render.args", line({"render", "scenes/sphere_cube.gltf", "--out", "x.png", "--width", "320", "--height",
                                     "200", "--samples=64", "--probe", "p.hdr", "--probe-layout", "angular", "--device", "0"}));
    put("cli", "bake.args", line({"bake", "a.gltf", "--bands", "3", "--seed", "7", "--cache", "c", "--weld", "30",
                                   "--max-edge", "0.05", "--json", "--progress", "--fp16"}));
    put("cli", "bench.args", line({"bench", "a.gltf", "--script", "s.json", "--fixed-step", "0.05", "--frame-cap", "0",
                                    "--report", "r.json", "--validate"}));
    put("cli", "view.args", line({"view", "a.glb", "--scene", "1", "--double-sided-sheets", "--window", "hanning",
                                   "--window-strength", "1.5", "--tonemap", "aces", "--converge-filter", "on"}));
    put("cli", "sh.args", line({"sh", "p.exr", "--bands", "4", "--window", "hanning"}));
    put("cli", "cache.args", line({"cache", "list", "--json", "--cache", "d"}));
    put("cli", "help.args", line({"demo", "--help"}));
    put("cli", "devices.args", line({"devices", "--verbose", "--validate-sync"}));
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n");
        return 2;
    }
    root = argv[1];
    gltfSeeds();
    probeSeeds();
    cacheSeeds();
    scriptSeeds();
    cliSeeds();
    std::printf("make_fuzz_seeds: seeds written under %s\n", root.c_str());
    return 0;
}
