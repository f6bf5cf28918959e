// src/render/camera.cpp: view and projection matrices, scene framing, --camera parsing.
#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

namespace vkprt {

glm::mat4 Camera::viewFromWorld() const { return glm::lookAt(eye, target, up); }

glm::mat4 Camera::clipFromView(float aspect) const {
    glm::mat4 p = glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane); // depth 0..1 (GLM_FORCE_DEPTH_ZERO_TO_ONE)
    p[1][1] = -p[1][1]; // Vulkan's framebuffer y points down
    return p;
}

Camera frameBounds(const Bounds& bounds, float aspect, float fovYDegrees) {
    Camera c;
    c.fovYDegrees = fovYDegrees;
    Bounds box = bounds;
    if (box.empty()) box.extend(glm::vec3(0.0f));
    glm::vec3 center = box.center();
    glm::vec3 back = glm::normalize(glm::vec3(0.35f, 0.45f, 1.0f)); // from the target toward the eye
    glm::vec3 right = glm::normalize(glm::cross(c.up, back)), up = glm::cross(back, right);
    // The nearest eye distance at which every box corner lies inside the view, with a 5% margin:
    // a corner at p (relative to the target) needs distance >= |p.right| / tan(halfX) + p.back, same for up.
    float tanY = std::tan(glm::radians(fovYDegrees) * 0.5f) * 0.95f, tanX = tanY * aspect;
    float distance = 1e-3f;
    for (int i = 0; i < 8; ++i) {
        glm::vec3 p = glm::vec3((i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                                (i & 4) ? box.max.z : box.min.z) - center;
        distance = std::max(distance, std::abs(glm::dot(p, right)) / tanX + glm::dot(p, back));
        distance = std::max(distance, std::abs(glm::dot(p, up)) / tanY + glm::dot(p, back));
    }
    distance = std::max(distance, 0.5f * glm::length(box.extent()) * 1.05f + 1e-3f); // stay outside the box
    c.target = center;
    c.eye = center + back * distance;
    return fitDepthRange(c, bounds);
}

Camera fitDepthRange(Camera c, const Bounds& bounds) {
    glm::vec3 center = bounds.empty() ? glm::vec3(0.0f) : bounds.center();
    float radius = bounds.empty() ? 1.0f : std::max(0.5f * glm::length(bounds.extent()), 1e-3f);
    float distance = glm::length(c.eye - center);
    c.farPlane = (distance + radius) * 1.1f;
    c.nearPlane = std::max((distance - radius) * 0.9f, c.farPlane * 1e-4f);
    return c;
}

Result<std::optional<Camera>> fileCamera(const Scene& scene, const std::string& nodeName) {
    const SceneCamera* chosen = nullptr;
    std::string names;
    for (const SceneCamera& c : scene.cameras) {
        names += (names.empty() ? "" : ", ") + c.name;
        if (nodeName.empty() ? (c.perspective && !chosen) : c.name == nodeName) chosen = chosen ? chosen : &c;
    }
    if (!nodeName.empty() && !chosen)
        return Error{"--camera-node " + nodeName + ": " + scene.path + " has no camera node of that name" +
                     (names.empty() ? " (it has no cameras)" : " (its cameras: " + names + ")")};
    if (!chosen) return std::optional<Camera>();
    if (!chosen->perspective)
        return Error{"--camera-node " + nodeName + ": the camera is orthographic; vkprt's views are perspective"};
    const glm::mat4& m = chosen->worldFromCamera;
    Camera c;
    c.eye = glm::vec3(m[3]);
    const glm::vec3 forward = glm::normalize(glm::mat3(m) * glm::vec3(0.0f, 0.0f, -1.0f));
    c.up = glm::normalize(glm::mat3(m) * glm::vec3(0.0f, 1.0f, 0.0f));
    const Bounds bounds = scene.worldBounds();
    // The target only sets the direction: a point ahead, as far as the scene's centre is (or 1 when it is behind).
    const float ahead = bounds.empty() ? 1.0f : glm::dot(bounds.center() - c.eye, forward);
    c.target = c.eye + forward * (ahead > 1e-3f ? ahead : 1.0f);
    c.fovYDegrees = glm::degrees(chosen->yfovRadians);
    return std::optional<Camera>(fitDepthRange(c, bounds));
}

Result<Camera> parseCamera(const std::string& text, const Camera& base) {
    std::vector<float> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        float f = std::strtof(item.c_str(), &end);
        if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(f))
            return Error{"--camera: '" + item + "' is not a number (expected eye,target,up,fov: 10 numbers)"};
        v.push_back(f);
    }
    if (v.size() != 10)
        return Error{"--camera: expected 10 comma-separated numbers (eye x,y,z, target x,y,z, up x,y,z, fov degrees), got " +
                     std::to_string(v.size())};
    Camera c = base;
    c.eye = {v[0], v[1], v[2]};
    c.target = {v[3], v[4], v[5]};
    c.up = {v[6], v[7], v[8]};
    c.fovYDegrees = v[9];
    if (glm::length(c.target - c.eye) < 1e-6f) return Error{"--camera: eye and target are the same point"};
    if (glm::length(glm::cross(c.target - c.eye, c.up)) < 1e-6f)
        return Error{"--camera: the up vector is zero or parallel to the view direction"};
    if (!(c.fovYDegrees > 0.5f && c.fovYDegrees < 179.0f)) return Error{"--camera: fov must be between 0.5 and 179 degrees"};
    return c;
}

} // namespace vkprt
