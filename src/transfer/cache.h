// src/transfer/cache.h: the bake cache: a finished transfer::Result saved next to its scene's key, so that
// an unchanged scene with unchanged settings loads in milliseconds instead of baking again. Deciding when to
// bake, and where the cache folder is, is the caller's business (the CLI and the viewer).
#pragma once

#include <cstdint>
#include <string>

#include "core/error.h"
#include "scene/scene.h"
#include "transfer/transfer.h"

namespace vkprt::transfer {

// File format, all integers little-endian, no padding:
//
//   offset  bytes  field
//        0      8  magic "VKPRTC\0\1"
//        8      4  formatVersion (kCacheFormatVersion)
//       12      4  headerBytes (184: where the coefficients start)
//       16      8  key (cacheKey of the scene and settings baked)
//       24      4  bands, samples, seed, flags (bit 0: the shown transfer was fp16; other bits 0)
//       40      4  vertexCount, objectCount, visibilityWords (= ceil(objectCount / 32)), reserved (0)
//       56      8  raysTraced
//       64      8  bakeSeconds (IEEE double)
//       72     48  writer: the vkprt that baked it (versionLine(), core/version.h), ASCII, zero-padded
//      120     64  device: what baked it (transfer::Result::device), ASCII or UTF-8, zero-padded; both text
//                  fields end in at least one zero byte and hold nothing but zeros after it
//      184         coefficients: vertexCount * bands^2 IEEE binary16 values, [vertex * bands^2 + i]
//                  visibility: objectCount * visibilityWords uint32, as transfer::Result::visibility
//      end-8    8  checksum: FNV-1a 64 of every byte before it
//
// 50 bytes per vertex at 5 bands (the thesis's text files took 236). Estimates are bounded by 4 max|Y_i|, a
// few units, far inside fp16's range; rounding to fp16 changes a value by at most 2^-11 of it (2^-25 below
// 2^-14, where fp16 is subnormal).
constexpr uint32_t kCacheFormatVersion = 3; // bump when the layout or the estimator changes (2: the
                                             // Fibonacci direction set; 3: the writer and device fields)
constexpr uint32_t kCacheHeaderBytes = 184;
constexpr uint32_t kCacheWriterBytes = 48, kCacheDeviceBytes = 64;

// FNV-1a 64 (Fowler, Noll, Vo; offset basis 0xcbf29ce484222325, prime 0x100000001b3) over, in order:
// kCacheFormatVersion; the mesh count and per mesh the position, normal and index counts and their raw
// little-endian bytes; the object count and per object its mesh index and worldFromObject (16 floats, column
// major); bands, samples, seed and halfPrecision. Floats are hashed as their bit patterns, so the key is the
// same on every run and machine and changes when any value moves by one ulp (0.0 and -0.0 differ too).
uint64_t cacheKey(const Scene& scene, const Settings& settings);

// "<dir>/<scene file stem>.b<bands>.s<samples>.seed<seed>[.fp16].prtcache".
std::string cachePath(const std::string& dir, const std::string& scenePath, const Settings& settings);

// Writes `result` (baked with `settings`) atomically: temporary file, fsync, rename; creates missing folders.
// Fails, writing nothing, when the result is inconsistent with itself or `settings`, or a coefficient is not
// finite or beyond fp16's range (such a file could never load).
Status saveCache(const std::string& path, uint64_t key, const Settings& settings, const Result& result);

enum class CacheState {
    Loaded,  // `result` holds the cached bake
    Missing, // no file at the path
    Stale,   // a sound file of another scene, other settings or another vertex or object count
    Corrupt, // anything else: unreadable, truncated, wrong magic or version, bad checksum, bad values
};

struct CacheLoad {
    CacheState state = CacheState::Missing;
    std::string message; // one line, path first, e.g. "<path>: corrupt cache (checksum mismatch); rebaking"
    Result result;       // when Loaded: coefficients as stored (fp16-rounded), device "cache", seconds = bake time
    std::string writer, device; // when Loaded: the header's writer and device (what baked it)
};

// Never throws and never trusts the file: every size is checked against the file's length before use.
CacheLoad loadCache(const std::string& path, uint64_t key, const Settings& expected, uint32_t expectedVertices,
                    uint32_t expectedObjects);

} // namespace vkprt::transfer
