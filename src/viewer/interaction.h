// src/viewer/interaction.h: the viewer's pure logic, testable without a window: the camera ray through a
// cursor position, ray-plane intersection for ground-plane drags, picking against the session's two-level
// BVH, the undo/redo history of object edits, and the estimate of the host's share of a frame.
// Conventions: cursor positions in framebuffer pixels, (0, 0) the top-left corner, y down (GLFW's).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "bvh/bvh.h"
#include "render/camera.h"
#include "scene/deform.h"

namespace vkprt {

struct Ray {
    glm::vec3 origin{0.0f}, direction{0.0f, 0.0f, -1.0f}; // direction: unit length
};

// The view ray through pixel position `cursor` of a `size` framebuffer (pixel centres at +0.5).
Ray cursorRay(const Camera& camera, glm::dvec2 cursor, glm::uvec2 size);

// Where the ray meets the plane through `point` with normal `normal`, if in front of its origin.
std::optional<glm::vec3> intersectPlane(const Ray& ray, glm::vec3 point, glm::vec3 normal);

// The nearest object the ray hits (Scene::objects index) and the hit point, if any.
struct Pick {
    uint32_t object = 0;
    glm::vec3 point{0.0f};
};
std::optional<Pick> pick(const bvh::BvhScene& bvh, const Ray& ray);

// An object's editable state: its transform and its deformation of the rest shape.
struct ObjectState {
    glm::mat4 worldFromObject{1.0f};
    Deformation deformation{};
    bool operator==(const ObjectState& o) const {
        return worldFromObject == o.worldFromObject && deformation.kind == o.deformation.kind &&
               deformation.amount == o.deformation.amount && deformation.frequency == o.deformation.frequency;
    }
};
struct Edit {
    uint32_t object = 0;
    ObjectState before, after;
};

// Undo and redo: push() records an edit (dropping what was undone); undo() returns the edit to revert (apply
// its `before`), redo() the one to apply again (its `after`). Edits that change nothing are not recorded.
class EditHistory {
public:
    void push(const Edit& edit);
    std::optional<Edit> undo();
    std::optional<Edit> redo();
    size_t undoable() const { return done_.size(); }
    size_t redoable() const { return undone_.size(); }

private:
    std::vector<Edit> done_, undone_;
};

// The host's share of a frame on a CPU device, where presenting shares the cores with rendering: per frame,
// the time the frame loop was busy (all but the frame cap's sleep) minus the device time of a frame; the
// estimate is the median of the last kFrames samples, clamped to [0, maxShare x the target frame time].
// Busy times above 4 target frames are stalls (minimised, a screenshot, a swapchain rebuild) and are left out.
class HostShare {
public:
    static constexpr size_t kFrames = 31;
    HostShare(double targetMs, double maxShare) : targetMs_(targetMs), maxShare_(maxShare) {}
    // Adds a frame's sample and returns the estimate (ms).
    double add(double busyMs, double deviceMs);
    double estimate() const { return estimate_; }

private:
    double targetMs_, maxShare_, estimate_ = 0.0;
    std::deque<double> samples_;
};

} // namespace vkprt
