// tests/cpu/neighbours_test.cpp: scene/neighbours.h on meshes whose neighbourhoods are known by hand: a grid
// of quads (rings 1 and 2), a seam that splits vertices (welded), a cube with split faces (corners weld,
// the normal weight keeps faces apart), degenerate triangles and an unreferenced vertex.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/neighbours.h"

using namespace vkprt;

namespace {

std::vector<uint32_t> listOf(const Neighbourhoods& n, uint32_t v) {
    return std::vector<uint32_t>(n.indices.begin() + n.offsets[v], n.indices.begin() + n.offsets[v + 1]);
}

// A 3 x 3 grid of vertices (index y * 3 + x), each quad split along its diagonal from (x, y) to (x+1, y+1).
Mesh grid() {
    Mesh m;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
            m.positions.push_back({float(x), float(y), 0.0f});
            m.normals.push_back({0, 0, 1});
        }
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 2; ++x) {
            uint32_t a = y * 3 + x, b = a + 1, c = a + 3, d = a + 4;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
    return m;
}

} // namespace

TEST(Neighbours, GridRingOneIsTheEdgeNeighbours) {
    Neighbourhoods n = meshNeighbourhoods(grid(), 1);
    ASSERT_EQ(n.offsets.size(), 10u);
    EXPECT_EQ(listOf(n, 0), (std::vector<uint32_t>{1, 3, 4}));          // corner: right, up, the diagonal
    EXPECT_EQ(listOf(n, 4), (std::vector<uint32_t>{0, 1, 3, 5, 7, 8})); // centre: six edges
    EXPECT_EQ(listOf(n, 2), (std::vector<uint32_t>{1, 5}));             // the corner off the diagonals
    for (uint32_t v = 0; v < 9; ++v)
        for (uint32_t u : listOf(n, v)) {
            std::vector<uint32_t> back = listOf(n, u);
            EXPECT_NE(std::find(back.begin(), back.end(), v), back.end()) << "symmetric: " << v << " " << u;
        }
}

TEST(Neighbours, GridRingTwoReachesTwoEdges) {
    Neighbourhoods n = meshNeighbourhoods(grid(), 2);
    EXPECT_EQ(listOf(n, 4).size(), 8u) << "the centre reaches everything";
    // from the corner off the diagonals: through 1 to 0, 4, 5 and through 5 to 4, 8; 3, 6 and 7 are three
    // edges away
    EXPECT_EQ(listOf(n, 2), (std::vector<uint32_t>{0, 1, 4, 5, 8}));
    EXPECT_EQ(listOf(n, 6), (std::vector<uint32_t>{0, 3, 4, 7, 8}));
}

TEST(Neighbours, SeamVerticesWeldAndShareTheirRings) {
    // The grid's middle column duplicated, as a UV seam does: vertices 9, 10, 11 sit on 1, 4, 7 and the right
    // half's triangles use them.
    Mesh m = grid();
    for (uint32_t v : {1u, 4u, 7u}) {
        m.positions.push_back(m.positions[v]);
        m.normals.push_back(m.normals[v]);
    }
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        bool right = false;
        for (int k = 0; k < 3; ++k) right |= m.indices[t + k] % 3 == 2;
        if (right)
            for (int k = 0; k < 3; ++k) {
                uint32_t& i = m.indices[t + k];
                if (i == 1) i = 9;
                else if (i == 4) i = 10;
                else if (i == 7) i = 11;
            }
    }
    Neighbourhoods n = meshNeighbourhoods(m, 1);
    // vertex 0 reaches across: 4's twin 10 too; 2 reaches the left copies of 1 and 4 through their twins
    EXPECT_EQ(listOf(n, 0), (std::vector<uint32_t>{1, 3, 4, 9, 10}));
    EXPECT_EQ(listOf(n, 2), (std::vector<uint32_t>{1, 5, 9}));
    EXPECT_EQ(listOf(n, 4), (std::vector<uint32_t>{0, 1, 3, 5, 7, 8, 9, 10, 11}));
    EXPECT_EQ(listOf(n, 10), (std::vector<uint32_t>{0, 1, 3, 4, 5, 7, 8, 9, 11}));
}

TEST(Neighbours, CubeCornersWeldAndTheNormalWeightKeepsFacesApart) {
    // A cube of 6 faces x 4 vertices with the faces' own normals.
    Mesh m;
    const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int a = 0; a < 3; ++a)
        for (float sign : {-1.0f, 1.0f}) {
            glm::vec3 nrm = sign * axes[a], u = axes[(a + 1) % 3], w = axes[(a + 2) % 3];
            uint32_t base = uint32_t(m.positions.size());
            for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
                m.positions.push_back(nrm + c.x * u + c.y * w);
                m.normals.push_back(nrm);
            }
            m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    Neighbourhoods n = meshNeighbourhoods(m, 1);
    for (uint32_t v = 0; v < 24; ++v) {
        // a corner: its two twins, and per face through it the two corners along its edges and, for the faces
        // whose diagonal runs through it, the opposite one; welded, those are 3 other corners of the cube
        // (and 3 more through a diagonal somewhere), each with its 3 vertices
        size_t sameFace = 0;
        for (uint32_t u : listOf(n, v)) sameFace += normalWeight(m.normals[v], m.normals[u]) > 0.5f;
        EXPECT_GE(sameFace, 2u) << v;
        EXPECT_LE(sameFace, 3u) << v;
        EXPECT_EQ(listOf(n, v).size() % 3, 2u) << "whole welded corners, minus itself";
    }
    EXPECT_FLOAT_EQ(normalWeight({0, 0, 1}, {0, 0, 1}), 1.0f);
    EXPECT_FLOAT_EQ(normalWeight({0, 0, 1}, {1, 0, 0}), 0.0f);
    EXPECT_FLOAT_EQ(normalWeight({0, 0, 1}, {0, 0, -1}), 0.0f);
    EXPECT_NEAR(normalWeight({0, 0, 1}, {0, std::sin(0.5f), std::cos(0.5f)}), std::pow(std::cos(0.5), 8.0), 1e-6);
}

TEST(Neighbours, DegenerateTrianglesAndUnreferencedVertices) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {0, 0, 0}};
    m.normals.assign(5, {0, 0, 1});
    m.indices = {0, 1, 1, 0, 0, 2, 4, 4, 0}; // two degenerate triangles with one edge each, and one over a weld
    Neighbourhoods n = meshNeighbourhoods(m, 1);
    EXPECT_EQ(listOf(n, 0), (std::vector<uint32_t>{1, 2, 4}));
    EXPECT_EQ(listOf(n, 4), (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(listOf(n, 1), (std::vector<uint32_t>{0, 4}));
    EXPECT_TRUE(listOf(n, 3).empty()) << "unreferenced, alone at its position";
}
