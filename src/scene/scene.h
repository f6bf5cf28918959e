// src/scene/scene.h: the scene vkprt works on: meshes in object space and the objects that place them.
// Axes and units are glTF's: right-handed, +y up, -z forward, metres. One Object per (glTF node, triangle
// primitive); nodes that use the same glTF mesh share its Mesh (and, later, its bottom-level BVH).
// Loading lives in gltf_load.cpp; this file holds the plain data and the geometry helpers.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/error.h"

namespace vkprt {

struct Bounds {
    glm::vec3 min{std::numeric_limits<float>::max()};
    glm::vec3 max{std::numeric_limits<float>::lowest()};

    bool empty() const { return min.x > max.x; }
    void extend(glm::vec3 p) {
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
    void extend(const Bounds& b) {
        if (!b.empty()) { extend(b.min); extend(b.max); }
    }
    glm::vec3 center() const { return 0.5f * (min + max); }
    glm::vec3 extent() const { return max - min; }
    // The bounds of this box's eight corners under `m` (a conservative box for the transformed contents).
    Bounds transformed(const glm::mat4& m) const;
};

struct Mesh {
    std::string name;                // "<glTF mesh name>" or "<name>/<primitive index>" when it has several
    std::vector<glm::vec3> positions; // object space
    std::vector<glm::vec3> normals;   // object space, unit length, one per position
    std::vector<uint32_t> indices;    // triangle list, counter-clockwise seen from the front
    std::vector<glm::vec2> uvs;       // TEXCOORD_0, one per position, or empty; glTF's convention: (0, 0) is
                                      // the image's first (top-left) texel, v grows downwards
    std::vector<glm::vec4> colors;    // COLOR_0, linear RGBA in [0, 1] (alpha 1 for a VEC3 one), one per position,
                                      // or empty; it multiplies the base colour (Object::baseColor), its alpha
                                      // too where a cut-out tests it (shaders/shared/alpha_mask.h)
    Bounds bounds;
    bool normalsComputed = false;     // true when the file had none and they were derived from the triangles
    bool doubleSided = false;         // its material's doubleSided: both faces are meant to be seen (and lit)
    bool backSheet = false;           // splitDoubleSided made it two sheets: each face is its own vertices
    uint32_t triangleCount() const { return static_cast<uint32_t>(indices.size() / 3); }
};

struct Object {
    std::string name;      // unique: the node name, "<node>/<primitive>" when its mesh has several primitives
    std::string nodeName;  // the glTF node's name ("node<N>" when it has none)
    uint32_t node = 0;     // glTF node index
    uint32_t mesh = 0;     // index into Scene::meshes
    glm::mat4 worldFromObject{1.0f};
    glm::vec4 baseColor{1.0f}; // linear RGBA, glTF baseColorFactor
    int baseColorTexture = -1; // index into Scene::textures (multiplies baseColor), or -1; only when the mesh has uvs
    std::string material;
    // glTF alphaMode MASK: where the base colour's alpha (the texture's times baseColor.a) is below alphaCutoff,
    // rays pass through (shaders/shared/alpha_mask.h) and the textured display shows nothing. OPAQUE and BLEND
    // objects (BLEND with a warning) are opaque.
    bool alphaMask = false;
    float alphaCutoff = 0.5f;  // glTF's default
};

// A decoded base-colour texture (glTF texture = image + sampler).
struct Texture {
    enum class Wrap : uint8_t { Repeat, MirroredRepeat, ClampToEdge };
    std::string name;                 // the image's name or URI, for messages and the HUD
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;        // width*height*4, sRGB-encoded 8-bit, row 0 = the image's top
    Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
    glm::vec3 meanLinear{1.0f};       // the mean of the texels in linear RGB: the object's "diffuse colour"
                                      // where the viewer shows one colour per object
};

// A camera node of the file's scene: where it stands (its world transform; glTF cameras look down their -z with
// +y up) and its perspective lens. Orthographic cameras are listed too (`perspective` false), for a warning.
struct SceneCamera {
    std::string name;          // the node's name (node<N> when it has none)
    glm::mat4 worldFromCamera{1.0f};
    bool perspective = true;
    float yfovRadians = 0.8f;  // glTF's yfov
    float znear = 0.05f;
    float zfar = 0.0f;         // 0: infinite
};

struct Scene {
    std::string path;
    std::vector<Mesh> meshes;
    std::vector<Object> objects;
    std::vector<Texture> textures;
    std::vector<std::string> warnings; // features the file uses that vkprt does not, each named
    std::vector<SceneCamera> cameras;  // the scene's camera nodes, in node-tree order (depth first)

    const Object* findObject(std::string_view name) const;
    Bounds worldBounds() const;
    size_t vertexCount() const;   // over objects (a shared mesh counts once per object)
    size_t triangleCount() const; // over objects
};

// Recomputes `mesh.normals` as area-weighted averages of the adjacent triangles' normals. A vertex no
// triangle uses gets +y.
// True when the mesh is the outward-facing boundary of a solid: with vertices welded by exact position, every edge
// bounds exactly two triangles that run along it in opposite directions (closed, consistently wound), and the
// enclosed signed volume is positive (counter-clockwise seen from outside). Seen from outside, its back faces are
// then always behind its front faces, so culling them leaves every pixel as it was.
bool isOutwardClosedSurface(const Mesh& mesh);
void computeNormals(Mesh& mesh);
// Takes an object's normals to world space: the inverse transpose of worldFromObject's linear part (a normal
// stays perpendicular to its surface under non-uniform scale), not normalized. The one definition: the bake's
// inputs, the world-space export and the GPU object table (ObjectData::normalWorldFromObject) all use it.
glm::mat3 normalWorldFromObject(const glm::mat4& worldFromObject);
void computeBounds(Mesh& mesh);

// Welds coincident vertices, as the thesis did (its default scene went from 10,450 to 5,612 vertices): vertices
// with the same position (bit for bit: glTF splits a vertex at hard edges and seams at the same coordinates) and
// the same texture coordinate and vertex colour become one when their normals lie within `maxDegrees` of each other, so that hard
// edges (a cube's, at 90 degrees) stay hard. A vertex joins the first group of its position whose first
// member's normal is within the angle; the group's normal is its members' normalized sum. Indices follow;
// triangles keep their winding; degenerate ones (two corners welded into one) are dropped. Returns how many
// vertices were removed.
size_t weldVertices(Mesh& mesh, float maxDegrees);

// Splits every edge longer than `maxLength` (object units) at its midpoint until none is, red-green style: each
// pass marks the long edges, and a triangle with one, two or three marked edges becomes two, three or four, all
// with the winding they came from; a marked edge gets one midpoint vertex that both its triangles use, so the
// mesh stays without cracks. Midpoints take the mean of the two ends' position, texture coordinate and colour and their
// normalized mean normal. Returns the vertices added.
size_t refineMesh(Mesh& mesh, float maxLength);

// Renumbers the vertices along a Morton curve of their positions (in the mesh's bounds, 10 bits an axis; ties
// keep their order) and sorts the triangles by their lowest new vertex, keeping each one's winding: consecutive
// vertices then lie together, so that an update's 64-vertex chunks and the convergence filter's neighbourhoods
// cover patches, not the scatter that refineMesh's passes append. tools/make_chess_board.py does the same.
void orderVerticesLocally(Mesh& mesh);

// A double-sided surface as two single-sided sheets (LoadOptions::doubleSidedSheets): the mesh's vertices and
// triangles, then a copy of each vertex with its normal negated, moved `offset` (object units) along that
// negated normal, and each triangle again with its winding reversed (so the copy faces the other way). Texture
// coordinates and colours are copied. Each face then has vertices (and transfer) of its own, lit from its side.
// The offset keeps the back sheet out of the front one's contact band (shaders/shared/ray_intersect.h looks
// that far behind a ray's origin for front faces), a margin against the two coplanar sheets' rays meeting each
// other; tests/cpu/gltf_authored_test.cpp checks that neither shadows the other. Sets backSheet; returns the
// vertices added.
size_t splitDoubleSided(Mesh& mesh, float offset);

// Loads a glTF 2.0 scene (.gltf with external or embedded buffers, or .glb): one scene's node tree (the default,
// or LoadOptions::scene), its camera nodes, and the base-colour textures its objects use (PNG or JPEG, TEXCOORD_0). Errors name the file and say what
// is wrong in one line; unsupported features become Scene::warnings, and so does a texture that is missing or
// cannot be decoded (its object keeps its baseColorFactor alone).
// `scene`: the index of the glTF scene to load (--scene N); -1 takes the file's default scene (or scene 0, or
// with no scenes every root node). An index the file does not have is an Error naming the count.
// `weldDegrees` >= 0 (--weld): every mesh's vertices are welded after loading (weldVertices); then with
// `maxEdge` > 0 (--max-edge) every triangle edge longer than maxEdge times the scene's world-space diagonal is
// split (refineMesh, in each object's own units), so that large receivers get vertices enough to show a shadow.
struct LoadOptions {
    int scene = -1;
    float weldDegrees = -1.0f; // < 0: no welding
    float maxEdge = 0.0f;      // of the scene's diagonal; 0: no refinement
    // --double-sided-sheets: every double-sided mesh that is not a closed solid (isOutwardClosedSurface: its back
    // faces are inside it) is split into two sheets (splitDoubleSided), last of all, the back one
    // kBackSheetOffset times the scene's diagonal behind (in each object's smallest scale).
    bool doubleSidedSheets = false;
};
// Twice the bake's ray-origin offset epsilon (1e-4 of the diagonal, transfer::prepareInputs): a ray leaving either
// sheet meets the other at least 3 epsilon behind its origin, past the contact band's 2 epsilon.
constexpr float kBackSheetOffset = 2e-4f;
Result<Scene> loadScene(const std::string& path, const LoadOptions& options = {});
// The load options as part of a file name: "" for the defaults, else ".scene<N>", ".weld<DEG>", ".edge<F>", ".sheets" for
// those given (a bake cache file of the same scene file loaded otherwise is another file).
std::string loadVariant(const LoadOptions& options);

} // namespace vkprt
