// shaders/shared/sh_basis.h: the real spherical-harmonic basis, one definition for GLSL and C++.
// Convention (Sloan, "Stupid Spherical Harmonics (SH) Tricks", 2008; DirectXMath XMSH*): real, orthonormal
// over the unit sphere, bands l = 0..7 (n bands = n*n coefficients), flat index i = l*(l+1)+m, Condon-Shortley
// phase included, polar axis +z, phi measured from +x toward +y. Directions are in the scene's axes (glTF,
// +y up): the polar axis is the scene's +z, not its up axis. So Y00 = 1/(2 sqrt(pi)), Y1-1 = -c*y, Y10 = c*z,
// Y11 = -c*x with c = sqrt(3/(4 pi)).
// Evaluation: for each m, (x + i y)^m gives cos(m phi) sin^m(theta) and sin(m phi) sin^m(theta) without trig;
// the fully normalised associated Legendre polynomials (with sin^m factored out) follow the standard three-
// term recurrence in l, with the sqrt(2) of m != 0 folded into the diagonal start value. No pow, acos or sqrt
// per call, and no loops: the recurrence is written out entry by entry (macros below). tests/cpu/sh_test.cpp
// checks the tables below against their closed forms.
#ifndef PRT_SH_BASIS_H
#define PRT_SH_BASIS_H
#include "shared/prelude.h"

#define SH_MAX_BANDS 8
#define SH_MAX_COEFFS 64
#define SH_TRI(l, m) ((l) * ((l) + 1) / 2 + (m)) // index of (l, m >= 0) in the recurrence tables

PRT_NAMESPACE_BEGIN

// P~_m^m / P~_(m-1)^(m-1) = -sqrt((2m+1)/(2m)); for m = 1 it also carries the sqrt(2) of the real basis.
PRT_FLOATS(SH_DIAG, SH_MAX_BANDS)
    0.000000000f, -1.732050808f, -1.118033989f, -1.080123450f,
    -1.060660172f, -1.048808848f, -1.040833000f, -1.035098339f
PRT_END_FLOATS;
// P~_(m+1)^m = sqrt(2m+3) z P~_m^m
PRT_FLOATS(SH_SUB, SH_MAX_BANDS)
    1.732050808f, 2.236067977f, 2.645751311f, 3.000000000f,
    3.316624790f, 3.605551275f, 3.872983346f, 4.123105626f
PRT_END_FLOATS;
// P~_l^m = A (z P~_(l-1)^m - B P~_(l-2)^m), A = sqrt((4l^2-1)/(l^2-m^2)), B = sqrt(((l-1)^2-m^2)/(4(l-1)^2-1)),
// at SH_TRI(l, m) for l >= m + 2 (zero elsewhere).
PRT_FLOATS(SH_REC_A, 36)
    0.000000000f, 0.000000000f, 0.000000000f, 1.936491673f, 0.000000000f, 0.000000000f,
    1.972026594f, 2.091650066f, 0.000000000f, 0.000000000f, 1.984313483f, 2.049390153f,
    2.291287847f, 0.000000000f, 0.000000000f, 1.989974874f, 2.031009601f, 2.171240593f,
    2.487468593f, 0.000000000f, 0.000000000f, 1.993043457f, 2.021314989f, 2.113941816f,
    2.301368353f, 2.673948391f, 0.000000000f, 0.000000000f, 1.994891435f, 2.015564437f,
    2.081665999f, 2.207940217f, 2.430862174f, 2.850438563f, 0.000000000f, 0.000000000f
PRT_END_FLOATS;
PRT_FLOATS(SH_REC_B, 36)
    0.000000000f, 0.000000000f, 0.000000000f, 0.577350269f, 0.000000000f, 0.000000000f,
    0.516397779f, 0.447213595f, 0.000000000f, 0.000000000f, 0.507092553f, 0.478091444f,
    0.377964473f, 0.000000000f, 0.000000000f, 0.503952631f, 0.487950036f, 0.436435780f,
    0.333333333f, 0.000000000f, 0.000000000f, 0.502518908f, 0.492365964f, 0.460566186f,
    0.402015126f, 0.301511345f, 0.000000000f, 0.000000000f, 0.501745206f, 0.494727445f,
    0.473049917f, 0.434524095f, 0.373978796f, 0.277350098f, 0.000000000f, 0.000000000f
PRT_END_FLOATS;

struct ShBasis {
    float v[SH_MAX_COEFFS]; // v[l*(l+1)+m]; only the first bands*bands entries are written
};

// The whole evaluation as straight-line code: SH_BASIS_BODY(d, bands, EMIT) runs EMIT(i, value) for every
// basis function i < bands^2 at the unit direction d. Every index and branch is a literal, so compilers fold
// them: no local arrays (GPU compilers keep everything in registers) and no loops (lavapipe counts loop
// iterations against a budget, see compute/transfer_batch.comp). shEvaluate collects the values; shaders
// that only accumulate pass an EMIT that adds straight into their sums.
// One entry (l, m >= 0) of the recurrence and its +-m pair; p1, p2 hold P~_(l-1)^m and P~_(l-2)^m.
#define SH_ENTRY(l, m, EMIT)                                                                                  \
    if (shBands_ > (l)) {                                                                                   \
        float p = (l) == (m) ? shPmm_                                                                       \
                : (l) == (m) + 1 ? SH_SUB[m] * shD_.z * shPmm_                                             \
                : SH_REC_A[SH_TRI(l, m)] * (shD_.z * shP1_ - SH_REC_B[SH_TRI(l, m)] * shP2_);             \
        if ((m) == 0) {                                                                                     \
            EMIT((l) * ((l) + 1), p);                                                                       \
        } else {                                                                                            \
            EMIT((l) * ((l) + 1) + (m), p * shC_);                                                          \
            EMIT((l) * ((l) + 1) - (m), p * shS_);                                                          \
        }                                                                                                   \
        shP2_ = shP1_;                                                                                      \
        shP1_ = p;                                                                                          \
    }
// Starts order m: (c, s) = (x + i y)^m and pmm = P~_m^m; the entries l = m, m+1, ... follow.
#define SH_ORDER(m)                                                                                           \
    if (shBands_ > (m)) {                                                                                   \
        if ((m) > 0) {                                                                                      \
            shPmm_ *= SH_DIAG[m];                                                                           \
            float cNext = shD_.x * shC_ - shD_.y * shS_;                                                    \
            shS_ = shD_.x * shS_ + shD_.y * shC_;                                                           \
            shC_ = cNext;                                                                                   \
        }                                                                                                   \
        shP1_ = 0.0f;                                                                                       \
        shP2_ = 0.0f;                                                                                       \
    }
#define SH_BASIS_BODY(d, bands, EMIT)                                                                         \
    {                                                                                                       \
        vec3 shD_ = (d);                                                                                    \
        int shBands_ = (bands);                                                                             \
        float shC_ = 1.0f, shS_ = 0.0f; /* Re, Im of (x + i y)^m */                                        \
        float shPmm_ = 0.282094791773878f; /* 1 / sqrt(4 pi) */                                            \
        float shP1_ = 0.0f, shP2_ = 0.0f;                                                                   \
        SH_ORDER(0) SH_ENTRY(0, 0, EMIT) SH_ENTRY(1, 0, EMIT) SH_ENTRY(2, 0, EMIT) SH_ENTRY(3, 0, EMIT)      \
        SH_ENTRY(4, 0, EMIT) SH_ENTRY(5, 0, EMIT) SH_ENTRY(6, 0, EMIT) SH_ENTRY(7, 0, EMIT)                 \
        SH_ORDER(1) SH_ENTRY(1, 1, EMIT) SH_ENTRY(2, 1, EMIT) SH_ENTRY(3, 1, EMIT) SH_ENTRY(4, 1, EMIT)      \
        SH_ENTRY(5, 1, EMIT) SH_ENTRY(6, 1, EMIT) SH_ENTRY(7, 1, EMIT)                                      \
        SH_ORDER(2) SH_ENTRY(2, 2, EMIT) SH_ENTRY(3, 2, EMIT) SH_ENTRY(4, 2, EMIT) SH_ENTRY(5, 2, EMIT)      \
        SH_ENTRY(6, 2, EMIT) SH_ENTRY(7, 2, EMIT)                                                           \
        SH_ORDER(3) SH_ENTRY(3, 3, EMIT) SH_ENTRY(4, 3, EMIT) SH_ENTRY(5, 3, EMIT) SH_ENTRY(6, 3, EMIT)      \
        SH_ENTRY(7, 3, EMIT)                                                                                \
        SH_ORDER(4) SH_ENTRY(4, 4, EMIT) SH_ENTRY(5, 4, EMIT) SH_ENTRY(6, 4, EMIT) SH_ENTRY(7, 4, EMIT)      \
        SH_ORDER(5) SH_ENTRY(5, 5, EMIT) SH_ENTRY(6, 5, EMIT) SH_ENTRY(7, 5, EMIT)                           \
        SH_ORDER(6) SH_ENTRY(6, 6, EMIT) SH_ENTRY(7, 6, EMIT)                                                \
        SH_ORDER(7) SH_ENTRY(7, 7, EMIT)                                                                     \
    }

#define SH_STORE_BASIS(i, value) b.v[i] = (value);

// All basis functions of bands 0..bands-1 at the unit direction d (1 <= bands <= SH_MAX_BANDS).
PRT_FN ShBasis shEvaluate(vec3 d, int bands) {
    ShBasis b;
    SH_BASIS_BODY(d, bands, SH_STORE_BASIS)
    return b;
}

PRT_NAMESPACE_END
#endif
