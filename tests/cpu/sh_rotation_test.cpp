// tests/cpu/sh_rotation_test.cpp: SH rotation (src/math/sh_rotation.h) against the independent numpy/scipy
// matrices in tests/data/sh-reference.json, against direct evaluation of the rotated function, its group
// properties, the sign of turns about +z, and the zxzxz fast path against the matrix.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "math/sh_rotation.h"
#include "reference_data.h"

using namespace vkprt;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr int kBands = sh::kMaxBands;
constexpr int kCoeffs = sh::coeffCount(kBands);

glm::dmat3 rotationAbout(glm::dvec3 axis, double angleRad) {
    return glm::mat3_cast(glm::angleAxis(angleRad, glm::normalize(axis)));
}
glm::dmat3 rotZ(double t) { return rotationAbout({0, 0, 1}, t); }
glm::dmat3 rotY(double t) { return rotationAbout({0, 1, 0}, t); }

glm::dmat3 randomRotation(std::mt19937& rng) {
    std::normal_distribution<double> n;
    return glm::mat3_cast(glm::normalize(glm::dquat(n(rng), n(rng), n(rng), n(rng))));
}

glm::vec3 randomDirection(std::mt19937& rng) {
    std::normal_distribution<float> n;
    return glm::normalize(glm::vec3(n(rng), n(rng), n(rng)));
}

std::vector<float> randomCoefficients(std::mt19937& rng, int count) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> c(count);
    for (float& x : c) x = u(rng);
    return c;
}

std::vector<glm::vec3> randomRgb(std::mt19937& rng, int count) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<glm::vec3> c(count);
    for (glm::vec3& x : c) x = glm::vec3(u(rng), u(rng), u(rng));
    return c;
}

// sum_i c_i Y_i(d), accumulated in double.
double evaluateSh(const float* c, int bands, glm::vec3 d) {
    float y[SH_MAX_COEFFS];
    sh::evaluate(d, bands, y);
    double sum = 0.0;
    for (int i = 0; i < bands * bands; ++i) sum += double(c[i]) * y[i];
    return sum;
}

double evaluateSh(const std::vector<double>& c, int bands, glm::vec3 d) {
    std::vector<float> f(c.begin(), c.end());
    return evaluateSh(f.data(), bands, d);
}

// Largest |A B - C| over flat entries, A, B, C given as at(row, col).
double productError(const sh::ShRotation& a, const sh::ShRotation& b, const sh::ShRotation& c) {
    const int n = sh::coeffCount(a.bands());
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            double sum = 0.0;
            for (int k = 0; k < n; ++k) sum += double(a.at(i, k)) * b.at(k, j);
            worst = std::max(worst, std::abs(sum - c.at(i, j)));
        }
    }
    return worst;
}

double maxDifference(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
    double worst = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        for (int k = 0; k < 3; ++k) worst = std::max(worst, double(std::abs(a[i][k] - b[i][k])));
    return worst;
}

// Rotations where ZYZ Euler angles degenerate or nearly do (beta near 0 or pi), plus plain ones.
std::vector<glm::dmat3> gimbalRotations() {
    std::vector<glm::dmat3> r = {glm::dmat3(1.0)};
    for (glm::dvec3 axis : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1), glm::dvec3(1, 1, 0),
                            glm::dvec3(0.3, -0.8, 0)}) {
        for (double t : {kPi, kPi - 1e-7, kPi - 1e-4, 1e-7, 1e-4, 1e-3, -1e-6, kPi / 2})
            r.push_back(rotationAbout(axis, t));
    }
    for (double t : {0.3, 1.0, 2.5, -2.0}) r.push_back(rotZ(t));
    for (double tiny : {0.0, 1e-8, 1e-6, 1e-4}) {
        r.push_back(rotZ(0.7) * rotY(tiny) * rotZ(-2.1));
        r.push_back(rotZ(-1.3) * rotY(kPi - tiny) * rotZ(0.4));
    }
    return r;
}

const test::ShReference& reference() {
    static const test::ShReference ref = test::loadShReference();
    return ref;
}
} // namespace

// Which reading of "matrix" the stated rule holds for, checked with the reference's own 64x64 matrix and our
// basis only (no rotation code of ours): rows, R[i][j] = matrix[i][j]; the transposed reading misses badly.
TEST(ShRotation, ReferenceMatricesFollowTheStatedRule) {
    const test::ShReference& ref = reference();
    ASSERT_EQ(ref.bands, kBands);
    ASSERT_EQ(ref.rotations.size(), 4u);
    EXPECT_NE(ref.rotationRule.find("f(R^-1 w)"), std::string::npos) << ref.rotationRule;
    std::mt19937 rng(11);
    for (const test::ShReference::Rotation& rot : ref.rotations) {
        std::vector<float> c = randomCoefficients(rng, kCoeffs);
        std::vector<double> g(kCoeffs, 0.0);
        for (int i = 0; i < kCoeffs; ++i)
            for (int j = 0; j < kCoeffs; ++j) g[i] += rot.sh[i * kCoeffs + j] * c[j];
        double worstRows = 0.0, worstTransposed = 0.0;
        for (int k = 0; k < 200; ++k) {
            glm::vec3 w = randomDirection(rng);
            double rotated = evaluateSh(g, kBands, w);
            glm::vec3 byRows(glm::transpose(rot.matrix) * glm::dvec3(w)); // R^-1 w, R[i][j] = matrix[i][j]
            glm::vec3 byColumns(rot.matrix * glm::dvec3(w));                // the same with R transposed
            worstRows = std::max(worstRows, std::abs(rotated - evaluateSh(c.data(), kBands, byRows)));
            worstTransposed = std::max(worstTransposed, std::abs(rotated - evaluateSh(c.data(), kBands, byColumns)));
        }
        EXPECT_LT(worstRows, 2e-5); // float basis evaluation; about 4e-6 seen
        EXPECT_GT(worstTransposed, 1.0);
    }
}

TEST(ShRotation, MatchesReferenceMatrices) {
    for (const test::ShReference::Rotation& rot : reference().rotations) {
        sh::ShRotation m = sh::ShRotation::fromMatrix(rot.matrix, kBands);
        sh::ShRotation mFloat = sh::ShRotation::fromMatrix(glm::mat3(rot.matrix), kBands);
        for (int i = 0; i < kCoeffs; ++i) {
            for (int j = 0; j < kCoeffs; ++j) {
                ASSERT_NEAR(m.at(i, j), rot.sh[i * kCoeffs + j], 1e-5) << i << "," << j;
                ASSERT_NEAR(mFloat.at(i, j), rot.sh[i * kCoeffs + j], 1e-5) << i << "," << j;
            }
        }
    }
}

TEST(ShRotation, FastPathMatchesReferenceMatrices) {
    for (const test::ShReference::Rotation& rot : reference().rotations) {
        for (int j = 0; j < kCoeffs; ++j) {
            std::vector<glm::vec3> in(kCoeffs, glm::vec3(0.0f)), out(kCoeffs);
            in[j] = glm::vec3(1.0f, 0.0f, -2.0f);
            sh::rotateRgb(glm::mat3(rot.matrix), kBands, in.data(), out.data());
            for (int i = 0; i < kCoeffs; ++i) {
                ASSERT_NEAR(out[i].x, rot.sh[i * kCoeffs + j], 1e-5) << i << "," << j;
                ASSERT_NEAR(out[i].y, 0.0f, 0.0f);
                ASSERT_NEAR(out[i].z, -2.0 * rot.sh[i * kCoeffs + j], 2e-5) << i << "," << j;
            }
        }
    }
}

// Pins the Condon-Shortley handling: with Y1-1 = -c y, Y10 = c z, Y11 = -c x, band 1 is R in the order
// (y, z, x) with the signs (-1, 1, -1) on rows and columns.
TEST(ShRotation, BandOneIsTheMatrixWithCondonShortleySigns) {
    std::mt19937 rng(5);
    const int axis[3] = {1, 2, 0};
    const double sign[3] = {-1, 1, -1};
    for (int k = 0; k < 10; ++k) {
        glm::dmat3 r = randomRotation(rng);
        sh::ShRotation m = sh::ShRotation::fromMatrix(r, 2);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) EXPECT_NEAR(m.at(1 + i, 1 + j), sign[i] * sign[j] * r[axis[j]][axis[i]], 1e-6);
    }
}

TEST(ShRotation, IdentityIsIdentityAndZeroOutsideBlocks) {
    sh::ShRotation m = sh::ShRotation::identity(kBands);
    EXPECT_EQ(m.bands(), kBands);
    for (int i = 0; i < kCoeffs; ++i)
        for (int j = 0; j < kCoeffs; ++j) EXPECT_NEAR(m.at(i, j), i == j ? 1.0f : 0.0f, 1e-7f) << i << "," << j;
    std::mt19937 rng(2);
    sh::ShRotation r = sh::ShRotation::fromMatrix(randomRotation(rng), kBands);
    for (int i = 0; i < kCoeffs; ++i) {
        const int li = int(std::sqrt(double(i)));
        for (int j = 0; j < kCoeffs; ++j) {
            if (int(std::sqrt(double(j))) != li) EXPECT_EQ(r.at(i, j), 0.0f) << i << "," << j;
        }
    }
}

TEST(ShRotation, IsOrthogonal) {
    std::mt19937 rng(7);
    for (int k = 0; k < 10; ++k) {
        glm::dmat3 r = randomRotation(rng);
        sh::ShRotation m = sh::ShRotation::fromMatrix(r, kBands);
        sh::ShRotation mt = sh::ShRotation::fromMatrix(glm::transpose(r), kBands);
        EXPECT_LT(productError(m, mt, sh::ShRotation::identity(kBands)), 1e-5); // M M^T = I, with M^T = M(R^T)
    }
}

TEST(ShRotation, ComposesLikeTheRotations) {
    std::mt19937 rng(8);
    for (int k = 0; k < 10; ++k) {
        glm::dmat3 a = randomRotation(rng), b = randomRotation(rng);
        EXPECT_LT(productError(sh::ShRotation::fromMatrix(a, kBands), sh::ShRotation::fromMatrix(b, kBands),
                               sh::ShRotation::fromMatrix(a * b, kBands)),
                  1e-5);
    }
}

TEST(ShRotation, InverseIsTranspose) {
    std::mt19937 rng(9);
    for (int k = 0; k < 10; ++k) {
        glm::dmat3 r = randomRotation(rng);
        sh::ShRotation m = sh::ShRotation::fromMatrix(r, kBands);
        sh::ShRotation inv = sh::ShRotation::fromMatrix(glm::transpose(r), kBands);
        for (int i = 0; i < kCoeffs; ++i)
            for (int j = 0; j < kCoeffs; ++j) ASSERT_NEAR(inv.at(i, j), m.at(j, i), 1e-6) << i << "," << j;
    }
}

// Turning Y11 = -c x by +90 degrees about z gives -c y = Y1-1: c'(l,-m) = sin(m t) c(l,m).
TEST(ShRotation, AboutZTurnsEachMPairBySinAndCosOfMT) {
    for (double t : {0.0, 0.4, kPi / 2, 2.9, -1.2}) {
        sh::ShRotation m = sh::ShRotation::fromMatrix(rotZ(t), kBands);
        for (int i = 0; i < kCoeffs; ++i) {
            for (int j = 0; j < kCoeffs; ++j) {
                const int l = int(std::sqrt(double(i)));
                const int mi = i - l * (l + 1), mj = j - l * (l + 1);
                double expected = 0.0;
                if (mj >= -l && mj <= l) {
                    const int am = std::abs(mi);
                    if (mi == mj) expected = std::cos(am * t);
                    else if (mi == -mj && mj > 0) expected = std::sin(am * t);  // row -m, column +m
                    else if (mi == -mj && mj < 0) expected = -std::sin(am * t); // row +m, column -m
                }
                ASSERT_NEAR(m.at(i, j), expected, 1e-6) << "t " << t << " row " << i << " col " << j;
            }
        }
    }
}

TEST(ShRotation, RotatedCoefficientsEvaluateAtTheInverseDirection) {
    std::mt19937 rng(10);
    for (int k = 0; k < 20; ++k) {
        glm::dmat3 r = randomRotation(rng);
        sh::ShRotation m = sh::ShRotation::fromMatrix(r, kBands);
        std::vector<float> c = randomCoefficients(rng, kCoeffs), g(kCoeffs);
        m.apply(c.data(), g.data());
        for (int s = 0; s < 50; ++s) {
            glm::vec3 w = randomDirection(rng);
            glm::vec3 back = glm::vec3(glm::transpose(r) * glm::dvec3(w));
            ASSERT_NEAR(evaluateSh(g.data(), kBands, w), evaluateSh(c.data(), kBands, back), 1e-5);
        }
    }
}

TEST(ShRotation, BandEnergyIsPreserved) {
    std::mt19937 rng(12);
    for (int k = 0; k < 20; ++k) {
        glm::mat3 r(randomRotation(rng));
        std::vector<glm::vec3> c = randomRgb(rng, kCoeffs), matrix(kCoeffs), fast(kCoeffs);
        sh::ShRotation::fromMatrix(r, kBands).applyRgb(c.data(), matrix.data());
        sh::rotateRgb(r, kBands, c.data(), fast.data());
        for (int l = 0; l < kBands; ++l) {
            glm::dvec3 before(0.0), afterMatrix(0.0), afterFast(0.0);
            for (int i = l * l; i < (l + 1) * (l + 1); ++i) {
                before += glm::dvec3(c[i] * c[i]);
                afterMatrix += glm::dvec3(matrix[i] * matrix[i]);
                afterFast += glm::dvec3(fast[i] * fast[i]);
            }
            for (int ch = 0; ch < 3; ++ch) {
                EXPECT_NEAR(afterMatrix[ch], before[ch], 1e-5 * (1 + before[ch])) << "band " << l;
                EXPECT_NEAR(afterFast[ch], before[ch], 1e-5 * (1 + before[ch])) << "band " << l;
            }
        }
    }
}

TEST(ShRotation, ApplyVariantsAgree) {
    std::mt19937 rng(13);
    glm::mat3 r(randomRotation(rng));
    sh::ShRotation m = sh::ShRotation::fromMatrix(r, kBands);
    std::vector<glm::vec3> c = randomRgb(rng, kCoeffs), rgb(kCoeffs);
    m.applyRgb(c.data(), rgb.data());
    for (int ch = 0; ch < 3; ++ch) {
        std::vector<float> one(kCoeffs), out(kCoeffs);
        for (int i = 0; i < kCoeffs; ++i) one[i] = c[i][ch];
        m.apply(one.data(), out.data());
        m.apply(one.data(), one.data()); // in place
        for (int i = 0; i < kCoeffs; ++i) {
            EXPECT_FLOAT_EQ(out[i], rgb[i][ch]);
            EXPECT_FLOAT_EQ(one[i], rgb[i][ch]);
        }
    }
    sh::ShRgb three(3); // fewer bands than the rotation: its leading blocks, same as a 3-band rotation
    for (int i = 0; i < 9; ++i) three.c[i] = c[i];
    sh::ShRgb rotated = m.apply(three);
    sh::ShRgb rotated3 = sh::ShRotation::fromMatrix(r, 3).apply(three);
    ASSERT_EQ(rotated.bands, 3);
    for (int i = 0; i < 9; ++i) {
        EXPECT_EQ(rotated.c[i], rgb[i]);
        EXPECT_EQ(rotated3.c[i], rgb[i]);
    }
    std::vector<glm::vec3> inPlace = c;
    sh::rotateRgb(r, kBands, inPlace.data(), inPlace.data());
    EXPECT_LT(maxDifference(inPlace, rgb), 1e-5);
}

TEST(ShRotation, FastPathMatchesMatrixForRandomRotations) {
    std::mt19937 rng(14);
    for (int bands = 1; bands <= kBands; ++bands) {
        for (int k = 0; k < 50; ++k) {
            glm::mat3 r(randomRotation(rng));
            std::vector<glm::vec3> c = randomRgb(rng, bands * bands), matrix(bands * bands), fast(bands * bands);
            sh::ShRotation::fromMatrix(r, bands).applyRgb(c.data(), matrix.data());
            sh::rotateRgb(r, bands, c.data(), fast.data());
            ASSERT_LT(maxDifference(fast, matrix), 1e-5) << "bands " << bands << " rotation " << k;
        }
    }
}

TEST(ShRotation, FastPathMatchesMatrixAtGimbalCases) {
    std::mt19937 rng(15);
    std::vector<glm::dmat3> rotations = gimbalRotations();
    for (size_t k = 0; k < rotations.size(); ++k) {
        glm::mat3 r(rotations[k]);
        std::vector<glm::vec3> c = randomRgb(rng, kCoeffs), matrix(kCoeffs), fast(kCoeffs);
        sh::ShRotation::fromMatrix(r, kBands).applyRgb(c.data(), matrix.data());
        sh::rotateRgb(r, kBands, c.data(), fast.data());
        EXPECT_LT(maxDifference(fast, matrix), 1e-5) << "gimbal case " << k;
    }
}

// 13 objects: one full batch of lanes and a partial one.
TEST(ShRotation, ManyMatchesOneAtATime) {
    std::mt19937 rng(16);
    std::vector<glm::mat3> rotations;
    for (int k = 0; k < 13; ++k) rotations.emplace_back(randomRotation(rng));
    rotations[3] = glm::mat3(1.0f);
    rotations[9] = glm::mat3(rotationAbout({1, 0, 0}, kPi));
    for (int bands : {1, 5, kBands}) {
        const int n = sh::coeffCount(bands);
        std::vector<glm::vec3> c = randomRgb(rng, n), many(rotations.size() * n), one(n), matrix(n);
        sh::rotateRgbMany(rotations, bands, c.data(), many.data());
        for (size_t k = 0; k < rotations.size(); ++k) {
            sh::rotateRgb(rotations[k], bands, c.data(), one.data());
            sh::ShRotation::fromMatrix(rotations[k], bands).applyRgb(c.data(), matrix.data());
            std::vector<glm::vec3> mine(many.begin() + k * n, many.begin() + (k + 1) * n);
            EXPECT_LT(maxDifference(mine, one), 1e-6) << "bands " << bands << " object " << k;
            EXPECT_LT(maxDifference(mine, matrix), 1e-5) << "bands " << bands << " object " << k;
        }
    }
}

TEST(ShRotationDeathTest, RefusesReflectionsAndScale) {
    glm::mat3 mirror(1.0f);
    mirror[2][2] = -1.0f;
    std::vector<glm::vec3> c(9), out(9);
    EXPECT_DEATH(sh::ShRotation::fromMatrix(mirror, 3), "reflection");
    EXPECT_DEATH(sh::rotateRgb(mirror, 3, c.data(), out.data()), "reflection");
    EXPECT_DEATH(sh::ShRotation::fromMatrix(glm::mat3(1.001f), 3), "orthonormal");
}

// A lighting drag composes a small turn onto the rotation every frame. In float, 50,000 of them drift past the
// 1e-4 from orthonormal that the SH rotation accepts (the soak's crash); through nearestRotation the product
// stays a rotation, within 1e-6 of orthonormal and of the exactly composed turn.
TEST(ShRotation, NearestRotationKeepsComposedTurnsARotation) {
    const glm::mat3 step(glm::rotate(glm::mat4(1.0f), 0.0137f, glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f))));
    auto offOrthonormal = [](const glm::mat3& r) {
        const glm::mat3 e = glm::transpose(r) * r - glm::mat3(1.0f);
        float worst = 0.0f;
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(e[c][k]));
        return worst;
    };
    glm::mat3 plain(1.0f), kept(1.0f);
    for (int i = 0; i < 50000; ++i) {
        plain = step * plain;
        kept = sh::nearestRotation(step * kept);
    }
    EXPECT_GT(offOrthonormal(plain), 1e-4f) << "the drift this guards against";
    EXPECT_LT(offOrthonormal(kept), 1e-6f);
    const glm::dmat3 exact(glm::rotate(glm::dmat4(1.0), 50000.0 * double(0.0137f),
                                       glm::normalize(glm::dvec3(glm::vec3(0.3f, 1.0f, -0.2f)))));
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(kept[c][k], exact[c][k], 2e-3) << c << k;
    // a mirror stays a mirror
    const glm::mat3 mirror(glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1));
    EXPECT_LT(glm::determinant(sh::nearestRotation(mirror)), 0.0f);
}
