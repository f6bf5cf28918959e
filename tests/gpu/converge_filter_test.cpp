// tests/gpu/converge_filter_test.cpp: the convergence filter (render/converge_filter.h) in a Session on the
// default scene. Mid-update, what the shading pass reads equals a CPU evaluation of the header's formula, from
// the read-back shown transfer, the filter's counts and the converged transfer before the edit; at the end it is
// the shown transfer bit for bit, and a from-scratch bake within 1e-4. While coarse, the filtered transfer is
// nearer the converged one than the raw estimates are. Updates are planned against a fixed sample count per
// frame, so every frame's work is the same on any machine.
#include "gpu_fixture.h"
#include "scene_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include <glm/gtc/matrix_transform.hpp>

#include "session/session.h"

using namespace vkprt;
using vkprt::test::GpuTest;
using vkprt::test::kDefaultScene;
using vkprt::test::loadDefault;
using vkprt::test::objectNamed;

namespace {

SessionOptions filterSession() {
    SessionOptions o;
    o.settings = {256, 3, 5, false}; // samples, bands, seed, fp16
    o.coarseSamples = 32;
    o.width = 64;
    o.height = 48;
    o.background = false;
    o.samplesPerFrame = 65536;
    return o;
}

// The header's formula, written out again in double precision: F_v from T (shown), B (converged before the
// edit), the counts and the neighbour lists.
std::vector<double> cpuFilter(const Session& s, const std::vector<float>& shown, const std::vector<float>& base,
                              const std::vector<uint32_t>& counts, uint32_t samples, int bands) {
    const ConvergeFilter& f = *s.convergeFilter();
    const std::vector<uint32_t>& offsets = f.neighbourOffsets();
    const std::vector<uint32_t>& indices = f.neighbourIndices();
    const size_t n = size_t(bands) * bands;
    // each global vertex's normal in its object's frame, from the scene's meshes
    std::vector<glm::vec3> normals;
    for (const Object& o : s.scene().objects)
        for (const glm::vec3& nm : s.scene().meshes[o.mesh].normals) normals.push_back(nm);
    std::vector<double> out(shown.size());
    for (uint32_t v = 0; v + 1 < offsets.size(); ++v) {
        const double own = counts[v];
        if (counts[v] >= samples || counts[v] == 0) { // complete, or not shown yet: its own record
            for (size_t i = 0; i < n; ++i) out[v * n + i] = shown[v * n + i];
            continue;
        }
        const double fade = std::pow(1.0 - own / samples, 4.0);
        std::vector<double> sum(n);
        double total = own;
        for (size_t i = 0; i < n; ++i) sum[i] = own * (double(shown[v * n + i]) - base[v * n + i]);
        for (uint32_t e = offsets[v]; e < offsets[v + 1]; ++e) {
            const uint32_t u = indices[e];
            const double d = std::max(0.0, double(glm::dot(normals[v], normals[u])));
            const double w = counts[u] * std::pow(d, 8.0) * fade;
            for (size_t i = 0; i < n; ++i) sum[i] += w * (double(shown[u * n + i]) - base[u * n + i]);
            total += w;
        }
        for (size_t i = 0; i < n; ++i)
            out[v * n + i] = total > 0.0 ? base[v * n + i] + sum[i] / total : shown[v * n + i];
    }
    return out;
}

// RMS over vertices and coefficients of a - b, over the vertices of `mask`.
double rms(const std::vector<double>& a, const std::vector<float>& b, const std::vector<uint8_t>& mask, size_t n) {
    double s = 0.0;
    size_t k = 0;
    for (size_t v = 0; v < mask.size(); ++v)
        if (mask[v])
            for (size_t i = 0; i < n; ++i, ++k) s += (a[v * n + i] - b[v * n + i]) * (a[v * n + i] - b[v * n + i]);
    return std::sqrt(s / double(std::max<size_t>(k, 1)));
}

} // namespace

// `edit` edits the session (before its next frame); the checks are those of the file's comment.
namespace {
void checkFilterThroughAnUpdate(vk::Context& ctx, const std::function<void(Session&)>& edit, double minGain) {
    const SessionOptions opt = filterSession();
    Session s(ctx, loadDefault(), makeConstantProbe(glm::vec3(1.0f)), opt);
    ASSERT_NE(s.convergeFilter(), nullptr);
    const size_t n = size_t(opt.settings.bands) * opt.settings.bands;
    const std::vector<float> before = s.readShown().coefficients; // B: converged, before the edit
    ASSERT_EQ(s.readDisplayed(), before) << "the filter starts as the shown transfer";

    double t = 0.0;
    s.frame(t);
    edit(s);
    // Frames until every chunk in the update has shown an estimate, and some are still short of the full count.
    int frames = 0;
    std::vector<uint32_t> counts;
    for (;;) {
        s.frame(t += 1.0 / 60.0);
        ASSERT_LT(++frames, 400) << "the update never reached its coarse estimates everywhere";
        s.finish();
        counts = s.convergeFilter()->readCounts();
        bool anyZero = false, anyPartial = false;
        for (uint32_t c : counts) {
            anyZero |= c == 0;
            anyPartial |= c > 0 && c < opt.settings.samples;
        }
        if (!anyZero && anyPartial) break;
    }
    const std::vector<float> shown = s.readShown().coefficients, displayed = s.readDisplayed();
    const std::vector<double> expected = cpuFilter(s, shown, before, counts, opt.settings.samples, opt.settings.bands);
    size_t filtered = 0, partial = 0;
    double worst = 0.0;
    for (size_t v = 0; v < counts.size(); ++v) {
        partial += counts[v] < opt.settings.samples;
        bool differs = false;
        for (size_t i = 0; i < n; ++i) {
            worst = std::max(worst, std::abs(expected[v * n + i] - displayed[v * n + i]));
            differs |= displayed[v * n + i] != shown[v * n + i];
        }
        filtered += differs;
        if (counts[v] >= opt.settings.samples)
            for (size_t i = 0; i < n; ++i)
                ASSERT_EQ(displayed[v * n + i], shown[v * n + i]) << "a complete vertex shows its own estimate";
    }
    EXPECT_LE(worst, 2e-5) << "the GPU filter against the formula";
    EXPECT_GT(filtered, partial / 4) << "the filter changed what " << partial << " partial vertices show";

    // The converged transfer of the new configuration, and how far raw and filtered are from it where they differ.
    const transfer::Result reference = s.bakeReference();
    std::vector<uint8_t> mask(counts.size(), 0);
    for (size_t v = 0; v < counts.size(); ++v) mask[v] = counts[v] < opt.settings.samples;
    std::vector<double> ref(reference.coefficients.begin(), reference.coefficients.end());
    const double raw = rms(ref, shown, mask, n), smooth = rms(ref, displayed, mask, n);
    std::printf("converge filter: %zu of %zu vertices partial after %d frames; RMS error raw %.5f, filtered %.5f "
                "(ratio %.3f)\n", partial, counts.size(), frames, raw, smooth, smooth / raw);
    EXPECT_LT(smooth, minGain * raw) << "the filtered coarse estimates are nearer the converged transfer";

    // To the end: what is shown is the shown transfer, bit for bit, and the bake.
    while (s.updating()) s.frame(t += 1.0 / 60.0);
    s.finish();
    const std::vector<float> last = s.readShown().coefficients;
    EXPECT_EQ(s.readDisplayed(), last);
    double diff = 0.0;
    for (size_t i = 0; i < last.size(); ++i) diff = std::max(diff, double(std::abs(last[i] - reference.coefficients[i])));
    EXPECT_LE(diff, 1e-4);
    for (uint32_t c : s.convergeFilter()->readCounts()) ASSERT_EQ(c, opt.settings.samples);
}
} // namespace

TEST_F(GpuTest, ConvergeFilterShowsTheFormulaThenExactlyTheBake) {
    checkFilterThroughAnUpdate(
        context(),
        [](Session& s) {
            const uint32_t cube = objectNamed(s.scene(), "Cube");
            s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0.6f, 0, 0.4f)) *
                                     s.scene().objects[cube].worldFromObject);
        },
        0.9);
}

// A deformation changes the floor's normals: the filter's normal weights follow them (the formula uses the
// deformed mesh's), and its transfer changes everywhere on it (every ray retraced).
TEST_F(GpuTest, ConvergeFilterFollowsADeformation) {
    checkFilterThroughAnUpdate(
        context(), [](Session& s) { s.setDeformation(objectNamed(s.scene(), "Floor"), {DeformKind::Wave, 0.08f, 2.0f}); },
        0.95);
}

TEST_F(GpuTest, ConvergeFilterOffShowsTheRawEstimates) {
    SessionOptions opt = filterSession();
    opt.convergeFilter = false;
    Session s(context(), loadDefault(), makeConstantProbe(glm::vec3(1.0f)), opt);
    EXPECT_EQ(s.convergeFilter(), nullptr);
    const uint32_t cube = objectNamed(s.scene(), "Cube");
    double t = 0.0;
    s.frame(t);
    s.setTransform(cube, glm::translate(glm::mat4(1.0f), glm::vec3(0.6f, 0, 0.4f)) * s.scene().objects[cube].worldFromObject);
    for (int i = 0; i < 6; ++i) s.frame(t += 1.0 / 60.0);
    EXPECT_EQ(s.readDisplayed(), s.readShown().coefficients);
}
