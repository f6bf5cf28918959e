// tests/cpu/scene_test.cpp: isOutwardClosedSurface, which decides where the scene pass culls back faces: a
// cube split at its edges (as glTF stores hard edges) is a closed outward solid; the same turned inside out, with a
// face missing, or a plane is not; in the default scene the sphere and the cube are, the floor and the walls not.
#include <gtest/gtest.h>

#include <algorithm>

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
