// src/render/converge_filter.h: what the user sees while an update converges. A progressive update shows each
// chunk's estimate after its first samples (UpdatePlanner: 64, 128, 256, ... of the full count); those coarse
// estimates are noisy, vertex by vertex. This pass shows, instead of the raw estimates, the last converged
// transfer plus the change since, averaged over each vertex's neighbourhood on the mesh, weighted by how alike
// the normals are and by how many samples each estimate has, handing over to the vertex's own estimate as its
// count grows. What did not change stays exactly as it was (the average of zero changes), so the filter
// blurs only where an edit moved shadows. Once a vertex has its full count it shows its own estimate, bit for
// bit: the final image is the bake's.
//
// With T_u vertex u's shown estimate, c_u its samples, B_u its last converged value (the shown transfer when
// the previous update ended, or the initial bake), D_u = T_u - B_u (as of u's last show), N the full count and
// the neighbourhood of scene/neighbours.h (kRings rings, seams welded), vertex v shows
//     c_v >= N, c_v = 0, or all weights 0:  F_v = T_v
//     else:  F_v = B_v + (c_v D_v + sum_u w_u D_u) / (c_v + sum_u w_u),   w_u = c_u s(n_v, n_u) (1 - c_v / N)^4
// s = normalWeight (normals of the object's current mesh, in the object's frame, where T lives too). Counts
// weigh estimates by the inverse of their variance (an estimate of c samples has variance ~ 1/c); the last
// factor fades the neighbours out as v's own estimate gets better (0.5 at 64 of 400 samples, 0.2 at 128,
// 0.02 at 256), so the image sharpens without a jump at the end. One ring and the fourth power measured best
// (vkprt bench --image-error on the cube move: mean RMSE 0.88x the raw estimates'; two rings, or the first or
// second power, blur the new shadow's edge more than they remove noise once counts pass ~128). A vertex whose update has started over but whose new estimate has not been shown yet counts 0 and
// shows its old shading (T_v still holds it: its change is unknown, and lending it the neighbours' change made
// every show refilter the whole neighbourhood of what it showed, 5x its own filtering, 2x the frames of the
// chessboard's knight jump); one outside the update counts N (it has not changed). So a show changes what its
// own vertices and the neighbours short of their full count (0 < c < N) show, no other vertex's.
//
// Queues and order (Session), all on the graphics queue: recordInvalidate when chunks start over;
// recordShow after TransferPass::recordShow copied a frame's finished estimates into the shown transfer (it
// sets their counts, writes their D, then filters the vertices whose value may have changed: the shown vertices
// and their neighbours short of their full count, Session::filterRanges); recordSettle in the frame that shows an update's last estimates.
// The shading pass reads output(). compute/converge_filter.comp is the GPU side; tests/gpu/converge_filter_test.cpp
// checks it against a CPU version of the formula above.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "scene/neighbours.h"
#include "scene/scene.h"
#include "shared/transfer_types.h"
#include "transfer/transfer.h"
#include "vk/pipeline.h"
#include "vk/resources.h"

namespace vkprt {

class ConvergeFilter {
public:
    static constexpr uint32_t kRings = 1;      // the neighbourhood: the vertices one edge away
    static constexpr uint32_t kSlots = 2;      // range lists, one per frame in flight (Scheduler::kMaxFramesInFlight)
    static constexpr uint32_t kRangeVertices = 64; // vertices per range (a workgroup): an UpdatePlanner chunk

    // How the filter starts: Converged, the shown transfer is a finished bake (every count N, B = T);
    // Restarting, every vertex is being recomputed from the shown one (counts 0, B = T); Empty, the shown
    // transfer holds nothing yet (counts 0, B = 0).
    enum class Start { Converged, Restarting, Empty };
    // Global vertex numbering as in transfer::Inputs: object o's vertices are objectFirst[o] + its mesh's
    // vertices. `rest`: each object's mesh as loaded (topology; welding by its positions), `current`: the
    // scene whose meshes give the normals. `shown`: the shown transfer (layout of transfer::Settings).
    // Null, with the reason in *whyNot, where the device's texel buffers cannot hold the records or the lists
    // (Session then shows raw estimates).
    static std::unique_ptr<ConvergeFilter> create(vk::Context& ctx, const Scene& current, std::span<const Mesh> rest,
                                                  std::span<const uint32_t> objectFirst,
                                                  const transfer::Settings& settings, const vk::Buffer& shown,
                                                  Start start = Start::Converged, std::string* whyNot = nullptr);
    ~ConvergeFilter();

    // The vertices of `ranges` (first vertex, count) start over: their counts become 0.
    void recordInvalidate(VkCommandBuffer cmd, std::span<const glm::uvec2> ranges);
    // After TransferPass::recordShow(jobs): the jobs' vertices now have sampleEnd samples, then filters `ranges`
    // (first vertex, count <= kRangeVertices), which must cover every vertex whose neighbourhood holds one of the
    // jobs' vertices. `slot` picks the range list (the frame slot).
    void recordShow(VkCommandBuffer cmd, uint32_t slot, std::span<const gpu::TransferJob> jobs,
                    std::span<const glm::uvec2> ranges);
    // The update has converged (every count N): B = T, D = 0.
    void recordSettle(VkCommandBuffer cmd);
    // The normal weights of `objects` again, from `current`'s meshes (after a deformation).
    void recordUpdateWeights(VkCommandBuffer cmd, vk::UploadArena& arena, const Scene& current,
                             std::span<const uint32_t> objects);

    const vk::Buffer& output() const { return filtered_; }
    const std::vector<uint32_t>& neighbourOffsets() const { return offsets_; } // global CSR, as uploaded
    const std::vector<uint32_t>& neighbourIndices() const { return indices_; } // global vertex indices
    // Reads back (waits) what the shading pass shows, in transfer::Result's coefficient order, and the counts.
    std::vector<float> readOutput() const;
    std::vector<uint32_t> readCounts() const;

private:
    void recordStart(VkCommandBuffer cmd, const vk::Buffer& shown, Start start); // the constructor's set-up
    struct NeighbourLists {
        std::vector<uint32_t> offsets, indices; // global CSR
        uint32_t ranges = 0;                    // kRangeVertices-ranges of the objects' vertices
    };
    static NeighbourLists buildLists(std::span<const Mesh> rest, std::span<const uint32_t> objectFirst);
    ConvergeFilter(vk::Context& ctx, const Scene& current, NeighbourLists lists, std::span<const uint32_t> objectFirst,
                   const transfer::Settings& settings, const vk::Buffer& shown, Start start);
    struct Device;
    vk::Context& ctx_;
    transfer::Settings settings_;
    uint32_t vertexCount_ = 0;
    std::vector<uint32_t> offsets_, indices_, objectFirst_;
    std::vector<float> weights_;
    std::unique_ptr<Device> d_;
    vk::Buffer filtered_;

    void computeWeights(const Scene& current, uint32_t object);
    std::vector<glm::uvec2> edgeRecords(uint32_t first, uint32_t end) const; // (neighbour, weight bits)
};

} // namespace vkprt
