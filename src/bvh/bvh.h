// src/bvh/bvh.h: the two-level BVH over a Scene, flattened into the records of shaders/shared/bvh_types.h, and
// the CPU traversal that is the reference for the GPU's. Builders: blas_build.cpp (binned SAH, bottom levels),
// tlas_build.cpp (top level, instances); traversal: traverse_cpu.cpp.
//  - One bottom level (BLAS) per Scene::meshes entry, in object space, however many objects use the mesh; all
//    BLASes share `blasNodes` and `triangles`, refs are absolute indices. One top level (TLAS) over one
//    BvhInstance per Scene::objects entry; its leaves' refs index `instances`, which is in leaf order.
//  - Nodes are written depth first: a level's root first, an inner child A right after its parent.
//  - Depth = nodes on the longest root-to-leaf path (a lone root has depth 1); builders keep every level's depth
//    <= BVH_MAX_STACK (asserted), so a traversal stack of BVH_MAX_STACK node indices per level is enough when a
//    visit pushes at most its two inner children.
//  - Every stored box is padded outward (see boxPadding). An absent child (a level with 0 or 1 primitives) has
//    the box kAbsentMin..kAbsentMax, which rayBoxEntry rejects for every ray, count 1 and ref 0.
//  - Builds are deterministic: the same Scene and options give the same bytes.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"
#include "shared/bvh_types.h"

namespace vkprt::bvh {

// Box padding as a fraction of the scene's size. rayBoxEntry's slab distances carry rounding errors of a few
// ulps of the distances involved, and the GPU's reciprocal is not even correctly rounded, while the triangle test
// is exact and identical on both sides. A box padded by 1e-5 of the scene's size (about 80 float ulps of it)
// therefore contains every point the triangle test can hit with room to spare, for rays that start within ~50
// scene diagonals, so neither traversal ever skips a hit; the cost is a negligible share of extra box hits.
inline constexpr float kBoxPaddingRelative = 1e-5f;

// The absent child's box. It is not the usual min = +inf, max = -inf: rayBoxEntry orders each slab's two
// distances, which turns that inverted box into an infinite one. Here the x slab sits at +inf and the y slab at
// -inf, so for any ray one of them gives the interval {-inf} (leave = -inf < 0 <= enter) or both give {+inf}
// (enter = +inf while leave <= the finite z slab distance): a miss for every origin, direction and tMax.
inline constexpr float kInf = std::numeric_limits<float>::infinity();
inline const glm::vec3 kAbsentMin{kInf, -kInf, 0.0f};
inline const glm::vec3 kAbsentMax{kInf, -kInf, 0.0f};

// Triangles whose edges are parallel to within kDegenerateSine (|e1 x e2| <= kDegenerateSine |e1| |e2|, in double)
// are stored with e1 = e2 = 0, so that rayHitsTriangle's det is exactly 0 and no device ever hits them. For them
// the division-free test compares rounding noise with rounding noise (det, u, v and t all near 0) and reports
// "hits" at arbitrary t, far outside their boxes, so traversals would disagree with each other and with brute
// force. Their area is at most kDegenerateSine / 2 |e1| |e2|: nothing a shadow could show. They keep their leaf
// slot and index (v0.w) like every other triangle.
inline constexpr double kDegenerateSine = 1e-4;
inline bool isDegenerateTriangle(glm::vec3 e1, glm::vec3 e2) {
    glm::dvec3 a(e1), b(e2);
    glm::dvec3 n = glm::cross(a, b);
    return glm::dot(n, n) <= kDegenerateSine * kDegenerateSine * glm::dot(a, a) * glm::dot(b, b);
}

// Binned SAH (ranges of at most 16 primitives get the exact sweep over their sorted centroids). The defaults, as
// measured by tools/bench_bvh (--sweep) on the default scene and a 1M-triangle sphere:
//  - traversalCost = intersectionCost = 1: a node visit fetches 64 bytes and runs two slab tests, a triangle
//    fetches 48 bytes and runs one test; the GPU traversal is bound by those fetches.
//  - BLASes: 32 bins on all three axes. 32 bins lower the SAH cost by 4% (default scene) and 1% (sphere) against
//    16, for ~6% more build time; all axes lower it by 1.5% and 3.5% against the largest centroid axis alone,
//    for ~1.3x the build time. BLASes are built once per scene load, and traced billions of times.
//  - The TLAS is rebuilt whenever objects move: 16 bins on the largest axis only (2% higher SAH cost, half the
//    rebuild time of all axes).
//  - Leaves: up to 4 triangles and up to 2 instances, where SAH says so; entering an instance (a ray transform
//    and its BLAS root's visit) costs about 4 node visits.
struct BuildOptions {
    uint32_t bins = 32;                // BLAS SAH bins per axis (at most kMaxBins)
    uint32_t tlasBins = 16;
    bool binAllAxes = true;            // BLAS: all three axes (false: only the largest centroid extent)
    bool tlasBinAllAxes = false;
    uint32_t maxLeafTriangles = 4;     // a BLAS leaf holds 1..maxLeafTriangles
    uint32_t maxLeafInstances = 2;     // a TLAS leaf holds 1..maxLeafInstances
    float traversalCost = 1.0f;        // one node visit (two box tests), in units of one triangle test
    float intersectionCost = 1.0f;     // one triangle test
    float instanceCost = 4.0f;         // entering an instance
    uint32_t maxDepth = BVH_MAX_STACK; // deeper subtrees switch to median splits (tests lower it)
};
inline constexpr uint32_t kMaxBins = 64;

struct BlasInfo {
    uint32_t rootNode = 0, nodeCount = 0;          // nodes [rootNode, rootNode + nodeCount) of blasNodes
    uint32_t firstTriangle = 0, triangleCount = 0; // triangles [first, first + count) in leaf order
    uint32_t depth = 0, leafCount = 0, forcedMedianSplits = 0;
    uint32_t degenerateTriangles = 0; // stored with zero edges (isDegenerateTriangle)
    Bounds bounds;        // the triangles' object-space bounds, unpadded (empty for a mesh without triangles)
    float padding = 0.0f; // object-space padding of this BLAS's boxes
    float sahCost = 0.0f; // SAH cost: expected node visits + triangle tests (weighted as above) per ray
                          // through the root's box, rays uniformly distributed
    bool convex = false;  // cannotShadowItself(mesh): rays from its own vertices skip it
};

// True when no ray from one of the mesh's vertices, above its tangent plane, can hit the mesh again: the mesh
// is planar, or closed (vertices welded by position), connected and locally convex. Then BvhInstance::info.w
// has BVH_INSTANCE_CONVEX and traversals that know the ray's own object skip that instance.
bool cannotShadowItself(const Mesh& mesh);

struct BuildStats {
    double blasSeconds = 0.0, tlasSeconds = 0.0;
    double trianglesPerSecond = 0.0;         // BLAS triangles (each mesh once) per BLAS-build second
    uint32_t blasNodeCount = 0, blasLeafCount = 0, tlasNodeCount = 0, tlasLeafCount = 0;
    uint32_t degenerateTriangles = 0;
    float blasSahCost = 0.0f;                // triangle-weighted mean over the BLASes
    float tlasSahCost = 0.0f;                // the same for the TLAS, entering an instance costing instanceCost
    uint32_t forcedMedianSplits = 0;         // BLAS SAH splits replaced by median ones to keep depth <= maxDepth
    uint32_t tlasForcedMedianSplits = 0;
};

struct BvhScene {
    std::vector<gpu::BvhNode> blasNodes;
    std::vector<gpu::BvhTriangle> triangles;
    std::vector<BlasInfo> blases; // per Scene::meshes entry
    std::vector<gpu::BvhNode> tlasNodes;
    std::vector<gpu::BvhInstance> instances; // per Scene::objects entry, in TLAS leaf order
    uint32_t tlasDepth = 0, maxBlasDepth = 0;
    float padding = 0.0f; // world-space padding of the TLAS boxes: boxPadding's formula on the instance boxes
    BuildOptions options;
    BuildStats stats;
    // Cut-outs (alphaMode MASK): the words of shaders/shared/alpha_mask.h, and per Scene::objects entry its
    // record's first word, or kNoAlphaMask (opaque: OPAQUE and BLEND objects, and masks opaque everywhere).
    // Empty when no object has a cut-out, and then the device leaves the alpha test out of its pipeline.
    std::vector<uint32_t> alphaWords;
    std::vector<uint32_t> alphaRecords;
    bool hasAlphaMasks() const { return !alphaWords.empty(); }
};
inline constexpr uint32_t kNoAlphaMask = 0xFFFFFFFFu;

// Fills alphaWords and alphaRecords from the scene's MASK objects (alpha_mask.cpp; buildBvh calls it): one
// thresholded bit mask per (texture, factor alpha, cutoff), one set of per-triangle texture coordinates per mesh.
void buildAlphaMasks(const Scene& scene, BvhScene& bvh);
// The alpha test: whether the ray o + t d (the instance's object space) that hit `triangle` of the object with
// `record` meets an opaque texel there (shaders/shared/alpha_mask.h).
bool alphaOpaque(const BvhScene& bvh, uint32_t record, const gpu::BvhTriangle& triangle, glm::vec3 o, glm::vec3 d);

// World-space box padding: kBoxPaddingRelative * (the scene's world-space diagonal, or its largest coordinate
// magnitude when that is larger, so that the padding never drowns in the rounding of far-off coordinates).
// Uses Scene::worldBounds, so Mesh::bounds must be current (loadScene and computeBounds keep them).
float boxPadding(const Scene& scene);

// Both levels from scratch. BLAS i's padding is the world padding mapped into mesh i's object space through the
// most shrinking instance that uses it (and at least kBoxPaddingRelative of its own coordinates).
BvhScene buildBvh(const Scene& scene, const BuildOptions& options = {});

// Rebuilds only the top level (instances, tlasNodes, padding, tlasDepth, TLAS stats) after objects moved. The
// scene must have the same objects and meshes as at buildBvh. BLAS paddings stay as built, which stays safe
// while no object shrinks by more than ~10x and the scene grows by less than ~10x; beyond that, call buildBvh.
void rebuildTopLevel(BvhScene& bvh, const Scene& scene);

// The rows of objectFromWorld = inverse(worldFromObject), computed in double and rounded once; worldFromObject is
// taken as affine (its last row as 0, 0, 0, 1). A singular transform gives zero rows: every ray then maps to
// o = d = 0, which the triangle test never hits.
std::array<glm::vec4, 3> objectFromWorldRows(const glm::mat4& worldFromObject);

// ---- the builder both levels share (blas_build.cpp) --------------------------------------------------------

// One primitive to build over: its box (w unused, 0: four lanes for SIMD min and max), the point it is binned by,
// and its caller-side index.
struct BuildPrimitive {
    glm::vec4 lo, hi;
    glm::vec3 centroid;
    uint32_t index;
};

struct SahParams {
    uint32_t bins = 16, maxLeaf = 4, maxDepth = BVH_MAX_STACK;
    bool allAxes = true;
    float traversalCost = 1.0f, primitiveCost = 1.0f;
};

struct TreeInfo {
    uint32_t root = 0, nodeCount = 0, leafCount = 0, depth = 0, forcedMedianSplits = 0;
    float sahCost = 0.0f;
    Bounds bounds; // of all primitives, unpadded
};

// Appends one level's nodes to `nodes` (the root first) and reorders `prims` into leaf order: a leaf child with
// ref r covers prims[r - firstRef ..]. Inner refs are absolute indices into `nodes`.
TreeInfo buildNodes(std::span<BuildPrimitive> prims, const SahParams& params, float padding, uint32_t firstRef,
                    std::vector<gpu::BvhNode>& nodes);

// One mesh's BLAS, appended to `nodes` and `triangles`.
BlasInfo buildBlas(const Mesh& mesh, const BuildOptions& options, float paddingObject,
                   std::vector<gpu::BvhNode>& nodes, std::vector<gpu::BvhTriangle>& triangles);

// ---- node access, for the traversal and the tests ----------------------------------------------------------

struct ChildSlot {
    glm::vec3 lo, hi;            // padded
    uint32_t ref = 0, count = 0; // count 0: inner node `ref`; otherwise a leaf of `count` primitives at `ref`
};
inline ChildSlot childA(const gpu::BvhNode& node) {
    return {glm::vec3(node.aMin), glm::vec3(node.aMax), std::bit_cast<uint32_t>(node.aMin.w),
            std::bit_cast<uint32_t>(node.aMax.w)};
}
inline ChildSlot childB(const gpu::BvhNode& node) {
    return {glm::vec3(node.bMin), glm::vec3(node.bMax), std::bit_cast<uint32_t>(node.bMin.w),
            std::bit_cast<uint32_t>(node.bMax.w)};
}
inline bool isAbsent(const ChildSlot& child) { return child.lo.x == kInf && child.hi.y == -kInf; }

// ---- CPU traversal (traverse_cpu.cpp) -----------------------------------------------------------------------
// Rays are origin + t * direction, hits decided by rayHitsTriangle with tMin as its contact band: either side at
// tMin < t < tMax (tMax may be +inf), within [-tMin, tMin] front faces and, from inside a solid, back faces (see there);
// boxes are entered from t = -tMin. The
// direction need not be unit length and is never renormalised, so t is the same in world and object space.
// The TLAS root is tlasNodes[0]. A child counts as hit when rayBoxEntry(...) < tMax
// (strictly: its miss value tMax + 1 rounds to tMax once tMax >= 2^24, and is +inf for tMax = +inf; a box entered
// only at tMax cannot hold a hit below tMax, padding included). Nearer child first; ties: child A.

// Hits on triangles of an instance with a cut-out (BVH_INSTANCE_ALPHA_MASK) count only where alphaOpaque says so;
// the others go on as if the triangle were not there.
// Any hit, with early exit. `hitObject` (if given) receives the Scene::objects index of the object hit. A ray
// from a vertex of object `selfObject` (above that vertex's horizon) skips that object when it cannot shadow
// itself (BlasInfo::convex); pass kNoObject for rays from elsewhere.
inline constexpr uint32_t kNoObject = 0xFFFFFFFFu;
bool occluded(const BvhScene& bvh, glm::vec3 originWorld, glm::vec3 directionWorld, float tMin, float tMax,
              uint32_t* hitObject = nullptr, uint32_t selfObject = kNoObject);

struct RayHit {
    float t = 0.0f;        // exact (divided) distance parameter of the nearest hit
    uint32_t object = 0;   // Scene::objects index
    uint32_t triangle = 0; // triangle index in its mesh
};
// The nearest hit (for picking). Which triangles are hit is decided by rayHitsTriangle with the ray's own tMin and
// tMax, exactly as in occluded(); their distances are then computed in double with a division, and the smallest
// wins (only box culling follows it). So closestHit hits exactly when occluded() does.
std::optional<RayHit> closestHit(const BvhScene& bvh, glm::vec3 originWorld, glm::vec3 directionWorld, float tMin,
                                 float tMax);

} // namespace vkprt::bvh
