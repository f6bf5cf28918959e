// tests/cpu/change_set_test.cpp: src/session/change_set.h: KnownVisibility's bits (unite, replace),
// objectBounds, affectedChunks' per-vertex half-space test against the old and new boxes (the visibility set
// gating the old one, the contact tolerance, normals turned by the object's frame, per-chunk reporting) on
// small hand-made inputs and on prepareInputs' own, and chunkPriority's nearness, size and view terms.
#include <gtest/gtest.h>

#include <algorithm>

#include <glm/gtc/matrix_transform.hpp>

#include "session/change_set.h"

using namespace vkprt;

namespace {

Bounds box(glm::vec3 min, glm::vec3 max) {
    Bounds b;
    b.extend(min);
    b.extend(max);
    return b;
}

struct Vertex {
    glm::vec3 position, normal; // world position; normal in the object's frame
};

// Hand-made transfer inputs: objects in order, each with its vertices and the rows of its worldFromFrame.
struct InputsBuilder {
    transfer::Inputs in;
    explicit InputsBuilder(float epsilon = 1e-3f) { in.epsilon = epsilon; }
    uint32_t add(const std::vector<Vertex>& vertices, const glm::mat3& worldFromFrame = glm::mat3(1.0f)) {
        const uint32_t index = uint32_t(in.objects.size());
        gpu::TransferObject o{};
        const glm::mat3 rows = glm::transpose(worldFromFrame);
        o.worldFromFrame0 = glm::vec4(rows[0], 0.0f);
        o.worldFromFrame1 = glm::vec4(rows[1], 0.0f);
        o.worldFromFrame2 = glm::vec4(rows[2], 0.0f);
        o.info = glm::uvec4(uint32_t(in.vertices.size()), uint32_t(vertices.size()), 0u, 0u);
        in.objects.push_back(o);
        for (const Vertex& v : vertices)
            in.vertices.push_back({glm::vec4(v.position, glm::uintBitsToFloat(index)), glm::vec4(v.normal, 0.0f),
                                   glm::vec4(0, 0, 0, 1)});
        in.visibilityWords = (uint32_t(in.objects.size()) + 31) / 32;
        return index;
    }
    std::vector<Chunk> chunks() const {
        std::vector<std::pair<uint32_t, uint32_t>> r;
        for (const gpu::TransferObject& o : in.objects) r.emplace_back(o.info.x, o.info.y);
        return makeChunks(r);
    }
};

// `count` vertices along x from x0 to x1 at height y and depth z, all with normal n.
std::vector<Vertex> row(int count, float x0, float x1, float y, float z, glm::vec3 n) {
    std::vector<Vertex> v;
    for (int i = 0; i < count; ++i)
        v.push_back({{x0 + (x1 - x0) * float(i) / float(std::max(count - 1, 1)), y, z}, n});
    return v;
}

// A wall at x = `x` (y from 0.5 to 1.5) facing along `nx`.
std::vector<Vertex> wall(float x, float nx, int count = 8) {
    std::vector<Vertex> v;
    for (int i = 0; i < count; ++i)
        v.push_back({{x, 0.5f + float(i) / float(count - 1), float(i % 3) - 1.0f}, {nx, 0, 0}});
    return v;
}

KnownVisibility noneSeen(uint32_t objects) {
    return KnownVisibility(objects, std::vector<uint32_t>(objects * ((objects + 31) / 32), 0u));
}

// Visibility rows in which object `first` saw object `second` for each pair.
std::vector<uint32_t> rowsOf(uint32_t objects, std::vector<std::pair<uint32_t, uint32_t>> pairs) {
    const uint32_t words = (objects + 31) / 32;
    std::vector<uint32_t> rows(objects * words, 0u);
    for (auto [object, other] : pairs) rows[object * words + other / 32] |= 1u << (other % 32);
    return rows;
}

KnownVisibility seen(uint32_t objects, std::vector<std::pair<uint32_t, uint32_t>> pairs) {
    return KnownVisibility(objects, rowsOf(objects, std::move(pairs)));
}

// The edit of every affectedChunks test: object 0, a unit box at the origin (y from 0.5 to 1.5), moves by 2
// along +x.
const Bounds kBefore = box({-0.5f, 0.5f, -0.5f}, {0.5f, 1.5f, 0.5f});
const Bounds kAfter = box({1.5f, 0.5f, -0.5f}, {2.5f, 1.5f, 0.5f});

// Objects around the edit: the edited one (whose vertices face away from both boxes), a floor under both
// boxes facing up (two chunks), a plane under the floor facing down, a wall left of both facing away, a wall
// between the boxes facing the old one only, a wall right of both facing both.
struct Layout {
    InputsBuilder b;
    uint32_t edited, floor, under, behind, facesOld, facesNew;
    Layout() {
        edited = b.add(row(10, -0.5f, 0.5f, 10.0f, 0.0f, {0, 1, 0}));
        floor = b.add(row(100, -5.0f, 5.0f, 0.0f, 0.0f, {0, 1, 0}));
        under = b.add(row(10, -5.0f, 5.0f, -1.0f, 0.0f, {0, -1, 0}));
        behind = b.add(wall(-3.0f, -1.0f));
        facesOld = b.add(wall(1.0f, -1.0f));
        facesNew = b.add(wall(3.0f, -1.0f));
    }
    std::vector<uint32_t> affected(const KnownVisibility& known, const Bounds& before = kBefore,
                                   const Bounds& after = kAfter) const {
        const std::vector<Chunk> c = b.chunks();
        return affectedChunks(c, b.in, edited, before, after, known);
    }
    std::vector<uint32_t> chunksOf(std::initializer_list<uint32_t> objects) const {
        std::vector<uint32_t> out;
        const std::vector<Chunk> c = b.chunks();
        for (uint32_t i = 0; i < c.size(); ++i)
            if (std::find(objects.begin(), objects.end(), c[i].object) != objects.end()) out.push_back(i);
        return out;
    }
};

} // namespace

// ---- KnownVisibility ------------------------------------------------------------------------------------

TEST(ChangeSetTest, KnownVisibilityReadsBitsAcrossWords) {
    const KnownVisibility k = seen(40, {{3, 33}, {3, 0}, {39, 39}});
    EXPECT_EQ(k.words(), 2u);
    EXPECT_TRUE(k.sees(3, 33));
    EXPECT_TRUE(k.sees(3, 0));
    EXPECT_TRUE(k.sees(39, 39));
    EXPECT_FALSE(k.sees(3, 1));
    EXPECT_FALSE(k.sees(3, 32));
    EXPECT_FALSE(k.sees(33, 3)) << "rows are not symmetric";
    EXPECT_FALSE(k.sees(4, 33));
}

TEST(ChangeSetTest, KnownVisibilityUnitesEveryRowAndReplacesOne) {
    KnownVisibility k = seen(40, {{3, 33}, {5, 1}});
    const std::vector<uint32_t> rows = rowsOf(40, {{3, 2}, {5, 6}, {7, 38}});
    k.unite(rows);
    EXPECT_TRUE(k.sees(3, 33));
    EXPECT_TRUE(k.sees(3, 2));
    EXPECT_TRUE(k.sees(5, 1));
    EXPECT_TRUE(k.sees(5, 6));
    EXPECT_TRUE(k.sees(7, 38));
    // replace: object 3's row becomes the readback's (33 gone), the others keep their union.
    k.replace(3, rows);
    EXPECT_FALSE(k.sees(3, 33));
    EXPECT_TRUE(k.sees(3, 2));
    EXPECT_TRUE(k.sees(5, 1));
    std::vector<uint32_t> empty(40 * 2, 0u);
    k.replace(5, empty);
    EXPECT_FALSE(k.sees(5, 1));
    EXPECT_FALSE(k.sees(5, 6));
    EXPECT_TRUE(k.sees(7, 38));
}

TEST(ChangeSetTest, KnownVisibilityRejectsRowsOfTheWrongSize) {
    EXPECT_DEATH(KnownVisibility(40, std::vector<uint32_t>(79)), "wrong size");
    KnownVisibility k = noneSeen(40);
    EXPECT_DEATH(k.unite(std::vector<uint32_t>(40)), "wrong size");
}

// ---- objectBounds ---------------------------------------------------------------------------------------

TEST(ChangeSetTest, ObjectBoundsCoverTheOriginsPadded) {
    InputsBuilder b;
    b.add(row(3, 0.0f, 1.0f, 5.0f, 5.0f, {0, 1, 0}));
    b.add({{{-1, 2, 3}, {0, 1, 0}}, {{4, -5, 6}, {0, 1, 0}}});
    b.add({});
    const Bounds a = objectBounds(b.in, 1, 0.25f);
    EXPECT_EQ(a.min, glm::vec3(-1.25f, -5.25f, 2.75f));
    EXPECT_EQ(a.max, glm::vec3(4.25f, 2.25f, 6.25f));
    const Bounds unpadded = objectBounds(b.in, 0, 0.0f);
    EXPECT_EQ(unpadded.min, glm::vec3(0, 5, 5));
    EXPECT_EQ(unpadded.max, glm::vec3(1, 5, 5));
    EXPECT_TRUE(objectBounds(b.in, 2, 0.25f).empty()) << "no vertices: empty, not a padded point";
}

// ---- affectedChunks -------------------------------------------------------------------------------------

TEST(ChangeSetTest, WithoutVisibilityOnlyTheEditedTheFloorAndWhatFacesTheNewBoxAreAffected) {
    const Layout l;
    ASSERT_EQ(l.b.chunks().size(), 7u); // the floor has two
    EXPECT_EQ(l.affected(noneSeen(6)), l.chunksOf({l.edited, l.floor, l.facesNew}));
}

TEST(ChangeSetTest, AnObjectThatSawTheEditedOneBeforeIsAffected) {
    const Layout l;
    EXPECT_EQ(l.affected(seen(6, {{l.facesOld, l.edited}})), l.chunksOf({l.edited, l.floor, l.facesOld, l.facesNew}));
    // Which object saw which matters: the edited object seeing the wall, or the wall seeing another, do not.
    EXPECT_EQ(l.affected(seen(6, {{l.edited, l.facesOld}, {l.facesOld, l.floor}})),
              l.chunksOf({l.edited, l.floor, l.facesNew}));
}

TEST(ChangeSetTest, ObjectsFacingAwayFromBothBoxesAreNotAffectedEvenIfTheySawTheEditedOne) {
    const Layout l;
    // `under` and `behind` saw the edited object (through some gap): their normals face away from both boxes.
    EXPECT_EQ(l.affected(seen(6, {{l.under, l.edited}, {l.behind, l.edited}})),
              l.chunksOf({l.edited, l.floor, l.facesNew}));
}

TEST(ChangeSetTest, EmptyBoxesLeaveOnlyTheEditedObject) {
    const Layout l;
    const KnownVisibility all = seen(6, {{1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}});
    EXPECT_EQ(l.affected(all, Bounds{}, Bounds{}), l.chunksOf({l.edited}));
    // Only the old box (the object left): who saw it and faces it (the wall right of both faces both).
    EXPECT_EQ(l.affected(all, kBefore, Bounds{}), l.chunksOf({l.edited, l.floor, l.facesOld, l.facesNew}));
    EXPECT_EQ(l.affected(noneSeen(6), kBefore, Bounds{}), l.chunksOf({l.edited}));
    // Only the new box (the object appeared): the visibility bits do not matter.
    EXPECT_EQ(l.affected(noneSeen(6), Bounds{}, kAfter), l.chunksOf({l.edited, l.floor, l.facesNew}));
}

TEST(ChangeSetTest, OneVertexFacingTheBoxMarksItsChunkOnly) {
    InputsBuilder b;
    b.add(row(4, -0.5f, 0.5f, 1.0f, 0.0f, {0, 1, 0}));
    std::vector<Vertex> v = row(200, -5.0f, 5.0f, 0.0f, 0.0f, {0, -1, 0}); // chunks 1..4: 64, 64, 64, 8; down
    v[150].normal = {0, 1, 0};                                     // in chunk 3 (128..191): up
    v[199].normal = glm::normalize(glm::vec3(-1.0f, -0.2f, 0.0f)); // in chunk 4, at x = 5: sideways, to the box
    b.add(v);
    const std::vector<Chunk> c = b.chunks();
    ASSERT_EQ(c.size(), 5u);
    EXPECT_EQ(affectedChunks(c, b.in, 0, kBefore, kAfter, noneSeen(2)), (std::vector<uint32_t>{0, 3, 4}));
}

// The box's support along n must exceed n . p less twice the contact band (4 epsilon): a vertex just above the
// box's top, facing up, still counts; one further up does not.
TEST(ChangeSetTest, TheContactToleranceIsFourEpsilon) {
    const float eps = 1e-3f;
    InputsBuilder b(eps);
    b.add(row(2, -0.5f, 0.5f, 1.0f, 0.0f, {0, -1, 0}));
    b.add(row(3, 1.5f, 2.5f, 1.5f + 3.0f * eps, 0.0f, {0, 1, 0})); // 3 eps above the new box's top
    b.add(row(3, 1.5f, 2.5f, 1.5f + 6.0f * eps, 0.0f, {0, 1, 0})); // 6 eps above
    const std::vector<Chunk> c = b.chunks();
    EXPECT_EQ(affectedChunks(c, b.in, 0, kBefore, kAfter, noneSeen(3)), (std::vector<uint32_t>{0, 1}));
}

// Normals are in the object's frame: worldFromFrame's rows turn them to world space. A frame turned 90 degrees
// about z takes +x to +y, so a frame normal of +x faces the boxes above; without the turn it faces away.
TEST(ChangeSetTest, NormalsAreTurnedIntoWorldSpaceByTheObjectsFrame) {
    const glm::mat3 turn = glm::mat3(glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1)));
    ASSERT_LT(glm::length(turn * glm::vec3(1, 0, 0) - glm::vec3(0, 1, 0)), 1e-6f);
    InputsBuilder b;
    b.add(row(2, -0.5f, 0.5f, 1.0f, 0.0f, {0, -1, 0}));
    b.add(row(4, -5.0f, -4.0f, 0.0f, 0.0f, {1, 0, 0}), turn);   // world +y: faces the boxes above
    b.add(row(4, -5.0f, -4.0f, 0.0f, 0.0f, {1, 0, 0}));         // world +x at x = -5..-4: faces them
    b.add(row(4, -5.0f, -4.0f, 0.0f, 0.0f, {-1, 0, 0}), turn);  // world -y: away
    b.add(row(4, -5.0f, -4.0f, 0.0f, 0.0f, {0, -1, 0}), turn);  // world +x: faces them
    b.add(row(4, 5.0f, 6.0f, 0.0f, 0.0f, {0, -1, 0}), turn);    // world +x at x = 5..6: away
    const std::vector<Chunk> c = b.chunks();
    EXPECT_EQ(affectedChunks(c, b.in, 0, kBefore, kAfter, noneSeen(6)), (std::vector<uint32_t>{0, 1, 2, 4}));
}

// The same test on prepareInputs' records of a scene: a floor, a panel below it facing down, and a panel
// turned so that its object-space -x normals face up in the world.
TEST(ChangeSetTest, WorksOnPreparedInputs) {
    auto quad = [](glm::vec3 normal) {
        Mesh m;
        m.positions = {{-1, 0, -1}, {1, 0, -1}, {-1, 0, 1}, {1, 0, 1}};
        m.normals.assign(4, normal);
        m.indices = {0, 2, 1, 1, 2, 3};
        computeBounds(m);
        return m;
    };
    Scene s;
    s.meshes = {quad({0, 1, 0}), quad({0, -1, 0}), quad({-1, 0, 0})};
    for (uint32_t mesh : {0u, 0u, 1u, 2u, 2u}) {
        Object o;
        o.name = "o" + std::to_string(s.objects.size());
        o.mesh = mesh;
        s.objects.push_back(o);
    }
    s.objects[0].worldFromObject = glm::translate(glm::mat4(1.0f), {0, 1, 0}); // the edited one, a floor at 1
    s.objects[1].worldFromObject = glm::translate(glm::mat4(1.0f), {0, 0, 0}); // floor facing up
    s.objects[2].worldFromObject = glm::translate(glm::mat4(1.0f), {0, -1, 0}); // facing down
    // -x turned by -90 degrees about z is +y
    s.objects[3].worldFromObject = glm::rotate(glm::translate(glm::mat4(1.0f), {5, -2, 0}), glm::radians(-90.0f),
                                               glm::vec3(0, 0, 1));
    // the same turn the other way: -y, facing down
    s.objects[4].worldFromObject = glm::rotate(glm::translate(glm::mat4(1.0f), {5, -2, 0}), glm::radians(90.0f),
                                               glm::vec3(0, 0, 1));
    const transfer::Inputs in = transfer::prepareInputs(s, {16, 2, 1, false});
    std::vector<std::pair<uint32_t, uint32_t>> r;
    for (const gpu::TransferObject& o : in.objects) r.emplace_back(o.info.x, o.info.y);
    const std::vector<Chunk> c = makeChunks(r);
    ASSERT_EQ(c.size(), 5u);
    const float pad = transfer::contactBand(in);
    const Bounds before = objectBounds(in, 0, pad);
    const Bounds after = before; // deformed in place, say
    EXPECT_NEAR(before.min.y, 1.0f, 1e-3f);
    EXPECT_EQ(affectedChunks(c, in, 0, before, after, noneSeen(5)), (std::vector<uint32_t>{0, 1, 3}));
}

// ---- chunkPriority --------------------------------------------------------------------------------------

TEST(ChangeSetTest, PriorityIsNearnessTimesRadiusOverDepth) {
    // With clipFromWorld = identity every point is at depth 1 and in view while |x|, |y| <= 1 + margin, so the
    // priority is nearness x radius.
    InputsBuilder b;
    b.add({{{0.0f, 0.0f, 0}, {0, 1, 0}}, {{0.02f, 0.0f, 0}, {0, 1, 0}}}); // inside the edit box
    b.add({{{0.5f, 0.0f, 0}, {0, 1, 0}}, {{0.52f, 0.0f, 0}, {0, 1, 0}}}); // 0.41 right of it
    b.add({{{0.0f, 0.0f, 0}, {0, 1, 0}}, {{0.08f, 0.0f, 0}, {0, 1, 0}}}); // inside, four times as large
    const std::vector<Chunk> c = b.chunks();
    const Bounds edit = box(glm::vec3(-0.1f), glm::vec3(0.1f));
    const float editSize = 0.5f * glm::length(glm::vec3(0.2f)) + 1e-6f;
    const glm::mat4 id(1.0f);
    EXPECT_NEAR(chunkPriority(b.in, c[0], edit, id), 0.01f, 1e-5f);
    EXPECT_NEAR(chunkPriority(b.in, c[1], edit, id), 0.01f / (1.0f + 0.41f / editSize), 1e-5f);
    EXPECT_NEAR(chunkPriority(b.in, c[2], edit, id), 0.04f, 1e-5f);
    EXPECT_GT(chunkPriority(b.in, c[0], edit, id), chunkPriority(b.in, c[1], edit, id));
}

TEST(ChangeSetTest, PriorityFallsWithDepthAndIsATenthOutOfView) {
    // A camera at the origin looking down -z; the edit box covers everything, so nearness is 1.
    const glm::mat4 clip = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 100.0f) *
                           glm::lookAt(glm::vec3(0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0));
    InputsBuilder b;
    auto pair = [](glm::vec3 p) { return std::vector<Vertex>{{p, {0, 1, 0}}, {p + glm::vec3(0.1f, 0, 0), {0, 1, 0}}}; };
    b.add(pair({0, 0, -2}));   // in view, depth 2
    b.add(pair({0, 0, -4}));   // in view, depth 4
    b.add(pair({0, 0, 2}));    // behind the camera, depth 2
    b.add(pair({50, 0, -2}));  // far to the side, depth 2
    const std::vector<Chunk> c = b.chunks();
    const Bounds edit = box(glm::vec3(-100), glm::vec3(100));
    const float front = chunkPriority(b.in, c[0], edit, clip);
    EXPECT_NEAR(front, 0.05f / 2.0f, 1e-5f);
    EXPECT_NEAR(chunkPriority(b.in, c[1], edit, clip), 0.5f * front, 1e-6f);
    EXPECT_NEAR(chunkPriority(b.in, c[2], edit, clip), 0.1f * front, 1e-6f);
    EXPECT_NEAR(chunkPriority(b.in, c[3], edit, clip), 0.1f * front, 1e-6f);
}

// The rays per sample of a box-mode job, at most: at least the share of directions from each of the chunk's
// vertices whose rays enter either box (counted over a dense Fibonacci sphere), and within 3x of it for a cube
// (its bounding sphere's cone against its silhouette); 1 where a vertex is within reach of a box, 0 without boxes.
TEST(ChangeSetTest, BoxRaysPerSampleBoundCoversTheRaysThatEnterTheBoxes) {
    InputsBuilder b(1e-4f);
    b.add(row(16, -0.3f, 0.3f, 0.0f, 0.0f, {0, 1, 0}));
    const std::vector<Chunk> chunks = b.chunks();
    ASSERT_EQ(chunks.size(), 1u);
    auto entered = [&](const Bounds& box) { // the largest share over the vertices, by ray-box slabs
        constexpr int kDirections = 20000;
        double most = 0.0;
        for (uint32_t v = 0; v < 16; ++v) {
            const glm::vec3 o(b.in.vertices[v].origin);
            int hits = 0;
            for (int i = 0; i < kDirections; ++i) {
                const float z = 1.0f - 2.0f * (float(i) + 0.5f) / float(kDirections);
                const float r = std::sqrt(1.0f - z * z), phi = 2.39996323f * float(i);
                const glm::vec3 d(r * std::cos(phi), r * std::sin(phi), z);
                float t0 = 0.0f, t1 = 1e30f;
                for (int k = 0; k < 3; ++k) {
                    const float inv = 1.0f / d[k];
                    float a = (box.min[k] - o[k]) * inv, c = (box.max[k] - o[k]) * inv;
                    if (a > c) std::swap(a, c);
                    t0 = std::max(t0, a);
                    t1 = std::min(t1, c);
                }
                hits += t0 <= t1;
            }
            most = std::max(most, double(hits) / kDirections);
        }
        return most;
    };
    const Bounds none;
    for (glm::vec3 at : {glm::vec3(0, 2, 0), glm::vec3(3, 1, -2), glm::vec3(0, 6, 1)}) {
        SCOPED_TRACE(testing::Message() << "box at " << at.x << " " << at.y << " " << at.z);
        const Bounds cube = box(at - glm::vec3(0.25f), at + glm::vec3(0.25f));
        const double bound = boxRaysPerSampleBound(b.in, chunks[0], cube, none), share = entered(cube);
        EXPECT_GE(bound, share);
        EXPECT_LE(bound, 3.0 * share + 0.002);
        EXPECT_EQ(boxRaysPerSampleBound(b.in, chunks[0], none, cube), float(bound)) << "old or new: the same";
        EXPECT_NEAR(boxRaysPerSampleBound(b.in, chunks[0], cube, cube), std::min(2.0 * bound, 1.0), 1e-6);
    }
    EXPECT_EQ(boxRaysPerSampleBound(b.in, chunks[0], none, none), 0.0f);
    EXPECT_EQ(boxRaysPerSampleBound(b.in, chunks[0], box({-0.1f, -0.1f, -0.1f}, {0.1f, 0.1f, 0.1f}), none), 1.0f);
}

