// src/session/change_set.h: which vertices' transfer an edit can change, found on the CPU without tracing.
// After object A moves or deforms (its world box going from `before` to `after`), vertex p of another object X
// has new transfer only if one of its rays can hit A now or could hit it before. A ray leaves p only into the
// half-space above p's tangent plane (n . s > 0), so it can reach a box only if some point q of the box has
// n . (q - p) > 0: the box's support in direction n, n . centre + |n| . halfExtent, must exceed n . p (less a
// tolerance for the contact band). The test is exact for planar receivers and conservative for all; it is run
// per vertex and reported per chunk. "Could hit it before" uses the recorded visibility sets first: when X's
// rays never hit A (KnownVisibility), A's old place cannot have shadowed X. A itself is always affected: its
// self-shadowing is still right in object space, but what the others do to it is not.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "scene/scene.h"
#include "session/update_planner.h"
#include "transfer/transfer.h"

namespace vkprt {

// A conservative record of which objects each object's rays hit (transfer::Result::visibility's layout): it
// only grows (unite) until an object's complete recompute replaces its row (replace).
class KnownVisibility {
public:
    KnownVisibility(uint32_t objects, std::vector<uint32_t> rows);
    bool sees(uint32_t object, uint32_t other) const {
        return (rows_[size_t(object) * words_ + other / 32] >> (other % 32)) & 1u;
    }
    void unite(std::span<const uint32_t> rows);                    // every row, from a readback
    void replace(uint32_t object, std::span<const uint32_t> rows); // `object`'s row from a readback
    uint32_t words() const { return words_; }
    const std::vector<uint32_t>& rows() const { return rows_; } // [object * words + word], as Result::visibility

private:
    uint32_t objects_, words_;
    std::vector<uint32_t> rows_;
};

// World-space bounds of object `object`'s vertices as the inputs hold them (the ray origins), padded by `pad`.
Bounds objectBounds(const transfer::Inputs& inputs, uint32_t object, float pad);

// The chunks (indices into `chunks`) whose transfer the edit of `edited` can change, in increasing order.
// `inputs` holds the configuration after the edit. `before` and `after` are the edited object's world boxes.
std::vector<uint32_t> affectedChunks(std::span<const Chunk> chunks, const transfer::Inputs& inputs,
                                     uint32_t edited, const Bounds& before, const Bounds& after,
                                     const KnownVisibility& known);

// A chunk's place in the queue: larger first. Chunks near the edit (distance to `editBox` against its size)
// and large on screen (radius over view depth; behind the camera or outside the view: a tenth) come first.
// A TRANSFER_TRACE_BOX job's rays per sample over `chunk`, at most: the share of the sphere of directions from
// its vertices that the two boxes' bounding spheres cover (what the bake shader's cones let through; the exact
// box test and the horizon leave out more). The cost of a chunk's first job after an edit, before any of its
// rays has been counted.
float boxRaysPerSampleBound(const transfer::Inputs& inputs, const Chunk& chunk, const Bounds& oldBox,
                            const Bounds& newBox);
float chunkPriority(const transfer::Inputs& inputs, const Chunk& chunk, const Bounds& editBox,
                    const glm::mat4& clipFromWorld);

} // namespace vkprt
