// tests/cpu/direction_set_test.cpp: the direction set b_j (transfer::baseDirections) on its own: it is the
// spherical Fibonacci set in another order; every prefix is well spread (the rotation-averaged error of an
// integrand with shadow edges, computed from the points alone); and, traced by the Embree reference on the default
// scene, its per-vertex noise at the full count is that of a randomly rotated spherical Fibonacci set of the same
// count, while its prefixes stay close to Fibonacci sets of their own size (issue 12). The Fibonacci sets, their
// rotations and the estimator are written here; of the product only baseDirections and vertexRotation are used.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <thread>

#include "reference/reference_tracer.h"
#include "transfer/transfer.h"

using namespace vkprt;

namespace {
constexpr double kPi = std::numbers::pi;

// The n-point spherical Fibonacci set: z = 1 - (2i + 1) / n, phi = 2 pi frac(i / golden ratio).
std::vector<glm::dvec3> fibonacci(uint32_t n) {
    const double inverseGolden = (std::sqrt(5.0) - 1.0) / 2.0;
    std::vector<glm::dvec3> out;
    for (uint32_t i = 0; i < n; ++i) {
        double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
        double phi = 2.0 * kPi * std::fmod(i * inverseGolden, 1.0);
        out.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
    return out;
}

std::vector<glm::dvec3> product(uint32_t n) {
    std::vector<glm::dvec3> out;
    for (const glm::vec4& b : transfer::baseDirections(n)) out.push_back(glm::dvec3(glm::vec3(b)));
    return out;
}

// For Q uniform on SO(3), the mean squared error of (4 pi / k) sum_j f(Q b_j) is 4 pi sum_{l >= 1} E_l S_l, E_l
// the energy of f in SH band l and S_l = (1 / k^2) sum_{j,m} P_l(b_j . b_m) (the addition theorem). A shadow
// edge makes E_l fall as l^-2: this is sum_l S_l / l^2 over l <= 160, the rest taken as for distinct random
// points (S_l = 1 / k).
double edgeError(const std::vector<glm::dvec3>& b, size_t k) {
    constexpr int L = 160;
    std::vector<double> s(L + 1, 0.0);
    for (size_t a = 0; a < k; ++a)
        for (size_t c = a; c < k; ++c) {
            const double x = glm::dot(b[a], b[c]), w = a == c ? 1.0 : 2.0;
            double p0 = 1.0, p1 = x;
            s[1] += w * p1;
            for (int l = 2; l <= L; ++l) {
                const double p2 = ((2 * l - 1) * x * p1 - (l - 1) * p0) / l;
                s[l] += w * p2;
                p0 = p1;
                p1 = p2;
            }
        }
    double sum = 1.0 / (double(k) * L);
    for (int l = 1; l <= L; ++l) sum += s[l] / (double(k) * k) / (double(l) * l);
    return sum;
}

glm::dmat3 quaternionMatrix(const glm::dvec4& q) { // q = (x, y, z, w), unit: v -> q v q^-1
    const double x = q.x, y = q.y, z = q.z, w = q.w;
    return glm::dmat3(glm::dvec3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)),
                      glm::dvec3(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)),
                      glm::dvec3(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)));
}

glm::dmat3 randomRotation(uint64_t seed) { // Shoemake's uniform rotation, from this test's own generator
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double u1 = u(rng), u2 = u(rng), u3 = u(rng), a = std::sqrt(1 - u1), b = std::sqrt(u1);
    return quaternionMatrix({a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3),
                             b * std::cos(2 * kPi * u3)});
}

glm::dvec3 closestOnTriangle(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    // Ericson, "Real-Time Collision Detection" (2005), 5.1.5.
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a, bp = p - b, cp = p - c;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap), d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d1 <= 0 && d2 <= 0) return a;
    if (d3 >= 0 && d4 <= d3) return b;
    if (d6 >= 0 && d5 <= d6) return c;
    const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
    if (va <= 0 && d4 >= d3 && d5 >= d6) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    const double inv = 1.0 / (va + vb + vc);
    return a + ab * (vb * inv) + ac * (vc * inv);
}

struct Probe {
    glm::dvec3 origin, normal; // world space; the origin moved off the surface like the bake's
    uint32_t object, vertex;   // vertex: its index in the object's mesh
};

// Every vertex whose mesh index is 5 mod 8 (so that no two share a rotation when vertexRotation gives chunks
// of up to 8 consecutive vertices one) and that lies farther than `clearance` from every other object.
std::vector<Probe> probesAwayFromContacts(const Scene& scene, double clearance, double epsilon) {
    std::vector<std::vector<glm::dvec3>> triangles(scene.objects.size()); // world-space corners, 3 a triangle
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        const Mesh& m = scene.meshes[scene.objects[o].mesh];
        for (uint32_t i : m.indices)
            triangles[o].push_back(glm::dvec3(scene.objects[o].worldFromObject * glm::vec4(m.positions[i], 1.0f)));
    }
    std::vector<Probe> out;
    for (uint32_t o = 0; o < scene.objects.size(); ++o) {
        const Object& object = scene.objects[o];
        const Mesh& m = scene.meshes[object.mesh];
        const glm::dmat3 normalFromObject = glm::transpose(glm::inverse(glm::dmat3(object.worldFromObject)));
        for (uint32_t v = 5; v < m.positions.size(); v += 8) {
            const glm::dvec3 p(object.worldFromObject * glm::vec4(m.positions[v], 1.0f));
            bool clear = true;
            for (size_t other = 0; other < triangles.size() && clear; ++other)
                for (size_t t = 0; other != o && t < triangles[other].size() && clear; t += 3) {
                    const std::vector<glm::dvec3>& c = triangles[other];
                    clear = glm::length(closestOnTriangle(p, c[t], c[t + 1], c[t + 2]) - p) > clearance;
                }
            if (!clear) continue;
            const glm::dvec3 n = glm::normalize(normalFromObject * glm::dvec3(m.normals[v]));
            out.push_back({p + epsilon * n, n, o, v});
        }
    }
    return out;
}

// The constant-light value sum_i L_i T_i under radiance 1, (4 / k) sum_{j<k} max(n . s_j, 0) V(s_j) with
// s_j = q b_j in world space, after each prefix length of `ks` (ascending). (The bake turns the same directions
// into world space by its object's frame first; a fixed rotation more changes no estimate's distribution.)
std::vector<double> constantLight(const reference::Tracer& tracer, const Probe& p, const std::vector<glm::dvec3>& b,
                                  const glm::dmat3& q, const std::vector<uint32_t>& ks, double band) {
    std::vector<double> out;
    double sum = 0.0;
    for (uint32_t j = 0; j < ks.back(); ++j) {
        const glm::dvec3 s = q * b[j];
        const double c = glm::dot(p.normal, s);
        if (c > 0.0 && !tracer.occluded(p.origin, s, band, nullptr)) sum += c;
        if (std::find(ks.begin(), ks.end(), j + 1) != ks.end()) out.push_back(4.0 * sum / (j + 1));
    }
    return out;
}

// f(i) for i < n on every core; each i's result goes to its own slot, so the results do not depend on timing.
template <class F> void forEachIndex(size_t n, F f) {
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i; (i = next.fetch_add(1)) < n;) f(i);
    };
    std::vector<std::thread> threads(std::max(1u, std::thread::hardware_concurrency()) - 1);
    for (std::thread& t : threads) t = std::thread(work);
    work();
    for (std::thread& t : threads) t.join();
}
} // namespace

TEST(DirectionSet, IsTheSphericalFibonacciSetInAnotherOrder) {
    for (uint32_t n : {1u, 2u, 3u, 10u, 64u, 400u, 1000u, 1024u, 4096u}) {
        const std::vector<glm::vec4> b = transfer::baseDirections(n);
        const std::vector<glm::dvec3> f = fibonacci(n);
        ASSERT_EQ(b.size(), n);
        std::vector<int> seen(n, 0);
        for (uint32_t j = 0; j < n; ++j) {
            const double i = std::round((1.0 - b[j].z) * n / 2.0 - 0.5); // z = 1 - (2i + 1) / n
            ASSERT_TRUE(i >= 0 && i < n) << n << " " << j;
            EXPECT_LT(glm::length(glm::dvec3(glm::vec3(b[j])) - f[size_t(i)]), 1e-6) << n << " " << j;
            EXPECT_EQ(b[j].w, 0.0f);
            ++seen[size_t(i)];
        }
        EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), n) << "not a permutation, " << n;
        EXPECT_LT(glm::length(glm::dvec3(glm::vec3(b[0])) - f[0]), 1e-6) << "b_0 is point 0";
    }
    EXPECT_EQ(transfer::baseDirections(1000), transfer::baseDirections(1000)); // deterministic
}

// The prefixes' rotation-averaged error against a Fibonacci set of their own size: 1 for the full set; 1.1-1.25
// here, where the R2 sequence the bake used before this set measures 1.35 for 400 points and 1.24-1.91 for its
// prefixes.
TEST(DirectionSet, EveryPrefixIsWellSpread) {
    for (uint32_t n : {400u, 1024u}) {
        const std::vector<glm::dvec3> b = product(n);
        for (uint32_t k : {8u, 16u, 32u, 64u, 100u, 128u, 256u, 400u}) {
            if (k > n) continue;
            const double ratio = std::sqrt(edgeError(b, k) / edgeError(fibonacci(k), k));
            std::printf("prefix %4u of %4u: %.3f x the error of a %u-point Fibonacci set\n", k, n, ratio, k);
            EXPECT_LE(ratio, k == n ? 1.001 : 1.3) << k << " of " << n;
        }
    }
}

// Issue 12's measure: per-vertex RMSE of the constant-light value against a 16,384-sample reference, at vertices
// of the default scene away from object contacts, for the product's set rotated by vertexRotation and for a
// spherical Fibonacci set of the same count rotated by this test's own random rotations.
TEST(DirectionSet, NoiseAtTheFullCountMatchesARotatedFibonacciSet) {
    Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    ASSERT_TRUE(scene.ok());
    const double epsilon = 1e-4 * glm::length(glm::dvec3(scene->worldBounds().extent())), band = 2.0 * epsilon;
    const std::vector<Probe> probes = probesAwayFromContacts(*scene, 0.1, epsilon);
    ASSERT_GT(probes.size(), 1000u);
    const reference::Tracer tracer(*scene);
    constexpr uint32_t kReferenceSamples = 16384, kRotations = 4; // rotations (seeds) per vertex and set
    const std::vector<glm::dvec3> reference = fibonacci(kReferenceSamples);
    std::vector<double> truth(probes.size());
    forEachIndex(probes.size(), [&](size_t i) {
        truth[i] = constantLight(tracer, probes[i], reference, randomRotation(i), {kReferenceSamples}, band)[0];
    });
    // RMSE over probes and rotations after each prefix of ks: the product's set, or (fibonacciOf) a Fibonacci set.
    auto rmse = [&](uint32_t n, const std::vector<uint32_t>& ks, bool fibonacciOf) {
        const std::vector<glm::dvec3> b = fibonacciOf ? fibonacci(n) : product(n);
        std::vector<std::vector<double>> e(probes.size() * kRotations);
        forEachIndex(e.size(), [&](size_t i) {
            const Probe& p = probes[i / kRotations];
            const uint32_t seed = uint32_t(i % kRotations) + 1;
            const glm::dmat3 q = fibonacciOf
                                     ? randomRotation(0x5EED0000ull * n + 7919ull * i + 1)
                                     : quaternionMatrix(glm::dvec4(transfer::vertexRotation(seed, p.object, p.vertex)));
            e[i] = constantLight(tracer, p, b, q, ks, band);
        });
        std::vector<double> out(ks.size(), 0.0);
        for (size_t i = 0; i < e.size(); ++i)
            for (size_t a = 0; a < ks.size(); ++a) out[a] += std::pow(e[i][a] - truth[i / kRotations], 2.0) / e.size();
        for (double& x : out) x = std::sqrt(x);
        return out;
    };
    std::printf("default scene, %zu vertices away from contacts x %u rotations, constant-light RMSE against %u "
                "samples:\n", probes.size(), kRotations, kReferenceSamples);
    for (uint32_t n : {1024u, 400u}) {
        std::vector<uint32_t> ks;
        for (uint32_t k : {16u, 64u, 100u, 256u, 400u, 1024u})
            if (k <= n) ks.push_back(k);
        const std::vector<double> ours = rmse(n, ks, false);
        const double theirs = rmse(n, {n}, true)[0];
        std::printf("  N = %4u: baseDirections %.5f, rotated Fibonacci %.5f: ratio %.3f\n", n, ours.back(), theirs,
                    ours.back() / theirs);
        EXPECT_LE(ours.back(), 1.1 * theirs) << n;
        for (size_t a = 0; a + 1 < ks.size(); ++a) {
            const double fibonacciK = rmse(ks[a], {ks[a]}, true)[0];
            std::printf("    its first %4u: %.5f, a rotated %u-point Fibonacci set %.5f: ratio %.3f\n", ks[a], ours[a],
                        ks[a], fibonacciK, ours[a] / fibonacciK);
            EXPECT_LE(ours[a], 1.35 * fibonacciK) << "the first " << ks[a] << " of " << n;
        }
    }
}
