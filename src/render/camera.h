// src/render/camera.h: a look-at perspective camera in world space (glTF axes: +y up) and Vulkan clip space
// (x right, y down, depth 0..1), and the default camera that frames a whole scene.
#pragma once

#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/error.h"
#include "scene/scene.h"

namespace vkprt {

struct Camera {
    glm::vec3 eye{0.0f, 1.0f, 5.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovYDegrees = 45.0f; // vertical field of view
    float nearPlane = 0.05f;
    float farPlane = 100.0f;

    glm::mat4 viewFromWorld() const;
    glm::mat4 clipFromView(float aspect) const; // Vulkan: y down, z in [0, 1]
    glm::mat4 clipFromWorld(float aspect) const { return clipFromView(aspect) * viewFromWorld(); }
};

// Looks at the scene's bounding sphere from the front, a little right and above (+x, +y, +z side), close
// enough that the sphere fills the view; near and far planes bracket the sphere.
Camera frameBounds(const Bounds& bounds, float aspect, float fovYDegrees = 45.0f);

// Sets near and far planes to bracket `bounds` as seen from the camera's eye.
Camera fitDepthRange(Camera camera, const Bounds& bounds);

// The view of one of the scene file's camera nodes (glTF: the camera looks down its node's -z, +y up, yfov the
// vertical field of view), its depth range fitted to the scene: the node named `nodeName` (--camera-node), or
// with "" the first perspective camera, or none when the file has none (the caller frames the scene). A name the
// scene has no camera node of, or an orthographic camera asked for by name, is an Error that says so.
Result<std::optional<Camera>> fileCamera(const Scene& scene, const std::string& nodeName);

// Parses "ex,ey,ez,tx,ty,tz,ux,uy,uz,fov" (the --camera option), keeping near/far from `base`.
Result<Camera> parseCamera(const std::string& text, const Camera& base);

} // namespace vkprt
