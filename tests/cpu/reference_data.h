// tests/cpu/reference_data.h: the independent SH reference (tests/data/sh-reference.json, numpy/scipy), read
// into plain structs for tests/cpu/*_test.cpp. The file's convention is ours (shaders/shared/sh_basis.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

namespace vkprt::test {

struct ShReference {
    struct Rotation {
        glm::dmat3 matrix;      // glm column-major: matrix * v rotates v. The file lists rows, checked by
                                // ShRotation.ReferenceMatricesFollowTheStatedRule (the transpose fails it)
        std::vector<double> sh; // (bands^2)^2, row-major: sh[row * bands^2 + col]
    };

    int bands = 0;
    std::vector<glm::dvec3> directions;
    std::vector<std::vector<double>> values; // values[k][i] = Y_i(directions[k]), bands^2 each
    std::vector<Rotation> rotations;         // g(w) = f(R^-1 w) has coefficients sh * c (rotationRule)
    std::vector<std::pair<glm::dvec3, std::vector<double>>> unoccludedTransfer; // (normal, T_i)
    std::string rotationRule, unoccludedTransferRule, generatedBy;
};

// Reads PRT_SOURCE_DIR "/tests/data/sh-reference.json"; throws std::runtime_error naming the file and the
// line and column on a missing file, malformed JSON or a field of the wrong shape.
ShReference loadShReference();

} // namespace vkprt::test
