// tests/gpu/scene_helpers.h: the scene the session tests edit, finding its objects by name, and a bake's inputs
// thinned to some of their vertices.
#pragma once

#include <stdexcept>
#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "scene/scene.h"
#include "transfer/transfer.h"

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

// Every `step`-th vertex of a bake's inputs, each object's range renumbered (vertices stay grouped by object, in
// order): a bake of many samples over few vertices (the estimator needs only each vertex's own record). With step
// a multiple of TRANSFER_ROTATION_CHUNK no two of them share a rotation.
inline transfer::Inputs subset(const transfer::Inputs& in, uint32_t step) {
    transfer::Inputs out = in;
    out.vertices.clear();
    for (gpu::TransferObject& o : out.objects) o.info.x = o.info.y = 0;
    for (size_t v = 0; v < in.vertices.size(); v += step) {
        gpu::TransferObject& o = out.objects[glm::floatBitsToUint(in.vertices[v].origin.w)];
        if (o.info.y == 0) o.info.x = uint32_t(out.vertices.size());
        ++o.info.y;
        out.vertices.push_back(in.vertices[v]);
    }
    return out;
}

} // namespace vkprt::test
