// tests/reference/reference_tracer.cpp: the Embree reference of reference_tracer.h.
#include "reference/reference_tracer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

#include "transfer/transfer.h" // baseDirections and vertexRotation only: the estimator's random numbers

namespace vkprt::reference {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kFacingTolerance = 1e-5; // of the cosine between a ray and a face's normal (loose and tight)

double factorialRatio(int l, int m) { // (l - m)! / (l + m)!
    double r = 1.0;
    for (int k = l - m + 1; k <= l + m; ++k) r /= k;
    return r;
}

// The rotation of a unit quaternion (x, y, z, w) as a matrix (Shoemake's formula), in double.
glm::dmat3 quaternionMatrix(const glm::vec4& q) {
    double x = q.x, y = q.y, z = q.z, w = q.w;
    // columns
    return glm::dmat3(glm::dvec3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)),
                      glm::dvec3(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)),
                      glm::dvec3(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)));
}

struct ObjectGeometry {
    uint32_t object = 0;
    std::vector<glm::dvec3> vertices; // world space
    std::vector<glm::uvec3> triangles; // wound so that (v1 - v0) x (v2 - v0) points out of the front face
    // A cut-out (alphaMode MASK): its base-colour texture (or none: the factor alone), the factor's alpha, the
    // cutoff, and per triangle its world corners as loaded (before any resize) and their texture coordinates.
    bool cutout = false;
    const Texture* texture = nullptr;
    double factor = 1.0, cutoff = 0.5;
    std::vector<std::array<glm::dvec3, 3>> corners;
    std::vector<std::array<glm::dvec2, 3>> uvs;
    std::vector<std::array<double, 3>> alphas; // per triangle its vertex colours' alphas (empty: none below 1)
};

constexpr double kTexelTolerance = 1e-4; // of a texel: Loose and Tight look this far around the hit's texel
constexpr double kAlphaTolerance = 1e-5; // and move the cutoff this far for vertex alphas

// A wrap mode on an integer texel coordinate (glTF's sampler, as Vulkan defines the modes), written apart from the
// product's alpha_mask.h.
int64_t wrapTexel(int64_t i, int64_t n, Texture::Wrap mode) {
    switch (mode) {
    case Texture::Wrap::ClampToEdge: return std::clamp<int64_t>(i, 0, n - 1);
    case Texture::Wrap::MirroredRepeat: {
        const int64_t m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    }
    default: return ((i % n) + n) % n;
    }
}

// Whether the base colour's alpha at texel coordinates (x, y), times the vertex alpha `va`, reaches the cutoff
// (moved by `slack`: Loose lowers it, Tight raises it).
bool opaqueTexel(const ObjectGeometry& g, double x, double y, double va, double slack) {
    double alpha = g.factor;
    if (g.texture) {
        const Texture& t = *g.texture;
        const int64_t i = wrapTexel(int64_t(std::floor(x)), t.width, t.wrapS);
        const int64_t j = wrapTexel(int64_t(std::floor(y)), t.height, t.wrapT);
        alpha *= double(t.rgba[size_t(j * t.width + i) * 4 + 3]) / 255.0;
    }
    return alpha * va >= g.cutoff + slack;
}

// The cut-out's answer at world point p on triangle `tri`: its barycentrics on the triangle as loaded (in double),
// the texture coordinates they interpolate, the nearest texel of mip 0 (texel floor(u w), floor(v h)). Loose: opaque
// when any texel within kTexelTolerance is; Tight: when all are.
bool cutoutOpaque(const ObjectGeometry& g, uint32_t tri, const glm::dvec3& p, int looseness) {
    const std::array<glm::dvec3, 3>& c = g.corners[tri];
    const glm::dvec3 e1 = c[1] - c[0], e2 = c[2] - c[0], q = p - c[0];
    const double d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
    const double d20 = glm::dot(q, e1), d21 = glm::dot(q, e2), denom = d00 * d11 - d01 * d01;
    const double b1 = denom != 0.0 ? (d11 * d20 - d01 * d21) / denom : 0.0;
    const double b2 = denom != 0.0 ? (d00 * d21 - d01 * d20) / denom : 0.0;
    const std::array<glm::dvec2, 3>& uv = g.uvs[tri];
    const glm::dvec2 at = uv[0] + b1 * (uv[1] - uv[0]) + b2 * (uv[2] - uv[0]);
    const double w = g.texture ? g.texture->width : 1, h = g.texture ? g.texture->height : 1;
    const double x = at.x * w, y = at.y * h;
    double va = 1.0;
    if (!g.alphas.empty()) {
        const std::array<double, 3>& a = g.alphas[tri];
        va = a[0] + b1 * (a[1] - a[0]) + b2 * (a[2] - a[0]);
    }
    if (looseness == 0) return opaqueTexel(g, x, y, va, 0.0);
    const double slack = g.alphas.empty() ? 0.0 : -looseness * kAlphaTolerance;
    bool any = false, all = true;
    for (double dx : {-kTexelTolerance, kTexelTolerance})
        for (double dy : {-kTexelTolerance, kTexelTolerance}) {
            const bool o = opaqueTexel(g, x + dx, y + dy, va, slack);
            any = any || o;
            all = all && o;
        }
    return looseness > 0 ? any : all;
}

struct PolicyContext {
    RTCIntersectContext embree; // first: Embree hands the filter a pointer to it
    double band = 0.0;
    double slackT = 0.0;        // Loose: the band's limits move out by it and the front-face test admits
    int looseness = 0;          // grazing rays; Tight: the other way round (+1 loose, -1 tight, 0 exact)
    Policy policy = Policy::Contact;
    uint32_t hitObject = 0;
    std::vector<uint32_t>* blockers = nullptr; // set: every blocking object is collected and traversal goes on
};

// Embree's occlusion filter: every candidate hit Embree finds goes through the contact policy. The ray starts
// 2 band behind the vertex's origin (Embree traces from t >= 0, and makes no promise about hits at t = 0), so the
// policy's t is Embree's minus 2 band.
void policyFilter(const RTCFilterFunctionNArguments* args) {
    const auto* geometry = static_cast<const ObjectGeometry*>(args->geometryUserPtr);
    auto* context = reinterpret_cast<PolicyContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const double t = RTCRayN_tfar(args->ray, args->N, i) - 2.0 * context->band;
        const glm::dvec3 d(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                           RTCRayN_dir_z(args->ray, args->N, i));
        const glm::uvec3 tri = geometry->triangles[RTCHitN_primID(args->hit, args->N, i)];
        const glm::dvec3 a = geometry->vertices[tri.x], b = geometry->vertices[tri.y], c = geometry->vertices[tri.z];
        const glm::dvec3 n = glm::cross(b - a, c - a);
        const double facing = glm::dot(d, n) / (glm::length(d) * glm::length(n)); // < 0: enters the front face
        bool blocks;
        // For a back face (facing > 0): the origin's depth behind its plane (t is in units of |d|).
        const double depthBehind = t * glm::length(d) * facing;
        if (context->policy == Policy::Free) {
            blocks = t > 0.0;
        } else if (context->policy == Policy::FrontOnly) {
            blocks = frontOnlyPolicyBlocks(t, facing < 0.0, context->band);
        } else if (context->looseness == 0) {
            blocks = contactPolicyBlocks(t, facing < 0.0, context->band, depthBehind);
        } else { // t ranges over [band - slack, band + slack] etc.: the limits moved out (loose) or in (tight)
            const double k = context->looseness * context->slackT, f = context->looseness * kFacingTolerance;
            const double depthSlack = k * glm::length(d); // the edge tolerance as a distance
            blocks = t > context->band - k || (t >= -context->band - k && facing < f) ||
                     (t > -k && facing > -f && depthBehind > kContactInsideDepth * context->band - depthSlack);
        }
        if (blocks && geometry->cutout) {
            const double tEmbree = RTCRayN_tfar(args->ray, args->N, i);
            const glm::dvec3 o(RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                               RTCRayN_org_z(args->ray, args->N, i));
            const uint32_t tri = RTCHitN_primID(args->hit, args->N, i);
            blocks = cutoutOpaque(*geometry, tri, o + tEmbree * d, context->looseness);
        }
        if (blocks && context->blockers) {
            if (std::find(context->blockers->begin(), context->blockers->end(), geometry->object) == context->blockers->end())
                context->blockers->push_back(geometry->object);
            args->valid[i] = 0;
        } else if (blocks) {
            context->hitObject = geometry->object;
        } else {
            args->valid[i] = 0;
        }
    }
}
} // namespace

void shBasis(const glm::dvec3& direction, int bands, double* out) {
    // K_l^m = sqrt((2l + 1) / (4 pi) (l - m)! / (l + m)!), times sqrt(2) for m > 0: computed once.
    static const std::vector<double> norm = [] {
        std::vector<double> k(64);
        for (int l = 0; l < 8; ++l)
            for (int m = 0; m <= l; ++m)
                k[l * (l + 1) + m] = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) * factorialRatio(l, m)) * (m ? std::sqrt(2.0) : 1.0);
        return k;
    }();
    const glm::dvec3 d = glm::normalize(direction);
    const double x = d.z; // cos theta
    // With sin^m theta factored out of P_l^m: cos(m phi) sin^m theta and sin(m phi) sin^m theta are the real and
    // imaginary parts of (d.x + i d.y)^m.
    double re = 1.0, im = 0.0;
    for (int m = 0; m < bands; ++m) {
        // Q_l^m = P_l^m / sin^m theta: Q_m^m = (-1)^m (2m - 1)!! (Condon-Shortley phase), Q_(m+1)^m = x (2m + 1) Q_m^m,
        // Q_l^m = ((2l - 1) x Q_(l-1)^m - (l + m - 1) Q_(l-2)^m) / (l - m).
        double qmm = 1.0;
        for (int k = 1; k <= m; ++k) qmm *= -(2.0 * k - 1.0);
        double qPrev = 0.0, q = qmm;
        for (int l = m; l < bands; ++l) {
            if (l == m + 1) {
                qPrev = q;
                q = x * (2.0 * m + 1.0) * qmm;
            } else if (l > m + 1) {
                const double next = ((2.0 * l - 1.0) * x * q - (l + m - 1.0) * qPrev) / (l - m);
                qPrev = q;
                q = next;
            }
            const double k = norm[l * (l + 1) + m] * q;
            if (m == 0) {
                out[l * (l + 1)] = k;
            } else {
                out[l * (l + 1) + m] = k * re;
                out[l * (l + 1) - m] = k * im;
            }
        }
        const double nextRe = re * d.x - im * d.y; // (re + i im)(d.x + i d.y)
        im = re * d.y + im * d.x;
        re = nextRe;
    }
}

glm::dmat3 frameOf(const glm::mat4& worldFromObject) {
    const glm::dvec3 c0(worldFromObject[0]), c1(worldFromObject[1]), c2(worldFromObject[2]);
    glm::dvec3 x = glm::normalize(c0);
    glm::dvec3 y = glm::normalize(c1 - glm::dot(c1, x) * x);
    if (glm::determinant(glm::dmat3(c0, c1, c2)) < 0.0) {
        x = -x;
        y = -y;
    }
    return glm::dmat3(x, y, glm::cross(x, y));
}

struct Tracer::State {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<ObjectGeometry> geometry;
    Tolerance tolerance = Tolerance::Exact;
    Policy policy = Policy::Contact;
    double size = 0.0; // the scene's bounding-box diagonal
};

namespace {
// Each triangle grown (scale > 0) or shrunk about its centroid so that every edge moves by `delta`: the
// centroid lies a third of each height from the edges.
void resize(std::vector<glm::dvec3>& vertices, std::vector<glm::uvec3>& triangles, double delta) {
    std::vector<glm::dvec3> out;
    for (glm::uvec3& t : triangles) {
        const glm::dvec3 a = vertices[t.x], b = vertices[t.y], c = vertices[t.z], g = (a + b + c) / 3.0;
        const double area2 = glm::length(glm::cross(b - a, c - a));
        const double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
        const double nearest = area2 > 0.0 ? area2 / (3.0 * longest) : 0.0; // centroid to its nearest edge
        double f = nearest > 0.0 ? 1.0 + delta / nearest : 1.0;
        f = std::max(f, 0.0);
        const uint32_t base = uint32_t(out.size());
        for (const glm::dvec3& p : {a, b, c}) out.push_back(g + (p - g) * f);
        t = glm::uvec3(base, base + 1, base + 2);
    }
    vertices = std::move(out);
}
} // namespace

Tracer::Tracer(const Scene& scene, Tolerance tolerance, Policy policy) : s_(std::make_unique<State>()) {
    s_->tolerance = tolerance;
    s_->policy = policy;
    {
        Bounds b;
        for (const Object& o : scene.objects)
            for (const glm::vec3& p : scene.meshes[o.mesh].positions) b.extend(glm::vec3(o.worldFromObject * glm::vec4(p, 1)));
        s_->size = b.empty() ? 1.0 : std::max(double(glm::length(b.extent())), 1e-6);
    }
    const double delta = kEdgeTolerance * s_->size;
    s_->device = rtcNewDevice(nullptr);
    if (!s_->device) throw std::runtime_error("Embree: rtcNewDevice failed");
    s_->scene = rtcNewScene(s_->device);
    rtcSetSceneFlags(s_->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s_->scene, RTC_BUILD_QUALITY_HIGH);
    s_->geometry.resize(scene.objects.size());
    for (uint32_t o = 0; o < scene.objects.size(); ++o) {
        const Object& object = scene.objects[o];
        const Mesh& mesh = scene.meshes[object.mesh];
        const glm::dmat4 m(object.worldFromObject);
        const bool mirrored = glm::determinant(glm::dmat3(m)) < 0.0;
        ObjectGeometry& g = s_->geometry[o];
        g.object = o;
        for (const glm::vec3& p : mesh.positions) g.vertices.push_back(glm::dvec3(m * glm::dvec4(glm::dvec3(p), 1.0)));
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            glm::uvec3 tri(mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]);
            g.triangles.push_back(mirrored ? glm::uvec3(tri.x, tri.z, tri.y) : tri);
        }
        if (object.alphaMask) {
            g.cutout = true;
            g.texture = object.baseColorTexture >= 0 && !mesh.uvs.empty() ? &scene.textures[object.baseColorTexture] : nullptr;
            g.factor = object.baseColor.a;
            g.cutoff = object.alphaCutoff;
            for (const glm::uvec3& t : g.triangles) {
                g.corners.push_back({g.vertices[t.x], g.vertices[t.y], g.vertices[t.z]});
                const auto uv = [&](uint32_t k) { return mesh.uvs.empty() ? glm::dvec2(0.0) : glm::dvec2(mesh.uvs[k]); };
                g.uvs.push_back({uv(t.x), uv(t.y), uv(t.z)});
            }
            bool vertexAlpha = false;
            for (const glm::vec4& c : mesh.colors) vertexAlpha = vertexAlpha || c.a < 1.0f;
            if (vertexAlpha)
                for (const glm::uvec3& t : g.triangles)
                    g.alphas.push_back({double(mesh.colors[t.x].a), double(mesh.colors[t.y].a), double(mesh.colors[t.z].a)});
        }
        if (tolerance != Tolerance::Exact) resize(g.vertices, g.triangles, tolerance == Tolerance::Loose ? delta : -delta);
        RTCGeometry geom = rtcNewGeometry(s_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), std::max<size_t>(g.vertices.size(), 1)));
        for (size_t i = 0; i < g.vertices.size(); ++i)
            for (int k = 0; k < 3; ++k) vb[3 * i + k] = float(g.vertices[i][k]);
        auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), g.triangles.size()));
        for (size_t i = 0; i < g.triangles.size(); ++i)
            for (int k = 0; k < 3; ++k) ib[3 * i + k] = g.triangles[i][k];
        rtcSetGeometryUserData(geom, &g);
        rtcSetGeometryOccludedFilterFunction(geom, policyFilter);
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(s_->scene, geom, o);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(s_->scene);
    if (rtcGetDeviceError(s_->device) != RTC_ERROR_NONE) throw std::runtime_error("Embree: building the scene failed");
}

Tracer::~Tracer() {
    if (s_->scene) rtcReleaseScene(s_->scene);
    if (s_->device) rtcReleaseDevice(s_->device);
}

bool Tracer::occluded(const glm::dvec3& origin, const glm::dvec3& direction, double band, uint32_t* hitObject,
                      std::vector<uint32_t>* blockers) const {
    PolicyContext context;
    if (blockers) blockers->clear();
    context.blockers = blockers;
    rtcInitIntersectContext(&context.embree);
    context.band = band;
    context.policy = s_->policy;
    context.looseness = s_->tolerance == Tolerance::Loose ? 1 : s_->tolerance == Tolerance::Tight ? -1 : 0;
    context.slackT = kEdgeTolerance * s_->size / std::max(glm::length(direction), 1e-30);
    RTCRay ray{};
    const glm::dvec3 start = origin - 2.0 * band * direction;
    ray.org_x = float(start.x);
    ray.org_y = float(start.y);
    ray.org_z = float(start.z);
    ray.dir_x = float(direction.x);
    ray.dir_y = float(direction.y);
    ray.dir_z = float(direction.z);
    ray.tnear = 0.0f;
    ray.tfar = std::numeric_limits<float>::infinity();
    ray.mask = ~0u;
    ray.flags = 0;
    rtcOccluded1(s_->scene, &context.embree, &ray);
    const bool blocked = blockers ? !blockers->empty() : ray.tfar == -std::numeric_limits<float>::infinity();
    if (blockers && blocked) context.hitObject = blockers->front();
    if (blocked && hitObject) *hitObject = context.hitObject;
    return blocked;
}

bool Tracer::nearest(const glm::dvec3& origin, const glm::dvec3& direction, double band, Hit& hit, double tMin) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    const glm::dvec3 start = origin - 2.0 * band * direction;
    rh.ray.org_x = float(start.x);
    rh.ray.org_y = float(start.y);
    rh.ray.org_z = float(start.z);
    rh.ray.dir_x = float(direction.x);
    rh.ray.dir_y = float(direction.y);
    rh.ray.dir_z = float(direction.z);
    rh.ray.tnear = float(std::max(0.0, 2.0 * band + tMin));
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s_->scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    const ObjectGeometry& g = s_->geometry[rh.hit.geomID];
    const glm::uvec3 tri = g.triangles[rh.hit.primID];
    const glm::dvec3 n = glm::cross(g.vertices[tri.y] - g.vertices[tri.x], g.vertices[tri.z] - g.vertices[tri.x]);
    hit.t = double(rh.ray.tfar) - 2.0 * band;
    hit.facing = glm::dot(direction, n) / (glm::length(direction) * glm::length(n));
    hit.object = g.object;
    hit.triangle = rh.hit.primID;
    return true;
}

std::vector<double> Sums::estimate(uint32_t k) const {
    std::vector<double> out(sums.size());
    for (size_t i = 0; i < sums.size(); ++i) out[i] = 4.0 * sums[i] / double(k);
    return out;
}

std::vector<double> Sums::allowance(uint32_t k) const {
    std::vector<double> out(slack.size());
    for (size_t i = 0; i < slack.size(); ++i) out[i] = 4.0 * slack[i] / double(k);
    return out;
}

Sums trace(const Scene& scene, const Estimator& est, uint32_t first, uint32_t end) {
    if (end > est.samples || first > end) throw std::invalid_argument("reference::trace: sample range out of bounds");
    if (est.bands < 1 || est.bands > 8) throw std::invalid_argument("reference::trace: bands out of range");
    Tracer tracer(scene, Tolerance::Exact, est.policy);
    std::unique_ptr<Tracer> loose, tight;
    if (est.ambiguity) {
        loose = std::make_unique<Tracer>(scene, Tolerance::Loose, est.policy);
        tight = std::make_unique<Tracer>(scene, Tolerance::Tight, est.policy);
    }
    const std::vector<glm::vec4> directions = transfer::baseDirections(est.samples);
    const int n = est.bands * est.bands;
    const uint32_t range = end - first;
    const double band = 2.0 * double(est.epsilon);

    struct VertexRef {
        uint32_t object, local;
    };
    std::vector<VertexRef> vertices;
    for (uint32_t o = 0; o < scene.objects.size(); ++o)
        for (uint32_t v = 0; v < scene.meshes[scene.objects[o].mesh].positions.size(); ++v) vertices.push_back({o, v});

    Sums out;
    out.bands = est.bands;
    out.first = first;
    out.end = end;
    out.vertexCount = uint32_t(vertices.size());
    out.sums.assign(vertices.size() * n, 0.0);
    out.blocked.assign(vertices.size() * range, 0);
    out.traced.assign(vertices.size() * range, 0);
    out.ambiguous.assign(vertices.size() * range, 0);
    out.slack.assign(vertices.size() * n, 0.0);
    const size_t objects = scene.objects.size();
    const unsigned threads = est.threads ? est.threads : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::vector<uint8_t>> sees(threads, std::vector<uint8_t>(objects * objects, 0));
    std::vector<std::vector<uint8_t>> mayHit(threads, std::vector<uint8_t>(objects * objects, 0));
    std::atomic<uint32_t> next{0};
    std::atomic<uint64_t> rays{0}, ambiguousRays{0};
    auto work = [&](int worker) {
        double y[64];
        std::vector<uint32_t> blockers;
        for (uint32_t begin; (begin = next.fetch_add(64)) < vertices.size();) {
            for (uint32_t g = begin; g < std::min<uint32_t>(begin + 64, uint32_t(vertices.size())); ++g) {
                const auto [o, local] = vertices[g];
                const Object& object = scene.objects[o];
                const Mesh& mesh = scene.meshes[object.mesh];
                const glm::dmat4 m(object.worldFromObject);
                const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(m)));
                const glm::dvec3 normal = glm::normalize(normalMatrix * glm::dvec3(mesh.normals[local]));
                const glm::dvec3 origin = glm::dvec3(m * glm::dvec4(glm::dvec3(mesh.positions[local]), 1.0)) +
                                          double(est.epsilon) * normal;
                const glm::dmat3 frame = frameOf(object.worldFromObject);
                const glm::dvec3 frameNormal = glm::transpose(frame) * normal;
                const glm::dmat3 q = quaternionMatrix(transfer::vertexRotation(est.seed, o, local));
                double* sum = &out.sums[size_t(g) * n];
                double* slack = &out.slack[size_t(g) * n];
                for (uint32_t j = first; j < end; ++j) {
                    const glm::dvec3 s = q * glm::dvec3(directions[j]);
                    const double c = glm::dot(frameNormal, s);
                    if (!(c > -1e-6)) continue;
                    const size_t at = size_t(g) * range + (j - first);
                    const glm::dvec3 d = frame * s;
                    uint32_t hit = 0, looseHit = 0, tightHit = 0;
                    const bool blocked = c > 0.0 && tracer.occluded(origin, d, band, &hit);
                    bool ambiguous = c < 1e-6; // the horizon: float rounding decides whether it is traced
                    if (loose && c > 0.0) {
                        const bool maybe = loose->occluded(origin, d, band, &looseHit, &blockers);
                        const bool surely = tight->occluded(origin, d, band, &tightHit);
                        ambiguous = ambiguous || maybe != surely;
                        for (uint32_t b : blockers) mayHit[worker][size_t(o) * objects + b] = 1;
                        // A ray surely blocked, and by one object only: the device must have found that one.
                        if (surely && !ambiguous && blockers.size() == 1) sees[worker][size_t(o) * objects + tightHit] = 1;
                    } else if (blocked) {
                        sees[worker][size_t(o) * objects + hit] = 1;
                        mayHit[worker][size_t(o) * objects + hit] = 1;
                    }
                    if (blocked) mayHit[worker][size_t(o) * objects + hit] = 1;
                    const glm::dvec3 shDirection = est.worldSpace ? d : s;
                    if (ambiguous) {
                        out.ambiguous[at] = 1;
                        ambiguousRays.fetch_add(1, std::memory_order_relaxed);
                        shBasis(shDirection, est.bands, y);
                        for (int i = 0; i < n; ++i) slack[i] += std::abs(c * y[i]);
                    }
                    if (!(c > 0.0)) continue;
                    out.traced[at] = 1;
                    rays.fetch_add(1, std::memory_order_relaxed);
                    if (blocked) {
                        out.blocked[at] = 1;
                        continue;
                    }
                    shBasis(shDirection, est.bands, y);
                    for (int i = 0; i < n; ++i) sum[i] += c * y[i];
                }
            }
        }
    };
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, int(t));
    work(0);
    for (std::thread& t : pool) t.join();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.rays = rays.load();
    out.ambiguousRays = ambiguousRays.load();
    out.sees.assign(objects, std::vector<uint8_t>(objects, 0));
    out.mayHit.assign(objects, std::vector<uint8_t>(objects, 0));
    for (size_t a = 0; a < objects; ++a)
        for (size_t b = 0; b < objects; ++b) {
            for (unsigned t = 0; t < threads; ++t) {
                out.sees[a][b] |= sees[t][a * objects + b];
                out.mayHit[a][b] |= mayHit[t][a * objects + b];
            }
        }
    return out;
}

} // namespace vkprt::reference
