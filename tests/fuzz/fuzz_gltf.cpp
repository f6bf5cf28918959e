// tests/fuzz/fuzz_gltf.cpp: the glTF/GLB loader (loadScene), as `vkprt bake FILE` meets a file.
// The input is written as input.glb when it starts with the GLB magic, else as input.gltf, into a folder where
// the bundled scenes' external files resolve (their .bin buffers and textures are linked there), so that the
// bundled .gltf seeds load whole and their mutations reach past the JSON. The load options come from the input's
// length (defaults, --weld, --max-edge, --double-sided-sheets, --scene 1), so every option's pass is driven too.
// Promises checked: an error is one line naming the file; a loaded scene has what every later stage assumes
// (indices in range, one normal per position, finite values, objects naming meshes and textures that exist),
// and its warnings are one line each.
#include <cstring>
#include <filesystem>
#include <string>

#include "fuzz_common.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using namespace vkprt;

namespace {

// <work>/chess/ holds the input and links to every file the bundled scenes name relative to themselves
// (sphere_cube.bin; chess_set.bin and textures/; chess_board.bin and ../chess_set/).
fs::path inputFolder() {
    static const fs::path folder = [] {
        const fs::path scenes = fs::path(PRT_SOURCE_DIR) / "scenes";
        const fs::path dir = fuzz::workDir() / "chess";
        fs::create_directories(dir);
        std::error_code ignored;
        const std::pair<fs::path, fs::path> links[] = {
            {dir / "sphere_cube.bin", scenes / "sphere_cube.bin"},
            {dir / "chess_set.bin", scenes / "chess_set" / "chess_set.bin"},
            {dir / "chess_board.bin", scenes / "chess" / "chess_board.bin"},
            {dir / "textures", scenes / "chess_set" / "textures"},
            {fuzz::workDir() / "chess_set", scenes / "chess_set"},
        };
        for (const auto& [link, target] : links)
            if (fs::exists(target)) fs::create_symlink(target, link, ignored);
        return dir;
    }();
    return folder;
}

void checkScene(const Scene& s) {
    using fuzz::require;
    require(!s.objects.empty(), "a loaded scene without objects");
    for (const Mesh& m : s.meshes) {
        const size_t n = m.positions.size();
        require(m.normals.size() == n, "normals not one per position in " + m.name);
        require(m.uvs.empty() || m.uvs.size() == n, "uvs not one per position in " + m.name);
        require(m.colors.empty() || m.colors.size() == n, "colours not one per position in " + m.name);
        require(m.indices.size() % 3 == 0, "an index count not a multiple of 3 in " + m.name);
        for (uint32_t i : m.indices) require(i < n, "an index out of range in " + m.name);
        for (size_t v = 0; v < n; ++v) {
            for (int c = 0; c < 3; ++c)
                require(fuzz::finite(m.positions[v][c]) && fuzz::finite(m.normals[v][c]),
                        "a position or normal not finite in " + m.name);
            if (!m.uvs.empty()) require(fuzz::finite(m.uvs[v].x) && fuzz::finite(m.uvs[v].y), "a uv not finite");
            if (!m.colors.empty())
                for (int c = 0; c < 4; ++c)
                    require(m.colors[v][c] >= 0.0f && m.colors[v][c] <= 1.0f, "a colour outside [0, 1]");
        }
    }
    for (const Object& o : s.objects) {
        require(o.mesh < s.meshes.size(), "an object naming a mesh that does not exist: " + o.name);
        require(o.baseColorTexture < int(s.textures.size()), "an object naming a texture that does not exist");
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) require(fuzz::finite(o.worldFromObject[c][r]), "a transform not finite");
        require(o.alphaCutoff == o.alphaCutoff, "an alpha cutoff that is NaN");
    }
    for (const Texture& t : s.textures)
        require(t.rgba.size() == size_t(t.width) * t.height * 4, "a texture whose texels do not match its size");
    for (const std::string& w : s.warnings)
        require(w.find('\n') == std::string::npos && w.find('\r') == std::string::npos, "a warning of more than one line");
    for (const SceneCamera& c : s.cameras) require(fuzz::finite(c.yfovRadians), "a camera's field of view not finite");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::string path = fuzz::writeInput(inputFolder() / (binary ? "input.glb" : "input.gltf"), data, size);
    LoadOptions options;
    switch (size % 6) {
    case 1: options.weldDegrees = 60.0f; break;
    case 2: options.maxEdge = 0.25f; break;
    case 3: options.doubleSidedSheets = true; break;
    case 4: options.scene = 1; break;
    case 5: options.weldDegrees = 0.0f; break;
    default: break;
    }
    Result<Scene> scene = loadScene(path, options);
    if (!scene) {
        fuzz::note(scene.error().message);
        fuzz::requireOneLine(scene.error(), path + ": ");
    } else {
        fuzz::note("loaded: " + std::to_string(scene->objects.size()) + " objects, " +
                   std::to_string(scene->vertexCount()) + " vertices");
        checkScene(*scene);
    }
    return 0;
}
