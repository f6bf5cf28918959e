// src/scene/scene.cpp: bounds, normals and lookups on the plain scene data.
#include "scene/scene.h"

namespace vkprt {

Bounds Bounds::transformed(const glm::mat4& m) const {
    Bounds out;
    if (empty()) return out;
    for (int i = 0; i < 8; ++i) {
        glm::vec3 corner((i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z);
        out.extend(glm::vec3(m * glm::vec4(corner, 1.0f)));
    }
    return out;
}

void computeNormals(Mesh& mesh) {
    std::vector<glm::vec3> sum(mesh.positions.size(), glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
        // The cross product's length is twice the triangle's area: summing it weights by area.
        glm::vec3 n = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
        sum[a] += n;
        sum[b] += n;
        sum[c] += n;
    }
    mesh.normals.resize(mesh.positions.size());
    for (size_t i = 0; i < sum.size(); ++i) {
        float len = glm::length(sum[i]);
        mesh.normals[i] = len > 0.0f ? sum[i] / len : glm::vec3(0.0f, 1.0f, 0.0f);
    }
    mesh.normalsComputed = true;
}

void computeBounds(Mesh& mesh) {
    mesh.bounds = Bounds{};
    for (const glm::vec3& p : mesh.positions) mesh.bounds.extend(p);
}

const Object* Scene::findObject(std::string_view name) const {
    for (const Object& o : objects)
        if (o.name == name) return &o;
    return nullptr;
}

Bounds Scene::worldBounds() const {
    Bounds b;
    for (const Object& o : objects) b.extend(meshes[o.mesh].bounds.transformed(o.worldFromObject));
    return b;
}

size_t Scene::vertexCount() const {
    size_t n = 0;
    for (const Object& o : objects) n += meshes[o.mesh].positions.size();
    return n;
}

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const Object& o : objects) n += meshes[o.mesh].triangleCount();
    return n;
}

} // namespace vkprt
