// src/core/file_io.h: reading whole files and writing files atomically (temporary file, fsync, rename),
// so that a crash or an error never leaves a half-written output behind.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"

namespace vkprt {

Result<std::vector<uint8_t>> readFileBytes(const std::string& path);

// Calls write(tmpPath) to produce the file under a temporary name in the same folder, then fsyncs it and
// renames it over `path`. If write fails (returns an Error) or throws, the temporary file is removed and
// `path` is left as it was. Creates missing parent folders.
Status writeFileAtomically(const std::string& path, const std::function<Status(const std::string& tmpPath)>& write);

// The same for bytes in memory.
Status writeBytesAtomically(const std::string& path, const void* data, size_t sizeBytes);

// Lower-case extension including the dot (".gltf"), or "" when there is none.
std::string fileExtension(const std::string& path);

} // namespace vkprt

namespace vkprt {
// This process's resident host memory in bytes (Linux: /proc/self/statm's resident pages), 0 where unknown.
uint64_t hostResidentBytes();
// The bytes this process's heap has handed out and not had back (glibc's mallinfo2: arena chunks in use plus
// mmapped blocks; under the sanitizers, their allocator's bytes in use), 0 where unknown. Unlike the resident
// size, it does not count freed memory the allocator keeps, so it tells a leak from retention.
uint64_t hostHeapBytes();
} // namespace vkprt
