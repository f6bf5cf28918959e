// src/transfer/transfer.cpp: the per-vertex rotations and frames, and the per-vertex records both bake paths
// read (the direction set is in direction_set.cpp).
#include "transfer/transfer.h"

#include <cmath>
#include <cstring>
#include <numbers>

#include <glm/gtc/packing.hpp>

#include "core/check.h"
#include "shared/sh_basis.h"

namespace vkprt::transfer {

namespace {
constexpr double kPi = std::numbers::pi;

// A 32-bit integer hash with good avalanche (Wellons' "lowbias32").
uint32_t hash32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

double unitInterval(uint32_t bits) { return (bits >> 8) * (1.0 / 16777216.0); } // [0, 1), 24 bits
} // namespace

glm::vec4 vertexRotation(uint32_t seed, uint32_t object, uint32_t vertex) {
    const uint32_t chunk = vertex / TRANSFER_ROTATION_CHUNK;
    uint32_t h = hash32(seed * 0x9E3779B9u ^ hash32(object * 0x85EBCA6Bu ^ hash32(chunk + 0x27D4EB2Fu)));
    double u1 = unitInterval(hash32(h ^ 0x68E31DA4u)), u2 = unitInterval(hash32(h ^ 0xB5297A4Du)),
           u3 = unitInterval(hash32(h ^ 0x1B56C4E9u));
    // Shoemake, "Uniform random rotations", Graphics Gems III (1992).
    double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    return glm::vec4(float(a * std::sin(2 * kPi * u2)), float(a * std::cos(2 * kPi * u2)),
                     float(b * std::sin(2 * kPi * u3)), float(b * std::cos(2 * kPi * u3)));
}

glm::mat3 frameRotation(const glm::mat4& worldFromObject) {
    glm::dmat3 m(worldFromObject);
    glm::dvec3 x = glm::normalize(m[0]);
    glm::dvec3 y = glm::normalize(m[1] - glm::dot(m[1], x) * x);
    glm::dvec3 z = glm::cross(x, y);
    if (glm::dot(z, m[2]) < 0.0) { // a mirror: negate into the nearest proper rotation
        x = -x;
        y = -y;
        z = glm::cross(x, y);
    }
    return glm::mat3(glm::dmat3(x, y, z));
}

namespace {
void fillObject(const Scene& scene, const Settings& settings, uint32_t objectIndex, uint32_t firstVertex,
                float epsilon, Inputs& inputs) {
    const Object& o = scene.objects[objectIndex];
    const Mesh& mesh = scene.meshes[o.mesh];
    glm::mat3 worldFromFrame = frameRotation(o.worldFromObject);
    glm::mat3 normalWorld = normalWorldFromObject(o.worldFromObject);
    gpu::TransferObject& record = inputs.objects[objectIndex];
    glm::mat3 rows = glm::transpose(worldFromFrame);
    record.worldFromFrame0 = glm::vec4(rows[0], 0.0f);
    record.worldFromFrame1 = glm::vec4(rows[1], 0.0f);
    record.worldFromFrame2 = glm::vec4(rows[2], 0.0f);
    record.info = glm::uvec4(firstVertex, uint32_t(mesh.positions.size()), 0u, 0u);
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        glm::vec3 normalW = glm::normalize(normalWorld * mesh.normals[v]);
        glm::vec3 originW = glm::vec3(o.worldFromObject * glm::vec4(mesh.positions[v], 1.0f)) + epsilon * normalW;
        gpu::TransferVertex& t = inputs.vertices[firstVertex + v];
        t.origin = glm::vec4(originW, glm::uintBitsToFloat(objectIndex));
        t.normal = glm::vec4(glm::normalize(glm::transpose(worldFromFrame) * normalW), 0.0f);
        t.rotation = vertexRotation(settings.seed, objectIndex, v);
    }
}

float sceneEpsilon(const Scene& scene) {
    Bounds b = scene.worldBounds();
    return 1e-4f * std::max(glm::length(b.extent()), 1e-6f);
}
} // namespace

Inputs prepareInputs(const Scene& scene, const Settings& settings, float epsilon) {
    PRT_ASSERT(settings.bands >= 1 && settings.bands <= SH_MAX_BANDS, "SH band count out of range");
    PRT_ASSERT(settings.samples >= 1, "at least one sample per vertex");
    Inputs in;
    in.epsilon = epsilon > 0.0f ? epsilon : sceneEpsilon(scene);
    in.vertices.resize(scene.vertexCount());
    in.objects.resize(scene.objects.size());
    in.directions = baseDirections(settings.samples);
    in.visibilityWords = uint32_t((scene.objects.size() + 31) / 32);
    uint32_t first = 0;
    for (uint32_t i = 0; i < scene.objects.size(); ++i) {
        fillObject(scene, settings, i, first, in.epsilon, in);
        first += uint32_t(scene.meshes[scene.objects[i].mesh].positions.size());
    }
    return in;
}

void updateInputs(const Scene& scene, const Settings& settings, const std::vector<uint32_t>& objects, Inputs& in) {
    for (uint32_t i : objects) {
        PRT_ASSERT(i < in.objects.size(), "object index out of range");
        PRT_ASSERT(in.objects[i].info.y == scene.meshes[scene.objects[i].mesh].positions.size(),
                   "an update keeps each object's vertex count");
        fillObject(scene, settings, i, in.objects[i].info.x, in.epsilon, in);
    }
}

std::vector<float> decodeRecords(const void* bytes, uint32_t vertexCount, int bands, bool halfPrecision) {
    const uint32_t n = uint32_t(bands * bands), stride = coefficientStride(bands);
    const uint8_t* in = static_cast<const uint8_t*>(bytes);
    std::vector<float> out(size_t(vertexCount) * n);
    for (uint32_t v = 0; v < vertexCount; ++v)
        for (uint32_t i = 0; i < n; ++i) {
            const size_t at = size_t(v) * stride + i;
            if (halfPrecision) {
                uint16_t h;
                std::memcpy(&h, in + at * 2, 2);
                out[size_t(v) * n + i] = glm::unpackHalf1x16(h);
            } else {
                std::memcpy(&out[size_t(v) * n + i], in + at * 4, 4);
            }
        }
    return out;
}

} // namespace vkprt::transfer
