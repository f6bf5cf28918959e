// shaders/shared/bvh_types.h: the flattened two-level BVH that compute/transfer_batch.comp traverses and that
// src/bvh/ builds and traverses on the CPU. Every record is a run of RGBA32F texels (a storage texel buffer:
// lavapipe inlines its loads, while storage buffers load lane by lane and a uniform texel buffer's fetch is a
// call); integers travel as float bit patterns (floatBitsToUint).
//  - Nodes are binary and store both children's boxes ("child boxes in the parent"): one node visit tests
//    two boxes. A child with triangleCount (or instanceCount) 0 is an inner node at index `ref`; otherwise it
//    is a leaf of `count` consecutive triangles (or TLAS instances) starting at `ref`. An absent child has an
//    empty box (min = +inf, max = -inf) and count 1, ref 0, so that no ray enters it.
//  - Bottom levels (one per mesh, object space) share one node array and one triangle array; `ref`s are
//    absolute indices into them. The top level has its own node array over the instances.
//  - On the GPU all of it is one RGBA32F texel buffer: the bottom levels' nodes, the top level's (room for
//    every rebuild), the instances, then the triangles (TransferParams::instanceTexel, triangleTexel), and
//    BVH_FETCH_TEXELS of padding. Each traversal step fetches BVH_FETCH_TEXELS texels from one address,
//    whatever it visits (a node, an instance or a triangle): lavapipe runs every branch of a step for every
//    lane, so one shared fetch costs a third of one per kind.
//  - Boxes are padded outward (see kBoxPadding in src/bvh/bvh.h) so that the rounding differences between
//    the CPU's and the GPU's slab tests can never skip a triangle that the (bit-identical) triangle test hits.
#ifndef PRT_BVH_TYPES_H
#define PRT_BVH_TYPES_H
#include "shared/prelude.h"

#define BVH_NODE_TEXELS 4      // texels per BvhNode
#define BVH_TRIANGLE_TEXELS 3  // texels per BvhTriangle
#define BVH_INSTANCE_TEXELS 4  // texels per BvhInstance
#define BVH_FETCH_TEXELS 4     // texels one traversal step fetches (the largest record)
#define BVH_MAX_STACK 64       // traversal stack entries per level; builders keep depth below it (asserted)

PRT_NAMESPACE_BEGIN

struct BvhNode {
    vec4 aMin; // xyz: child A's box min; w: child A's ref (uint bits)
    vec4 aMax; // xyz: child A's box max; w: child A's count (uint bits), 0 for an inner node
    vec4 bMin; // the same for child B
    vec4 bMax;
};

struct BvhTriangle {
    vec4 v0; // xyz: first vertex (object space); w: the triangle's index in its mesh (uint bits)
    vec4 e1; // xyz: v1 - v0
    vec4 e2; // xyz: v2 - v0
};

struct BvhInstance {
    vec4 objectFromWorld0; // rows of the 3x4 matrix taking world points into the instance's object space
    vec4 objectFromWorld1;
    vec4 objectFromWorld2;
    vec4 info;             // uint bits: x = root node of its bottom level, y = object index, z = its cut-out's
                           // record (alpha_mask.h) or 0, w = flags (BVH_INSTANCE_*)
};

// The instance's mesh cannot shadow itself (bvh::cannotShadowItself): rays from its own vertices skip it.
#define BVH_INSTANCE_CONVEX 1u
// The instance has a cut-out (alphaMode MASK): its hits count only where the alpha test finds an opaque texel.
#define BVH_INSTANCE_ALPHA_MASK 2u

PRT_NAMESPACE_END

#ifdef __cplusplus
static_assert(sizeof(vkprt::gpu::BvhNode) == 16 * BVH_NODE_TEXELS);
static_assert(sizeof(vkprt::gpu::BvhTriangle) == 16 * BVH_TRIANGLE_TEXELS);
static_assert(sizeof(vkprt::gpu::BvhInstance) == 16 * BVH_INSTANCE_TEXELS);
#endif
#endif
