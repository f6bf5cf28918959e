// src/math/sh_rotation.cpp: SH rotation matrices by the Ivanic-Ruedenberg recurrence, and the zxzxz fast path
// built on two of them. Recurrence: J. Ivanic, K. Ruedenberg, J. Phys. Chem. 100 (1996) 6342, with the
// corrections of J. Phys. Chem. A 102 (1998) 9099. zxzxz: Kautz, Sloan, Snyder, "Fast, arbitrary BRDF shading
// for low-frequency lighting using spherical harmonics", EGRW 2002; Sloan, "Stupid SH Tricks", 2008.
#include "math/sh_rotation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>

#include "core/check.h"

namespace vkprt::sh {
namespace {

// Start of band l's (2l+1)^2 block: sum of (2k+1)^2 for k < l.
constexpr int blockOffset(int l) { return l * (2 * l - 1) * (2 * l + 1) / 3; }

} // namespace

glm::mat3 nearestRotation(const glm::mat3& m) {
    const glm::dmat3 d(m);
    const glm::dvec3 x = glm::normalize(d[0]);
    const glm::dvec3 y = glm::normalize(d[1] - glm::dot(d[1], x) * x);
    glm::dvec3 z = glm::cross(x, y);
    if (glm::dot(z, d[2]) < 0.0) z = -z;
    return glm::mat3(glm::dmat3(x, y, z));
}

namespace {
void checkBands(int bands) { PRT_ASSERT(bands >= 1 && bands <= kMaxBands, "SH rotation: band count out of range"); }

void checkRotation(const glm::dmat3& r) {
    const glm::dvec3 c0 = r[0], c1 = r[1], c2 = r[2];
    const double worst = std::max({std::abs(glm::dot(c0, c0) - 1.0), std::abs(glm::dot(c1, c1) - 1.0),
                                   std::abs(glm::dot(c2, c2) - 1.0), std::abs(glm::dot(c0, c1)),
                                   std::abs(glm::dot(c0, c2)), std::abs(glm::dot(c1, c2))}); // r^T r - I
    PRT_ASSERT(worst <= 1e-4, "SH rotation: matrix is not orthonormal (scale or shear left in it?)");
    // Orthonormal to 1e-4 leaves det within 2e-4 of +1 or -1; its sign tells a rotation from a reflection.
    PRT_ASSERT(glm::dot(c0, glm::cross(c1, c2)) > 0.0, "SH rotation: det -1 is a reflection, not a rotation");
}

// One band l >= 2 of the Ivanic-Ruedenberg recurrence, in THEIR convention: real SH without the Condon-Shortley
// phase, band 1 proportional to (y, z, x). Indices are centred: m, n in -l..l. Names follow the paper: entry
// (m, n) of band l is u U + v V + w W, with U, V, W built from the functions P of band 1 and band l-1.
struct IrBand {
    const double* r1;   // band 1, 3x3 row-major
    const double* prev; // band l-1, (2l-1)^2 row-major
    int l;

    double r(int i, int j) const { return r1[(i + 1) * 3 + (j + 1)]; }
    double below(int a, int b) const { return prev[(a + l - 1) * (2 * l - 1) + (b + l - 1)]; }

    double p(int i, int a, int b) const {
        if (b == l) return r(i, 1) * below(a, l - 1) - r(i, -1) * below(a, 1 - l);
        if (b == -l) return r(i, 1) * below(a, 1 - l) + r(i, -1) * below(a, l - 1);
        return r(i, 0) * below(a, b);
    }
    // For m < 0, sqrt(1 + delta(m,-1)) goes with the P^-1 term and (1 - delta(m,-1)) with P^1, mirroring m > 0.
    // Printed versions differ here; ShRotation.MatchesReferenceMatrices and direct evaluation settle it.
    double bigV(int m, int n) const {
        if (m == 0) return p(1, 1, n) + p(-1, -1, n);
        if (m == 1) return std::sqrt(2.0) * p(1, 0, n);
        if (m > 1) return p(1, m - 1, n) - p(-1, 1 - m, n);
        if (m == -1) return std::sqrt(2.0) * p(-1, 0, n);
        return p(1, m + 1, n) + p(-1, -m - 1, n);
    }
    double bigW(int m, int n) const {
        if (m > 0) return p(1, m + 1, n) + p(-1, -m - 1, n);
        return p(1, m - 1, n) - p(-1, 1 - m, n); // m < 0; w = 0 at m = 0
    }
    double entry(int m, int n) const {
        const int am = std::abs(m);
        const double d = m == 0 ? 1.0 : 0.0;
        const double denom = std::abs(n) == l ? 2.0 * l * (2.0 * l - 1.0) : double(l + n) * double(l - n);
        const double u = std::sqrt(double(l + m) * double(l - m) / denom);
        const double v = 0.5 * std::sqrt((1.0 + d) * double(l + am - 1) * double(l + am) / denom) * (1.0 - 2.0 * d);
        const double w = m != 0 && am + 1 < l ? -0.5 * std::sqrt(double(l - am - 1) * double(l - am) / denom) : 0.0;
        double sum = 0.0;
        if (u != 0.0) sum += u * p(0, m, n);
        if (v != 0.0) sum += v * bigV(m, n);
        if (w != 0.0) sum += w * bigW(m, n);
        return sum;
    }
};

// All blocks of bands 0..bands-1 in OUR convention, in double.
// Convention: ours Y(l,m) = (-1)^m Y_IR(l,m) (the Condon-Shortley phase of P_l^|m|; the same sign for +m and
// -m, none for m = 0). With D = diag((-1)^m), ours M = D M_IR D, i.e. entry (m, n) gets (-1)^(m+n). The
// recurrence runs entirely in IR's convention and the signs are applied once at the end.
std::vector<double> rotationBlocks(const glm::dmat3& r, int bands) {
    std::vector<double> blocks(blockOffset(bands), 0.0);
    blocks[0] = 1.0;
    if (bands == 1) return blocks;
    // f(w) = a.w rotates to (R a).w, so band 1 is R itself with rows and columns in basis order y, z, x.
    // glm is column-major: R(row, col) = r[col][row].
    constexpr int axis[3] = {1, 2, 0};
    double* band1 = &blocks[blockOffset(1)];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) band1[i * 3 + j] = r[axis[j]][axis[i]];
    for (int l = 2; l < bands; ++l) {
        IrBand band{band1, &blocks[blockOffset(l - 1)], l};
        double* out = &blocks[blockOffset(l)];
        for (int m = -l; m <= l; ++m)
            for (int n = -l; n <= l; ++n) out[(m + l) * (2 * l + 1) + (n + l)] = band.entry(m, n);
    }
    for (int l = 1; l < bands; ++l) {
        double* out = &blocks[blockOffset(l)];
        for (int m = -l; m <= l; ++m)
            for (int n = -l; n <= l; ++n)
                if ((m + n) % 2 != 0) out[(m + l) * (2 * l + 1) + (n + l)] *= -1.0;
    }
    return blocks;
}

} // namespace

ShRotation ShRotation::identity(int bands) { return fromMatrix(glm::dmat3(1.0), bands); }

ShRotation ShRotation::fromMatrix(const glm::mat3& r, int bands) { return fromMatrix(glm::dmat3(r), bands); }

ShRotation ShRotation::fromMatrix(const glm::dmat3& r, int bands) {
    checkBands(bands);
    checkRotation(r);
    std::vector<double> blocks = rotationBlocks(r, bands);
    ShRotation out;
    out.bands_ = bands;
    out.blocks_.assign(blocks.begin(), blocks.end());
    return out;
}

float ShRotation::at(int row, int col) const {
    const int n = bands_ * bands_;
    PRT_ASSERT(row >= 0 && row < n && col >= 0 && col < n, "SH rotation: index out of range");
    int l = 0; // row lies in band l: l^2 <= row < (l+1)^2
    while ((l + 1) * (l + 1) <= row) ++l;
    if (col < l * l || col >= (l + 1) * (l + 1)) return 0.0f;
    return blocks_[blockOffset(l) + (row - l * l) * (2 * l + 1) + (col - l * l)];
}

void ShRotation::apply(const float* in, float* out) const {
    for (int l = 0; l < bands_; ++l) {
        const int size = 2 * l + 1;
        const float* block = &blocks_[blockOffset(l)];
        float band[2 * kMaxBands - 1];
        std::copy(in + l * l, in + l * l + size, band); // allows in == out
        for (int i = 0; i < size; ++i) {
            float sum = 0.0f;
            for (int j = 0; j < size; ++j) sum += block[i * size + j] * band[j];
            out[l * l + i] = sum;
        }
    }
}

void ShRotation::applyRgb(const glm::vec3* in, glm::vec3* out) const { applyRgbBands(in, out, bands_); }

void ShRotation::applyRgbBands(const glm::vec3* in, glm::vec3* out, int bands) const {
    for (int l = 0; l < bands; ++l) {
        const int size = 2 * l + 1;
        const float* block = &blocks_[blockOffset(l)];
        glm::vec3 band[2 * kMaxBands - 1];
        std::copy(in + l * l, in + l * l + size, band);
        for (int i = 0; i < size; ++i) {
            glm::vec3 sum(0.0f);
            for (int j = 0; j < size; ++j) sum += block[i * size + j] * band[j];
            out[l * l + i] = sum;
        }
    }
}

ShRgb ShRotation::apply(const ShRgb& in) const {
    PRT_ASSERT(in.bands <= bands_, "SH rotation: built for fewer bands than the coefficients have");
    ShRgb out(in.bands);
    applyRgbBands(in.c.data(), out.c.data(), in.bands); // block diagonal: the first in.bands blocks suffice
    return out;
}

// ---- fast path ---------------------------------------------------------------------------------------------
// Work is done on kLanes objects at once, laid out [coefficient][channel][lane], so that every step is a loop
// over 3 * kLanes contiguous floats that the compiler vectorises; rotateRgb is the same code with one lane.

namespace {

// A fixed rotation as compressed sparse rows over all kMaxBands bands (flat indices).
struct SparseRows {
    std::array<std::uint16_t, SH_MAX_COEFFS + 1> rowStart{};
    std::vector<std::uint8_t> col;
    std::vector<float> value;
};

// Reflection parities of Y(l,m) (m >= 0: cos(m phi) type, m < 0: sin(|m| phi) type): under y -> -y
// (phi -> -phi) and under z -> -z (P_l^|m| has parity (-1)^(l+|m|)).
int parityY(int m) { return m >= 0 ? 1 : -1; }
int parityZ(int l, int m) { return (l + m) % 2 == 0 ? 1 : -1; }

// Rx(+-90) swaps the y and z reflections (Rx S_z Rx^-1 = S_y and back), so entry (i, j) can be non-zero only
// where parityY(i) = parityZ(j) and parityZ(i) = parityY(j): l^2 + l + 1 of band l's (2l+1)^2 entries,
// 45 in all for 5 bands, 176 for 8. The build checks that everything else is zero, then drops it.
SparseRows sparseXRows(double sign) {
    const glm::dmat3 rx(1, 0, 0, 0, 0, sign, 0, -sign, 0); // Rx(sign * 90 degrees): y -> sign z, z -> -sign y
    const std::vector<double> blocks = rotationBlocks(rx, kMaxBands);
    SparseRows rows;
    for (int l = 0; l < kMaxBands; ++l) {
        for (int m = -l; m <= l; ++m) {
            for (int n = -l; n <= l; ++n) {
                double v = blocks[blockOffset(l) + (m + l) * (2 * l + 1) + (n + l)];
                bool allowed = parityY(m) == parityZ(l, n) && parityZ(l, m) == parityY(n);
                PRT_ASSERT(allowed || std::abs(v) < 1e-12, "SH rotation: x(90) block breaks its zero pattern");
                if (!allowed) continue;
                rows.col.push_back(std::uint8_t(index(l, n)));
                rows.value.push_back(float(v));
            }
            rows.rowStart[index(l, m) + 1] = std::uint16_t(rows.col.size());
        }
    }
    return rows;
}

struct XBlocks {
    SparseRows plus = sparseXRows(1.0);   // M(Rx(+90))
    SparseRows minus = sparseXRows(-1.0); // M(Rx(-90)) = M(Rx(+90))^T
};

const XBlocks& xBlocks() {
    static const XBlocks blocks; // built once; C++ makes this initialisation thread-safe
    return blocks;
}

template <int kLanes>
using Coeffs = float[SH_MAX_COEFFS][3][kLanes];

// cos(m t) and sin(m t), m = 0..kMaxBands-1, per lane, for each of the three z turns.
template <int kLanes>
struct Turns {
    float cos[3][kMaxBands][kLanes];
    float sin[3][kMaxBands][kLanes];
};
enum TurnAxis { kAlpha, kBeta, kGamma };

// ZYZ angles r = Rz(alpha) Ry(beta) Rz(gamma), read off r's quaternion without trig:
// q = (w, x, y, z) = (cos(b/2) cos(s), -sin(b/2) sin(d), sin(b/2) cos(d), cos(b/2) sin(s)) with
// s = (alpha + gamma)/2, d = (alpha - gamma)/2. Near beta = 0 d is ill-defined but weighs only sin(b/2) in r,
// near beta = pi likewise s; taking 0 for a phase whose weight is below 1e-12 moves r by at most 1e-12.
template <int kLanes>
void setTurns(const glm::mat3& r, int bands, int lane, Turns<kLanes>& t) {
    const glm::dmat3 rd(r);
    checkRotation(rd);
    const glm::dquat q = glm::quat_cast(rd); // unit to within what checkRotation lets through
    const double cc = q.w * q.w + q.z * q.z, ss = q.x * q.x + q.y * q.y;
    const double cosHalf = std::sqrt(cc), sinHalf = std::sqrt(ss);
    using Complex = std::complex<double>;
    const Complex sum = cosHalf > 1e-12 ? Complex(q.w, q.z) * (1.0 / cosHalf) : 1.0;  // e^{is}
    const Complex diff = sinHalf > 1e-12 ? Complex(q.y, -q.x) * (1.0 / sinHalf) : 1.0; // e^{id}
    const Complex unit[3] = {sum * diff, Complex(cc - ss, 2.0 * cosHalf * sinHalf) * (1.0 / (cc + ss)),
                             sum * std::conj(diff)}; // e^{i alpha}, e^{i beta}, e^{i gamma}
    for (int axis = 0; axis < 3; ++axis) {
        std::complex<double> p = 1.0;
        for (int m = 0; m < bands; ++m, p *= unit[axis]) {
            t.cos[axis][m][lane] = float(p.real());
            t.sin[axis][m][lane] = float(p.imag());
        }
    }
}

template <int kLanes>
void setIdentityTurns(int bands, int lane, Turns<kLanes>& t) {
    for (int axis = 0; axis < 3; ++axis) {
        for (int m = 0; m < bands; ++m) {
            t.cos[axis][m][lane] = 1.0f;
            t.sin[axis][m][lane] = 0.0f;
        }
    }
}

// In place, about +z, by the rule in sh_rotation.h.
template <int kLanes>
void turnZ(const Turns<kLanes>& t, TurnAxis axis, int bands, Coeffs<kLanes>& c) {
    for (int l = 1; l < bands; ++l) {
        const int centre = l * (l + 1);
        for (int m = 1; m <= l; ++m) {
            const float* cs = t.cos[axis][m];
            const float* sn = t.sin[axis][m];
            for (int ch = 0; ch < 3; ++ch) {
                float* a = c[centre + m][ch];
                float* b = c[centre - m][ch];
                for (int k = 0; k < kLanes; ++k) {
                    const float x = a[k], y = b[k];
                    a[k] = cs[k] * x - sn[k] * y;
                    b[k] = sn[k] * x + cs[k] * y;
                }
            }
        }
    }
}

template <int kLanes>
void applySparse(const SparseRows& x, int count, const Coeffs<kLanes>& in, Coeffs<kLanes>& out) {
    for (int i = 0; i < count; ++i) {
        float sum[3][kLanes] = {};
        for (int e = x.rowStart[i]; e < x.rowStart[i + 1]; ++e) {
            const float v = x.value[e];
            const auto& src = in[x.col[e]];
            for (int ch = 0; ch < 3; ++ch)
                for (int k = 0; k < kLanes; ++k) sum[ch][k] += v * src[ch][k];
        }
        for (int ch = 0; ch < 3; ++ch)
            for (int k = 0; k < kLanes; ++k) out[i][ch][k] = sum[ch][k];
    }
}

// out + k * outStride = M(r[k]) (in + k * inStride) for k < count <= kLanes; inStride 0 shares one input.
template <int kLanes>
void rotateLanes(const glm::mat3* r, int count, int bands, const glm::vec3* in, size_t inStride, glm::vec3* out,
                 size_t outStride) {
    const XBlocks& x = xBlocks();
    const int n = bands * bands;
    Turns<kLanes> turns;
    alignas(32) Coeffs<kLanes> a, b;
    for (int k = 0; k < kLanes; ++k) {
        if (k < count) setTurns(r[k], bands, k, turns);
        else setIdentityTurns(bands, k, turns);
    }
    for (int i = 0; i < n; ++i)
        for (int ch = 0; ch < 3; ++ch)
            for (int k = 0; k < kLanes; ++k) a[i][ch][k] = in[(k < count ? k : 0) * inStride + i][ch];
    turnZ(turns, kGamma, bands, a);
    applySparse(x.plus, n, a, b);
    turnZ(turns, kBeta, bands, b);
    applySparse(x.minus, n, b, a);
    turnZ(turns, kAlpha, bands, a);
    for (int k = 0; k < count; ++k)
        for (int i = 0; i < n; ++i) out[k * outStride + i] = glm::vec3(a[i][0][k], a[i][1][k], a[i][2][k]);
}

constexpr int kBatchLanes = 8; // two SSE or one AVX register per channel and coefficient

} // namespace

void rotateRgb(const glm::mat3& r, int bands, const glm::vec3* in, glm::vec3* out) {
    checkBands(bands);
    rotateLanes<1>(&r, 1, bands, in, 0, out, 0);
}

void rotateRgbMany(std::span<const glm::mat3> rotations, int bands, const glm::vec3* in, glm::vec3* out) {
    checkBands(bands);
    const size_t n = size_t(bands) * bands;
    for (size_t first = 0; first < rotations.size(); first += kBatchLanes) {
        const int count = int(std::min<size_t>(kBatchLanes, rotations.size() - first));
        rotateLanes<kBatchLanes>(rotations.data() + first, count, bands, in, 0, out + first * n, n);
    }
}

} // namespace vkprt::sh
