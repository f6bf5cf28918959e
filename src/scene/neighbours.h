// src/scene/neighbours.h: which vertices of a mesh lie next to each other on its surface, as compressed lists
// (CSR), for filters over per-vertex values (the convergence filter, src/render/converge_filter.h).
//  - Welding: vertices at exactly the same object-space position are one surface point (a UV seam, a hard edge
//    or a face boundary split it into several). They are each other's neighbours and share their rings, so a
//    filter crosses seams; whether it should cross a hard edge is the weight's business (normalWeight).
//  - Ring 1 of a point: the points one triangle edge away; ring r: those r edges away. A vertex's neighbours
//    are every vertex of the points within `rings` edges of its own, its weld twins included, itself not.
//  - Degenerate triangles (repeated indices) add no edges between a point and itself; an unreferenced vertex has
//    only its weld twins.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace vkprt {

struct Neighbourhoods {
    std::vector<uint32_t> offsets; // vertexCount + 1: vertex v's neighbours are indices[offsets[v] .. offsets[v + 1])
    std::vector<uint32_t> indices; // vertex indices of the same mesh, ascending in each list, never v itself
    uint32_t count(uint32_t v) const { return offsets[v + 1] - offsets[v]; }
};

Neighbourhoods meshNeighbourhoods(const Mesh& mesh, uint32_t rings);

// How much a neighbour with unit normal b counts for a vertex with unit normal a: max(a . b, 0)^8, so 1 on a
// flat patch, 0.66 at 10 degrees, 0.1 at 30 degrees, 0.004 at 60 degrees and nothing across a right angle (a cube's
// faces stay apart).
float normalWeight(const glm::vec3& a, const glm::vec3& b);

} // namespace vkprt
