// tools/accuracy.cpp: how far vkprt's bake is from a tracer with no contact rule, per scene. For every vertex
// it compares the constant-light value (what the vertex shades to under radiance 1 from every direction: 1 when
// nothing blocks, sum over samples of (4/k) max(N.s, 0) V(s)) of
//  - vkprt: the product's own bake (its CPU path, transfer::bakeCpu, which the tests hold equal to the device's),
//  - contact: the independent reference tracer (tests/reference, Embree) with the product's contact rule
//    re-implemented from its written definition (a check that the first is what the rule says),
//  - free: the same reference with no contact rule: every hit at t > 0 from the offset origin blocks,
// on the same rays (same directions, rotations and origins). The rule's bias on authored meshes is vkprt - free;
// the same for the rule before its depth test (front faces only within the band, the reference's FrontOnly).
// Free is no truth where surfaces meet: a cube's bottom face on the floor sees through the floor, and an origin
// that lies on another face's plane (up to rounding) is blocked or not as rounding has it. "Away from contacts"
// leaves out those vertices: the ones with a ray that meets a face within the contact band whose plane passes
// within 1/20 epsilon of the origin, or a face of another object within the band.
//
// Usage: accuracy SCENE... [--samples N] [--seed S] [--threads T] [--worst K] [--json]
// Prints one line per scene (mean error, mean |error|, 99th percentile of |error|, the worst vertex) and with
// --json one JSON object per scene. For benchmarks and the README's table; never part of vkprt.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "core/json.h"
#include "reference/reference_tracer.h"
#include "scene/scene.h"
#include "transfer/transfer.h"

using namespace vkprt;

namespace {
struct Options {
    std::vector<std::string> scenes;
    uint32_t samples = 256;
    uint32_t seed = 1;
    unsigned threads = 0;
    int worst = 0;
    std::vector<uint32_t> explain; // vertices whose rays to describe
    bool json = false;
};

struct Stats {
    double mean = 0.0, meanAbs = 0.0, p99 = 0.0, max = 0.0;
    uint32_t worstVertex = 0;
    size_t count = 0;
};

Stats statsOf(const std::vector<double>& a, const std::vector<double>& b) {
    Stats s;
    std::vector<double> abs;
    for (size_t v = 0; v < a.size(); ++v) {
        const double e = a[v] - b[v];
        s.mean += e;
        s.meanAbs += std::abs(e);
        abs.push_back(std::abs(e));
        if (std::abs(e) > s.max) {
            s.max = std::abs(e);
            s.worstVertex = uint32_t(v);
        }
    }
    s.count = a.size();
    if (!a.empty()) {
        s.mean /= double(a.size());
        s.meanAbs /= double(a.size());
        std::sort(abs.begin(), abs.end());
        s.p99 = abs[std::min(abs.size() - 1, size_t(std::ceil(0.99 * double(abs.size()))) - 1)];
    }
    return s;
}

// The constant-light value of every vertex from the reference's sums over all samples.
std::vector<double> values(const reference::Sums& sums, uint32_t samples) {
    std::vector<double> out(sums.vertexCount);
    const double y0 = 0.5 / std::sqrt(std::numbers::pi); // Y_0
    for (uint32_t v = 0; v < sums.vertexCount; ++v) out[v] = 4.0 * sums.vertex(v)[0] / double(samples) / y0;
    return out;
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        auto value = [&](const char* name) -> long {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "accuracy: %s needs a value\n", name);
                std::exit(2);
            }
            char* end = nullptr;
            long v = std::strtol(argv[++i], &end, 10);
            if (*end || v < 0 || v > (1 << 20)) {
                std::fprintf(stderr, "accuracy: %s: '%s' is not a count\n", name, argv[i]);
                std::exit(2);
            }
            return v;
        };
        if (!std::strcmp(argv[i], "--samples")) o.samples = uint32_t(std::max(1L, value("--samples")));
        else if (!std::strcmp(argv[i], "--seed")) o.seed = uint32_t(value("--seed"));
        else if (!std::strcmp(argv[i], "--threads")) o.threads = unsigned(value("--threads"));
        else if (!std::strcmp(argv[i], "--worst")) o.worst = int(value("--worst"));
        else if (!std::strcmp(argv[i], "--json")) o.json = true;
        else if (!std::strcmp(argv[i], "--explain")) o.explain.push_back(uint32_t(value("--explain")));
        else if (argv[i][0] == '-') {
            std::fprintf(stderr, "accuracy: unknown option '%s'\n", argv[i]);
            std::exit(2);
        } else o.scenes.push_back(argv[i]);
    }
    if (o.scenes.empty()) {
        std::fputs("usage: accuracy SCENE... [--samples N] [--seed S] [--threads T] [--worst K] [--json]\n", stderr);
        std::exit(2);
    }
    return o;
}

glm::vec3 rotate(const glm::vec4& q, const glm::vec3& v) { // unit quaternion (x, y, z, w)
    const glm::vec3 u(q);
    return 2.0f * glm::dot(u, v) * u + (q.w * q.w - glm::dot(u, u)) * v + 2.0f * q.w * glm::cross(u, v);
}

// The object whose range holds global vertex v.
uint32_t objectOf(const transfer::Inputs& inputs, uint32_t v) {
    uint32_t object = 0;
    while (object + 1 < inputs.objects.size() && inputs.objects[object + 1].info.x <= v) ++object;
    return object;
}

// Vertex v's sample j as a world direction: s = Q_v b_j in its object's frame, turned into world space.
glm::dvec3 worldDirection(const transfer::Inputs& inputs, uint32_t v, uint32_t j, glm::vec3* frameDirection = nullptr) {
    const gpu::TransferVertex& tv = inputs.vertices[v];
    const gpu::TransferObject& to = inputs.objects[objectOf(inputs, v)];
    const glm::vec3 s = rotate(tv.rotation, glm::vec3(inputs.directions[j]));
    if (frameDirection) *frameDirection = s;
    return glm::dvec3(glm::dot(glm::vec3(to.worldFromFrame0), s), glm::dot(glm::vec3(to.worldFromFrame1), s),
                      glm::dot(glm::vec3(to.worldFromFrame2), s));
}

// Whether some ray of vertex v's first `samples` directions (both hemispheres) meets, within the contact band of
// its origin (|t| <= 2 epsilon), a surface for which `counts(hit)` holds (up to 8 surfaces a ray, nearest first).
template <class Counts>
bool anyBandHit(const reference::Tracer& tracer, const transfer::Inputs& inputs, uint32_t v, uint32_t samples,
                Counts counts) {
    const glm::dvec3 origin(glm::vec3(inputs.vertices[v].origin));
    const double band = 2.0 * inputs.epsilon;
    for (uint32_t j = 0; j < samples; ++j) {
        const glm::dvec3 d = worldDirection(inputs, v, j);
        double from = -band;
        reference::Tracer::Hit hit;
        for (int k = 0; k < 8 && tracer.nearest(origin, d, band, hit, from) && hit.t <= band; ++k) {
            if (counts(hit)) return true;
            from = hit.t + 1e-6 * band;
        }
    }
    return false;
}

// What vertex v's rays meet first (no rule): nothing, a face within the contact band (front or back), or one
// beyond it; for the back faces in the band, how far behind their plane the origin lies.
void explain(const Scene& scene, const transfer::Inputs& inputs, uint32_t v, uint32_t samples) {
    const reference::Tracer tracer(scene, reference::Tolerance::Exact, reference::Policy::Free);
    const gpu::TransferVertex& tv = inputs.vertices[v];
    const double eps = inputs.epsilon, band = 2.0 * eps;
    // Ahead of the origin (t > 0): nothing, a face within the band (front or back), one beyond; behind it (t in
    // [-2 eps, 0]): a front face the rule counts.
    size_t none = 0, frontBand = 0, backBand = 0, beyond = 0, traced = 0, frontBehind = 0, freeBlocked = 0;
    std::vector<double> depths;
    std::map<std::string, int> kinds; // what the rays meet: category, object and face normal
    auto faceNormal = [&](const reference::Tracer::Hit& h) {
        const Object& ob = scene.objects[h.object];
        const Mesh& m = scene.meshes[ob.mesh];
        glm::vec3 a(ob.worldFromObject * glm::vec4(m.positions[m.indices[3 * h.triangle]], 1)),
            b(ob.worldFromObject * glm::vec4(m.positions[m.indices[3 * h.triangle + 1]], 1)),
            c(ob.worldFromObject * glm::vec4(m.positions[m.indices[3 * h.triangle + 2]], 1));
        glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
        if (glm::determinant(glm::mat3(ob.worldFromObject)) < 0) n = -n;
        char t[160];
        std::snprintf(t, sizeof t, "%s n=(%.2f,%.2f,%.2f)", ob.name.c_str(), n.x, n.y, n.z);
        return std::string(t);
    };
    for (uint32_t j = 0; j < samples; ++j) {
        glm::vec3 s;
        const glm::dvec3 d = worldDirection(inputs, v, j, &s);
        if (!(glm::dot(glm::vec3(tv.normal), s) > 0.0f)) continue;
        ++traced;
        const glm::dvec3 origin(glm::vec3(tv.origin));
        reference::Tracer::Hit hit, behind;
        if (tracer.nearest(origin, d, band, behind, -band) && behind.t <= 0.0 && behind.facing < 0.0) {
            ++frontBehind;
            ++kinds["front behind: " + faceNormal(behind)];
        }
        if (!tracer.nearest(origin, d, band, hit, 0.0)) {
            ++none;
            continue;
        }
        ++kinds[std::string(hit.t > band ? "beyond" : hit.facing < 0 ? "front ahead" : "back ahead") + ": " +
                faceNormal(hit)];
        ++freeBlocked;
        if (hit.t > band) {
            ++beyond;
        } else if (hit.facing < 0.0) {
            ++frontBand;
        } else {
            ++backBand;
            depths.push_back(hit.t * hit.facing / eps);
        }
    }
    std::sort(depths.begin(), depths.end());
    auto q = [&](double f) { return depths.empty() ? 0.0 : depths[std::min(depths.size() - 1, size_t(f * depths.size()))]; };
    std::printf("  vertex %u: normal (frame) (%.3f, %.3f, %.3f), origin (%.5f, %.5f, %.5f), eps %.3g, %u rays; ahead: "
                "%zu escape, %zu front within 2 eps, %zu back within 2 eps (origin behind the plane by %.3g / %.3g / "
                "%.3g eps: min, median, max), %zu beyond; %zu cross a front face in [-2 eps, 0]\n",
                v, tv.normal.x, tv.normal.y, tv.normal.z, tv.origin.x, tv.origin.y, tv.origin.z, eps, unsigned(traced),
                none, frontBand, backBand, q(0.0), q(0.5), q(1.0), beyond, frontBehind);
    for (const auto& [k, n] : kinds) std::printf("    %4d rays: %s\n", n, k.c_str());
}

// Whether vertex v touches another object: some ray of its directions (both hemispheres) meets a triangle of another
// object within the contact band of its origin (|t| <= 2 epsilon). There every rule must guess (a cube's
// bottom face on the floor, a floor vertex at a wall's foot): "away from object contacts" leaves them out.
bool touchesAnotherObject(const reference::Tracer& tracer, const transfer::Inputs& inputs, uint32_t v, uint32_t samples) {
    const uint32_t object = objectOf(inputs, v);
    return anyBandHit(tracer, inputs, v, samples, [&](const reference::Tracer::Hit& h) { return h.object != object; });
}

// Whether a ray of vertex v meets, within the contact band, a face whose plane passes within 1/20 epsilon of its
// origin: there the origin lies on that face's plane up to rounding, and a tracer without a contact rule answers
// by rounding (a hit at t = 0+ or 0-), so that neither answer is the truth.
bool onAnotherPlane(const reference::Tracer& tracer, const transfer::Inputs& inputs, uint32_t v, uint32_t samples) {
    return anyBandHit(tracer, inputs, v, samples, [&](const reference::Tracer::Hit& h) {
        return std::abs(h.t * h.facing) < 0.05 * inputs.epsilon;
    });
}

std::string statsJson(const Stats& s) {
    char b[256];
    std::snprintf(b, sizeof b, "{\"mean\": %.6f, \"mean_abs\": %.6f, \"p99_abs\": %.6f, \"max_abs\": %.6f, \"vertices\": %zu}",
                  s.mean, s.meanAbs, s.p99, s.max, s.count);
    return b;
}
} // namespace

int main(int argc, char** argv) {
    const Options opt = parse(argc, argv);
    int status = 0;
    for (const std::string& path : opt.scenes) {
        vkprt::Result<Scene> scene = loadScene(path);
        if (!scene) {
            std::fprintf(stderr, "accuracy: %s\n", scene.error().message.c_str());
            status = 2;
            continue;
        }
        const transfer::Settings settings{opt.samples, 1, opt.seed, false};
        const transfer::Inputs inputs = transfer::prepareInputs(*scene, settings);
        const bvh::BvhScene bvh = bvh::buildBvh(*scene);
        const transfer::Result baked = transfer::bakeCpu(inputs, bvh, settings, opt.threads);
        std::vector<double> product(baked.vertexCount);
        const double l0 = 2.0 * std::sqrt(std::numbers::pi);
        for (uint32_t v = 0; v < baked.vertexCount; ++v) product[v] = baked.coefficients[v] * l0;

        reference::Estimator est{opt.samples, 1, opt.seed, inputs.epsilon, false, false, opt.threads};
        est.policy = reference::Policy::Contact;
        const std::vector<double> contact = values(reference::trace(*scene, est, 0, opt.samples), opt.samples);
        est.policy = reference::Policy::Free;
        const std::vector<double> free = values(reference::trace(*scene, est, 0, opt.samples), opt.samples);

        // Away from object contacts.
        const reference::Tracer plain(*scene, reference::Tolerance::Exact, reference::Policy::Free);
        std::vector<double> awayProduct, awayFree, offPlaneProduct, offPlaneFree;
        for (uint32_t v = 0; v < free.size(); ++v) {
            const bool onPlane = onAnotherPlane(plain, inputs, v, std::min(opt.samples, 64u));
            if (!onPlane) {
                offPlaneProduct.push_back(product[v]);
                offPlaneFree.push_back(free[v]);
            }
            if (!onPlane && !touchesAnotherObject(plain, inputs, v, std::min(opt.samples, 64u))) {
                awayProduct.push_back(product[v]);
                awayFree.push_back(free[v]);
            }
        }
        const Stats offPlane = statsOf(offPlaneProduct, offPlaneFree);
        const Stats bias = statsOf(product, free), rule = statsOf(product, contact), away = statsOf(awayProduct, awayFree);
        std::printf("%s: %zu vertices, %u samples: vkprt - free: mean %+.4f, mean |e| %.4f, p99 |e| %.4f, max %.3f "
                    "(vertex %u: %.3f vs %.3f); away from contacts (%zu): mean %+.4f, p99 %.4f; vkprt - contact "
                    "reference: mean |e| %.2g, max %.2g; off other faces' planes (%zu): mean %+.4f, p99 %.4f\n",
                    path.c_str(), product.size(), opt.samples, bias.mean, bias.meanAbs, bias.p99, bias.max,
                    bias.worstVertex, product[bias.worstVertex], free[bias.worstVertex], away.count, away.mean,
                    away.p99, rule.meanAbs, rule.max, offPlane.count, offPlane.mean, offPlane.p99);
        est.policy = reference::Policy::FrontOnly;
        const std::vector<double> frontOnly = values(reference::trace(*scene, est, 0, opt.samples), opt.samples);
        const Stats before = statsOf(frontOnly, free);
        std::printf("  the rule before its depth test (front faces only within the band) - free: mean %+.4f, "
                    "mean |e| %.4f, p99 %.4f\n",
                    before.mean, before.meanAbs, before.p99);
        const std::vector<double>& shown = product;
        if (opt.worst > 0) {
            std::vector<uint32_t> order(product.size());
            for (uint32_t v = 0; v < order.size(); ++v) order[v] = v;
            std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
                return std::abs(shown[a] - free[a]) > std::abs(shown[b] - free[b]);
            });
            for (int k = 0; k < opt.worst && k < int(order.size()); ++k) {
                const uint32_t v = order[k];
                const uint32_t object = objectOf(inputs, v);
                const glm::vec4 o = inputs.vertices[v].origin;
                std::printf("  vertex %u (object %u %s, local %u) at (%.4f, %.4f, %.4f): vkprt %.3f, contact %.3f, "
                            "free %.3f, shown %.3f\n",
                            v, object, scene->objects[object].name.c_str(), v - inputs.objects[object].info.x, o.x, o.y,
                            o.z, product[v], contact[v], free[v], shown[v]);
            }
        }
        for (uint32_t v : opt.explain)
            if (v < inputs.vertices.size()) explain(*scene, inputs, v, opt.samples);
        if (opt.json)
            std::printf("{\"scene\": %s, \"samples\": %u, \"epsilon\": %.9g, \"vkprt_vs_free\": %s, \"away_from_contacts\": %s, "
                        "\"vkprt_vs_contact_reference\": %s, \"off_other_planes\": %s, \"front_only_vs_free\": %s}\n",
                        json::quote(path).c_str(), opt.samples, inputs.epsilon, statsJson(bias).c_str(),
                        statsJson(away).c_str(), statsJson(rule).c_str(), statsJson(offPlane).c_str(),
                        statsJson(before).c_str());
        std::fflush(stdout);
    }
    return status;
}
