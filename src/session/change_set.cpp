// src/session/change_set.cpp: the per-vertex half-space test of an edit, visibility sets and priorities.
#include "session/change_set.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace vkprt {

KnownVisibility::KnownVisibility(uint32_t objects, std::vector<uint32_t> rows)
    : objects_(objects), words_((objects + 31) / 32), rows_(std::move(rows)) {
    PRT_ASSERT(rows_.size() == size_t(objects_) * words_, "visibility rows of the wrong size");
}

void KnownVisibility::unite(std::span<const uint32_t> rows) {
    PRT_ASSERT(rows.size() == rows_.size(), "visibility rows of the wrong size");
    for (size_t i = 0; i < rows.size(); ++i) rows_[i] |= rows[i];
}

void KnownVisibility::replace(uint32_t object, std::span<const uint32_t> rows) {
    PRT_ASSERT(rows.size() == rows_.size() && object < objects_, "visibility rows of the wrong size");
    std::copy_n(rows.begin() + size_t(object) * words_, words_, rows_.begin() + size_t(object) * words_);
}

namespace {
glm::vec3 worldNormal(const gpu::TransferObject& o, const gpu::TransferVertex& v) {
    // normal is in the object's frame; worldFromFrame's rows turn it into world space
    glm::vec3 n(v.normal);
    return glm::vec3(glm::dot(glm::vec3(o.worldFromFrame0), n), glm::dot(glm::vec3(o.worldFromFrame1), n),
                     glm::dot(glm::vec3(o.worldFromFrame2), n));
}

// Can a ray from p, above the plane with normal n, reach the box? (support of the box along n above n . p)
bool reaches(glm::vec3 p, glm::vec3 n, glm::vec3 centre, glm::vec3 half, float tolerance) {
    return glm::dot(n, centre - p) + glm::dot(glm::abs(n), half) > -tolerance;
}
} // namespace

Bounds objectBounds(const transfer::Inputs& inputs, uint32_t object, float pad) {
    const glm::uvec4 info = inputs.objects[object].info;
    Bounds b;
    for (uint32_t v = info.x; v < info.x + info.y; ++v) b.extend(glm::vec3(inputs.vertices[v].origin));
    if (!b.empty()) {
        b.min -= glm::vec3(pad);
        b.max += glm::vec3(pad);
    }
    return b;
}

std::vector<uint32_t> affectedChunks(std::span<const Chunk> chunks, const transfer::Inputs& inputs, uint32_t edited,
                                     const Bounds& before, const Bounds& after, const KnownVisibility& known) {
    std::vector<uint32_t> out;
    const float tolerance = 2.0f * transfer::contactBand(inputs);
    const glm::vec3 c0 = before.center(), h0 = 0.5f * before.extent();
    const glm::vec3 c1 = after.center(), h1 = 0.5f * after.extent();
    for (uint32_t i = 0; i < chunks.size(); ++i) {
        const Chunk& c = chunks[i];
        if (c.object == edited) {
            out.push_back(i);
            continue;
        }
        const bool sawBefore = !before.empty() && known.sees(c.object, edited);
        const gpu::TransferObject& o = inputs.objects[c.object];
        for (uint32_t v = c.firstVertex; v < c.firstVertex + c.vertexCount; ++v) {
            const gpu::TransferVertex& tv = inputs.vertices[v];
            glm::vec3 p(tv.origin), n = worldNormal(o, tv);
            if ((!after.empty() && reaches(p, n, c1, h1, tolerance)) || (sawBefore && reaches(p, n, c0, h0, tolerance))) {
                out.push_back(i);
                break;
            }
        }
    }
    return out;
}

float boxRaysPerSampleBound(const transfer::Inputs& inputs, const Chunk& chunk, const Bounds& oldBox,
                            const Bounds& newBox) {
    Bounds b;
    for (uint32_t v = chunk.firstVertex; v < chunk.firstVertex + chunk.vertexCount; ++v)
        b.extend(glm::vec3(inputs.vertices[v].origin));
    const glm::vec3 centre = b.center();
    const float reach = 0.5f * glm::length(b.extent());
    const float band = 2.0f * transfer::contactBand(inputs);
    // a cone of half-angle asin(R / d) holds (1 - cos) / 2 of the sphere; the nearest vertex is d - reach away
    auto share = [&](const Bounds& box) {
        if (box.empty()) return 0.0f;
        const float radius = 0.5f * glm::length(box.extent()) + band;
        const float d = glm::length(box.center() - centre) - reach;
        if (d <= radius) return 1.0f;
        const float sine = radius / d;
        return 0.5f * (1.0f - std::sqrt(1.0f - sine * sine));
    };
    return std::min(share(oldBox) + share(newBox), 1.0f);
}

float chunkPriority(const transfer::Inputs& inputs, const Chunk& chunk, const Bounds& editBox,
                    const glm::mat4& clipFromWorld) {
    Bounds b;
    for (uint32_t v = chunk.firstVertex; v < chunk.firstVertex + chunk.vertexCount; ++v)
        b.extend(glm::vec3(inputs.vertices[v].origin));
    const glm::vec3 centre = b.center();
    const float radius = 0.5f * glm::length(b.extent()) + 1e-6f;
    // distance from the chunk's centre to the edit's box, against the box's size
    const glm::vec3 outside = glm::max(glm::max(editBox.min - centre, centre - editBox.max), glm::vec3(0.0f));
    const float editSize = 0.5f * glm::length(editBox.extent()) + 1e-6f;
    const float nearness = 1.0f / (1.0f + glm::length(outside) / editSize);
    // size on screen: radius over view depth (w of the clip position)
    const glm::vec4 clip = clipFromWorld * glm::vec4(centre, 1.0f);
    const float depth = std::max(std::abs(clip.w), 1e-3f);
    const float size = radius / depth, margin = 2.0f * size;
    const bool inView = clip.w > 0.0f && std::abs(clip.x / clip.w) <= 1.0f + margin &&
                        std::abs(clip.y / clip.w) <= 1.0f + margin;
    return nearness * size * (inView ? 1.0f : 0.1f);
}

} // namespace vkprt
