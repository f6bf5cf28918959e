// src/viewer/interaction.cpp: camera rays, planes, picking, the edit history.
#include "viewer/interaction.h"

#include <algorithm>

#include <cmath>

namespace vkprt {

Ray cursorRay(const Camera& camera, glm::dvec2 cursor, glm::uvec2 size) {
    const float aspect = float(size.x) / float(std::max(size.y, 1u));
    const glm::mat4 worldFromClip = glm::inverse(camera.clipFromWorld(aspect));
    const float x = float(cursor.x / double(size.x)) * 2.0f - 1.0f;
    const float y = float(cursor.y / double(size.y)) * 2.0f - 1.0f; // Vulkan clip y points down, as pixels do
    glm::vec4 nearPoint = worldFromClip * glm::vec4(x, y, 0.0f, 1.0f);
    glm::vec4 farPoint = worldFromClip * glm::vec4(x, y, 1.0f, 1.0f);
    glm::vec3 a = glm::vec3(nearPoint) / nearPoint.w, b = glm::vec3(farPoint) / farPoint.w;
    return Ray{camera.eye, glm::normalize(b - a)};
}

std::optional<glm::vec3> intersectPlane(const Ray& ray, glm::vec3 point, glm::vec3 normal) {
    const float denom = glm::dot(ray.direction, normal);
    if (std::abs(denom) < 1e-6f) return std::nullopt; // parallel
    const float t = glm::dot(point - ray.origin, normal) / denom;
    if (t <= 0.0f) return std::nullopt;
    return ray.origin + t * ray.direction;
}

std::optional<Pick> pick(const bvh::BvhScene& bvh, const Ray& ray) {
    std::optional<bvh::RayHit> hit = bvh::closestHit(bvh, ray.origin, ray.direction, 1e-5f, bvh::kInf);
    if (!hit) return std::nullopt;
    return Pick{hit->object, ray.origin + hit->t * ray.direction};
}

void EditHistory::push(const Edit& edit) {
    if (edit.before == edit.after) return;
    done_.push_back(edit);
    undone_.clear();
}

std::optional<Edit> EditHistory::undo() {
    if (done_.empty()) return std::nullopt;
    Edit e = done_.back();
    done_.pop_back();
    undone_.push_back(e);
    return e;
}

std::optional<Edit> EditHistory::redo() {
    if (undone_.empty()) return std::nullopt;
    Edit e = undone_.back();
    undone_.pop_back();
    done_.push_back(e);
    return e;
}

double HostShare::add(double busyMs, double deviceMs) {
    if (busyMs > 4.0 * targetMs_) return estimate_;
    samples_.push_back(busyMs - deviceMs);
    if (samples_.size() > kFrames) samples_.pop_front();
    std::vector<double> sorted(samples_.begin(), samples_.end());
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    estimate_ = std::clamp(sorted[sorted.size() / 2], 0.0, maxShare_ * targetMs_);
    return estimate_;
}

} // namespace vkprt
