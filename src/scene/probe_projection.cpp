// src/scene/probe_projection.cpp: the CPU probe projection: lat-long separably through the shared tables,
// the angular map by its texel quadrature.
#include "scene/probe_projection.h"

#include <vector>

#include "core/check.h"
#include "math/sh_projection.h"
#include "shared/sh_project_types.h"

namespace vkprt::sh {
namespace {

ShRgb projectLatLong(const Probe& probe, int bands) {
    LatLongTables t = makeLatLongTables(probe.width, probe.height, bands);
    const int terms = 2 * bands - 1;
    std::vector<glm::vec3> rowTerms(size_t(probe.height) * terms, glm::vec3(0.0f));
    for (uint32_t y = 0; y < probe.height; ++y) {
        std::vector<glm::dvec3> f(terms, glm::dvec3(0.0));
        for (uint32_t x = 0; x < probe.width; ++x) {
            glm::dvec3 l(probe.texel(x, y));
            for (int k = 0; k < terms; ++k) f[k] += l * double(t.columns[size_t(k) * probe.width + x]);
        }
        for (int k = 0; k < terms; ++k) rowTerms[size_t(y) * terms + k] = glm::vec3(f[k]);
    }
    return combineLatLongRows(t, rowTerms);
}

ShRgb projectAngular(const Probe& probe, int bands) {
    const int n = bands * bands;
    std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
    for (uint32_t py = 0; py < probe.height; ++py) {
        for (uint32_t px = 0; px < probe.width; ++px) {
            glm::dvec3 radiance(probe.texel(px, py));
            for (const TexelPoint& p : probeTexelQuadrature(probe, px, py)) {
                if (p.weight <= 0.0) continue;
                gpu::ShBasis y = gpu::shEvaluate(p.direction, bands);
                glm::dvec3 weighted = radiance * p.weight;
                for (int i = 0; i < n; ++i) sum[i] += weighted * double(y.v[i]);
            }
        }
    }
    ShRgb out(bands);
    for (int i = 0; i < n; ++i) out.c[i] = glm::vec3(sum[i]);
    return out;
}

} // namespace

ShRgb projectProbe(const Probe& probe, int bands) {
    PRT_ASSERT(bands >= 1 && bands <= SH_MAX_BANDS, "SH band count out of range");
    return probe.layout == ProbeLayout::LatLong ? projectLatLong(probe, bands) : projectAngular(probe, bands);
}

} // namespace vkprt::sh
