// tests/cpu/bvh_test.cpp: the BVH builders and CPU traversal (src/bvh/bvh.h): every triangle in exactly one leaf,
// child boxes around their contents and inside their parents, depth bookkeeping, byte-identical rebuilds, the
// absent-child box, and traversal equal to brute force (the same triangle test and ray transform over every
// instance and triangle) ray by ray, over several scenes and kinds of rays; TLAS rebuilds equal fresh builds.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bvh/bvh.h"
#include "scene/scene.h"
#include "shared/ray_intersect.h"

namespace vkprt::bvh {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

uint32_t bitsOf(float f) { return std::bit_cast<uint32_t>(f); }

// ---- scenes ---------------------------------------------------------------------------------------------

Mesh makeMesh(std::string name, std::vector<glm::vec3> positions, std::vector<uint32_t> indices) {
    Mesh mesh;
    mesh.name = std::move(name);
    mesh.positions = std::move(positions);
    mesh.indices = std::move(indices);
    computeNormals(mesh);
    computeBounds(mesh);
    return mesh;
}

Mesh sphereMesh(int rings, int segments) {
    std::vector<glm::vec3> p;
    std::vector<uint32_t> idx;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s <= segments; ++s) {
            float theta = 3.14159265f * r / rings, phi = 6.2831853f * s / segments;
            p.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
        }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            uint32_t a = r * (segments + 1) + s, b = a + segments + 1;
            idx.insert(idx.end(), {a, b, a + 1, a + 1, b, b + 1}); // the poles' slivers have zero area
        }
    return makeMesh("sphere", p, idx);
}

Mesh singleTriangleMesh() { return makeMesh("one", {{-1, 0, -1}, {1, 0, -1}, {0, 0.5f, 1}}, {0, 1, 2}); }

// Triangles whose float centroids all equal (0, 0, 0): c = -(a + b) makes (a + b) + c exactly 0. Some have zero
// area (a line through the origin, or a point).
Mesh coincidentCentroidMesh(int count) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<glm::vec3> p;
    std::vector<uint32_t> idx;
    for (int i = 0; i < count; ++i) {
        glm::vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
        if (i % 10 == 3) b = -a;              // zero area: a line
        if (i % 10 == 7) a = b = glm::vec3(0); // zero area: a point
        glm::vec3 c = -(a + b);
        uint32_t base = static_cast<uint32_t>(p.size());
        p.insert(p.end(), {a, b, c});
        idx.insert(idx.end(), {base, base + 1, base + 2});
    }
    return makeMesh("coincident", p, idx);
}

// Tiny triangles at x = 1.2^i: SAH would peel them off one by one into a deep chain.
Mesh geometricMesh(int count) {
    std::vector<glm::vec3> p;
    std::vector<uint32_t> idx;
    for (int i = 0; i < count; ++i) {
        float x = std::pow(1.2f, float(i) * 0.25f), s = 0.001f * x;
        uint32_t base = static_cast<uint32_t>(p.size());
        p.insert(p.end(), {{x, 0, 0}, {x + s, s, 0}, {x, s, s}});
        idx.insert(idx.end(), {base, base + 1, base + 2});
    }
    return makeMesh("geometric", p, idx);
}

Object makeObject(uint32_t mesh, const glm::mat4& worldFromObject, std::string name) {
    Object object;
    object.name = object.nodeName = std::move(name);
    object.mesh = mesh;
    object.worldFromObject = worldFromObject;
    return object;
}

Scene singleMeshScene(Mesh mesh, const glm::mat4& worldFromObject = glm::mat4(1.0f)) {
    Scene scene;
    scene.meshes.push_back(std::move(mesh));
    scene.objects.push_back(makeObject(0, worldFromObject, "only"));
    return scene;
}

glm::mat4 randomTransform(std::mt19937& rng, float spread) {
    std::normal_distribution<float> n;
    std::uniform_real_distribution<float> u(0.3f, 2.0f), t(-spread, spread);
    glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(t(rng), t(rng), t(rng)));
    m = m * glm::mat4_cast(glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng))));
    return glm::scale(m, glm::vec3(u(rng), u(rng), u(rng)));
}

// Rotated, non-uniformly scaled and translated instances of one sphere, plus a few of a second mesh.
Scene instancedScene(uint32_t seed = 3) {
    Scene scene;
    scene.meshes.push_back(sphereMesh(8, 12));
    scene.meshes.push_back(coincidentCentroidMesh(12));
    std::mt19937 rng(seed);
    for (int i = 0; i < 23; ++i) {
        uint32_t mesh = i < 20 ? 0 : 1;
        scene.objects.push_back(makeObject(mesh, randomTransform(rng, 6.0f), "object" + std::to_string(i)));
    }
    return scene;
}

Scene defaultScene() {
    Result<Scene> loaded = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : loaded.error().message);
    return loaded.ok() ? std::move(loaded).value() : Scene{};
}

// ---- structure checks -------------------------------------------------------------------------------------

struct LevelCheck {
    const std::vector<gpu::BvhNode>& nodes;
    uint32_t firstNode, nodeCount, firstRef, refCount;
    std::vector<int> nodeSeen, refSeen;
    uint32_t maxDepth = 0, leaves = 0;
    std::function<void(uint32_t ref, const ChildSlot& box)> checkLeafItem; // every item of every leaf

    void visit(uint32_t node, uint32_t depth, const ChildSlot* parentBox) {
        ASSERT_GE(node, firstNode);
        ASSERT_LT(node, firstNode + nodeCount);
        ASSERT_EQ(nodeSeen[node - firstNode]++, 0) << "node " << node << " reached twice";
        maxDepth = std::max(maxDepth, depth);
        for (const ChildSlot& child : {childA(nodes[node]), childB(nodes[node])}) {
            if (isAbsent(child)) continue;
            if (parentBox) { // inside the parent's padded box
                EXPECT_TRUE(glm::all(glm::greaterThanEqual(child.lo, parentBox->lo))) << "node " << node;
                EXPECT_TRUE(glm::all(glm::lessThanEqual(child.hi, parentBox->hi))) << "node " << node;
            }
            if (child.count == 0) {
                visit(child.ref, depth + 1, &child);
                continue;
            }
            ++leaves;
            ASSERT_GE(child.ref, firstRef);
            ASSERT_LE(child.ref + child.count, firstRef + refCount);
            for (uint32_t r = child.ref; r < child.ref + child.count; ++r) {
                ++refSeen[r - firstRef];
                checkLeafItem(r, child);
            }
        }
        ChildSlot a = childA(nodes[node]);
        if (!isAbsent(a) && a.count == 0) {
            EXPECT_EQ(a.ref, node + 1) << "child A must follow its parent";
        }
    }

    void run(uint32_t root, uint32_t expectedDepth) {
        nodeSeen.assign(nodeCount, 0);
        refSeen.assign(refCount, 0);
        visit(root, 1, nullptr);
        EXPECT_EQ(maxDepth, expectedDepth);
        EXPECT_LE(maxDepth, uint32_t(BVH_MAX_STACK));
        for (uint32_t i = 0; i < nodeCount; ++i) EXPECT_EQ(nodeSeen[i], 1) << "node " << firstNode + i;
        for (uint32_t i = 0; i < refCount; ++i) EXPECT_EQ(refSeen[i], 1) << "item " << firstRef + i << " in one leaf";
    }
};

// The box holds p with at least half the padding to spare.
void expectInside(glm::vec3 p, const ChildSlot& box, float padding, const char* what) {
    for (int k = 0; k < 3; ++k) {
        EXPECT_GE(p[k] - box.lo[k], 0.5f * padding) << what << " axis " << k;
        EXPECT_GE(box.hi[k] - p[k], 0.5f * padding) << what << " axis " << k;
    }
}

void checkBlases(const BvhScene& bvh, const Scene& scene) {
    ASSERT_EQ(bvh.blases.size(), scene.meshes.size());
    uint32_t maxDepth = 0, nodes = 0;
    for (size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        const BlasInfo& info = bvh.blases[m];
        ASSERT_EQ(info.triangleCount, mesh.triangleCount());
        std::vector<int> indexSeen(info.triangleCount, 0);
        uint32_t degenerates = 0;
        LevelCheck level{bvh.blasNodes, info.rootNode, info.nodeCount, info.firstTriangle, info.triangleCount};
        level.checkLeafItem = [&](uint32_t r, const ChildSlot& box) {
            const gpu::BvhTriangle& t = bvh.triangles[r];
            uint32_t index = bitsOf(t.v0.w);
            ASSERT_LT(index, info.triangleCount);
            ++indexSeen[index];
            const uint32_t* v = &mesh.indices[3 * size_t(index)];
            glm::vec3 v0 = mesh.positions[v[0]], v1 = mesh.positions[v[1]], v2 = mesh.positions[v[2]];
            EXPECT_EQ(glm::vec3(t.v0), v0);
            bool degenerate = isDegenerateTriangle(v1 - v0, v2 - v0);
            degenerates += degenerate;
            EXPECT_EQ(glm::vec3(t.e1), degenerate ? glm::vec3(0.0f) : v1 - v0);
            EXPECT_EQ(glm::vec3(t.e2), degenerate ? glm::vec3(0.0f) : v2 - v0);
            for (glm::vec3 p : {v0, v1, v2}) expectInside(p, box, info.padding, "triangle vertex");
        };
        level.run(info.rootNode, info.depth);
        EXPECT_EQ(level.leaves, info.leafCount);
        EXPECT_EQ(degenerates, info.degenerateTriangles);
        for (uint32_t i = 0; i < info.triangleCount; ++i) EXPECT_EQ(indexSeen[i], 1) << "mesh " << m << " tri " << i;
        maxDepth = std::max(maxDepth, info.depth);
        nodes += info.nodeCount;
    }
    EXPECT_EQ(bvh.maxBlasDepth, maxDepth);
    EXPECT_EQ(nodes, bvh.blasNodes.size());
}

void checkTlas(const BvhScene& bvh, const Scene& scene) {
    ASSERT_EQ(bvh.instances.size(), scene.objects.size());
    std::vector<int> objectSeen(scene.objects.size(), 0);
    LevelCheck level{bvh.tlasNodes, 0, uint32_t(bvh.tlasNodes.size()), 0, uint32_t(bvh.instances.size())};
    level.checkLeafItem = [&](uint32_t r, const ChildSlot& box) {
        const gpu::BvhInstance& instance = bvh.instances[r];
        uint32_t object = bitsOf(instance.info.y);
        ASSERT_LT(object, scene.objects.size());
        ++objectSeen[object];
        const Object& o = scene.objects[object];
        EXPECT_EQ(bitsOf(instance.info.x), bvh.blases[o.mesh].rootNode);
        for (glm::vec3 p : scene.meshes[o.mesh].positions)
            expectInside(glm::vec3(o.worldFromObject * glm::vec4(p, 1.0f)), box, bvh.padding, "instance vertex");
    };
    level.run(0, bvh.tlasDepth);
    for (size_t i = 0; i < objectSeen.size(); ++i) EXPECT_EQ(objectSeen[i], 1) << "object " << i;
}

// ---- brute force ------------------------------------------------------------------------------------------

struct BruteResult {
    bool any = false;
    std::vector<double> nearestPerObject; // exact t of each object's nearest hit, or +inf
    double nearest = kInfinity;
};

// Every triangle of every object, with the rows and the triangle data derived here from the Scene; degenerate
// triangles are never hit (bvh.h).
struct BruteForce {
    const Scene& scene;
    std::vector<std::array<glm::vec4, 3>> rows;

    explicit BruteForce(const Scene& s) : scene(s) {
        for (const Object& o : scene.objects) rows.push_back(objectFromWorldRows(o.worldFromObject)); // tested below
    }

    BruteResult trace(glm::vec3 o, glm::vec3 d, float tMin, float tMax) const {
        BruteResult result;
        result.nearestPerObject.assign(scene.objects.size(), kInfinity);
        for (size_t i = 0; i < scene.objects.size(); ++i) {
            const Mesh& mesh = scene.meshes[scene.objects[i].mesh];
            glm::vec3 oo = gpu::transformPoint3x4(rows[i][0], rows[i][1], rows[i][2], o);
            glm::vec3 dd = gpu::transformVector3x4(rows[i][0], rows[i][1], rows[i][2], d);
            for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
                glm::vec3 v0 = mesh.positions[mesh.indices[t]];
                glm::vec3 e1 = mesh.positions[mesh.indices[t + 1]] - v0, e2 = mesh.positions[mesh.indices[t + 2]] - v0;
                if (isDegenerateTriangle(e1, e2) || !gpu::rayHitsTriangle(oo, dd, v0, e1, e2, tMin, tMax)) continue;
                glm::dvec3 s = glm::dvec3(oo) - glm::dvec3(v0), p = glm::cross(glm::dvec3(dd), glm::dvec3(e2));
                double exact = glm::dot(glm::dvec3(e2), glm::cross(s, glm::dvec3(e1))) / glm::dot(glm::dvec3(e1), p);
                result.any = true;
                result.nearestPerObject[i] = std::min(result.nearestPerObject[i], exact);
                result.nearest = std::min(result.nearest, exact);
            }
        }
        return result;
    }
};

// ---- rays -------------------------------------------------------------------------------------------------

struct TestRay {
    glm::vec3 o, d;
    float tMin = 0.0f, tMax = kInfinity;
};

struct WorldGeometry {
    std::vector<glm::vec3> vertices, normals; // world space, all objects
    Bounds bounds;
};

WorldGeometry worldGeometry(const Scene& scene) {
    WorldGeometry g;
    for (const Object& o : scene.objects) {
        const Mesh& mesh = scene.meshes[o.mesh];
        glm::mat3 normalFromObject = glm::transpose(glm::inverse(glm::mat3(o.worldFromObject)));
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
            g.vertices.push_back(glm::vec3(o.worldFromObject * glm::vec4(mesh.positions[i], 1.0f)));
            glm::vec3 n = normalFromObject * mesh.normals[i];
            g.normals.push_back(glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0, 1, 0));
            g.bounds.extend(g.vertices.back());
        }
    }
    return g;
}

// Six kinds of rays, `perKind` each: random origins and lengths; shadow rays from vertices; axis-aligned rays
// (zero direction components) through vertices; rays starting inside instance boxes; tMax-limited rays; rays
// aimed at vertices and edge midpoints that stop exactly there or a float step before or after.
std::vector<TestRay> makeRays(const Scene& scene, const BvhScene& bvh, int perKind, uint32_t seed) {
    WorldGeometry g = worldGeometry(scene);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> n;
    glm::vec3 lo = g.bounds.min - 0.2f * g.bounds.extent(), size = 1.4f * g.bounds.extent();
    float diag = glm::length(g.bounds.extent());
    auto point = [&] { return lo + glm::vec3(u(rng), u(rng), u(rng)) * size; };
    auto direction = [&] { return glm::normalize(glm::vec3(n(rng), n(rng), n(rng))); };
    auto vertex = [&] { return g.vertices[rng() % g.vertices.size()]; };
    std::vector<TestRay> rays;
    for (int i = 0; i < perKind; ++i) {
        float length = 0.1f + 10.0f * u(rng);
        rays.push_back({point(), direction() * length, 0.0f, u(rng) < 0.5f ? kInfinity : diag * u(rng)});
        size_t v = rng() % g.vertices.size();
        glm::vec3 d = direction();
        if (glm::dot(d, g.normals[v]) < 0.0f) d = -d;
        rays.push_back({g.vertices[v], d, 1e-4f * diag, kInfinity});
        glm::vec3 axisDir(0.0f);
        axisDir[rng() % 3] = u(rng) < 0.5f ? -1.0f : 1.0f;
        if (i % 3 == 0) axisDir[rng() % 3] += 0.5f; // one or two zero components
        glm::vec3 origin = vertex();
        origin[rng() % 3] += (u(rng) - 0.5f) * diag; // on a vertex's coordinate lines
        rays.push_back({origin, axisDir, 0.0f, kInfinity});
        const gpu::BvhInstance& instance = bvh.instances[rng() % bvh.instances.size()];
        const Object& object = scene.objects[bitsOf(instance.info.y)];
        const Bounds& b = scene.meshes[object.mesh].bounds;
        glm::vec3 inside = b.min + glm::vec3(u(rng), u(rng), u(rng)) * b.extent();
        rays.push_back({glm::vec3(object.worldFromObject * glm::vec4(inside, 1.0f)), direction(), 0.0f, kInfinity});
        rays.push_back({point(), direction(), 0.0f, 0.5f * diag * u(rng)});
        const Mesh& mesh = scene.meshes[object.mesh];
        if (mesh.indices.empty()) continue;
        size_t t = 3 * (rng() % mesh.triangleCount());
        glm::vec3 a = mesh.positions[mesh.indices[t]], c = mesh.positions[mesh.indices[t + 1 + rng() % 2]];
        glm::vec3 target = glm::vec3(object.worldFromObject * glm::vec4(i % 2 ? a : 0.5f * (a + c), 1.0f));
        glm::vec3 from = point();
        float stops[4] = {1.0f, std::nextafter(1.0f, 0.0f), std::nextafter(1.0f, 2.0f), kInfinity};
        rays.push_back({from, target - from, 0.0f, stops[rng() % 4]});
    }
    return rays;
}

// Occlusion and closest hit against brute force, ray by ray.
void expectTraversalMatchesBruteForce(const Scene& scene, const BvhScene& bvh, const std::vector<TestRay>& rays) {
    BruteForce brute(scene);
    int hits = 0, mismatches = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        const TestRay& r = rays[i];
        BruteResult expected = brute.trace(r.o, r.d, r.tMin, r.tMax);
        uint32_t object = ~0u;
        bool hit = occluded(bvh, r.o, r.d, r.tMin, r.tMax, &object);
        std::optional<RayHit> closest = closestHit(bvh, r.o, r.d, r.tMin, r.tMax);
        hits += hit;
        if (hit != expected.any || closest.has_value() != expected.any) {
            if (++mismatches < 10)
                ADD_FAILURE() << "ray " << i << ": occluded " << hit << ", closestHit " << closest.has_value()
                              << ", brute force " << expected.any;
            continue;
        }
        if (!hit) continue;
        ASSERT_LT(object, scene.objects.size());
        EXPECT_LT(expected.nearestPerObject[object], kInfinity) << "ray " << i << ": object " << object << " not hit";
        EXPECT_NEAR(closest->t, expected.nearest, 1e-5 * std::abs(expected.nearest)) << "ray " << i;
        EXPECT_NEAR(expected.nearestPerObject[closest->object], expected.nearest, 1e-5 * std::abs(expected.nearest))
            << "ray " << i << ": closest object " << closest->object;
    }
    EXPECT_EQ(mismatches, 0);
    // The scenes are built so that the rays see both answers often.
    EXPECT_GT(hits, int(rays.size() / 20));
    EXPECT_LT(hits, int(rays.size() - rays.size() / 20));
}

// ---- tests --------------------------------------------------------------------------------------------------

TEST(BvhBuild, DefaultSceneStructure) {
    Scene scene = defaultScene();
    ASSERT_EQ(scene.objects.size(), 5u);
    BvhScene bvh = buildBvh(scene);
    checkBlases(bvh, scene);
    checkTlas(bvh, scene);
    EXPECT_EQ(bvh.blases.size(), scene.meshes.size()); // Wall1 and Wall2 share one BLAS
    EXPECT_LT(bvh.blases.size(), scene.objects.size());
    EXPECT_FLOAT_EQ(bvh.padding, boxPadding(scene));
    EXPECT_GT(bvh.stats.trianglesPerSecond, 0.0);
    EXPECT_GT(bvh.stats.blasSahCost, 0.0f);
    EXPECT_EQ(bvh.stats.blasNodeCount, bvh.blasNodes.size());
    EXPECT_EQ(bvh.stats.tlasNodeCount, bvh.tlasNodes.size());
}

TEST(BvhBuild, InstancedAndDegenerateStructure) {
    for (uint32_t bins : {2u, 16u, 64u})
        for (bool allAxes : {true, false}) {
            BuildOptions options;
            options.bins = options.tlasBins = bins;
            options.binAllAxes = options.tlasBinAllAxes = allAxes;
            for (const Scene& scene : {instancedScene(), singleMeshScene(singleTriangleMesh()),
                                       singleMeshScene(coincidentCentroidMesh(100))}) {
                BvhScene bvh = buildBvh(scene, options);
                checkBlases(bvh, scene);
                checkTlas(bvh, scene);
            }
        }
}

TEST(BvhBuild, SingleTriangleIsRootWithOneLeafAndAnAbsentChild) {
    BvhScene bvh = buildBvh(singleMeshScene(singleTriangleMesh()));
    ASSERT_EQ(bvh.blasNodes.size(), 1u);
    ChildSlot a = childA(bvh.blasNodes[0]), b = childB(bvh.blasNodes[0]);
    EXPECT_EQ(a.count, 1u);
    EXPECT_EQ(a.ref, 0u);
    EXPECT_TRUE(isAbsent(b));
    EXPECT_EQ(b.count, 1u);
    EXPECT_EQ(b.ref, 0u);
    EXPECT_EQ(bvh.blases[0].depth, 1u);
    ASSERT_EQ(bvh.tlasNodes.size(), 1u); // one instance: the same shape
    EXPECT_TRUE(isAbsent(childB(bvh.tlasNodes[0])));
}

TEST(BvhBuild, CoincidentCentroidsSplitByCount) {
    Scene scene = singleMeshScene(coincidentCentroidMesh(100));
    BvhScene bvh = buildBvh(scene);
    EXPECT_GE(bvh.blases[0].leafCount, 25u); // 100 triangles, at most 4 per leaf
    EXPECT_LE(bvh.blases[0].depth, 7u);      // balanced
}

TEST(BvhBuild, EmptyMeshesAndScenes) {
    Scene scene = singleMeshScene(makeMesh("empty", {{0, 0, 0}}, {}));
    scene.meshes.push_back(singleTriangleMesh());
    scene.objects.push_back(makeObject(1, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 3)), "tri"));
    BvhScene bvh = buildBvh(scene);
    checkBlases(bvh, scene);
    EXPECT_TRUE(isAbsent(childA(bvh.blasNodes[bvh.blases[0].rootNode])));
    EXPECT_TRUE(occluded(bvh, {0, 1, 3}, {0, -1, 0}, 0.0f, kInfinity));
    EXPECT_FALSE(occluded(bvh, {0, 1, 0}, {0, -1, 0}, 0.0f, kInfinity));

    BvhScene none = buildBvh(Scene{});
    ASSERT_EQ(none.tlasNodes.size(), 1u);
    EXPECT_FALSE(occluded(none, {0, 0, 0}, {0, 1, 0}, 0.0f, kInfinity));
    EXPECT_FALSE(closestHit(none, {0, 0, 0}, {0, 1, 0}, 0.0f, kInfinity).has_value());
}

TEST(BvhBuild, DepthLimitForcesMedianSplits) {
    Scene scene = singleMeshScene(geometricMesh(512));
    BvhScene free = buildBvh(scene);
    BuildOptions options;
    options.maxDepth = 9; // need(512) = log2(512 / 4) = 7 levels
    BvhScene limited = buildBvh(scene, options);
    EXPECT_GT(free.blases[0].depth, options.maxDepth) << "the mesh no longer makes SAH go deep";
    EXPECT_LE(limited.blases[0].depth, options.maxDepth);
    EXPECT_GT(limited.stats.forcedMedianSplits, 0u);
    checkBlases(limited, scene);
    expectTraversalMatchesBruteForce(scene, limited, makeRays(scene, limited, 500, 17));
}

TEST(BvhBuild, Deterministic) {
    for (const Scene& scene : {defaultScene(), instancedScene()}) {
        BvhScene a = buildBvh(scene), b = buildBvh(scene);
        auto same = [](const auto& x, const auto& y) {
            return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0;
        };
        EXPECT_TRUE(same(a.blasNodes, b.blasNodes));
        EXPECT_TRUE(same(a.triangles, b.triangles));
        EXPECT_TRUE(same(a.tlasNodes, b.tlasNodes));
        EXPECT_TRUE(same(a.instances, b.instances));
    }
}

TEST(BvhBuild, InstanceRowsInvertWorldFromObject) {
    std::mt19937 rng(9);
    for (int i = 0; i < 100; ++i) {
        glm::mat4 worldFromObject = randomTransform(rng, 100.0f);
        std::array<glm::vec4, 3> rows = objectFromWorldRows(worldFromObject);
        glm::vec3 p(1.5f, -2.0f, 0.25f);
        glm::vec3 world(worldFromObject * glm::vec4(p, 1.0f));
        glm::vec3 back = gpu::transformPoint3x4(rows[0], rows[1], rows[2], world);
        EXPECT_NEAR(glm::length(back - p), 0.0f, 1e-4f);
        glm::dmat4 inverse = glm::inverse(glm::dmat4(worldFromObject));
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) EXPECT_NEAR(rows[r][c], inverse[c][r], 1e-6 * (1.0 + std::abs(inverse[c][r])));
        glm::vec3 v = gpu::transformVector3x4(rows[0], rows[1], rows[2], glm::mat3(worldFromObject) * p);
        EXPECT_NEAR(glm::length(v - p), 0.0f, 1e-4f);
    }
    std::array<glm::vec4, 3> singular = objectFromWorldRows(glm::scale(glm::mat4(1.0f), glm::vec3(1, 0, 1)));
    for (const glm::vec4& r : singular) EXPECT_EQ(r, glm::vec4(0.0f));
}

// rayBoxEntry orders each slab's distances, so the usual empty box (min = +inf, max = -inf) is entered by every
// ray; kAbsentMin..kAbsentMax is entered by none, whatever the origin, direction (zeros included) and tMax.
TEST(BvhTraversal, AbsentChildBoxIsNeverEntered) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(-100.0f, 100.0f);
    int invertedEntered = 0;
    for (int i = 0; i < 20000; ++i) {
        glm::vec3 o(u(rng), u(rng), u(rng)), d(u(rng), u(rng), u(rng));
        for (int k = 0; k < 3; ++k)
            if (rng() % 4 == 0) d[k] = (rng() % 2) ? 0.0f : -0.0f;
        glm::vec3 invD = gpu::safeInverse(d);
        for (float tMax : {kInfinity, 1e30f, 100.0f, 0.0f}) {
            float entry = gpu::rayBoxEntry(o, invD, kAbsentMin, kAbsentMax, 0.0f, tMax);
            EXPECT_FALSE(entry < tMax); // the traversals' test
            if (tMax < 1e7f) {
                EXPECT_GT(entry, tMax); // rayBoxEntry's own miss value, meaningful while tMax + 1 > tMax
            }
        }
        invertedEntered += gpu::rayBoxEntry(o, invD, glm::vec3(kInfinity), glm::vec3(-kInfinity), 0.0f, 100.0f) <= 100.0f;
    }
    EXPECT_EQ(invertedEntered, 20000);
}

TEST(BvhTraversal, DefaultSceneMatchesBruteForce) {
    Scene scene = defaultScene();
    BvhScene bvh = buildBvh(scene);
    expectTraversalMatchesBruteForce(scene, bvh, makeRays(scene, bvh, 1000, 1));
}

TEST(BvhTraversal, InstancedSceneMatchesBruteForce) {
    Scene scene = instancedScene();
    BvhScene bvh = buildBvh(scene);
    expectTraversalMatchesBruteForce(scene, bvh, makeRays(scene, bvh, 2500, 2));
    BuildOptions largestAxis;
    largestAxis.binAllAxes = false;
    largestAxis.maxLeafInstances = 2;
    largestAxis.maxLeafTriangles = 8;
    BvhScene other = buildBvh(scene, largestAxis);
    expectTraversalMatchesBruteForce(scene, other, makeRays(scene, other, 1000, 3));
}

TEST(BvhTraversal, SingleTriangleMatchesBruteForce) {
    Scene scene = singleMeshScene(singleTriangleMesh(), glm::rotate(glm::mat4(1.0f), 0.3f, glm::vec3(1, 1, 0)));
    BvhScene bvh = buildBvh(scene);
    expectTraversalMatchesBruteForce(scene, bvh, makeRays(scene, bvh, 10000, 4));
}

TEST(BvhTraversal, CoincidentCentroidsMatchBruteForce) {
    Scene scene = singleMeshScene(coincidentCentroidMesh(100), glm::scale(glm::mat4(1.0f), glm::vec3(2, 0.5f, 1)));
    BvhScene bvh = buildBvh(scene);
    expectTraversalMatchesBruteForce(scene, bvh, makeRays(scene, bvh, 5000, 5));
}

TEST(BvhTraversal, RebuiltTopLevelEqualsFreshBuild) {
    Scene scene = instancedScene();
    BvhScene bvh = buildBvh(scene);
    std::mt19937 rng(11);
    for (Object& o : scene.objects)
        if (rng() % 2) o.worldFromObject = randomTransform(rng, 8.0f);
    rebuildTopLevel(bvh, scene);
    BvhScene fresh = buildBvh(scene);
    ASSERT_EQ(bvh.tlasNodes.size(), fresh.tlasNodes.size());
    EXPECT_EQ(std::memcmp(bvh.tlasNodes.data(), fresh.tlasNodes.data(), bvh.tlasNodes.size() * sizeof(gpu::BvhNode)),
              0);
    ASSERT_EQ(bvh.instances.size(), fresh.instances.size());
    EXPECT_EQ(std::memcmp(bvh.instances.data(), fresh.instances.data(),
                          bvh.instances.size() * sizeof(gpu::BvhInstance)), 0);
    checkTlas(bvh, scene);
    std::vector<TestRay> rays = makeRays(scene, fresh, 2000, 6);
    for (const TestRay& r : rays) {
        uint32_t a = 0, b = 0;
        ASSERT_EQ(occluded(bvh, r.o, r.d, r.tMin, r.tMax, &a), occluded(fresh, r.o, r.d, r.tMin, r.tMax, &b));
        EXPECT_EQ(a, b);
    }
    expectTraversalMatchesBruteForce(scene, bvh, rays);
}

} // namespace
} // namespace vkprt::bvh

namespace {
vkprt::Mesh uvSphere(int rings, int segments, glm::vec3 center, float radius) {
    vkprt::Mesh m;
    m.positions.push_back(center + glm::vec3(0, radius, 0));
    for (int r = 1; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            float t = 3.14159265f * r / rings, p = 6.2831853f * s / segments;
            m.positions.push_back(center + radius * glm::vec3(std::sin(t) * std::cos(p), std::cos(t), std::sin(t) * std::sin(p)));
        }
    m.positions.push_back(center - glm::vec3(0, radius, 0));
    uint32_t south = uint32_t(m.positions.size() - 1);
    auto ring = [&](int r, int s) { return uint32_t(1 + (r - 1) * segments + (s % segments)); };
    for (int s = 0; s < segments; ++s) m.indices.insert(m.indices.end(), {0u, ring(1, s + 1), ring(1, s)});
    for (int r = 1; r + 1 < rings; ++r)
        for (int s = 0; s < segments; ++s)
            m.indices.insert(m.indices.end(), {ring(r, s), ring(r, s + 1), ring(r + 1, s), ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s)});
    for (int s = 0; s < segments; ++s) m.indices.insert(m.indices.end(), {south, ring(rings - 1, s), ring(rings - 1, s + 1)});
    vkprt::computeNormals(m);
    vkprt::computeBounds(m);
    return m;
}
} // namespace

// The bake skips a ray's own object only when that object provably cannot shadow itself.
TEST(BvhConvexity, KnowsWhichMeshesCannotShadowThemselves) {
    vkprt::Result<vkprt::Scene> scene = vkprt::loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    for (const vkprt::Mesh& m : scene->meshes) EXPECT_TRUE(vkprt::bvh::cannotShadowItself(m)) << m.name; // planes, sphere, cube
    EXPECT_TRUE(vkprt::bvh::cannotShadowItself(uvSphere(12, 16, glm::vec3(0), 1.0f)));
    // Two spheres: each convex, together not (one shadows the other).
    vkprt::Mesh two = uvSphere(8, 8, glm::vec3(0), 1.0f), other = uvSphere(8, 8, glm::vec3(3, 0, 0), 1.0f);
    uint32_t offset = uint32_t(two.positions.size());
    two.positions.insert(two.positions.end(), other.positions.begin(), other.positions.end());
    for (uint32_t i : other.indices) two.indices.push_back(i + offset);
    vkprt::computeNormals(two);
    vkprt::computeBounds(two);
    EXPECT_FALSE(vkprt::bvh::cannotShadowItself(two));
    // An open hemisphere bowl (not closed) and a sphere with a dent (not locally convex).
    vkprt::Mesh bowl = uvSphere(8, 8, glm::vec3(0), 1.0f);
    bowl.indices.resize(bowl.indices.size() / 2);
    vkprt::computeBounds(bowl);
    EXPECT_FALSE(vkprt::bvh::cannotShadowItself(bowl));
    vkprt::Mesh dented = uvSphere(8, 8, glm::vec3(0), 1.0f);
    dented.positions[0] = glm::vec3(0, 0.2f, 0); // the north pole pushed deep inside
    vkprt::computeBounds(dented);
    EXPECT_FALSE(vkprt::bvh::cannotShadowItself(dented));
}
