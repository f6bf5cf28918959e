// src/scene/deform.h: closed-form deformations of a mesh's rest shape (bend, wave) for dynamic-geometry scenes.
// Which objects deform and when is the session's business (src/session/script.h describes the script events).
#pragma once

#include <string_view>

#include "core/error.h"
#include "scene/scene.h"

namespace vkprt {

// Both kinds move each rest vertex p = (x, y, z), in object space, along the object's local +y by an offset
// that depends on x alone; x and z stay as they are. With the rest positions' bounds giving
//     cx   = (minX + maxX) / 2,   hx = (maxX - minX) / 2   (the centre and half extent in x),
//     bend:  y' = y + amount * hx * ((x - cx) / hx)^2
//            (a parabola through the centre: the ends at minX and maxX rise by amount * hx),
//     wave:  y' = y + amount * hx * sin(2 pi * frequency * (x - minX) / (2 hx))
//            (frequency whole periods across the width, starting at zero at minX).
// Offsets scale with hx, so `amount` is a proportion of the half width and does not depend on the mesh's units.
// Negative amounts bend or wave the other way; frequency is used by wave only.
enum class DeformKind { Bend, Wave };

struct Deformation {
    DeformKind kind = DeformKind::Bend;
    float amount = 0.0f;
    float frequency = 1.0f;
};

// Writes the deformed copy of `rest` into `out` (which must be another Mesh; its storage is reused, so calling
// this every frame does not allocate): positions as above, indices and name copied, area-weighted normals
// recomputed (computeNormals) and bounds recomputed (computeBounds).
// When amount is 0, or hx is not positive (a mesh that is flat in x, or has no vertices), `out` becomes an
// exact copy of `rest`, the rest normals included: a deformation animated back to 0 restores the rest shape
// bit for bit. Recomputed normals can differ from a file's authored ones, so shading may change slightly
// between amount 0 and the smallest non-zero amount.
void applyDeformation(const Mesh& rest, const Deformation& d, Mesh& out);

// "bend" or "wave" ("sine" is accepted for wave). The error message names the accepted words; the caller
// prefixes where the word came from.
Result<DeformKind> parseDeformKind(std::string_view word);

// "bend" or "wave".
const char* deformKindName(DeformKind kind);

} // namespace vkprt
