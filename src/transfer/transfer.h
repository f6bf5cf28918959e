// src/transfer/transfer.h: the shadowed-transfer bake's inputs and results, shared by the GPU path
// (transfer_pass.h, compute/transfer_batch.comp) and the CPU reference (bakeCpu). The estimator and its
// conventions are written down once, in shaders/shared/transfer_types.h.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"
#include "shared/transfer_types.h"

namespace vkprt::bvh {
struct BvhScene;
}

namespace vkprt::transfer {

struct Settings {
    uint32_t samples = 1024; // directions per vertex (over the whole sphere; those below the horizon are free)
    int bands = 5;           // SH bands: bands^2 coefficients per vertex
    uint32_t seed = 1;       // picks every vertex's random rotation of the direction set
    bool halfPrecision = false; // store the shown transfer as fp16 instead of fp32
};

// The direction set b_0 .. b_{count-1} (direction_set.cpp): the spherical Fibonacci set of `count` points,
// z_i = 1 - (2i + 1) / count, phi_i = 2 pi frac(i / golden ratio), i < count (Swinbank and Purser 2006), visited
// in a greedy energy order, so that the whole set is among the most even sphere sets of its size and every
// prefix is well spread too (the progressive update refines by sample ranges):
//  - b_0 is point 0; each next b_k is the unused point p of least energy sum_{j<k} max(0, log(rho_j / |p - b_j|))
//    against those already chosen, ties to the lower i; rho_j = min(2, 6 sqrt(4 pi / (j + 1))), six times the
//    spacing of the first j + 1 points (each point's reach shrinks with the prefix it completed);
//  - the set depends on `count` as a whole: the first k of N directions are a prefix of the N-point set, not
//    the k-point set (no two counts share a point);
//  - rotated per vertex (vertexRotation), the whole set has the per-vertex error of a randomly rotated Fibonacci
//    set of its count, and the first k about 1.1-1.25 times that of a k-point one (the R2 sequence used before:
//    1.31 times at 1,024 samples, 1.25-2.1 times for prefixes); tests/cpu/direction_set_test.cpp measures it.
// O(count log count) on one thread; on the 2-core CI machine about 20 ms for 1,024 directions, 2 s for 65,536
// and 1-2 minutes for the command line's most, 1,048,576 (whose bake takes hours).
std::vector<glm::vec4> baseDirections(uint32_t count);

// Q_v: a uniformly random rotation (Shoemake's method) from a hash of the seed, the object and the chunk of
// TRANSFER_ROTATION_CHUNK consecutive vertices of the object that `vertex` (its index in the object's mesh) is
// in: the vertices of a chunk share it (transfer_types.h says why).
glm::vec4 vertexRotation(uint32_t seed, uint32_t object, uint32_t vertex);

// Rotation part of worldFromObject (columns normalised and orthogonalised; a mirror is negated into a proper
// rotation): the object's frame, in which transfer vectors live.
glm::mat3 frameRotation(const glm::mat4& worldFromObject);

// Global vertex numbering: objects in Scene order, each object's vertices in mesh order.
struct Inputs {
    std::vector<gpu::TransferVertex> vertices;
    std::vector<gpu::TransferObject> objects;
    std::vector<glm::vec4> directions;
    float epsilon = 0.0f;       // the ray-origin offset along the normal (world units)
    uint32_t visibilityWords = 0;
};
// `epsilon` > 0 replaces the scene-relative offset (a Session keeps the one of the scene it loaded, so that a
// from-scratch bake of an edited scene that must equal its progressive update uses the same rays).
Inputs prepareInputs(const Scene& scene, const Settings& settings, float epsilon = 0.0f);
// Recomputes the vertices and objects of `objects` (after they moved or deformed), keeping the directions.
void updateInputs(const Scene& scene, const Settings& settings, const std::vector<uint32_t>& objects, Inputs& inputs);

// The rays' contact band (rayHitsTriangle): twice the origin offset.
inline float contactBand(const Inputs& inputs) { return 2.0f * inputs.epsilon; }

constexpr uint32_t coefficientStride(int bands) { return (uint32_t(bands * bands) + 3u) / 4u * 4u; }
// The device's per-vertex records (coefficientStride(bands) fp32 or fp16 values per vertex, the shown transfer's
// layout) as Result::coefficients ([v * bands^2 + i]).
std::vector<float> decodeRecords(const void* bytes, uint32_t vertexCount, int bands, bool halfPrecision);

struct Result {
    int bands = 0;
    uint32_t samples = 0;
    uint32_t vertexCount = 0;
    std::vector<float> coefficients; // [globalVertex * bands^2 + i], in each object's frame
    std::vector<uint32_t> visibility; // [object * visibilityWords + word]: bit b set when that object's rays hit
                                      // object 32 * word + b (itself included)
    uint32_t visibilityWords = 0;
    uint64_t raysTraced = 0;          // directions above the horizon (traced), of vertexCount * samples
    double seconds = 0.0;             // bake time (no BVH build, no set-up)
    std::string device;
    bool loopBudgetExceeded = false;  // lavapipe cut a dispatch short: these values are not to be used
    bool stopped = false;             // the progress callback stopped the bake: no coefficients, not to be used

    bool sees(uint32_t object, uint32_t other) const {
        return (visibility[size_t(object) * visibilityWords + other / 32] >> (other % 32)) & 1u;
    }
    const float* vertex(uint32_t globalVertex) const { return &coefficients[size_t(globalVertex) * bands * bands]; }
};

// How far a whole-scene bake has come, for a progress line.
struct BakeProgress {
    uint64_t doneVertexSamples = 0;  // vertices x samples finished (the work, whatever the rays)
    uint64_t totalVertexSamples = 0; // vertexCount x samples
    uint64_t raysTraced = 0;         // so far
    double seconds = 0.0;            // since this bake began (after a restart: since the restart)
};
// A device bake stopped between two chunks, enough to resume it with the same result bit for bit
// (TransferPass::BakeOptions::resume; saved beside the cache as a partial bake, transfer/partial_bake.h): where it
// got to in the bake's order and, word for word, the device's running state then.
struct BakeState {
    uint32_t samplesPerDispatch = 0; // the bake's sample ranges (its order depends on them)
    uint64_t nextItem = 0;           // the first item not done: sample range r of 64-vertex job j is r * jobs + j
    uint64_t doneVertexSamples = 0;  // the work of the items before it
    double seconds = 0.0;            // the bake's time so far
    std::vector<uint32_t> sums;       // the running sums, vertexCount * 2 * bands^2 floats as bits
    std::vector<uint32_t> outputs;    // the estimates written so far, vertexCount * the shown stride
    std::vector<uint32_t> visibility; // objectCount * visibilityWords
    std::vector<uint32_t> counters;   // the ray counters and the loop-budget flag (TRANSFER_RAY_COUNTERS + 1)
};

// Called on the thread that runs the bake, as the work goes on and once more at the end (done == total).
// Returning false while work remains stops the bake: its Result has `stopped` set and nothing else to use.
using BakeProgressFn = std::function<bool(const BakeProgress&)>;

// The reference: the same estimator on the same flattened BVH, on `threads` CPU threads (0: all cores);
// `progress`, when given, about 4 times a second.
Result bakeCpu(const Inputs& inputs, const bvh::BvhScene& bvh, const Settings& settings, unsigned threads = 0,
               const BakeProgressFn& progress = {});

} // namespace vkprt::transfer
