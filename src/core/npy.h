// src/core/npy.h: float32 arrays as NumPy .npy files (format 1.0, C order, little-endian), so that bakes and
// intermediate buffers can be inspected with numpy.load. Writes are atomic (core/file_io.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"

namespace vkprt {

// Format (numpy.lib.format, version 1.0): "\x93NUMPY", bytes 1 and 0, a little-endian uint16 header length,
// then the header, a Python dict literal such as {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
// padded with spaces and ended by '\n' so that the data starts at a multiple of 64 bytes; then the values.
struct NpyArray {
    std::vector<uint64_t> shape; // empty for a 0-d array (one value)
    std::vector<float> data;     // C order: the last index varies fastest
};

// Writes prod(shape) floats from `data` (which may be null when that product is 0). Fails when the header
// would not fit version 1.0's 65535 bytes or the element count overflows.
Status writeNpyFloat32(const std::string& path, const float* data, std::vector<uint64_t> shape);

// Reads a version 1.0 or 2.0 file holding a C-order '<f4' array, checking the header and that the file holds
// exactly prod(shape) values. Errors are one line naming the file.
Result<NpyArray> readNpyFloat32(const std::string& path);

} // namespace vkprt
