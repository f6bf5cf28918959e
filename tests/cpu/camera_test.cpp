// tests/cpu/camera_test.cpp: projection conventions (Vulkan clip space), scene framing and --camera parsing.
#include <gtest/gtest.h>

#include "render/camera.h"

#include <glm/gtc/matrix_transform.hpp>

using namespace vkprt;

TEST(Camera, ProjectsToVulkanClipSpace) {
    Camera c;
    c.eye = {0, 0, 5};
    c.target = {0, 0, 0};
    glm::mat4 m = c.clipFromWorld(1.0f);
    auto ndc = [&](glm::vec3 p) { glm::vec4 h = m * glm::vec4(p, 1); return glm::vec3(h) / h.w; };
    EXPECT_NEAR(ndc({0, 0, 0}).x, 0.0f, 1e-6f);
    EXPECT_LT(ndc({0, 1, 0}).y, 0.0f); // world up is toward the top of the image: Vulkan y points down
    EXPECT_GT(ndc({1, 0, 0}).x, 0.0f); // world +x is to the right
    EXPECT_NEAR(ndc(c.eye + glm::vec3(0, 0, -c.nearPlane)).z, 0.0f, 1e-5f); // depth 0 at the near plane
    EXPECT_NEAR(ndc(c.eye + glm::vec3(0, 0, -c.farPlane)).z, 1.0f, 1e-5f);  // and 1 at the far plane
}

TEST(Camera, FramingKeepsTheWholeSceneInView) {
    Bounds b;
    b.extend({-3.5f, 0.0f, -2.0f});
    b.extend({3.5f, 2.0f, 2.0f});
    for (float aspect : {16.0f / 9.0f, 1.0f, 0.5f}) {
        Camera c = frameBounds(b, aspect);
        glm::mat4 m = c.clipFromWorld(aspect);
        for (int i = 0; i < 8; ++i) {
            glm::vec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
            glm::vec4 h = m * glm::vec4(corner, 1);
            glm::vec3 ndc = glm::vec3(h) / h.w;
            EXPECT_LE(std::abs(ndc.x), 1.0f) << aspect;
            EXPECT_LE(std::abs(ndc.y), 1.0f) << aspect;
            EXPECT_GT(ndc.z, 0.0f);
            EXPECT_LT(ndc.z, 1.0f);
        }
    }
}

TEST(Camera, ParsesTheCameraOption) {
    Result<Camera> c = parseCamera("1,2,3,0,0,0,0,1,0,60", Camera{});
    ASSERT_TRUE(c.ok()) << c.error().message;
    EXPECT_EQ(c->eye, glm::vec3(1, 2, 3));
    EXPECT_EQ(c->fovYDegrees, 60.0f);
    for (const char* bad : {"1,2,3", "1,2,3,0,0,0,0,1,0,x", "0,0,0,0,0,0,0,1,0,45", "0,0,5,0,0,0,0,0,1,45",
                            "0,0,5,0,0,0,0,1,0,0", "", "1,,3,0,0,0,0,1,0,45"}) {
        Result<Camera> r = parseCamera(bad, Camera{});
        EXPECT_FALSE(r.ok()) << bad;
        if (!r.ok()) EXPECT_NE(r.error().message.find("--camera"), std::string::npos);
    }
}

// The view of a scene file's camera node: its eye, its -z as the view direction, its +y as up, its yfov; the
// first perspective camera by default, a node by name, and errors for a name the scene lacks or an orthographic
// camera asked for.
TEST(Camera, FileCameraIsTheNodesView) {
    Scene scene;
    scene.path = "x.gltf";
    Mesh m;
    m.positions = {{-1, 0, -1}, {1, 0, -1}, {0, 1, -1}};
    m.indices = {0, 1, 2};
    computeBounds(m);
    scene.meshes.push_back(m);
    Object o;
    o.name = "tri";
    scene.objects.push_back(o);
    EXPECT_FALSE(fileCamera(scene, "").value().has_value()) << "no cameras: the caller frames the scene";
    SceneCamera flat;
    flat.name = "Flat";
    flat.perspective = false;
    SceneCamera lens;
    lens.name = "Lens";
    lens.yfovRadians = 0.5f;
    // Turned 90 degrees about +y (its -z looks toward -x), standing at (3, 0.5, -1).
    lens.worldFromCamera = glm::translate(glm::mat4(1), {3.0f, 0.5f, -1.0f}) *
                           glm::rotate(glm::mat4(1), glm::radians(90.0f), glm::vec3(0, 1, 0));
    scene.cameras = {flat, lens};
    Result<std::optional<Camera>> c = fileCamera(scene, "");
    ASSERT_TRUE(c.ok()) << c.error().message;
    ASSERT_TRUE(c->has_value()) << "the first perspective camera";
    const Camera& cam = **c;
    EXPECT_NEAR(glm::distance(cam.eye, glm::vec3(3.0f, 0.5f, -1.0f)), 0.0f, 1e-5f);
    const glm::vec3 dir = glm::normalize(cam.target - cam.eye);
    EXPECT_NEAR(dir.x, -1.0f, 1e-5f);
    EXPECT_NEAR(cam.up.y, 1.0f, 1e-5f);
    EXPECT_NEAR(cam.fovYDegrees, glm::degrees(0.5f), 1e-4f);
    EXPECT_LT(cam.nearPlane, 2.0f); // the depth range brackets the scene (3 to 4 m ahead)
    EXPECT_GT(cam.farPlane, 4.0f);
    EXPECT_TRUE(fileCamera(scene, "Lens").ok());
    Result<std::optional<Camera>> missing = fileCamera(scene, "Nope");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("its cameras: Flat, Lens"), std::string::npos) << missing.error().message;
    Result<std::optional<Camera>> ortho = fileCamera(scene, "Flat");
    ASSERT_FALSE(ortho.ok());
    EXPECT_NE(ortho.error().message.find("orthographic"), std::string::npos);
}
