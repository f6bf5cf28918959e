// tests/cpu/interaction_test.cpp: the viewer's pure logic: camera rays through cursor positions (centre,
// corners, against the projection), ray-plane intersection, picking through the two-level BVH (nearest
// object, moved objects, misses), and the undo/redo history.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "viewer/interaction.h"

using namespace vkprt;

namespace {
Mesh quad(float half, float y) { // facing +y
    Mesh m;
    m.name = "quad";
    m.positions = {{-half, y, -half}, {half, y, -half}, {-half, y, half}, {half, y, half}};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 2, 1, 1, 2, 3};
    computeBounds(m);
    return m;
}

Scene twoQuads() { // a floor at y = 0 and a small quad "Lid" at y = 1 above the origin
    Scene s;
    s.meshes = {quad(5.0f, 0.0f), quad(0.5f, 0.0f)};
    Object floor, lid;
    floor.name = "Floor";
    floor.mesh = 0;
    lid.name = "Lid";
    lid.mesh = 1;
    lid.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(0, 1, 0));
    s.objects = {floor, lid};
    return s;
}

Camera lookingDown() {
    Camera c;
    c.eye = {0, 5, 0.001f};
    c.target = {0, 0, 0};
    c.fovYDegrees = 60.0f;
    return c;
}
} // namespace

TEST(InteractionTest, CursorRayThroughTheCentreLooksAtTheTarget) {
    Camera c;
    c.eye = {3, 2, 4};
    c.target = {0, 0.5f, 0};
    Ray r = cursorRay(c, {320, 180}, {640, 360});
    EXPECT_NEAR(glm::length(r.origin - c.eye), 0.0f, 1e-5f);
    glm::vec3 want = glm::normalize(c.target - c.eye);
    EXPECT_NEAR(glm::dot(r.direction, want), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(r.direction), 1.0f, 1e-5f);
}

TEST(InteractionTest, CursorRayProjectsBackToTheCursor) {
    Camera c;
    c.eye = {3, 2, 4};
    c.target = {0, 0.5f, 0};
    const glm::uvec2 size{640, 360};
    for (glm::dvec2 cursor : {glm::dvec2(10, 20), glm::dvec2(600, 30), glm::dvec2(100, 350), glm::dvec2(500, 300)}) {
        Ray r = cursorRay(c, cursor, size);
        glm::vec4 clip = c.clipFromWorld(640.0f / 360.0f) * glm::vec4(r.origin + 3.0f * r.direction, 1.0f);
        glm::vec2 ndc = glm::vec2(clip) / clip.w;
        EXPECT_NEAR((ndc.x + 1) * 0.5 * size.x, cursor.x, 1e-2);
        EXPECT_NEAR((ndc.y + 1) * 0.5 * size.y, cursor.y, 1e-2) << "pixel y grows downward";
    }
}

TEST(InteractionTest, PlaneIntersection) {
    Ray r{{0, 2, 0}, glm::normalize(glm::vec3(1, -1, 0))};
    std::optional<glm::vec3> p = intersectPlane(r, {0, 0, 0}, {0, 1, 0});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x, 2.0f, 1e-5f);
    EXPECT_NEAR(p->y, 0.0f, 1e-5f);
    EXPECT_FALSE(intersectPlane(r, {0, 3, 0}, {0, 1, 0})) << "behind the origin";
    EXPECT_FALSE(intersectPlane(Ray{{0, 2, 0}, {1, 0, 0}}, {0, 0, 0}, {0, 1, 0})) << "parallel";
}

TEST(InteractionTest, PickFindsTheNearestObjectAndFollowsMoves) {
    Scene scene = twoQuads();
    bvh::BvhScene bvh = bvh::buildBvh(scene);
    const Camera c = lookingDown();
    std::optional<Pick> centre = pick(bvh, cursorRay(c, {320, 180}, {640, 360}));
    ASSERT_TRUE(centre);
    EXPECT_EQ(centre->object, 1u) << "the lid is above the floor";
    EXPECT_NEAR(centre->point.y, 1.0f, 1e-4f);
    std::optional<Pick> side = pick(bvh, cursorRay(c, {40, 180}, {640, 360}));
    ASSERT_TRUE(side);
    EXPECT_EQ(side->object, 0u);
    EXPECT_FALSE(pick(bvh, Ray{{0, 5, 0}, {0, 1, 0}})) << "looking up: nothing";
    // The lid moves aside: the centre now sees the floor (the top level rebuilt, as a Session does).
    scene.objects[1].worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(3, 1, 0));
    bvh::rebuildTopLevel(bvh, scene);
    centre = pick(bvh, cursorRay(c, {320, 180}, {640, 360}));
    ASSERT_TRUE(centre);
    EXPECT_EQ(centre->object, 0u);
}

TEST(InteractionTest, HistoryUndoesAndRedoesInOrder) {
    EditHistory h;
    ObjectState a, b, c;
    b.worldFromObject = glm::translate(glm::mat4(1.0f), glm::vec3(1, 0, 0));
    c.deformation = Deformation{DeformKind::Bend, 0.2f, 1.0f};
    h.push({0, a, a}); // no change: not recorded
    EXPECT_EQ(h.undoable(), 0u);
    h.push({0, a, b});
    h.push({1, a, c});
    ASSERT_EQ(h.undoable(), 2u);
    std::optional<Edit> e = h.undo();
    ASSERT_TRUE(e);
    EXPECT_EQ(e->object, 1u);
    EXPECT_TRUE(e->before == a);
    e = h.undo();
    ASSERT_TRUE(e);
    EXPECT_EQ(e->object, 0u);
    EXPECT_FALSE(h.undo());
    e = h.redo();
    ASSERT_TRUE(e);
    EXPECT_TRUE(e->after == b);
    h.push({1, a, b}); // a new edit drops what was undone
    EXPECT_EQ(h.redoable(), 0u);
    EXPECT_FALSE(h.redo());
    EXPECT_EQ(h.undoable(), 2u);
}

// The host's share of a frame: the median of busy - device over the last 31 frames (one outlier does not
// move it), never negative, at most maxShare of the target, and stalls left out.
TEST(HostShare, MedianOfBusyMinusDeviceClampedAndStallsLeftOut) {
    HostShare h(16.0, 0.25);
    EXPECT_EQ(h.estimate(), 0.0);
    for (int i = 0; i < 10; ++i) h.add(15.0, 13.0);
    EXPECT_DOUBLE_EQ(h.estimate(), 2.0);
    EXPECT_DOUBLE_EQ(h.add(30.0, 13.0), 2.0) << "one slow frame is not the median";
    EXPECT_DOUBLE_EQ(h.add(100.0, 13.0), 2.0) << "a stall (> 4 frames) is left out";
    for (int i = 0; i < 40; ++i) h.add(13.0, 14.0);
    EXPECT_DOUBLE_EQ(h.estimate(), 0.0) << "the device busier than the host: no reserve";
    for (int i = 0; i < 40; ++i) h.add(40.0, 10.0);
    EXPECT_DOUBLE_EQ(h.estimate(), 4.0) << "at most a quarter of the 16 ms frame";
    HostShare g(16.0, 0.25);
    for (int i = 0; i < 16; ++i) g.add(13.0, 12.0); // 1 ms each
    for (int i = 0; i < 15; ++i) g.add(16.0, 13.0); // 3 ms each: 16 of 31 still at 1
    EXPECT_DOUBLE_EQ(g.estimate(), 1.0);
    g.add(16.0, 13.0); // the oldest 1 ms sample drops out: 15 and 16
    EXPECT_DOUBLE_EQ(g.estimate(), 3.0);
}
