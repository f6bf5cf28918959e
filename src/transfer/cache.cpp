// src/transfer/cache.cpp: the bake cache's key, file names, writer, loader and inspection (format in cache.h). The
// loader treats the file as hostile: it checks the length, the header fields and the checksum before it reads a
// value; inspectCache checks a file the same way without a bake to compare it with.
#include "transfer/cache.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>

#include <glm/gtc/packing.hpp>

#include "bvh/bvh.h"
#include "core/check.h"
#include "core/file_io.h"
#include "core/version.h"
#include "shared/sh_basis.h"
#include "shared/transfer_types.h"

namespace vkprt::transfer {

namespace {

constexpr uint8_t kMagic[8] = {'V', 'K', 'P', 'R', 'T', 'C', 0, 1};
constexpr uint32_t kFlagHalf = 1u;   // the shown transfer was fp16 (Settings::halfPrecision)
constexpr size_t kChecksumBytes = 8;
constexpr float kHalfMax = 65504.0f; // the largest finite fp16

// FNV-1a 64, fed integers and floats byte by byte in little-endian order whatever the host's order.
struct Fnv1a64 {
    uint64_t h = 0xcbf29ce484222325ull;

    void byte(uint8_t b) { h = (h ^ b) * 0x100000001b3ull; }
    void bytes(const uint8_t* p, size_t n) {
        for (size_t i = 0; i < n; ++i) byte(p[i]);
    }
    void u32(uint32_t v) {
        for (int i = 0; i < 4; ++i) byte(uint8_t(v >> (8 * i)));
    }
    void u64(uint64_t v) {
        for (int i = 0; i < 8; ++i) byte(uint8_t(v >> (8 * i)));
    }
    void f32(float f) { u32(std::bit_cast<uint32_t>(f)); }
};

struct ByteWriter {
    std::vector<uint8_t> out;

    void u16(uint16_t v) { out.insert(out.end(), {uint8_t(v), uint8_t(v >> 8)}); }
    void u32(uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    }
    void u64(uint64_t v) {
        for (int i = 0; i < 8; ++i) out.push_back(uint8_t(v >> (8 * i)));
    }
};

uint16_t le16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }
uint32_t le32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t le64(const uint8_t* p) { return uint64_t(le32(p)) | uint64_t(le32(p + 4)) << 32; }

struct Header {
    uint32_t formatVersion, headerBytes;
    uint64_t key;
    uint32_t bands, samples, seed, flags;
    uint32_t vertexCount, objectCount, visibilityWords, reserved;
    uint64_t raysTraced;
    double bakeSeconds;
    const uint8_t* writer; // kCacheWriterBytes
    const uint8_t* device; // kCacheDeviceBytes
};

Header readHeader(const uint8_t* p) {
    return Header{le32(p + 8),  le32(p + 12), le64(p + 16), le32(p + 24), le32(p + 28), le32(p + 32),
                  le32(p + 36), le32(p + 40), le32(p + 44), le32(p + 48), le32(p + 52), le64(p + 56),
                  std::bit_cast<double>(le64(p + 64)), p + 72, p + 72 + kCacheWriterBytes};
}

// The scene path of a header whose headerBytes examine() has checked.
std::string sceneField(const uint8_t* p, const Header& h) {
    const uint32_t sceneBytes = h.headerBytes - kCacheFixedHeaderBytes;
    return std::string(reinterpret_cast<const char*>(p + kCacheFixedHeaderBytes), sceneBytes);
}

// A zero-padded text field: its text, or an Error when it has no terminating zero, a control byte, or anything
// but zeros after the text.
vkprt::Result<std::string> textField(const uint8_t* p, uint32_t bytes) {
    uint32_t n = 0;
    while (n < bytes && p[n] != 0) {
        if (p[n] < 0x20 || p[n] == 0x7f) return Error{"a control character"};
        ++n;
    }
    if (n == bytes) return Error{"no terminating zero"};
    for (uint32_t i = n; i < bytes; ++i)
        if (p[i] != 0) return Error{"bytes after the terminating zero"};
    return std::string(reinterpret_cast<const char*>(p), n);
}

// `text` in a zero-padded field of `bytes`, cut to leave the terminating zero (at a character boundary of UTF-8).
void putText(std::vector<uint8_t>& out, const std::string& text, uint32_t bytes) {
    size_t n = std::min<size_t>(text.size(), bytes - 1);
    while (n > 0 && n < text.size() && (uint8_t(text[n]) & 0xC0) == 0x80) --n; // not inside a UTF-8 sequence
    for (size_t i = 0; i < n; ++i) out.push_back(text[i] < 0x20 && text[i] >= 0 ? '?' : uint8_t(text[i]));
    out.insert(out.end(), bytes - n, 0);
}

uint32_t wordsFor(uint64_t objectCount) { return uint32_t((objectCount + 31) / 32); }

// Why `result` cannot be saved, or "" when it can.
std::string unsavable(const Settings& settings, const Result& result) {
    if (settings.bands < 1 || settings.bands > SH_MAX_BANDS) return "band count out of range";
    if (result.bands != settings.bands || result.samples != settings.samples)
        return "the result was baked with other settings than those given";
    if (result.coefficients.size() != uint64_t(result.vertexCount) * uint64_t(result.bands * result.bands))
        return "the coefficient count does not match the vertex count";
    const uint64_t objectCount = result.visibilityWords ? result.visibility.size() / result.visibilityWords : 0;
    if (objectCount > UINT32_MAX || objectCount * result.visibilityWords != result.visibility.size() ||
        wordsFor(objectCount) != result.visibilityWords)
        return "the visibility sets do not match the word count";
    if (objectCount % 32 != 0)
        for (uint64_t o = 0; o < objectCount; ++o)
            if (result.visibility[(o + 1) * result.visibilityWords - 1] >> (objectCount % 32))
                return "the visibility sets name objects past the last";
    if (result.raysTraced > uint64_t(result.vertexCount) * result.samples) return "more rays traced than samples";
    if (!std::isfinite(result.seconds) || result.seconds < 0.0) return "the bake time is not a finite duration";
    for (float c : result.coefficients)
        if (!(std::fabs(c) <= kHalfMax)) return "a coefficient is not finite or beyond fp16's range";
    return "";
}

CacheLoad corrupt(const std::string& path, const std::string& why) {
    return CacheLoad{CacheState::Corrupt, fileError(path, "corrupt cache (" + why + "); rebaking").message, {}};
}

// `why`: what the parentheses say, e.g. "the scene or the settings changed: samples 256, now 512".
CacheLoad stale(const std::string& path, const std::string& why) {
    return CacheLoad{CacheState::Stale, fileError(path, "stale cache (" + why + "); rebaking").message, {}};
}

std::string changed(const char* what, uint64_t stored, uint64_t expected) {
    return std::string(": ") + what + " " + std::to_string(stored) + ", now " + std::to_string(expected);
}

// A text of `bytes` bytes with no zero byte (the scene path, as the file system spells it): its text, or an Error.
vkprt::Result<std::string> plainText(const uint8_t* p, uint32_t bytes) {
    for (uint32_t i = 0; i < bytes; ++i)
        if (p[i] == 0) return Error{"a zero byte"};
    return std::string(reinterpret_cast<const char*>(p), bytes);
}

// What `bytes` are, and when not a sound cache of this format, why: first whether the file is a vkprt cache at
// all (the magic) and of which format, then everything the payload's position and size depend on, then the
// checksum over all of it, then the header's values. Fills `h` once the file is of this format and a header long.
struct Verdict {
    CacheFileKind kind;
    std::string problem;
};

// Why a file whose header says it is `expectedBytes` long is unsound by its length or trailing checksum, or "".
std::string sizeOrChecksumProblem(const std::vector<uint8_t>& bytes, uint64_t expectedBytes) {
    if (bytes.size() != expectedBytes)
        return (bytes.size() < expectedBytes ? "truncated: " : "size mismatch: ") + std::to_string(bytes.size()) +
               " bytes, the header says " + std::to_string(expectedBytes);
    Fnv1a64 checksum;
    checksum.bytes(bytes.data(), bytes.size() - kChecksumBytes);
    if (checksum.h != le64(bytes.data() + bytes.size() - kChecksumBytes)) return "checksum mismatch";
    return "";
}

Verdict examine(const std::vector<uint8_t>& bytes, Header& h) {
    const uint8_t* p = bytes.data();
    auto corruptBecause = [](std::string why) { return Verdict{CacheFileKind::Corrupt, std::move(why)}; };
    const std::string truncated = "truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header";
    if (bytes.empty()) return {CacheFileKind::Foreign, "empty file"};
    if (bytes.size() < sizeof kMagic) return {CacheFileKind::Foreign, truncated};
    if (std::memcmp(p, kMagic, sizeof kMagic) != 0) return {CacheFileKind::Foreign, "wrong magic"};
    if (bytes.size() < 12) return corruptBecause(truncated);
    const uint32_t formatVersion = le32(p + 8);
    if (formatVersion >= 1 && formatVersion < kCacheFormatVersion)
        return {CacheFileKind::OldFormat, "format " + std::to_string(formatVersion) + ", this build reads " +
                                              std::to_string(kCacheFormatVersion)};
    if (formatVersion != kCacheFormatVersion)
        return corruptBecause("format version " + std::to_string(formatVersion) + ", this build reads " +
                              std::to_string(kCacheFormatVersion));
    if (bytes.size() < kCacheFixedHeaderBytes + kChecksumBytes) return corruptBecause(truncated);
    h = readHeader(p);
    if (h.headerBytes < kCacheFixedHeaderBytes || h.headerBytes - kCacheFixedHeaderBytes > kCacheMaxSceneBytes)
        return corruptBecause("header size " + std::to_string(h.headerBytes));
    if (h.bands < 1 || h.bands > SH_MAX_BANDS) return corruptBecause("band count " + std::to_string(h.bands));
    if ((h.flags & ~kFlagHalf) != 0) return corruptBecause("unknown flags");
    if (h.reserved != 0) return corruptBecause("reserved field not zero");
    if (h.visibilityWords != wordsFor(h.objectCount)) return corruptBecause("visibility word count");
    const uint64_t expectedBytes = h.headerBytes + uint64_t(h.vertexCount) * h.bands * h.bands * 2 +
                                   uint64_t(h.objectCount) * h.visibilityWords * 4 + kChecksumBytes;
    if (std::string why = sizeOrChecksumProblem(bytes, expectedBytes); !why.empty()) return corruptBecause(why);
    if (h.raysTraced > uint64_t(h.vertexCount) * h.samples) return corruptBecause("more rays traced than samples");
    if (!std::isfinite(h.bakeSeconds) || h.bakeSeconds < 0.0) return corruptBecause("bake time");
    if (vkprt::Result<std::string> w = textField(h.writer, kCacheWriterBytes); !w)
        return corruptBecause("writer field: " + w.error().message);
    if (vkprt::Result<std::string> d = textField(h.device, kCacheDeviceBytes); !d)
        return corruptBecause("device field: " + d.error().message);
    const uint32_t sceneBytes = h.headerBytes - kCacheFixedHeaderBytes;
    if (vkprt::Result<std::string> s = plainText(p + kCacheFixedHeaderBytes, sceneBytes); !s)
        return corruptBecause("scene path field: " + s.error().message);
    return {CacheFileKind::Sound, ""};
}

// How a sound file differs from the bake asked for ("" when only the key does), or nullopt when it is that bake.
std::optional<std::string> staleReason(const Header& h, uint64_t key, const Settings& expected,
                                       uint32_t expectedVertices, uint32_t expectedObjects) {
    if (h.bands != uint32_t(expected.bands)) return changed("bands", h.bands, uint32_t(expected.bands));
    if (h.samples != expected.samples) return changed("samples", h.samples, expected.samples);
    if (h.seed != expected.seed) return changed("seed", h.seed, expected.seed);
    if (((h.flags & kFlagHalf) != 0) != expected.halfPrecision)
        return std::string(expected.halfPrecision ? ": fp32, now fp16" : ": fp16, now fp32");
    if (h.vertexCount != expectedVertices) return changed("vertices", h.vertexCount, expectedVertices);
    if (h.objectCount != expectedObjects) return changed("objects", h.objectCount, expectedObjects);
    if (h.key != key) return std::string();
    return std::nullopt;
}

// Decodes the payload of a sound file into `r`; returns why its values are bad, or "".
std::string decodePayload(const uint8_t* p, const Header& h, Result& r) {
    r.coefficients.resize(size_t(h.vertexCount) * h.bands * h.bands);
    const uint8_t* at = p + h.headerBytes;
    for (size_t i = 0; i < r.coefficients.size(); ++i, at += 2) {
        uint16_t half = le16(at);
        if ((half & 0x7c00u) == 0x7c00u) return "coefficient " + std::to_string(i) + " is not finite";
        r.coefficients[i] = glm::unpackHalf1x16(half);
    }
    r.visibility.resize(size_t(h.objectCount) * h.visibilityWords);
    for (size_t i = 0; i < r.visibility.size(); ++i, at += 4) r.visibility[i] = le32(at);
    if (h.objectCount % 32 != 0) {
        const uint32_t unused = ~0u << (h.objectCount % 32); // bits past the last object in each set
        for (uint32_t o = 0; o < h.objectCount; ++o)
            if (r.visibility[(size_t(o) + 1) * h.visibilityWords - 1] & unused)
                return "visibility bits past the last object";
    }
    r.bands = int(h.bands);
    r.samples = h.samples;
    r.vertexCount = h.vertexCount;
    r.visibilityWords = h.visibilityWords;
    r.raysTraced = h.raysTraced;
    r.seconds = h.bakeSeconds;
    r.device = "cache";
    return "";
}

CacheLoad loadCacheUnguarded(const std::string& path, uint64_t key, const Settings& expected,
                             uint32_t expectedVertices, uint32_t expectedObjects) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (status.type() == fs::file_type::not_found)
        return CacheLoad{CacheState::Missing, fileError(path, "no cache yet; baking").message, {}};
    if (ec) return corrupt(path, "cannot read: " + ec.message());
    if (fs::is_directory(status)) return corrupt(path, "a folder, not a file");
    if (!fs::is_regular_file(status)) return corrupt(path, "not a regular file"); // a FIFO would block the read
    vkprt::Result<std::vector<uint8_t>> read = readFileBytes(path);
    if (!read) {
        std::string why = read.error().message;
        if (why.starts_with(path + ": ")) why.erase(0, path.size() + 2);
        return corrupt(path, why);
    }

    Header h{};
    const Verdict verdict = examine(read.value(), h);
    if (verdict.kind == CacheFileKind::OldFormat) return stale(path, "written by an older vkprt: " + verdict.problem);
    if (verdict.kind == CacheFileKind::Foreign) return corrupt(path, "not a vkprt bake cache: " + verdict.problem);
    if (verdict.kind != CacheFileKind::Sound) return corrupt(path, verdict.problem);
    if (std::optional<std::string> why = staleReason(h, key, expected, expectedVertices, expectedObjects))
        return stale(path, "the scene or the settings changed" + *why);
    const std::string writer = textField(h.writer, kCacheWriterBytes).value(),
                      device = textField(h.device, kCacheDeviceBytes).value(); // checked by examine
    CacheLoad load{CacheState::Loaded,
                   fileError(path, "loaded the cached bake (baked by " + writer + " on " + device + ")").message, {},
                   writer, device, sceneField(read.value().data(), h)};
    if (std::string why = decodePayload(read.value().data(), h, load.result); !why.empty()) return corrupt(path, why);
    return load;
}

} // namespace

uint64_t cacheKey(const Scene& scene, const Settings& settings) {
    Fnv1a64 hash;
    hash.u32(kCacheFormatVersion);
    hash.u64(scene.meshes.size());
    for (const Mesh& mesh : scene.meshes) {
        hash.u64(mesh.positions.size());
        for (const glm::vec3& v : mesh.positions) { hash.f32(v.x); hash.f32(v.y); hash.f32(v.z); }
        hash.u64(mesh.normals.size());
        for (const glm::vec3& n : mesh.normals) { hash.f32(n.x); hash.f32(n.y); hash.f32(n.z); }
        hash.u64(mesh.indices.size());
        for (uint32_t i : mesh.indices) hash.u32(i);
    }
    hash.u64(scene.objects.size());
    for (const Object& object : scene.objects) {
        hash.u32(object.mesh);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) hash.f32(object.worldFromObject[c][r]);
    }
    // Cut-outs: what the rays' alpha test reads (nothing for a scene without them, whose key stays as it was).
    bvh::BvhScene masks;
    bvh::buildAlphaMasks(scene, masks);
    if (masks.hasAlphaMasks()) {
        hash.u64(masks.alphaWords.size());
        for (uint32_t w : masks.alphaWords) hash.u32(w);
        for (uint32_t r : masks.alphaRecords) hash.u32(r);
    }
    hash.u32(uint32_t(settings.bands));
    hash.u32(settings.samples);
    hash.u32(settings.seed);
    hash.u32(settings.halfPrecision ? 1u : 0u);
    return hash.h;
}

std::string cacheScenePath(const std::string& scenePath) {
    namespace fs = std::filesystem;
    if (scenePath.empty()) return "";
    std::error_code ec;
    fs::path absolute = fs::absolute(fs::path(scenePath), ec);
    if (ec) absolute = fs::path(scenePath);
    fs::path resolved = fs::weakly_canonical(absolute, ec);
    if (ec) resolved = absolute; // e.g. a folder on the way that cannot be read
    return resolved.lexically_normal().string();
}

std::string cachePath(const std::string& dir, const std::string& scenePath, const Settings& settings,
                      const std::string& variant) {
    std::string stem = std::filesystem::path(scenePath).stem().string();
    if (stem.size() > 64) {
        size_t n = 64;
        while (n > 0 && (uint8_t(stem[n]) & 0xC0) == 0x80) --n; // not inside a UTF-8 sequence
        stem.resize(n);
    }
    if (stem.empty()) stem = "scene";
    const std::string where = cacheScenePath(scenePath);
    Fnv1a64 hash;
    hash.bytes(reinterpret_cast<const uint8_t*>(where.data()), where.size());
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash.h));
    std::string name = stem + "-" + hex + ".b" + std::to_string(settings.bands) + ".s" +
                       std::to_string(settings.samples) + ".seed" + std::to_string(settings.seed) +
                       (settings.halfPrecision ? ".fp16" : "") + variant + ".prtcache";
    return (std::filesystem::path(dir) / name).string();
}

Status saveCache(const std::string& path, uint64_t key, const Settings& settings, const Result& result,
                 const std::string& scenePath) {
    if (std::string why = unsavable(settings, result); !why.empty())
        return fileError(path, "cannot cache the bake: " + why);
    const std::string scene = cacheScenePath(scenePath);
    if (scene.size() > kCacheMaxSceneBytes)
        return fileError(path, "cannot cache the bake: the scene's path is longer than " +
                                   std::to_string(kCacheMaxSceneBytes) + " bytes");
    const uint32_t objectCount = result.visibilityWords ? uint32_t(result.visibility.size() / result.visibilityWords) : 0;
    ByteWriter w;
    const uint32_t headerBytes = kCacheFixedHeaderBytes + uint32_t(scene.size());
    w.out.reserve(headerBytes + result.coefficients.size() * 2 + result.visibility.size() * 4 + kChecksumBytes);
    w.out.assign(std::begin(kMagic), std::end(kMagic));
    w.u32(kCacheFormatVersion);
    w.u32(headerBytes);
    w.u64(key);
    w.u32(uint32_t(settings.bands));
    w.u32(settings.samples);
    w.u32(settings.seed);
    w.u32(settings.halfPrecision ? kFlagHalf : 0u);
    w.u32(result.vertexCount);
    w.u32(objectCount);
    w.u32(result.visibilityWords);
    w.u32(0);
    w.u64(result.raysTraced);
    w.u64(std::bit_cast<uint64_t>(result.seconds));
    putText(w.out, versionLine(), kCacheWriterBytes);
    putText(w.out, result.device, kCacheDeviceBytes);
    PRT_ASSERT(w.out.size() == kCacheFixedHeaderBytes, "the header's fields fill kCacheFixedHeaderBytes");
    w.out.insert(w.out.end(), scene.begin(), scene.end());
    for (float c : result.coefficients) w.u16(uint16_t(glm::packHalf1x16(c)));
    for (uint32_t word : result.visibility) w.u32(word);
    Fnv1a64 checksum;
    checksum.bytes(w.out.data(), w.out.size());
    w.u64(checksum.h);
    return writeBytesAtomically(path, w.out.data(), w.out.size());
}

CacheLoad loadCache(const std::string& path, uint64_t key, const Settings& expected, uint32_t expectedVertices,
                    uint32_t expectedObjects) {
    // The one catch in this module: a cache is an optimisation, so running out of memory while reading one
    // (a huge file at the path) must cost a rebake, not the run.
    try {
        return loadCacheUnguarded(path, key, expected, expectedVertices, expectedObjects);
    } catch (const std::exception& e) {
        return corrupt(path, std::string("cannot read: ") + e.what());
    }
}

CacheLookup lookUpCache(const std::string& dir, const Scene& scene, const std::string& scenePath,
                        const Settings& settings, const std::string& variant) {
    CacheLookup out;
    out.key = cacheKey(scene, settings);
    out.file = cachePath(dir, scenePath, settings, variant);
    out.load = loadCache(out.file, out.key, settings, uint32_t(scene.vertexCount()), uint32_t(scene.objects.size()));
    return out;
}

namespace {
// A file for inspectCache and inspectPartialBake: its bytes, or nullopt with `info` saying why it is unreadable
// (not a regular file: a FIFO would block the read).
std::optional<std::vector<uint8_t>> readForInspection(const std::string& path, CacheFileInfo& info) {
    std::error_code ec;
    const std::filesystem::file_status status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::is_regular_file(status)) {
        info.kind = CacheFileKind::Unreadable;
        info.problem = ec ? ec.message() : "not a regular file";
        return std::nullopt;
    }
    vkprt::Result<std::vector<uint8_t>> read = readFileBytes(path);
    if (!read) {
        info.kind = CacheFileKind::Unreadable;
        info.problem = read.error().message;
        if (info.problem.starts_with(path + ": ")) info.problem.erase(0, path.size() + 2);
        return std::nullopt;
    }
    return std::move(read.value());
}
} // namespace

CacheFileInfo inspectCache(const std::string& path) {
    CacheFileInfo info;
    try {
        std::optional<std::vector<uint8_t>> read = readForInspection(path, info);
        if (!read) return info;
        const std::vector<uint8_t>& bytes = *read;
        info.sizeBytes = bytes.size();
        Header h{};
        const Verdict verdict = examine(bytes, h);
        info.kind = verdict.kind;
        info.problem = verdict.problem;
        if (bytes.size() >= 12 && verdict.kind != CacheFileKind::Foreign) info.formatVersion = le32(bytes.data() + 8);
        if (verdict.kind != CacheFileKind::Sound) return info;
        Result payload;
        if (std::string why = decodePayload(bytes.data(), h, payload); !why.empty()) {
            info.kind = CacheFileKind::Corrupt;
            info.problem = why;
            return info;
        }
        info.scene = sceneField(bytes.data(), h);
        info.settings = Settings{.samples = h.samples, .bands = int(h.bands), .seed = h.seed,
                                 .halfPrecision = (h.flags & kFlagHalf) != 0};
        info.vertexCount = h.vertexCount;
        info.objectCount = h.objectCount;
        info.writer = textField(h.writer, kCacheWriterBytes).value();
        info.device = textField(h.device, kCacheDeviceBytes).value();
        return info;
    } catch (const std::exception& e) { // as loadCache: out of memory reading a huge file
        return CacheFileInfo{.kind = CacheFileKind::Unreadable, .problem = std::string("cannot read: ") + e.what()};
    }
}

namespace {

constexpr uint8_t kPartialMagic[8] = {'V', 'K', 'P', 'R', 'T', 'R', 0, 1};

struct PartialHeader {
    uint32_t formatVersion, sceneBytes;
    uint64_t key;
    uint32_t bands, samples, seed, flags;
    uint32_t vertexCount, objectCount, samplesPerDispatch, reserved;
    uint64_t nextItem, doneVertexSamples;
    double seconds;
    uint32_t words[4]; // sums, outputs, visibility, counters
};

PartialHeader readPartialHeader(const uint8_t* p) {
    PartialHeader h{le32(p + 8),  le32(p + 12), le64(p + 16), le32(p + 24), le32(p + 28), le32(p + 32),
                    le32(p + 36), le32(p + 40), le32(p + 44), le32(p + 48), le32(p + 52), le64(p + 56),
                    le64(p + 64), std::bit_cast<double>(le64(p + 72)), {}};
    for (int i = 0; i < 4; ++i) h.words[i] = le32(p + 80 + 4 * i);
    return h;
}

// Whether `bytes` are a sound partial bake of this format (then `h` is filled); else what and why.
Verdict examinePartial(const std::vector<uint8_t>& bytes, PartialHeader& h) {
    const uint8_t* p = bytes.data();
    auto corruptBecause = [](std::string why) { return Verdict{CacheFileKind::Corrupt, std::move(why)}; };
    if (bytes.size() < sizeof kPartialMagic || std::memcmp(p, kPartialMagic, sizeof kPartialMagic) != 0)
        return {CacheFileKind::Foreign, bytes.empty() ? "empty file" : "wrong magic"};
    if (bytes.size() < kPartialHeaderBytes + kChecksumBytes)
        return corruptBecause("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header");
    h = readPartialHeader(p);
    if (h.formatVersion != kPartialFormatVersion)
        return corruptBecause("format version " + std::to_string(h.formatVersion) + ", this build reads " +
                              std::to_string(kPartialFormatVersion));
    if (h.sceneBytes > kCacheMaxSceneBytes) return corruptBecause("scene path size " + std::to_string(h.sceneBytes));
    uint64_t expectedBytes = uint64_t(kPartialHeaderBytes) + h.sceneBytes + kChecksumBytes;
    for (uint32_t w : h.words) expectedBytes += uint64_t(w) * 4;
    if (std::string why = sizeOrChecksumProblem(bytes, expectedBytes); !why.empty()) return corruptBecause(why);
    if (h.bands < 1 || h.bands > SH_MAX_BANDS) return corruptBecause("band count " + std::to_string(h.bands));
    if ((h.flags & ~kFlagHalf) != 0) return corruptBecause("unknown flags");
    if (h.reserved != 0) return corruptBecause("reserved field not zero");
    if (h.samplesPerDispatch < 1 || h.samplesPerDispatch > h.samples) return corruptBecause("samples per dispatch");
    if (h.doneVertexSamples > uint64_t(h.vertexCount) * h.samples) return corruptBecause("more work done than the bake has");
    if (!std::isfinite(h.seconds) || h.seconds < 0.0) return corruptBecause("bake time");
    if (vkprt::Result<std::string> sc = plainText(p + kPartialHeaderBytes, h.sceneBytes); !sc)
        return corruptBecause("scene path field: " + sc.error().message);
    return {CacheFileKind::Sound, ""};
}

PartialLoad partialProblem(CacheState state, const std::string& path, const std::string& what) {
    PartialLoad out;
    out.state = state;
    out.message = fileError(path, what + "; baking from the start").message;
    return out;
}

PartialLoad loadPartialUnguarded(const std::string& path, uint64_t key, const Settings& settings, uint32_t vertexCount,
                                 uint32_t objectCount, const BakeStateShape& shape) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (status.type() == fs::file_type::not_found) return PartialLoad{};
    if (ec || !fs::is_regular_file(status))
        return partialProblem(CacheState::Corrupt, path, "unusable partial bake (" + (ec ? ec.message() : "not a regular file") + ")");
    vkprt::Result<std::vector<uint8_t>> read = readFileBytes(path);
    if (!read) return partialProblem(CacheState::Corrupt, path, "unusable partial bake (" + read.error().message + ")");
    PartialHeader h{};
    const Verdict verdict = examinePartial(*read, h);
    if (verdict.kind != CacheFileKind::Sound)
        return partialProblem(CacheState::Corrupt, path, "corrupt partial bake (" + verdict.problem + ")");
    std::string why;
    if (h.bands != uint32_t(settings.bands)) why = changed("bands", h.bands, uint32_t(settings.bands));
    else if (h.samples != settings.samples) why = changed("samples", h.samples, settings.samples);
    else if (h.seed != settings.seed) why = changed("seed", h.seed, settings.seed);
    else if (((h.flags & kFlagHalf) != 0) != settings.halfPrecision) why = ": fp16 differs";
    else if (h.vertexCount != vertexCount) why = changed("vertices", h.vertexCount, vertexCount);
    else if (h.objectCount != objectCount) why = changed("objects", h.objectCount, objectCount);
    else if (h.key != key) why = " ";
    if (!why.empty())
        return partialProblem(CacheState::Stale, path, "stale partial bake (the scene or the settings changed" +
                                                          (why == " " ? std::string() : why) + ")");
    const uint64_t want[4] = {shape.sumWords, shape.outputWords, shape.visibilityWords, shape.counterWords};
    for (int i = 0; i < 4; ++i)
        if (h.words[i] != want[i]) return partialProblem(CacheState::Corrupt, path, "corrupt partial bake (array sizes)");
    const uint64_t items = uint64_t((h.samples + h.samplesPerDispatch - 1) / h.samplesPerDispatch) * shape.jobCount;
    if (h.nextItem == 0 || h.nextItem >= items)
        return partialProblem(CacheState::Corrupt, path, "corrupt partial bake (its place in the bake)");
    PartialLoad out;
    out.state = CacheState::Loaded;
    out.bake.samplesPerDispatch = h.samplesPerDispatch;
    out.bake.nextItem = h.nextItem;
    out.bake.doneVertexSamples = h.doneVertexSamples;
    out.bake.seconds = h.seconds;
    const uint8_t* at = read.value().data() + kPartialHeaderBytes;
    out.scene.assign(reinterpret_cast<const char*>(at), h.sceneBytes);
    at += h.sceneBytes;
    std::vector<uint32_t>* arrays[4] = {&out.bake.sums, &out.bake.outputs, &out.bake.visibility, &out.bake.counters};
    for (int i = 0; i < 4; ++i) {
        arrays[i]->resize(h.words[i]);
        for (uint32_t& w : *arrays[i]) {
            w = le32(at);
            at += 4;
        }
    }
    if (out.bake.counters.size() > TRANSFER_RAY_COUNTERS && out.bake.counters[TRANSFER_RAY_COUNTERS] != 0)
        return partialProblem(CacheState::Corrupt, path, "corrupt partial bake (a dispatch ran out of its loop budget)");
    out.message = fileError(path, "resuming the stopped bake at " +
                                      std::to_string(int(100.0 * double(h.doneVertexSamples) /
                                                         std::max(1.0, double(h.vertexCount) * h.samples))) +
                                      "%").message;
    return out;
}

} // namespace

std::string partialBakePath(const std::string& cacheFile) { return cacheFile + ".partial"; }

Status savePartialBake(const std::string& path, uint64_t key, const Settings& settings, uint32_t vertexCount,
                       uint32_t objectCount, const BakeStateShape& shape, const BakeState& state,
                       const std::string& scenePath) {
    const std::vector<uint32_t>* arrays[4] = {&state.sums, &state.outputs, &state.visibility, &state.counters};
    const uint64_t want[4] = {shape.sumWords, shape.outputWords, shape.visibilityWords, shape.counterWords};
    for (int i = 0; i < 4; ++i)
        if (arrays[i]->size() != want[i] || want[i] > UINT32_MAX)
            return fileError(path, "cannot save the partial bake: its arrays do not fit the bake");
    const std::string scene = cacheScenePath(scenePath);
    if (scene.size() > kCacheMaxSceneBytes)
        return fileError(path, "cannot save the partial bake: the scene's path is longer than " +
                                   std::to_string(kCacheMaxSceneBytes) + " bytes");
    ByteWriter w;
    w.out.assign(std::begin(kPartialMagic), std::end(kPartialMagic));
    w.u32(kPartialFormatVersion);
    w.u32(uint32_t(scene.size()));
    w.u64(key);
    w.u32(uint32_t(settings.bands));
    w.u32(settings.samples);
    w.u32(settings.seed);
    w.u32(settings.halfPrecision ? kFlagHalf : 0u);
    w.u32(vertexCount);
    w.u32(objectCount);
    w.u32(state.samplesPerDispatch);
    w.u32(0);
    w.u64(state.nextItem);
    w.u64(state.doneVertexSamples);
    w.u64(std::bit_cast<uint64_t>(state.seconds));
    for (const std::vector<uint32_t>* a : arrays) w.u32(uint32_t(a->size()));
    PRT_ASSERT(w.out.size() == kPartialHeaderBytes, "the partial header's fields fill kPartialHeaderBytes");
    w.out.insert(w.out.end(), scene.begin(), scene.end());
    for (const std::vector<uint32_t>* a : arrays)
        for (uint32_t word : *a) w.u32(word);
    Fnv1a64 checksum;
    checksum.bytes(w.out.data(), w.out.size());
    w.u64(checksum.h);
    return writeBytesAtomically(path, w.out.data(), w.out.size());
}

PartialLoad loadPartialBake(const std::string& path, uint64_t key, const Settings& settings, uint32_t vertexCount,
                            uint32_t objectCount, const BakeStateShape& shape) {
    try {
        return loadPartialUnguarded(path, key, settings, vertexCount, objectCount, shape);
    } catch (const std::exception& e) { // as loadCache: out of memory reading a huge file
        return partialProblem(CacheState::Corrupt, path, std::string("unusable partial bake (cannot read: ") + e.what() + ")");
    }
}

CacheFileInfo inspectPartialBake(const std::string& path) {
    CacheFileInfo info;
    info.partial = true;
    try {
        std::optional<std::vector<uint8_t>> read = readForInspection(path, info);
        if (!read) return info;
        info.sizeBytes = read->size();
        PartialHeader h{};
        const Verdict verdict = examinePartial(*read, h);
        info.kind = verdict.kind;
        info.problem = verdict.problem;
        if (verdict.kind != CacheFileKind::Sound) return info;
        info.scene.assign(reinterpret_cast<const char*>(read->data() + kPartialHeaderBytes), h.sceneBytes);
        info.settings = Settings{.samples = h.samples, .bands = int(h.bands), .seed = h.seed,
                                 .halfPrecision = (h.flags & kFlagHalf) != 0};
        info.vertexCount = h.vertexCount;
        info.objectCount = h.objectCount;
        info.doneFraction = double(h.doneVertexSamples) / std::max(1.0, double(h.vertexCount) * h.samples);
        return info;
    } catch (const std::exception& e) {
        return CacheFileInfo{.kind = CacheFileKind::Unreadable, .problem = std::string("cannot read: ") + e.what(),
                             .partial = true};
    }
}

} // namespace vkprt::transfer
