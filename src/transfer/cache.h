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
//       12      4  headerBytes (184 + S: where the coefficients start)
//       16      8  key (cacheKey of the scene and settings baked)
//       24      4  bands, samples, seed, flags (bit 0: the shown transfer was fp16; other bits 0)
//       40      4  vertexCount, objectCount, visibilityWords (= ceil(objectCount / 32)), reserved (0)
//       56      8  raysTraced
//       64      8  bakeSeconds (IEEE double)
//       72     48  writer: the vkprt that baked it (versionLine(), core/version.h), ASCII, zero-padded
//      120     64  device: what baked it (transfer::Result::device), ASCII or UTF-8, zero-padded; both text
//                  fields end in at least one zero byte and hold nothing but zeros after it
//      184      S  scene: the scene file it was baked from, as cacheScenePath() spells it, byte for byte (on
//                  Linux any byte but zero), no terminator; S = headerBytes - 184, 0 to kCacheMaxSceneBytes (0: not
//                  recorded). Informational (`vkprt cache list` and `clear`): loading never compares it
//      headerBytes coefficients: vertexCount * bands^2 IEEE binary16 values, [vertex * bands^2 + i]
//                  visibility: objectCount * visibilityWords uint32, as transfer::Result::visibility
//      end-8    8  checksum: FNV-1a 64 of every byte before it
//
// 50 bytes per vertex at 5 bands (the thesis's text files took 236). Estimates are bounded by 4 max|Y_i|, a
// few units, far inside fp16's range; rounding to fp16 changes a value by at most 2^-11 of it (2^-25 below
// 2^-14, where fp16 is subnormal). A file of an earlier format (1 to kCacheFormatVersion - 1) is stale, never
// read past its version; one of a later format is corrupt.
constexpr uint32_t kCacheFormatVersion = 4; // bump when the layout or the estimator changes (2: the Fibonacci
                                             // direction set; 3: the writer and device fields; 4: the scene path)
constexpr uint32_t kCacheFixedHeaderBytes = 184; // the header before the scene path
constexpr uint32_t kCacheWriterBytes = 48, kCacheDeviceBytes = 64;
constexpr uint32_t kCacheMaxSceneBytes = 4096; // PATH_MAX on Linux

// FNV-1a 64 (Fowler, Noll, Vo; offset basis 0xcbf29ce484222325, prime 0x100000001b3) over, in order:
// kCacheFormatVersion; the mesh count and per mesh the position, normal and index counts and their raw
// little-endian bytes; the object count and per object its mesh index and worldFromObject (16 floats, column
// major); when some object has a cut-out (alphaMode MASK), the count and words of bvh::buildAlphaMasks and its
// per-object records (what the rays' alpha test reads; nothing otherwise, so the keys of scenes without one are
// as before); bands, samples, seed and halfPrecision. Floats are hashed as their bit patterns, so the key is the
// same on every run and machine and changes when any value moves by one ulp (0.0 and -0.0 differ too).
uint64_t cacheKey(const Scene& scene, const Settings& settings);

// The scene file's path as the cache names and records it: absolute, with symbolic links, "." and ".."
// resolved as far as the path exists (std::filesystem::weakly_canonical) and lexically normalised past that,
// so that every spelling of one file is one string. "" for "".
std::string cacheScenePath(const std::string& scenePath);

// "<dir>/<stem>-<hash>.b<bands>.s<samples>.seed<seed>[.fp16]<variant>.prtcache", where <stem> is the scene file's stem
// (at most its first 64 bytes; "scene" when it has none) and <hash> the 16 lower-case hex digits of FNV-1a 64
// over the bytes of cacheScenePath(scenePath) (UTF-8 on Linux; no terminator). Two scene files never share a
// name (but for a 64-bit hash collision), whatever their file names, nor do two settings; a file's content key
// still decides whether it is that bake. E.g. scenes/sphere_cube.gltf, 64 samples:
// "sphere_cube-<16 hex>.b5.s64.seed1.prtcache". `variant` (loadVariant: ".scene1.weld60", "" for the defaults)
// names a scene loaded otherwise from the same file.
std::string cachePath(const std::string& dir, const std::string& scenePath, const Settings& settings,
                      const std::string& variant = "");

// Writes `result` (baked with `settings` from the scene file `scenePath`, recorded as cacheScenePath spells it;
// "" records none) atomically: temporary file, fsync, rename; creates missing folders. Fails, writing nothing,
// when the result is inconsistent with itself or `settings`, a coefficient is not finite or beyond fp16's range
// (such a file could never load), or the scene path is longer than kCacheMaxSceneBytes. The path is recorded
// byte for byte (control characters too: `cache list` shows them as '?', its --json escapes them).
Status saveCache(const std::string& path, uint64_t key, const Settings& settings, const Result& result,
                 const std::string& scenePath);

enum class CacheState {
    Loaded,  // `result` holds the cached bake
    Missing, // no file at the path
    Stale,   // a sound file of another scene, other settings or another vertex or object count, or a file of an
             // earlier format
    Corrupt, // anything else: unreadable, truncated, wrong magic, a later format, bad checksum, bad values
};

struct CacheLoad {
    CacheState state = CacheState::Missing;
    std::string message; // one line, path first, e.g. "<path>: corrupt cache (checksum mismatch); rebaking"
    Result result;       // when Loaded: coefficients as stored (fp16-rounded), device "cache", seconds = bake time
    std::string writer, device; // when Loaded: the header's writer and device (what baked it)
    std::string scene;          // when Loaded: the header's scene path ("" when none was recorded)
};

// Never throws and never trusts the file: every size is checked against the file's length before use.
CacheLoad loadCache(const std::string& path, uint64_t key, const Settings& expected, uint32_t expectedVertices,
                    uint32_t expectedObjects);

// The cache file of `scene` (loaded from `scenePath` as `variant` says) at `settings` in the folder `dir`, its
// key, and what loading it found: cachePath, cacheKey and loadCache together, as every command looks one up.
struct CacheLookup {
    std::string file;
    uint64_t key = 0;
    CacheLoad load;
};
CacheLookup lookUpCache(const std::string& dir, const Scene& scene, const std::string& scenePath,
                        const Settings& settings, const std::string& variant);

// What a file in a cache folder is, for `vkprt cache list` and `clear`.
enum class CacheFileKind {
    Sound,      // a cache of this format: every field of CacheFileInfo is set
    OldFormat,  // a vkprt cache of an earlier format (formatVersion): stale, never loaded
    Corrupt,    // starts with the magic, but is unsound (problem says why)
    Foreign,    // not a vkprt cache (no magic: problem says why); `cache clear` never deletes it
    Unreadable, // cannot be read (problem says why), so not known to be a cache; never deleted either
};

struct CacheFileInfo {
    CacheFileKind kind = CacheFileKind::Foreign;
    std::string problem;        // Corrupt, Foreign, Unreadable: why, e.g. "checksum mismatch"
    uint64_t sizeBytes = 0;
    uint32_t formatVersion = 0; // Sound, OldFormat
    std::string scene;          // Sound: the recorded scene path, "" when none was recorded
    Settings settings;          // Sound: bands, samples, seed, halfPrecision
    uint32_t vertexCount = 0, objectCount = 0;
    std::string writer, device; // Sound
    bool partial = false;       // a partial bake (inspectPartialBake), not a cache
    double doneFraction = 0.0;  // a sound partial bake: the share of its bake it holds
};

// Reads the file whole and checks it as loadCache does, without a scene to compare with. Never throws.
CacheFileInfo inspectCache(const std::string& path);

// ---- partial bakes: a stopped device bake's finished part, so that the next bake resumes it ----
// "<cache file>.partial" beside the cache file it will become (partialBakePath). `vkprt bake` and `render` with
// a cache write it when Ctrl-C stops a bake (the cache file itself stays as it was), resume from it when it is of
// the same scene and settings (the cache key, vertex and object counts, the pass's sizes), and remove it once
// the cache is written. Format, all integers little-endian, no padding:
//
//   offset  bytes  field
//        0      8  magic "VKPRTR\0\1"
//        8      4  formatVersion (kPartialFormatVersion)
//       12      4  sceneBytes S (0 to kCacheMaxSceneBytes)
//       16      8  key (cacheKey)
//       24     16  bands, samples, seed, flags (as the cache's)
//       40     16  vertexCount, objectCount, samplesPerDispatch, reserved (0)
//       56      8  nextItem (BakeState)
//       64      8  doneVertexSamples
//       72      8  seconds (IEEE double)
//       80     16  word counts: sums, outputs, visibility, counters
//       96      S  scene: as the cache's scene field (informational)
//     96+S         the words (uint32): sums, outputs, visibility, counters, in that order
//    end-8      8  checksum: FNV-1a 64 of every byte before it
// The estimates are kept as the device holds them (fp32 sums), so the resumed bake is the uninterrupted one bit
// for bit. A partial file of another scene or settings, or an unsound one, is reported and baked over.
constexpr uint32_t kPartialFormatVersion = 1;
constexpr uint32_t kPartialHeaderBytes = 96; // before the scene path
std::string partialBakePath(const std::string& cacheFile);

// What a resumable state must look like for the bake at hand (TransferPass's sizes).
struct BakeStateShape {
    uint64_t sumWords = 0, outputWords = 0, visibilityWords = 0, counterWords = 0;
    uint64_t jobCount = 0; // the bake's 64-vertex jobs (its items are sample ranges x jobs)
};

// Atomically (temporary file, fsync, rename). Fails, writing nothing, when `state` does not fit `shape`.
Status savePartialBake(const std::string& path, uint64_t key, const Settings& settings, uint32_t vertexCount,
                       uint32_t objectCount, const BakeStateShape& shape, const BakeState& state,
                       const std::string& scenePath);

struct PartialLoad {
    CacheState state = CacheState::Missing; // Loaded, Missing, Stale (another bake's), Corrupt
    std::string message;                    // one line, path first (Stale, Corrupt: what was wrong)
    BakeState bake;                         // when Loaded
    std::string scene;                      // when Loaded or inspected: the recorded scene path
};
// Never throws and never trusts the file: every size and place is checked before use.
PartialLoad loadPartialBake(const std::string& path, uint64_t key, const Settings& settings, uint32_t vertexCount,
                            uint32_t objectCount, const BakeStateShape& shape);

// For `vkprt cache list|clear`: a file named *.prtcache.partial, as inspectCache reads a cache file (partial set;
// kind Sound: settings, counts, scene and doneFraction set; Corrupt: it has the magic; or Foreign, Unreadable).
CacheFileInfo inspectPartialBake(const std::string& path);

} // namespace vkprt::transfer
