// tests/cpu/scene_test.cpp: isOutwardClosedSurface, which decides where the scene pass culls back faces: a
// cube split at its edges (as glTF stores hard edges) is a closed outward solid; the same turned inside out, with a
// face missing, or a plane is not; in the default scene the sphere and the cube are, the floor and the walls not.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <tuple>

#include "scene/scene.h"

using namespace vkprt;

namespace {

// The unit cube [0, 1]^3, each face its own four vertices, counter-clockwise seen from outside.
Mesh splitCube() {
    Mesh m;
    const glm::vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& normal : n) {
        // two axes u, v in the face with u x v = normal, so that (0,0) (1,0) (1,1) (0,1) runs counter-clockwise
        glm::vec3 u = std::abs(normal.x) > 0.5f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
        glm::vec3 v = glm::cross(normal, u);
        const glm::vec3 centre = glm::vec3(0.5f) + 0.5f * normal;
        const uint32_t first = uint32_t(m.positions.size());
        for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
            m.positions.push_back(centre + 0.5f * (c.x * u + c.y * v));
            m.normals.push_back(normal);
        }
        for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(first + i);
    }
    return m;
}

} // namespace

TEST(Scene, SplitCubeIsAnOutwardClosedSurface) {
    const Mesh cube = splitCube();
    // the construction's winding is what the test means: every triangle's normal points out of the cube
    for (size_t t = 0; t < cube.indices.size(); t += 3) {
        const glm::vec3 a = cube.positions[cube.indices[t]], b = cube.positions[cube.indices[t + 1]],
                        c = cube.positions[cube.indices[t + 2]];
        ASSERT_GT(glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0f - glm::vec3(0.5f)), 0.0f) << "triangle " << t / 3;
    }
    EXPECT_TRUE(isOutwardClosedSurface(cube));
}

TEST(Scene, InsideOutOpenOrEmptyMeshesAreNotOutwardClosed) {
    Mesh inside = splitCube();
    for (size_t t = 0; t < inside.indices.size(); t += 3) std::swap(inside.indices[t + 1], inside.indices[t + 2]);
    EXPECT_FALSE(isOutwardClosedSurface(inside)) << "closed, but its front faces look inward";
    Mesh open = splitCube();
    open.indices.resize(open.indices.size() - 6);
    EXPECT_FALSE(isOutwardClosedSurface(open)) << "a face missing";
    Mesh twice = splitCube();
    twice.indices.insert(twice.indices.end(), twice.indices.begin(), twice.indices.begin() + 6);
    EXPECT_FALSE(isOutwardClosedSurface(twice)) << "a face doubled: its edges bound three triangles";
    Mesh plane;
    plane.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
    plane.indices = {0, 2, 1, 0, 3, 2};
    EXPECT_FALSE(isOutwardClosedSurface(plane));
    EXPECT_FALSE(isOutwardClosedSurface(Mesh{}));
}

TEST(Scene, DefaultSceneSolidsAreOutwardClosedAndItsPlanesNot) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene) << scene.error().message;
    for (const Object& o : scene->objects) {
        const bool solid = o.name == "Sphere" || o.name == "Cube";
        EXPECT_EQ(isOutwardClosedSurface(scene->meshes[o.mesh]), solid) << o.name;
    }
}

// Welding: a split cube keeps its 24 vertices below 90 degrees (hard edges stay hard) and becomes 8 corners
// above, each with the normalized sum of its faces' normals, the triangles still facing out; vertices at one
// position with different texture coordinates stay apart; a triangle two of whose corners weld is dropped.
TEST(Scene, WeldingMergesCoincidentVerticesWithinTheAngle) {
    Mesh hard = splitCube();
    EXPECT_EQ(weldVertices(hard, 30.0f), 0u);
    EXPECT_EQ(hard.positions.size(), 24u);
    Mesh soft = splitCube();
    EXPECT_EQ(weldVertices(soft, 91.0f), 16u);
    ASSERT_EQ(soft.positions.size(), 8u);
    EXPECT_EQ(soft.indices.size(), 36u);
    for (size_t v = 0; v < 8; ++v) {
        const glm::vec3 outward = glm::normalize(soft.positions[v] - glm::vec3(0.5f));
        EXPECT_NEAR(glm::dot(soft.normals[v], outward), 1.0f, 1e-5f) << v; // the corner's diagonal
    }
    EXPECT_TRUE(isOutwardClosedSurface(soft));
    // Same position, different uv: kept apart; same position and uv: welded.
    Mesh seam;
    seam.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
    seam.normals.assign(6, glm::vec3(0, 0, 1));
    seam.uvs = {{0, 0}, {1, 0}, {0, 1}, {0.5f, 0}, {0, 1}, {1, 1}};
    seam.indices = {0, 1, 2, 3, 4, 5};
    EXPECT_EQ(weldVertices(seam, 10.0f), 1u); // vertex 4 joins vertex 2; vertex 3 (another uv) stays
    EXPECT_EQ(seam.indices, (std::vector<uint32_t>{0, 1, 2, 3, 2, 4}));
    // A sliver whose two corners share a position: dropped.
    Mesh sliver;
    sliver.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}};
    sliver.normals.assign(3, glm::vec3(0, 0, 1));
    sliver.indices = {0, 1, 2};
    EXPECT_EQ(weldVertices(sliver, 0.0f), 1u);
    EXPECT_TRUE(sliver.indices.empty());
}

// Refinement: every edge ends up no longer than the limit; the surface is the same (area, facing) and stays
// closed without cracks (a split cube refined is still an outward closed surface: every edge has its twin, so no
// T-junction); midpoints carry the mean texture coordinate.
TEST(Scene, RefinementSplitsLongEdgesWithoutCracks) {
    Mesh cube = splitCube();
    auto area = [](const Mesh& m) {
        double a = 0.0;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
            a += 0.5 * glm::length(glm::cross(glm::dvec3(m.positions[m.indices[t + 1]] - m.positions[m.indices[t]]),
                                              glm::dvec3(m.positions[m.indices[t + 2]] - m.positions[m.indices[t]])));
        return a;
    };
    const double before = area(cube);
    const size_t added = refineMesh(cube, 0.3f);
    EXPECT_GT(added, 0u);
    EXPECT_EQ(cube.positions.size(), 24u + added);
    EXPECT_NEAR(area(cube), before, 1e-5);
    for (size_t t = 0; t + 2 < cube.indices.size(); t += 3) {
        const glm::vec3 a = cube.positions[cube.indices[t]], b = cube.positions[cube.indices[t + 1]],
                        c = cube.positions[cube.indices[t + 2]];
        for (const glm::vec3& e : {b - a, c - b, a - c}) EXPECT_LE(glm::length(e), 0.3f + 1e-6f);
        const glm::vec3 n = glm::cross(b - a, c - a);
        EXPECT_GT(glm::dot(n, cube.normals[cube.indices[t]]), 0.0f) << "a triangle turned over";
    }
    EXPECT_TRUE(isOutwardClosedSurface(cube)) << "a crack or a T-junction";
    // A textured triangle: its midpoints' uvs are the means of the ends'.
    Mesh tri;
    tri.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
    tri.normals.assign(3, glm::vec3(0, 0, 1));
    tri.uvs = {{0, 0}, {1, 0}, {0, 1}};
    tri.indices = {0, 1, 2};
    refineMesh(tri, 1.5f);
    for (size_t v = 3; v < tri.positions.size(); ++v) {
        const glm::vec3 p = tri.positions[v];
        EXPECT_NEAR(tri.uvs[v].x, p.x / 2.0f, 1e-6f); // uv = position / 2 on this triangle
        EXPECT_NEAR(tri.uvs[v].y, p.y / 2.0f, 1e-6f);
    }
    EXPECT_EQ(refineMesh(tri, 10.0f), 0u) << "nothing longer than the limit";
}

// orderVerticesLocally: the same triangles (corners, attributes, winding), renumbered so that each 64-vertex
// chunk's triangles reach few other chunks (a compact patch of a grid has 8 neighbours; the refinement's order
// scatters them).
TEST(Scene, LocalVertexOrderKeepsTheTrianglesAndGroupsNeighbours) {
    Mesh plane;
    plane.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    plane.normals.assign(4, glm::vec3(0, 0, 1));
    plane.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    plane.indices = {0, 1, 2, 0, 2, 3};
    refineMesh(plane, 0.01f);
    ASSERT_GT(plane.positions.size(), 10000u);
    // each triangle as its corners' attributes, from its lowest-position corner on (the winding kept)
    auto corners = [](const Mesh& m) {
        std::vector<std::array<float, 24>> out;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            int first = 0;
            for (int k = 1; k < 3; ++k) {
                const glm::vec3 a = m.positions[m.indices[t + k]], b = m.positions[m.indices[t + first]];
                if (std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z)) first = k;
            }
            std::array<float, 24> c{};
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = m.indices[t + (first + k) % 3];
                const float row[8] = {m.positions[v].x, m.positions[v].y, m.positions[v].z, m.normals[v].x,
                                      m.normals[v].y, m.normals[v].z, m.uvs[v].x, m.uvs[v].y};
                std::copy(row, row + 8, c.begin() + 8 * k);
            }
            out.push_back(c);
        }
        std::sort(out.begin(), out.end());
        return out;
    };
    // the mean count of distinct chunks that one chunk's triangles touch (itself included)
    auto halo = [](const Mesh& m) {
        std::map<uint32_t, std::set<uint32_t>> reach;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) reach[m.indices[t + a] / 64].insert(m.indices[t + b] / 64);
        double sum = 0.0;
        for (const auto& [chunk, others] : reach) sum += double(others.size());
        return sum / double(reach.size());
    };
    const auto before = corners(plane);
    const double scattered = halo(plane);
    orderVerticesLocally(plane);
    EXPECT_EQ(corners(plane), before);
    const double grouped = halo(plane);
    EXPECT_LT(grouped, 11.0);
    EXPECT_GT(scattered, 2.0 * grouped) << "the refinement's own order was already local: the test shows nothing";
}
