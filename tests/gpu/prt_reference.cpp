// tests/gpu/prt_reference.cpp: the CPU reference of prt_reference.h. It uses the product only for the
// world-space export (its input), the scene's meshes, and the SH basis (pinned against closed forms in
// tests/cpu/sh_test.cpp); projection, shading, rasterization and the tone map are written here.
#include "prt_reference.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <stdexcept>

#include "core/npy.h"
#include "math/sh.h"
#include "transfer/bake.h"

namespace vkprt::test {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// A camera's own projection, from its parameters: right-handed look-at, vertical field of view, Vulkan's
// clip space (x right, y down). Returns (pixel x, pixel y, distance along the view direction).
struct Projector {
    glm::vec3 eye, right, up, forward;
    float tanHalf, aspect;
    uint32_t width, height;
    Projector(const Camera& c, uint32_t w, uint32_t h) : eye(c.eye), width(w), height(h) {
        forward = glm::normalize(c.target - c.eye);
        right = glm::normalize(glm::cross(forward, c.up));
        up = glm::cross(right, forward);
        tanHalf = std::tan(0.5f * c.fovYDegrees * kPi / 180.0f);
        aspect = float(w) / float(h);
    }
    glm::vec3 operator()(glm::vec3 p) const {
        glm::vec3 q = p - eye;
        float depth = glm::dot(q, forward);
        float ndcX = glm::dot(q, right) / (depth * tanHalf * aspect);
        float ndcY = -glm::dot(q, up) / (depth * tanHalf);
        return {(0.5f * ndcX + 0.5f) * float(width), (0.5f * ndcY + 0.5f) * float(height), depth};
    }
};

float edge(glm::vec2 a, glm::vec2 b, glm::vec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

float segmentDistance(glm::vec2 a, glm::vec2 b, glm::vec2 p) {
    glm::vec2 ab = b - a;
    float t = glm::dot(ab, ab) > 0.0f ? std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0f, 1.0f) : 0.0f;
    return glm::length(p - (a + t * ab));
}

// Per triangle of `mesh`, bit k set when its edge k (vertices k, k+1 mod 3) is used by no other triangle's
// same two vertex indices: a crease or seam (vertices duplicated) or the mesh's border.
std::vector<uint8_t> boundaryEdges(const Mesh& mesh) {
    std::map<std::pair<uint32_t, uint32_t>, int> count;
    auto key = [](uint32_t a, uint32_t b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
    for (size_t t = 0; t < mesh.indices.size(); t += 3)
        for (int k = 0; k < 3; ++k) ++count[key(mesh.indices[t + k], mesh.indices[t + (k + 1) % 3])];
    std::vector<uint8_t> bits(mesh.indices.size() / 3, 0);
    for (size_t t = 0; t < mesh.indices.size(); t += 3)
        for (int k = 0; k < 3; ++k)
            if (count[key(mesh.indices[t + k], mesh.indices[t + (k + 1) % 3])] != 2) bits[t / 3] |= uint8_t(1u << k);
    return bits;
}

} // namespace

WorldExport exportWorld(const Scene& scene, const transfer::Result& result, const std::string& tag) {
    namespace fs = std::filesystem;
    fs::path dir = fs::path(::testing::TempDir()) / ("vkprt_export_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string prefix = (dir / "bake").string();
    if (Status s = transfer::exportNpy(prefix, scene, result); !s) throw std::runtime_error(s.error().message);
    Result<NpyArray> transfer = readNpyFloat32(prefix + ".transfer.npy");
    Result<NpyArray> positions = readNpyFloat32(prefix + ".positions.npy");
    fs::remove_all(dir);
    if (!transfer) throw std::runtime_error(transfer.error().message);
    if (!positions) throw std::runtime_error(positions.error().message);
    WorldExport w;
    w.vertexCount = uint32_t(transfer->shape.at(0));
    w.bands = int(std::lround(std::sqrt(double(transfer->shape.at(1)))));
    if (uint64_t(w.bands * w.bands) != transfer->shape[1] || positions->shape.at(0) != w.vertexCount ||
        positions->shape.at(1) != 6)
        throw std::runtime_error("the export's shapes do not match");
    w.transfer = std::move(transfer->data);
    w.positions = std::move(positions->data);
    return w;
}

glm::vec3 latLongTexelDirection(uint32_t x, uint32_t y, uint32_t width, uint32_t height) {
    // Inverts u = 0.5 + atan2(x, -z) / (2 pi), v = acos(y) / pi at the texel's centre.
    double theta = std::numbers::pi * (y + 0.5) / height, phi = 2.0 * std::numbers::pi * ((x + 0.5) / width - 0.5);
    return glm::vec3(glm::dvec3(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)));
}

std::vector<glm::vec3> projectLatLongWorld(const Probe& probe, int bands) {
    if (probe.layout != ProbeLayout::LatLong) throw std::runtime_error("projectLatLongWorld needs a lat-long probe");
    const int n = bands * bands;
    std::vector<glm::dvec3> sum(size_t(n), glm::dvec3(0.0));
    std::vector<float> y(static_cast<size_t>(n));
    for (uint32_t row = 0; row < probe.height; ++row) {
        double t0 = std::numbers::pi * row / probe.height, t1 = std::numbers::pi * (row + 1) / probe.height;
        double solidAngle = 2.0 * std::numbers::pi / probe.width * (std::cos(t0) - std::cos(t1));
        for (uint32_t col = 0; col < probe.width; ++col) {
            sh::evaluate(latLongTexelDirection(col, row, probe.width, probe.height), bands, y.data());
            glm::dvec3 l(probe.texel(col, row));
            for (int i = 0; i < n; ++i) sum[size_t(i)] += l * (double(y[size_t(i)]) * solidAngle);
        }
    }
    return std::vector<glm::vec3>(sum.begin(), sum.end());
}

std::vector<glm::vec3> vertexRadiance(const Scene& scene, const WorldExport& world,
                                      const std::vector<glm::vec3>& lighting, float ambient) {
    const int n = world.bands * world.bands;
    if (int(lighting.size()) < n) throw std::runtime_error("the lighting has fewer bands than the transfer");
    std::vector<glm::vec3> out;
    out.reserve(world.vertexCount);
    uint32_t v = 0;
    float y[9];
    for (const Object& o : scene.objects) {
        const size_t count = scene.meshes[o.mesh].positions.size();
        for (size_t k = 0; k < count; ++k, ++v) {
            glm::vec3 shadowed(0.0f);
            for (int i = 0; i < n; ++i) shadowed += lighting[size_t(i)] * world.transfer[size_t(v) * n + i];
            glm::vec3 c = glm::max(shadowed, glm::vec3(0.0f));
            if (ambient > 0.0f) {
                const int bands = std::min(world.bands, 3);
                sh::evaluate(world.normal(v), bands, y);
                glm::vec3 unshadowed(0.0f);
                for (int i = 0; i < bands * bands; ++i)
                    unshadowed += lighting[size_t(i)] * (y[i] * (i == 0 ? 1.0f : i < 4 ? 2.0f / 3.0f : 0.25f));
                c += ambient * glm::max(unshadowed, glm::vec3(0.0f));
            }
            out.push_back(c * glm::vec3(o.baseColor));
        }
    }
    if (v != world.vertexCount) throw std::runtime_error("the export does not match the scene's vertices");
    return out;
}

glm::uvec2 ReferenceImage::pixelOf(glm::vec3 world) const {
    glm::vec3 s = Projector(camera, width, height)(world);
    return {uint32_t(std::clamp(s.x, 0.0f, float(width - 1))), uint32_t(std::clamp(s.y, 0.0f, float(height - 1)))};
}

ReferenceImage rasterize(const Scene& scene, const WorldExport& world, const std::vector<glm::vec3>& radiance,
                         const Camera& camera, uint32_t width, uint32_t height) {
    ReferenceImage img;
    img.width = width;
    img.height = height;
    img.camera = camera;
    const size_t pixels = size_t(width) * height;
    img.radiance.assign(pixels, glm::vec3(0.0f));
    img.object.assign(pixels, -1);
    img.nearCrease.assign(pixels, 0);
    std::vector<float> depth(pixels, camera.farPlane);
    const Projector project(camera, width, height);
    uint32_t firstVertex = 0;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Mesh& mesh = scene.meshes[scene.objects[o].mesh];
        const std::vector<uint8_t> boundary = boundaryEdges(mesh);
        for (size_t t = 0; t < mesh.indices.size(); t += 3) {
            uint32_t v[3];
            glm::vec3 s[3];
            for (int k = 0; k < 3; ++k) {
                v[k] = firstVertex + mesh.indices[t + k];
                s[k] = project(world.position(v[k]));
            }
            if (s[0].z <= camera.nearPlane || s[1].z <= camera.nearPlane || s[2].z <= camera.nearPlane)
                throw std::runtime_error("the reference rasterizer does not clip: keep the scene in front of the camera");
            const glm::vec2 a(s[0]), b(s[1]), c(s[2]);
            const float area = edge(a, b, c);
            if (std::abs(area) < 1e-12f) continue;
            const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}))));
            const int x1 = std::min(int(width) - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
            const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}))));
            const int y1 = std::min(int(height) - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
            for (int py = y0; py <= y1; ++py)
                for (int px = x0; px <= x1; ++px) {
                    const glm::vec2 p(px + 0.5f, py + 0.5f);
                    float l0 = edge(b, c, p) / area, l1 = edge(c, a, p) / area, l2 = edge(a, b, p) / area;
                    if (l0 < 0.0f || l1 < 0.0f || l2 < 0.0f) continue;
                    // 1/depth is affine in screen space: perspective-correct weights
                    float w0 = l0 / s[0].z, w1 = l1 / s[1].z, w2 = l2 / s[2].z, sum = w0 + w1 + w2;
                    float d = 1.0f / sum;
                    const size_t i = size_t(py) * width + px;
                    if (d >= depth[i]) continue;
                    depth[i] = d;
                    img.radiance[i] = (w0 * radiance[v[0]] + w1 * radiance[v[1]] + w2 * radiance[v[2]]) / sum;
                    img.object[i] = int(o);
                    bool crease = false;
                    const glm::vec2 corner[3] = {a, b, c};
                    for (int k = 0; k < 3; ++k)
                        if ((boundary[t / 3] >> k) & 1u)
                            crease |= segmentDistance(corner[k], corner[(k + 1) % 3], p) < 1.0f;
                    img.nearCrease[i] = crease;
                }
        }
        firstVertex += uint32_t(mesh.positions.size());
    }
    return img;
}

uint8_t clampToSrgb8(float linear) {
    double x = std::clamp(double(linear), 0.0, 1.0);
    double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    return uint8_t(std::lround(s * 255.0));
}

namespace {
struct Cluster {
    glm::vec3 lo{1e30f}, hi{-1e30f};
    std::vector<glm::vec3> corners; // 3 per triangle, world space
};

bool hitsBox(const Cluster& c, glm::vec3 o, glm::vec3 invDir) {
    glm::vec3 t0 = (c.lo - o) * invDir, t1 = (c.hi - o) * invDir;
    glm::vec3 tn = glm::min(t0, t1), tf = glm::max(t0, t1);
    float tNear = std::max({tn.x, tn.y, tn.z, 0.0f}), tFar = std::min({tf.x, tf.y, tf.z});
    return tNear <= tFar;
}

// Moller-Trumbore, both faces, t > tMin.
bool hitsTriangle(glm::vec3 o, glm::vec3 d, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, float tMin) {
    glm::vec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
    float det = glm::dot(e1, pv);
    if (std::abs(det) < 1e-12f) return false;
    float inv = 1.0f / det;
    glm::vec3 tv = o - p0;
    float u = glm::dot(tv, pv) * inv;
    if (u < 0.0f || u > 1.0f) return false;
    glm::vec3 qv = glm::cross(tv, e1);
    float v = glm::dot(d, qv) * inv;
    if (v < 0.0f || u + v > 1.0f) return false;
    return glm::dot(e2, qv) * inv > tMin;
}
} // namespace

float visibleCosineFraction(const Scene& scene, glm::vec3 origin, glm::vec3 normal, uint32_t n) {
    std::vector<Cluster> clusters;
    for (const Object& o : scene.objects) {
        const Mesh& mesh = scene.meshes[o.mesh];
        for (size_t t = 0; t < mesh.indices.size(); t += 3) {
            if (t % (3 * 32) == 0) clusters.emplace_back();
            for (int k = 0; k < 3; ++k) {
                glm::vec3 p = glm::vec3(o.worldFromObject * glm::vec4(mesh.positions[mesh.indices[t + k]], 1.0f));
                clusters.back().corners.push_back(p);
                clusters.back().lo = glm::min(clusters.back().lo, p);
                clusters.back().hi = glm::max(clusters.back().hi, p);
            }
        }
    }
    normal = glm::normalize(normal);
    glm::vec3 t = glm::normalize(glm::cross(std::abs(normal.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0), normal));
    glm::vec3 b = glm::cross(normal, t);
    const float offset = 1e-3f;
    const glm::vec3 o = origin + offset * normal;
    uint32_t open = 0;
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = 0; j < n; ++j) {
            // cosine-weighted: r = sqrt(u1), phi = 2 pi u2 on the disc, lifted to the hemisphere
            float u1 = (i + 0.5f) / n, u2 = (j + 0.5f) / n, r = std::sqrt(u1), phi = 2.0f * kPi * u2;
            glm::vec3 d = glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1.0f - u1) * normal);
            glm::vec3 invDir = 1.0f / d;
            bool blocked = false;
            for (const Cluster& c : clusters) {
                if (!hitsBox(c, o, invDir)) continue;
                for (size_t k = 0; k < c.corners.size() && !blocked; k += 3)
                    blocked = hitsTriangle(o, d, c.corners[k], c.corners[k + 1], c.corners[k + 2], 1e-4f);
                if (blocked) break;
            }
            open += blocked ? 0u : 1u;
        }
    return float(open) / float(n * n);
}

} // namespace vkprt::test
