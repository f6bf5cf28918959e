// src/scene/deform.cpp: bend and wave offsets along local +y (formulas in deform.h).
#include "scene/deform.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/check.h"
#include "core/json.h"

namespace vkprt {

void applyDeformation(const Mesh& rest, const Deformation& d, Mesh& out) {
    PRT_ASSERT(&rest != &out, "applyDeformation reads the rest shape while writing the output: pass another Mesh");
    float minX = std::numeric_limits<float>::max(), maxX = std::numeric_limits<float>::lowest();
    for (const glm::vec3& p : rest.positions) {
        minX = std::min(minX, p.x);
        maxX = std::max(maxX, p.x);
    }
    // Computed in double: cx and hx must not round differently from the formula's exact values near the ends.
    const double cx = 0.5 * (double(minX) + double(maxX)), hx = 0.5 * (double(maxX) - double(minX));
    if (d.amount == 0.0f || !(hx > 0.0) || !std::isfinite(hx)) {
        out = rest;
        return;
    }

    constexpr double kTwoPi = 6.283185307179586476925286766559;
    const double amount = d.amount, frequency = d.frequency;
    out.name = rest.name;
    out.indices = rest.indices;
    out.uvs = rest.uvs;
    out.colors = rest.colors;
    out.positions.resize(rest.positions.size());
    for (size_t i = 0; i < rest.positions.size(); ++i) {
        const glm::vec3 p = rest.positions[i];
        double offset = 0.0;
        if (d.kind == DeformKind::Bend) {
            const double u = (double(p.x) - cx) / hx; // -1 at minX, +1 at maxX
            offset = amount * hx * u * u;
        } else {
            offset = amount * hx * std::sin(kTwoPi * frequency * (double(p.x) - double(minX)) / (2.0 * hx));
        }
        out.positions[i] = glm::vec3(p.x, float(double(p.y) + offset), p.z);
    }
    computeNormals(out);
    computeBounds(out);
}

Result<DeformKind> parseDeformKind(std::string_view word) {
    if (word == "bend") return DeformKind::Bend;
    if (word == "wave" || word == "sine") return DeformKind::Wave;
    return Error{"unknown deformation " + json::quote(word.substr(0, 40)) + " (use bend or wave)"};
}

const char* deformKindName(DeformKind kind) { return kind == DeformKind::Bend ? "bend" : "wave"; }

} // namespace vkprt
