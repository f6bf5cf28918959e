// tests/gpu/scene_helpers.h: the scene the session tests edit, and finding its objects by name.
#pragma once

#include <stdexcept>
#include <string>

#include "scene/scene.h"

namespace vkprt::test {

inline const std::string kDefaultScene = std::string(PRT_SOURCE_DIR) + "/scenes/sphere_cube.gltf";

// scenes/sphere_cube.gltf, loaded (a failure to load it is a broken checkout: it throws).
inline Scene loadDefault() {
    Result<Scene> s = loadScene(kDefaultScene);
    if (!s) throw std::runtime_error(s.error().message);
    return std::move(s.value());
}

inline uint32_t objectNamed(const Scene& scene, const std::string& name) {
    for (uint32_t i = 0; i < scene.objects.size(); ++i)
        if (scene.objects[i].name == name) return i;
    throw std::runtime_error("no object " + name);
}

} // namespace vkprt::test
