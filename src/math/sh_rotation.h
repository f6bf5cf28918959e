// src/math/sh_rotation.h: rotation of SH coefficients. ShRotation is the exact block-diagonal matrix (Ivanic-
// Ruedenberg recurrence); rotateRgb is the per-frame fast path (zxzxz) that gives the same result without
// building it. The basis and its convention are in shaders/shared/sh_basis.h.
// Rule (also that of tests/data/sh-reference.json): for f(w) = sum c_i Y_i(w), the rotated function
// g(w) = f(R^-1 w) has coefficients M(R) c. So M(AB) = M(A) M(B) and M(R^T) = M(R)^T, and about +z by angle t
// each pair turns as c'(l,m) = cos(mt) c(l,m) - sin(mt) c(l,-m), c'(l,-m) = sin(mt) c(l,m) + cos(mt) c(l,-m).
// World lighting L_world seen from an object is L_object(w) = L_world(worldFromObject w): pass objectFromWorld.
//
// Rotations only: r must be orthonormal to 1e-4 per entry of r^T r - I, with det +1 (PRT_ASSERT). Scale or shear
// left in an instance transform must be taken out first. A reflection Q (det -1) is not a rotation: for it use
// M(Q) = diag((-1)^l) M(-Q), since w -> -w multiplies band l by (-1)^l.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "math/sh.h"

namespace vkprt::sh {

// M(R) for bands 0..bands-1, one (2l+1)^2 block per band. Computed in double, stored in float: every user
// holds float coefficients, float entries are within 6e-8 of the double ones, and half the size keeps all
// 680 entries of 8 bands in 2.7 KB.
class ShRotation {
public:
    ShRotation() = default; // zero bands; rotates nothing
    static ShRotation identity(int bands);
    static ShRotation fromMatrix(const glm::mat3& r, int bands);  // r as glm stores it: r * v rotates v
    static ShRotation fromMatrix(const glm::dmat3& r, int bands); // the same, for exact reference input

    int bands() const { return bands_; }
    float at(int row, int col) const; // flat indices l*(l+1)+m; 0 outside the diagonal blocks

    // out = M in over bands()^2 coefficients. `in` may equal `out`; other overlaps are not allowed.
    void apply(const float* in, float* out) const;
    void applyRgb(const glm::vec3* in, glm::vec3* out) const;
    ShRgb apply(const ShRgb& in) const; // rotates in.bands bands; needs in.bands <= bands()

private:
    void applyRgbBands(const glm::vec3* in, glm::vec3* out, int bands) const;

    int bands_ = 0;
    std::vector<float> blocks_; // band l's block, row-major, starting at l(2l-1)(2l+1)/3
};

// The rotation nearest `m`, a rotation that rounding has moved off orthonormal (Gram-Schmidt on its columns, in
// double; a mirror's sign is kept). What composes turns frame after frame (a lighting drag) passes through it:
// 20,000 float products drifted past the 1e-4 the rotations here accept (the soak found it).
glm::mat3 nearestRotation(const glm::mat3& m);

// The fast path: out = M(r) in for one RGB function of `bands` bands (1..8), as ZYZ Euler angles and
// M(r) = Z(alpha) X(-90) Z(beta) X(+90) Z(gamma): z turns cost O(l) per band, the two fixed x blocks are
// precomputed and three quarters zero. No trig per call; the angles come from r's quaternion, so beta near 0
// or pi loses no accuracy. `in` may equal `out`. Agrees with ShRotation to float rounding.
void rotateRgb(const glm::mat3& r, int bands, const glm::vec3* in, glm::vec3* out);

// The same function seen by many objects: out[k * bands^2 + i] = (M(rotations[k]) in)[i]. Works on 8 objects
// at a time and is about twice as fast per object as rotateRgb; this is the one for the per-frame lighting.
void rotateRgbMany(std::span<const glm::mat3> rotations, int bands, const glm::vec3* in, glm::vec3* out);

} // namespace vkprt::sh
