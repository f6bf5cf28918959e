// tests/reference/cutout_scene.h: a generated cut-out scene for the alpha MASK tests (CPU, device and reference):
// a glTF file and its PNG written into a folder, then loaded as a user's file is. A 2 m floor (y = 0) and above
// it, at kCutoutHeight, a 1 m quad whose base-colour texture is a 4 x 4 checker of alpha 255 (opaque) and 0: the
// texel (i, j), i along +x, j along +z (u = x + 0.5, v = z + 0.5 on the quad; v downwards in the image), is
// opaque when i + j is even. Loaded with --max-edge so that the floor has a vertex under every cell's centre.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "scene/scene.h"

namespace vkprt::test {

inline constexpr float kCutoutHeight = 0.1f;
inline constexpr int kCutoutCells = 4; // per side, 0.25 m each
inline constexpr float kCutoutMaxEdge = 0.025f; // of the scene's diagonal (2.83 m): floor edges of 1/16 m

// The texel (cell) a point (x, z) under the quad lies under, and whether it is opaque. `vertexAlpha`: the quad's
// COLOR_0 alphas are 1 at x = -0.5 and 0 at x = 0.5 (alpha 0.5 - x, below the cutoff past x = 0), so only the
// checker's opaque cells with i < 2 stay opaque.
inline bool cutoutCellOpaque(int i, int j, bool vertexAlpha = false) {
    return (i + j) % 2 == 0 && (!vertexAlpha || i < 2);
}

// Writes cutout.gltf (and checker.png) into `dir` with the quad's material in `alphaMode` ("MASK", "OPAQUE",
// "BLEND"), and with `vertexAlpha` a COLOR_0 of white with the alphas above; returns the glTF's path.
inline std::string writeCutoutScene(const std::filesystem::path& dir, const std::string& alphaMode,
                                    bool vertexAlpha = false) {
    std::vector<uint8_t> rgba;
    for (int j = 0; j < kCutoutCells; ++j)
        for (int i = 0; i < kCutoutCells; ++i) {
            const uint8_t a = cutoutCellOpaque(i, j) ? 255 : 0;
            rgba.insert(rgba.end(), {200, 180, 120, a});
        }
    Status png = writePng((dir / "checker.png").string(), kCutoutCells, kCutoutCells, rgba.data());
    if (!png) throw std::runtime_error(png.error().message);
    // Buffer: floor positions, normals, quad positions, normals, quad uvs, indices (both quads).
    const float h = kCutoutHeight;
    const std::vector<float> floats = {
        -1, 0, -1, 1, 0, -1, 1, 0, 1, -1, 0, 1,                     // floor positions
        0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0,                         // normals (both quads)
        -0.5f, h, -0.5f, 0.5f, h, -0.5f, 0.5f, h, 0.5f, -0.5f, h, 0.5f, // quad positions
        0, 0, 1, 0, 1, 1, 0, 1};                                    // quad uvs: u = x + 0.5, v = z + 0.5
    const std::vector<uint16_t> indices = {0, 3, 2, 0, 2, 1}; // counter-clockwise seen from +y
    std::string bin(reinterpret_cast<const char*>(floats.data()), floats.size() * 4);
    bin.append(reinterpret_cast<const char*>(indices.data()), indices.size() * 2);
    const std::vector<float> colors = {1, 1, 1, 1, 1, 1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 1}; // at 188: quad COLOR_0
    bin.append(reinterpret_cast<const char*>(colors.data()), colors.size() * 4);
    std::ofstream(dir / "cutout.bin", std::ios::binary) << bin;
    const std::string json = R"({"asset":{"version":"2.0"},
"buffers":[{"uri":"cutout.bin","byteLength":)" + std::to_string(bin.size()) + R"(}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},
 {"buffer":0,"byteOffset":96,"byteLength":48},{"buffer":0,"byteOffset":144,"byteLength":32},
 {"buffer":0,"byteOffset":176,"byteLength":12},{"buffer":0,"byteOffset":188,"byteLength":64}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,0,-1],"max":[1,0,1]},
 {"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},
 {"bufferView":2,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,)" + std::to_string(h) +
                             R"(,-0.5],"max":[0.5,)" + std::to_string(h) + R"(,0.5]},
 {"bufferView":3,"componentType":5126,"count":4,"type":"VEC2"},
 {"bufferView":4,"componentType":5123,"count":6,"type":"SCALAR"},
 {"bufferView":5,"componentType":5126,"count":4,"type":"VEC4"}],
"images":[{"uri":"checker.png"}],
"samplers":[{"magFilter":9728,"minFilter":9728}],
"textures":[{"source":0,"sampler":0}],
"materials":[{"name":"floor","pbrMetallicRoughness":{"baseColorFactor":[0.8,0.8,0.8,1]}},
 {"name":"checker","alphaMode":")" + alphaMode + R"(","alphaCutoff":0.5,
  "pbrMetallicRoughness":{"baseColorTexture":{"index":0}},"doubleSided":true}],
"meshes":[{"name":"floor","primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":4,"material":0}]},
 {"name":"cutout","primitives":[{"attributes":{"POSITION":2,"NORMAL":1,"TEXCOORD_0":3)" +
                             std::string(vertexAlpha ? R"(,"COLOR_0":5)" : "") + R"(},"indices":4,"material":1}]}],
"nodes":[{"name":"Floor","mesh":0},{"name":"Cutout","mesh":1}],
"scenes":[{"nodes":[0,1]}],"scene":0})";
    std::ofstream(dir / "cutout.gltf") << json;
    return (dir / "cutout.gltf").string();
}

inline LoadOptions cutoutLoadOptions() {
    LoadOptions o;
    o.maxEdge = kCutoutMaxEdge;
    return o;
}

// The floor's vertices under the centres of the quad's cells (within 1 cm), each with whether its cell is opaque.
struct CellVertex {
    uint32_t vertex; // global (the bake's numbering: objects in order, each mesh's vertices in order)
    bool opaque;
};
inline std::vector<CellVertex> cutoutCellVertices(const Scene& scene, bool vertexAlpha = false) {
    std::vector<CellVertex> out;
    uint32_t first = 0;
    for (const Object& o : scene.objects) {
        const Mesh& mesh = scene.meshes[o.mesh];
        if (o.name == "Floor")
            for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
                const glm::vec3 p = mesh.positions[v];
                const float cx = (p.x + 0.5f) * kCutoutCells - 0.5f, cz = (p.z + 0.5f) * kCutoutCells - 0.5f;
                const int i = int(std::lround(cx)), j = int(std::lround(cz));
                if (i < 0 || j < 0 || i >= kCutoutCells || j >= kCutoutCells) continue;
                if (std::abs(cx - i) > 0.04f || std::abs(cz - j) > 0.04f) continue;
                out.push_back({first + v, cutoutCellOpaque(i, j, vertexAlpha)});
            }
        first += uint32_t(mesh.positions.size());
    }
    return out;
}

} // namespace vkprt::test
