// tests/gpu/prt_reference.h: an independent CPU reference for PRT renders, for the render tests. It starts from
// the bake's world-space export (transfer::exportNpy, what `vkprt bake --export-npy` writes) and never rotates
// lighting: per-vertex radiance = albedo x max(T_world . L_world, 0) (+ the ambient term from the world normal),
// a small rasterizer of its own (perspective from the camera's parameters, pixel centres, perspective-correct
// interpolation, depth test), and the clamp tone curve and sRGB encoding written from their definitions. Also
// a brute-force ray caster for the shadowed diffuse visibility at a point (no BVH, no SH).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/camera.h"
#include "scene/probe.h"
#include "scene/scene.h"
#include "transfer/transfer.h"

namespace vkprt::test {

// What exportNpy wrote, read back: per vertex (the bake's global order) bands^2 world-space transfer
// coefficients, and its world position and unit normal.
struct WorldExport {
    int bands = 0;
    uint32_t vertexCount = 0;
    std::vector<float> transfer;  // [v * bands^2 + i]
    std::vector<float> positions; // [v * 6 + 0..2] position, [v * 6 + 3..5] normal
    glm::vec3 position(uint32_t v) const { return {positions[6 * v], positions[6 * v + 1], positions[6 * v + 2]}; }
    glm::vec3 normal(uint32_t v) const { return {positions[6 * v + 3], positions[6 * v + 4], positions[6 * v + 5]}; }
};
// Writes the export of `result` into a fresh temporary folder (named after `tag`), reads it back, removes it.
WorldExport exportWorld(const Scene& scene, const transfer::Result& result, const std::string& tag);

// The lat-long probe's SH coefficients in world (scene) axes by midpoint quadrature over its texels: each texel
// is its centre direction (u = 0.5 + atan2(x, -z) / 2 pi, v = acos(y) / pi, probe_mapping.h's definition,
// inverted here) times its exact solid angle. No rotation anywhere. [i] = rgb for i < bands^2.
std::vector<glm::vec3> projectLatLongWorld(const Probe& probe, int bands);

// A lat-long probe from a function of the world direction, evaluated at each texel centre.
template <class F> Probe latLongProbe(uint32_t width, uint32_t height, F radiance);
glm::vec3 latLongTexelDirection(uint32_t x, uint32_t y, uint32_t width, uint32_t height);

// Per-vertex radiance as the Diffuse display mode defines it (renderer.h, prt_radiance.comp):
// albedo x (max(T . L, 0) + ambient x max(U(n) . L, 0)), U the unshadowed transfer of the world normal over
// bands 0-2 (U_lm = A_l / pi Y_lm(n) with A_l / pi = 1, 2/3, 1/4), albedo = Object::baseColor.
std::vector<glm::vec3> vertexRadiance(const Scene& scene, const WorldExport& world,
                                      const std::vector<glm::vec3>& lighting, float ambient = 0.0f);

struct ReferenceImage {
    uint32_t width = 0, height = 0;
    std::vector<glm::vec3> radiance; // linear, row 0 = top
    std::vector<int> object;         // -1: background
    std::vector<uint8_t> nearCrease; // 1: within 1 px of a triangle edge that is an index-topology boundary
                                     // (a crease or seam, where the interpolated value may jump)
    glm::vec3 at(uint32_t x, uint32_t y) const { return radiance[size_t(y) * width + x]; }
    // The pixel that `world` projects into.
    glm::uvec2 pixelOf(glm::vec3 world) const;
    Camera camera;
};

// Rasterizes the export's world positions with `radiance` per vertex as seen by `camera` (its eye, target, up,
// vertical field of view; Vulkan clip space: y down).
ReferenceImage rasterize(const Scene& scene, const WorldExport& world, const std::vector<glm::vec3>& radiance,
                         const Camera& camera, uint32_t width, uint32_t height);

// TONEMAP_CLAMP at exposure 0 and the sRGB encoding (IEC 61966-2-1), to 8 bits, rounded.
uint8_t clampToSrgb8(float linear);

// (1/pi) integral over the hemisphere about `normal` of V(w) cos: the fraction of cosine-weighted directions
// from `origin` that leave the scene, by `n` x `n` stratified cosine-weighted rays tested against every
// triangle of every object (world space, no BVH). Under constant radiance 1 this is the shadowed transfer's
// shaded value.
float visibleCosineFraction(const Scene& scene, glm::vec3 origin, glm::vec3 normal, uint32_t n = 64);

// ---- implementation of the template ----
template <class F> Probe latLongProbe(uint32_t width, uint32_t height, F radiance) {
    Probe p = makeConstantProbe(glm::vec3(0.0f), width, height);
    p.path = "synthetic lat-long";
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            glm::vec3 c = radiance(latLongTexelDirection(x, y, width, height));
            for (int k = 0; k < 3; ++k) p.rgb[3 * (size_t(y) * width + x) + k] = c[k];
        }
    return p;
}

} // namespace vkprt::test
