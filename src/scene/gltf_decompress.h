// src/scene/gltf_decompress.h: compressed glTF geometry made plain before the loader reads it (gltf_load.cpp):
// KHR_draco_mesh_compression primitives with libdraco's decoder, EXT_meshopt_compression bufferViews with
// meshoptimizer's (the Debian 12 packages). What they decode to is data tinygltf could have read from the file.
#pragma once

#include <cstdint>
#include <vector>

#include "core/error.h"

namespace tinygltf {
class Model;
}

namespace vkprt {

// Two things tinygltf refuses in valid compressed files, made acceptable in the document's JSON before it
// parses it: EXT_meshopt_compression's fallback buffers may have no uri (no data: every view into them is
// compressed elsewhere), refused in a .gltf and read from the BIN chunk in a .glb; each gets a one-byte data URI.
// A KHR_draco_mesh_compression primitive's index accessor may have no bufferView; it gets the extension's. Other
// files, and documents that are not valid JSON (tinygltf reports those), come back as they were.
std::vector<uint8_t> prepareForTinygltf(std::vector<uint8_t> bytes, bool binary);

// Replaces each EXT_meshopt_compression bufferView by its decoded bytes (in a new buffer: the view then names
// it at offset 0), and each KHR_draco_mesh_compression primitive's indices and attributes by new accessors
// holding the decoded mesh (in each accessor's own component type). A malformed stream, a size that does not
// match, or a mode or filter the extension does not define is an Error in one line naming the bufferView or
// primitive.
Status decompressModel(tinygltf::Model& model);

} // namespace vkprt
