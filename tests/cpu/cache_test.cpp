// tests/cpu/cache_test.cpp: the bake cache: the documented byte layout, round trips within fp16 rounding,
// size per vertex, Stale for every changed input and for older formats, Corrupt (never a crash, never wrong
// data) for truncated, flipped, hostile and foreign files, clean failures when saving, the key's sensitivity and
// determinism, the file names (one per scene file and settings, whatever the path's spelling) and inspectCache.
#include <gtest/gtest.h>

#include "temp_dir_test.h"

#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "scene/scene.h"
#include "core/version.h"
#include "transfer/cache.h"

namespace vkprt::transfer {
namespace {

namespace fs = std::filesystem;

using Bytes = std::vector<uint8_t>;

Bytes readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const Bytes& bytes) {
    std::error_code ec;
    fs::remove(path, ec); // a new file, not a truncated one: ext4 flushes files truncated and rewritten
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// An independent FNV-1a 64, so that the tests pin the documented checksum and key rather than echo the code.
uint64_t fnv1a64(const uint8_t* p, size_t n, uint64_t h = 0xcbf29ce484222325ull) {
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

uint32_t get32(const Bytes& b, size_t at) {
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}
uint64_t get64(const Bytes& b, size_t at) { return uint64_t(get32(b, at)) | uint64_t(get32(b, at + 4)) << 32; }
void put32(Bytes& b, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + i] = uint8_t(v >> (8 * i));
}
void put64(Bytes& b, size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) b[at + i] = uint8_t(v >> (8 * i));
}

// Recomputes the trailing checksum, so that a test can hand the loader hostile fields that pass it.
Bytes resealed(Bytes b) {
    put64(b, b.size() - 8, fnv1a64(b.data(), b.size() - 8));
    return b;
}

uint32_t lcg(uint32_t& state) { return state = state * 1664525u + 1013904223u; }

// A plausible bake: coefficients of every magnitude fp16 meets (zeros, subnormals, a few units, fp16's
// largest), visibility bits only for existing objects.
Result fakeResult(uint32_t vertexCount, int bands, uint32_t objectCount, uint32_t samples = 256) {
    Result r;
    r.bands = bands;
    r.samples = samples;
    r.vertexCount = vertexCount;
    r.coefficients.resize(size_t(vertexCount) * bands * bands);
    uint32_t state = 12345;
    for (size_t i = 0; i < r.coefficients.size(); ++i) {
        float u = float(lcg(state) >> 8) / float(1u << 24) * 2.0f - 1.0f;
        switch (i % 7) {
        case 0: r.coefficients[i] = 0.0f; break;
        case 1: r.coefficients[i] = u * 3e-6f; break; // fp16 subnormals
        default: r.coefficients[i] = u * 3.5f; break;
        }
    }
    if (r.coefficients.size() > 3) {
        r.coefficients[2] = 65504.0f;
        r.coefficients[3] = -0.0f;
    }
    r.visibilityWords = (objectCount + 31) / 32;
    r.visibility.resize(size_t(objectCount) * r.visibilityWords);
    for (uint32_t o = 0; o < objectCount; ++o)
        for (uint32_t other = 0; other < objectCount; ++other)
            if ((lcg(state) >> 16) & 1u || o == other) r.visibility[o * r.visibilityWords + other / 32] |= 1u << (other % 32);
    r.raysTraced = uint64_t(vertexCount) * samples / 2 + 3;
    r.seconds = 12.625;
    r.device = "fake gpu";
    return r;
}

Settings settingsOf(const Result& r, uint32_t seed = 7, bool half = false) {
    return Settings{.samples = r.samples, .bands = r.bands, .seed = seed, .halfPrecision = half};
}

uint32_t objectsOf(const Result& r) { return r.visibilityWords ? uint32_t(r.visibility.size() / r.visibilityWords) : 0; }

constexpr uint64_t kKey = 0x0123456789abcdefull;

class CacheTest : public test::TempDirTest {
protected:
    std::vector<std::string> filesInFolder() const {
        std::vector<std::string> names;
        for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir_))
            names.push_back(fs::relative(e.path(), dir_).string());
        std::sort(names.begin(), names.end());
        return names;
    }

    // Saves `r` under `name` with kKey and the settings of `r` (recording `scene`), and returns the file's bytes.
    Bytes saved(const std::string& name, const Result& r, const std::string& scene = "") {
        Status status = saveCache(path(name), kKey, settingsOf(r), r, scene);
        EXPECT_TRUE(status.ok()) << status.error().message;
        return readAll(path(name));
    }
    CacheLoad load(const std::string& name, const Result& r, uint64_t key = kKey) {
        return loadCache(path(name), key, settingsOf(r), r.vertexCount, objectsOf(r));
    }
    void expectMessage(const CacheLoad& l, const std::string& name, const std::string& contains) {
        EXPECT_EQ(l.message.rfind(path(name) + ": ", 0), 0u) << l.message;
        EXPECT_NE(l.message.find(contains), std::string::npos) << l.message;
        EXPECT_EQ(l.message.find('\n'), std::string::npos) << l.message;
    }
    void expectCorrupt(const std::string& name, const Bytes& bytes, const Result& r, const std::string& why) {
        writeAll(path(name), bytes);
        CacheLoad l = load(name, r);
        EXPECT_EQ(l.state, CacheState::Corrupt) << why << ": " << l.message;
        expectMessage(l, name, "corrupt cache (");
        EXPECT_TRUE(l.result.coefficients.empty()) << why;
    }
};

TEST_F(CacheTest, FileLayoutIsTheDocumentedOne) {
    Result r = fakeResult(5, 3, 33);
    fs::create_directories(path("scenes"));
    // Recorded absolute, ".." resolved (the folder exists), "one" kept though it does not exist.
    Status status = saveCache(path("c.prtcache"), kKey, settingsOf(r, 99, true), r, path("scenes/../one/scene.gltf"));
    ASSERT_TRUE(status.ok()) << status.error().message;
    const std::string scene = fs::canonical(dir_).string() + "/one/scene.gltf";
    const size_t headerBytes = 184 + scene.size();
    Bytes b = readAll(path("c.prtcache"));
    ASSERT_EQ(b.size(), headerBytes + 5 * 9 * 2 + 33 * 2 * 4 + 8);
    EXPECT_EQ(Bytes(b.begin(), b.begin() + 8), (Bytes{'V', 'K', 'P', 'R', 'T', 'C', 0, 1}));
    EXPECT_EQ(kCacheFormatVersion, 4u);
    EXPECT_EQ(get32(b, 8), kCacheFormatVersion);
    EXPECT_EQ(get32(b, 12), headerBytes);
    EXPECT_EQ(get64(b, 16), kKey);
    EXPECT_EQ(get32(b, 24), 3u);   // bands
    EXPECT_EQ(get32(b, 28), 256u); // samples
    EXPECT_EQ(get32(b, 32), 99u);  // seed
    EXPECT_EQ(get32(b, 36), 1u);   // flags: fp16
    EXPECT_EQ(get32(b, 40), 5u);   // vertices
    EXPECT_EQ(get32(b, 44), 33u);  // objects
    EXPECT_EQ(get32(b, 48), 2u);   // visibility words
    EXPECT_EQ(get32(b, 52), 0u);   // reserved
    EXPECT_EQ(get64(b, 56), r.raysTraced);
    EXPECT_EQ(get64(b, 64), std::bit_cast<uint64_t>(r.seconds));
    auto text = [&](size_t at, size_t bytes, const std::string& want) { // zero-padded
        Bytes expected(want.begin(), want.end());
        expected.resize(bytes, 0);
        EXPECT_EQ(Bytes(b.begin() + long(at), b.begin() + long(at + bytes)), expected) << want;
    };
    text(72, 48, std::string("vkprt ") + vkprt::version() + " (commit " + vkprt::commit() + ")"); // the writer
    text(120, 64, "fake gpu");                                                                     // the device
    EXPECT_EQ(std::string(b.begin() + 184, b.begin() + long(headerBytes)), scene);                // no terminator
    for (size_t i = 0; i < r.coefficients.size(); ++i)
        ASSERT_EQ(uint32_t(b[headerBytes + 2 * i] | b[headerBytes + 1 + 2 * i] << 8),
                  glm::packHalf1x16(r.coefficients[i]))
            << i;
    const size_t visibilityAt = headerBytes + r.coefficients.size() * 2;
    for (size_t i = 0; i < r.visibility.size(); ++i) ASSERT_EQ(get32(b, visibilityAt + 4 * i), r.visibility[i]) << i;
    EXPECT_EQ(get64(b, b.size() - 8), fnv1a64(b.data(), b.size() - 8));
    CacheLoad l = loadCache(path("c.prtcache"), kKey, settingsOf(r, 99, true), 5, 33);
    ASSERT_EQ(l.state, CacheState::Loaded) << l.message;
    EXPECT_EQ(l.scene, scene);
}

TEST_F(CacheTest, NoScenePathRecordsNone) {
    Result r = fakeResult(5, 3, 33);
    Bytes b = saved("c.prtcache", r);
    EXPECT_EQ(get32(b, 12), 184u);
    EXPECT_EQ(b.size(), 184u + 5 * 9 * 2 + 33 * 2 * 4 + 8);
    CacheLoad l = load("c.prtcache", r);
    ASSERT_EQ(l.state, CacheState::Loaded) << l.message;
    EXPECT_EQ(l.scene, "");
}

TEST_F(CacheTest, RoundTripKeepsValuesWithinFp16RoundingAndAllMetadata) {
    Result r = fakeResult(301, 5, 70);
    saved("sub/c.prtcache", r, "/no/such/folder/scene.gltf");
    EXPECT_EQ(filesInFolder(), (std::vector<std::string>{"sub", "sub/c.prtcache"})); // folder made, no temp left
    CacheLoad l = load("sub/c.prtcache", r);
    ASSERT_EQ(l.state, CacheState::Loaded) << l.message;
    EXPECT_EQ(l.message.rfind(path("sub/c.prtcache") + ": ", 0), 0u) << l.message;
    const Result& got = l.result;
    EXPECT_EQ(got.bands, 5);
    EXPECT_EQ(got.samples, 256u);
    EXPECT_EQ(got.vertexCount, 301u);
    EXPECT_EQ(got.visibilityWords, 3u);
    EXPECT_EQ(got.visibility, r.visibility);
    EXPECT_EQ(got.raysTraced, r.raysTraced);
    EXPECT_EQ(got.seconds, 12.625);
    EXPECT_EQ(got.device, "cache");
    EXPECT_EQ(l.writer, vkprt::versionLine());
    EXPECT_EQ(l.device, "fake gpu");
    EXPECT_NE(l.message.find("(baked by " + l.writer + " on fake gpu)"), std::string::npos) << l.message;
    EXPECT_EQ(l.scene, "/no/such/folder/scene.gltf");
    ASSERT_EQ(got.coefficients.size(), r.coefficients.size());
    for (size_t i = 0; i < r.coefficients.size(); ++i) {
        const float c = r.coefficients[i];
        ASSERT_EQ(got.coefficients[i], glm::unpackHalf1x16(glm::packHalf1x16(c))) << i;
        ASSERT_LE(std::fabs(got.coefficients[i] - c), std::fabs(c) * 0x1p-11f + 0x1p-25f) << i << ": " << c;
    }
    EXPECT_TRUE(std::signbit(got.coefficients[3])); // -0 stays -0
    EXPECT_TRUE(got.sees(4, 4));
}

TEST_F(CacheTest, FiveBandsTakeAtMost52BytesPerVertex) {
    Result r = fakeResult(20000, 5, 40);
    Bytes b = saved("big.prtcache", r);
    EXPECT_EQ(b.size(), 184u + 20000 * 25 * 2 + 40 * 2 * 4 + 8);
    EXPECT_LE(double(b.size()) / r.vertexCount, 52.0);
    EXPECT_EQ(load("big.prtcache", r).state, CacheState::Loaded);
}

TEST_F(CacheTest, NoFileIsMissing) {
    Result r = fakeResult(4, 2, 1);
    CacheLoad l = load("none.prtcache", r);
    EXPECT_EQ(l.state, CacheState::Missing);
    expectMessage(l, "none.prtcache", "");
}

TEST_F(CacheTest, ChangedKeySettingsOrCountsAreStale) {
    Result r = fakeResult(9, 3, 3);
    saved("c.prtcache", r);
    const std::string p = path("c.prtcache");
    Settings s = settingsOf(r);
    struct Case { const char* what; CacheLoad load; };
    Settings samples = s, bands = s, seed = s, half = s;
    samples.samples = 512;
    bands.bands = 4;
    seed.seed = 8;
    half.halfPrecision = true;
    const Case cases[] = {
        {"key", loadCache(p, kKey + 1, s, 9, 3)},       {"samples", loadCache(p, kKey, samples, 9, 3)},
        {"bands", loadCache(p, kKey, bands, 9, 3)},     {"seed", loadCache(p, kKey, seed, 9, 3)},
        {"fp16", loadCache(p, kKey, half, 9, 3)},       {"vertices", loadCache(p, kKey, s, 10, 3)},
        {"objects", loadCache(p, kKey, s, 9, 2)},
    };
    for (const Case& c : cases) {
        EXPECT_EQ(c.load.state, CacheState::Stale) << c.what << ": " << c.load.message;
        expectMessage(c.load, "c.prtcache", "stale cache (the scene or the settings changed");
        EXPECT_NE(c.load.message.find("); rebaking"), std::string::npos) << c.load.message;
        EXPECT_TRUE(c.load.result.coefficients.empty()) << c.what;
    }
    EXPECT_EQ(cases[0].load.message, p + ": stale cache (the scene or the settings changed); rebaking");
    EXPECT_EQ(loadCache(p, kKey, s, 9, 3).state, CacheState::Loaded);
}

TEST_F(CacheTest, OlderFormatsAreStaleInOneLine) {
    Result r = fakeResult(9, 3, 3);
    const Bytes good = saved("c.prtcache", r, "/x/scene.gltf");
    const std::string p = path("c.prtcache");
    for (uint32_t format = 1; format < kCacheFormatVersion; ++format) {
        Bytes old = good;
        put32(old, 8, format);
        writeAll(p, resealed(old));
        CacheLoad l = load("c.prtcache", r);
        EXPECT_EQ(l.state, CacheState::Stale) << l.message;
        EXPECT_EQ(l.message, p + ": stale cache (written by an older vkprt: format " + std::to_string(format) +
                                 ", this build reads " + std::to_string(kCacheFormatVersion) + "); rebaking");
        EXPECT_TRUE(l.result.coefficients.empty());
        // Never read past the version: a format-3 file (whose header has no scene path) is stale even cut short.
        writeAll(p, Bytes(old.begin(), old.begin() + 40));
        EXPECT_EQ(load("c.prtcache", r).state, CacheState::Stale) << format;
    }
}

TEST_F(CacheTest, EveryTruncationIsCorrupt) {
    Result r = fakeResult(9, 3, 3);
    const Bytes whole = saved("c.prtcache", r);
    for (size_t length = 0; length < whole.size(); ++length)
        expectCorrupt("cut.prtcache", Bytes(whole.begin(), whole.begin() + length), r, "length " + std::to_string(length));
}

TEST_F(CacheTest, EveryByteFlipIsCaught) {
    for (const Result& r : {fakeResult(9, 3, 3), fakeResult(600, 5, 37)}) {
        const Bytes whole = saved("c.prtcache", r, "/scenes/x/scene.gltf");
        const size_t headerBytes = get32(whole, 12);
        ASSERT_EQ(headerBytes, 184u + 20);
        const size_t step = whole.size() < 1000 ? 1 : 97; // small file: every byte; large: header, then a sample
        for (size_t at = 0; at < whole.size(); at += (at < headerBytes || at + 16 >= whole.size()) ? 1 : step) {
            for (uint8_t mask : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xff)}) {
                Bytes flipped = whole;
                flipped[at] ^= mask;
                writeAll(path("flip.prtcache"), flipped);
                CacheLoad l = load("flip.prtcache", r);
                ASSERT_TRUE(l.state == CacheState::Corrupt || l.state == CacheState::Stale)
                    << "byte " << at << " ^ " << int(mask) << ": " << l.message;
            }
        }
    }
}

TEST_F(CacheTest, GarbageEmptyFilesAndFoldersAreCorrupt) {
    Result r = fakeResult(9, 3, 3);
    expectCorrupt("empty.prtcache", {}, r, "empty");
    uint32_t state = 99;
    for (size_t size : {1u, 79u, 80u, 254u, 5000u}) {
        Bytes garbage(size);
        for (uint8_t& b : garbage) b = uint8_t(lcg(state) >> 24);
        expectCorrupt("garbage.prtcache", garbage, r, "garbage of " + std::to_string(size));
        std::copy_n(saved("good.prtcache", r).begin(), std::min<size_t>(size, 184), garbage.begin());
        expectCorrupt("garbage.prtcache", garbage, r, "a good header over garbage of " + std::to_string(size));
    }
    fs::create_directories(path("folder.prtcache"));
    CacheLoad l = load("folder.prtcache", r);
    EXPECT_EQ(l.state, CacheState::Corrupt) << l.message;
    expectMessage(l, "folder.prtcache", "corrupt cache (");
    ASSERT_EQ(::mkfifo(path("fifo.prtcache").c_str(), 0600), 0);
    l = load("fifo.prtcache", r); // must not block waiting for a writer
    EXPECT_EQ(l.state, CacheState::Corrupt) << l.message;
    expectMessage(l, "fifo.prtcache", "corrupt cache (");
}

TEST_F(CacheTest, HostileFieldsUnderAValidChecksumAreCorrupt) {
    Result r = fakeResult(9, 3, 3);
    const Bytes good = saved("c.prtcache", r);
    auto with32 = [&](size_t at, uint32_t v) { Bytes b = good; put32(b, at, v); return resealed(b); };
    auto with64 = [&](size_t at, uint64_t v) { Bytes b = good; put64(b, at, v); return resealed(b); };
    expectCorrupt("h.prtcache", with32(8, kCacheFormatVersion + 1), r, "a later format version");
    expectCorrupt("h.prtcache", with32(8, 0), r, "format version 0");
    expectCorrupt("h.prtcache", with32(12, 64), r, "header bytes 64");
    expectCorrupt("h.prtcache", with32(12, 0xffffffffu), r, "header bytes 2^32-1");
    expectCorrupt("h.prtcache", with32(24, 0), r, "0 bands");
    expectCorrupt("h.prtcache", with32(24, 200), r, "200 bands");
    expectCorrupt("h.prtcache", with32(24, 0x80000000u), r, "2^31 bands");
    expectCorrupt("h.prtcache", with32(36, 2), r, "unknown flag");
    expectCorrupt("h.prtcache", with32(40, 0xffffffffu), r, "2^32-1 vertices");
    expectCorrupt("h.prtcache", with32(40, 8), r, "one vertex fewer than the payload");
    expectCorrupt("h.prtcache", with32(44, 0xffffffffu), r, "2^32-1 objects, words unchanged");
    {
        Bytes b = good;
        put32(b, 44, 0xffffffffu);
        put32(b, 48, 0x08000000u);
        expectCorrupt("h.prtcache", resealed(b), r, "2^32-1 objects with matching words");
    }
    expectCorrupt("h.prtcache", with32(48, 2), r, "visibility words not ceil(objects / 32)");
    expectCorrupt("h.prtcache", with32(52, 1), r, "reserved not zero");
    expectCorrupt("h.prtcache", with64(56, ~0ull), r, "more rays than samples");
    expectCorrupt("h.prtcache", with64(64, std::bit_cast<uint64_t>(std::numeric_limits<double>::quiet_NaN())), r, "NaN s");
    expectCorrupt("h.prtcache", with64(64, std::bit_cast<uint64_t>(-1.0)), r, "negative seconds");
    for (uint16_t bad : {uint16_t(0x7c00), uint16_t(0xfc00), uint16_t(0x7e00)}) { // +Inf, -Inf, NaN
        Bytes b = good;
        b[184 + 2 * 10] = uint8_t(bad);
        b[185 + 2 * 10] = uint8_t(bad >> 8);
        expectCorrupt("h.prtcache", resealed(b), r, "non-finite coefficient " + std::to_string(bad));
    }
    {
        Bytes b = good;
        b[184 + r.coefficients.size() * 2 + 4] |= 0x08; // object 1 sees object 3 of 3
        expectCorrupt("h.prtcache", resealed(b), r, "visibility bit past the last object");
    }
    {
        Bytes b = good;
        b.push_back(0);
        expectCorrupt("h.prtcache", resealed(b), r, "one byte too many");
    }
    // The scene path: within kCacheMaxSceneBytes, no zero byte (control characters are a file name's bytes too).
    {
        Result small = fakeResult(9, 3, 3);
        const Bytes withScene = saved("s.prtcache", small, "/a/scene.gltf");
        {
            Bytes b = withScene;
            b[184 + 3] = 0;
            expectCorrupt("h.prtcache", resealed(b), small, "a zero byte in the scene path");
        }
        for (uint8_t control : {uint8_t(0x09), uint8_t(0x0a), uint8_t(0x7f)}) {
            Bytes b = withScene;
            b[184 + 3] = control;
            writeAll(path("c.prtcache"), resealed(b));
            const CacheFileInfo info = inspectCache(path("c.prtcache"));
            EXPECT_EQ(info.kind, CacheFileKind::Sound) << int(control) << ": " << info.problem;
            EXPECT_EQ(uint8_t(info.scene[3]), control) << "the path's bytes, as recorded";
        }
        Bytes b = withScene;
        put32(b, 12, 184 + kCacheMaxSceneBytes + 1);
        expectCorrupt("h.prtcache", resealed(b), small, "a scene path longer than the most");
        b = withScene;
        put32(b, 12, 184 + 12);
        expectCorrupt("h.prtcache", resealed(b), small, "header bytes one short of the scene path");
        Bytes longScene = withScene; // a header that claims 4096 bytes of path, the file grown to match
        longScene.insert(longScene.begin() + 184, kCacheMaxSceneBytes - 13, uint8_t('x'));
        put32(longScene, 12, 184 + kCacheMaxSceneBytes);
        writeAll(path("long.prtcache"), resealed(longScene));
        CacheLoad l = load("long.prtcache", small);
        ASSERT_EQ(l.state, CacheState::Loaded) << l.message;
        EXPECT_EQ(l.scene.size(), kCacheMaxSceneBytes);
    }
    // The text fields: each must end in a zero byte, hold no control character, and only zeros after the text.
    for (size_t field : {72u, 120u}) {
        const size_t bytes = field == 72 ? 48 : 64;
        Bytes full = good;
        std::fill_n(full.begin() + long(field), bytes, uint8_t('x'));
        expectCorrupt("h.prtcache", resealed(full), r, "a text field without a terminating zero");
        Bytes control = good;
        control[field] = 0x07;
        expectCorrupt("h.prtcache", resealed(control), r, "a control character in a text field");
        Bytes after = good;
        after[field + bytes - 2] = 'y';
        expectCorrupt("h.prtcache", resealed(after), r, "text after the terminating zero");
    }
}

TEST_F(CacheTest, SavingIntoAnUnwritablePlaceFailsCleanly) {
    Result r = fakeResult(9, 3, 3);
    std::ofstream(path("blocker")) << "not a folder";
    Status status = saveCache(path("blocker/c.prtcache"), kKey, settingsOf(r), r, "scene.gltf");
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().message.rfind(path("blocker/c.prtcache") + ": ", 0), 0u) << status.error().message;
    EXPECT_EQ(status.error().message.find('\n'), std::string::npos);
    fs::create_directories(path("taken.prtcache/inside"));
    status = saveCache(path("taken.prtcache"), kKey, settingsOf(r), r, "scene.gltf");
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.error().message.rfind(path("taken.prtcache") + ": ", 0), 0u) << status.error().message;
    EXPECT_EQ(filesInFolder(), (std::vector<std::string>{"blocker", "taken.prtcache", "taken.prtcache/inside"}));
}

TEST_F(CacheTest, InconsistentResultsAreNotSaved) {
    Result r = fakeResult(9, 3, 3);
    auto expectRefused = [&](const Result& bad, const Settings& s, const char* why, const std::string& scene = "") {
        Status status = saveCache(path("c.prtcache"), kKey, s, bad, scene);
        EXPECT_FALSE(status.ok()) << why;
        if (!status.ok()) {
            EXPECT_EQ(status.error().message.rfind(path("c.prtcache") + ": ", 0), 0u) << status.error().message;
        }
        EXPECT_FALSE(fs::exists(path("c.prtcache"))) << why;
    };
    Result bad = r;
    bad.coefficients.pop_back();
    expectRefused(bad, settingsOf(r), "a coefficient missing");
    bad = r;
    bad.coefficients[5] = std::numeric_limits<float>::quiet_NaN();
    expectRefused(bad, settingsOf(r), "NaN");
    bad.coefficients[5] = 70000.0f;
    expectRefused(bad, settingsOf(r), "beyond fp16");
    bad = r;
    bad.visibility.pop_back();
    expectRefused(bad, settingsOf(r), "visibility short");
    bad = r;
    bad.visibility[0] |= 0x80000000u;
    expectRefused(bad, settingsOf(r), "visibility past the last object");
    bad = r;
    bad.raysTraced = uint64_t(r.vertexCount) * r.samples + 1;
    expectRefused(bad, settingsOf(r), "too many rays");
    Settings other = settingsOf(r);
    other.samples = 128;
    expectRefused(r, other, "other settings");
    expectRefused(r, settingsOf(r), "a scene path longer than kCacheMaxSceneBytes",
                  "/" + std::string(kCacheMaxSceneBytes, 'x'));
    EXPECT_TRUE(filesInFolder().empty());
}

TEST_F(CacheTest, SavingReplacesAnOlderCache) {
    Result first = fakeResult(9, 3, 3), second = fakeResult(9, 3, 3);
    for (float& c : second.coefficients) c = 0.5f * c + 0.25f;
    saved("c.prtcache", first);
    saved("c.prtcache", second);
    CacheLoad l = load("c.prtcache", second);
    ASSERT_EQ(l.state, CacheState::Loaded) << l.message;
    EXPECT_EQ(l.result.coefficients[1], glm::unpackHalf1x16(glm::packHalf1x16(second.coefficients[1])));
    EXPECT_EQ(filesInFolder(), std::vector<std::string>{"c.prtcache"});
}

// The documented name: "<dir>/<stem>-<16 hex of FNV-1a 64 over the absolute path>.b<B>.s<N>.seed<S>[.fp16].prtcache".
std::string expectedName(const std::string& stem, const std::string& absolutePath, const std::string& settingsPart) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  (unsigned long long)fnv1a64(reinterpret_cast<const uint8_t*>(absolutePath.data()), absolutePath.size()));
    return stem + "-" + hex + settingsPart + ".prtcache";
}

// Runs in the test's folder, and goes back to where it was afterwards.
class CachePathTest : public test::TempDirTest {
protected:
    void SetUp() override {
        TempDirTest::SetUp();
        previous_ = fs::current_path();
        fs::current_path(dir_);
        root_ = fs::canonical(dir_).string();
    }
    void TearDown() override {
        fs::current_path(previous_);
        TempDirTest::TearDown();
    }
    void touch(const std::string& name) {
        fs::create_directories(fs::path(path(name)).parent_path());
        std::ofstream(path(name)) << "{}";
    }
    fs::path previous_;
    std::string root_; // dir_ with symbolic links resolved
};

TEST(CachePathHash, TheTestsFnv1aMeetsItsKnownVectors) {
    EXPECT_EQ(fnv1a64(nullptr, 0), 0xcbf29ce484222325ull);
    EXPECT_EQ(fnv1a64(reinterpret_cast<const uint8_t*>("a"), 1), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(fnv1a64(reinterpret_cast<const uint8_t*>("foobar"), 6), 0x85944171f73967e8ull);
}

TEST_F(CachePathTest, IsTheDocumentedName) {
    touch("scenes/sphere_cube.gltf");
    Settings s{.samples = 256, .bands = 3, .seed = 7};
    const std::string scene = root_ + "/scenes/sphere_cube.gltf";
    EXPECT_EQ(cachePath("cache", "scenes/sphere_cube.gltf", s),
              "cache/" + expectedName("sphere_cube", scene, ".b3.s256.seed7"));
    s.halfPrecision = true;
    EXPECT_EQ(cachePath("/tmp/c", "/x/y/two_boxes.glb", s),
              "/tmp/c/" + expectedName("two_boxes", "/x/y/two_boxes.glb", ".b3.s256.seed7.fp16"));
    EXPECT_EQ(cacheScenePath(""), "");
    EXPECT_EQ(cacheScenePath("scenes/sphere_cube.gltf"), scene);
    EXPECT_EQ(cacheScenePath("/x/./y//z/../two_boxes.glb"), "/x/y/two_boxes.glb"); // lexical past what exists
}

TEST_F(CachePathTest, TwoScenesOfOneFileNameInTwoFoldersGetTwoFiles) {
    touch("one/scene.gltf");
    touch("two/scene.gltf");
    const Settings s;
    const std::string a = cachePath("cache", "one/scene.gltf", s), b = cachePath("cache", "two/scene.gltf", s);
    EXPECT_NE(a, b);
    EXPECT_EQ(fs::path(a).filename().string().rfind("scene-", 0), 0u) << a; // the readable stem stays
    EXPECT_EQ(fs::path(b).filename().string().rfind("scene-", 0), 0u) << b;
    EXPECT_EQ(a, "cache/" + expectedName("scene", root_ + "/one/scene.gltf", ".b5.s1024.seed1"));
    EXPECT_EQ(b, "cache/" + expectedName("scene", root_ + "/two/scene.gltf", ".b5.s1024.seed1"));
}

TEST_F(CachePathTest, EverySpellingOfOneSceneGetsOneFile) {
    touch("a/scene.gltf");
    fs::create_directory_symlink(path("a"), path("link"));
    const Settings s;
    const std::string want = cachePath("cache", "a/scene.gltf", s);
    for (const std::string& spelling : std::vector<std::string>{"./a/../a/scene.gltf", "a//scene.gltf", "./a/./scene.gltf",
                                                                path("a/scene.gltf"), path("a/../a/scene.gltf"),
                                                                "link/scene.gltf"})
        EXPECT_EQ(cachePath("cache", spelling, s), want) << spelling;
    EXPECT_EQ(cacheScenePath("./a/../a/scene.gltf"), root_ + "/a/scene.gltf");
    // A scene file that does not exist (yet) is still one name, spelt lexically.
    EXPECT_EQ(cachePath("cache", "gone/../b/x.gltf", s), cachePath("cache", "b/x.gltf", s));
    EXPECT_EQ(cacheScenePath("gone/../b/x.gltf"), root_ + "/b/x.gltf");
}

TEST_F(CachePathTest, EverySettingGetsItsOwnFile) {
    touch("scene.gltf");
    const Settings base{.samples = 64, .bands = 5, .seed = 1};
    Settings samples = base, bands = base, seed = base, half = base;
    samples.samples = 65;
    bands.bands = 4;
    seed.seed = 2;
    half.halfPrecision = true;
    std::vector<std::string> names;
    for (const Settings& s : {base, samples, bands, seed, half}) names.push_back(cachePath("c", "scene.gltf", s));
    std::sort(names.begin(), names.end());
    EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
    EXPECT_EQ(cachePath("c", "scene.gltf", half), "c/" + expectedName("scene", root_ + "/scene.gltf", ".b5.s64.seed1.fp16"));
}

TEST_F(CachePathTest, LongAndEmptyStems) {
    const std::string longStem(100, 'n');
    const std::string name = fs::path(cachePath("c", "/x/" + longStem + ".gltf", Settings{})).filename().string();
    EXPECT_EQ(name, expectedName(std::string(64, 'n'), "/x/" + longStem + ".gltf", ".b5.s1024.seed1"));
    std::string utf8(63, 'n');
    utf8 += "\xc3\xa9\xc3\xa9"; // "éé": byte 64 is inside the first, so the stem stops before it
    const std::string cut = fs::path(cachePath("c", "/x/" + utf8 + ".gltf", Settings{})).filename().string();
    EXPECT_EQ(cut.substr(0, 64), std::string(63, 'n') + "-") << cut;
    EXPECT_EQ(fs::path(cachePath("c", "/x/.gltf", Settings{})).filename().string().rfind(".gltf-", 0), 0u);
}

TEST_F(CacheTest, InspectTellsSoundOldCorruptForeignAndUnreadableFiles) {
    Result r = fakeResult(9, 3, 3);
    const Bytes good = saved("good.prtcache", r, "/scenes/scene.gltf");
    CacheFileInfo info = inspectCache(path("good.prtcache"));
    EXPECT_EQ(info.kind, CacheFileKind::Sound) << info.problem;
    EXPECT_EQ(info.sizeBytes, good.size());
    EXPECT_EQ(info.formatVersion, kCacheFormatVersion);
    EXPECT_EQ(info.scene, "/scenes/scene.gltf");
    EXPECT_EQ(info.settings.samples, 256u);
    EXPECT_EQ(info.settings.bands, 3);
    EXPECT_EQ(info.settings.seed, 7u);
    EXPECT_FALSE(info.settings.halfPrecision);
    EXPECT_EQ(info.vertexCount, 9u);
    EXPECT_EQ(info.objectCount, 3u);
    EXPECT_EQ(info.writer, vkprt::versionLine());
    EXPECT_EQ(info.device, "fake gpu");

    Bytes old = good;
    put32(old, 8, kCacheFormatVersion - 1);
    writeAll(path("old.prtcache"), resealed(old));
    info = inspectCache(path("old.prtcache"));
    EXPECT_EQ(info.kind, CacheFileKind::OldFormat) << info.problem;
    EXPECT_EQ(info.formatVersion, kCacheFormatVersion - 1);

    Bytes flipped = good;
    flipped[200] ^= 0x10;
    writeAll(path("flipped.prtcache"), flipped);
    info = inspectCache(path("flipped.prtcache"));
    EXPECT_EQ(info.kind, CacheFileKind::Corrupt);
    EXPECT_EQ(info.problem, "checksum mismatch");
    writeAll(path("cut.prtcache"), Bytes(good.begin(), good.begin() + 100));
    EXPECT_EQ(inspectCache(path("cut.prtcache")).kind, CacheFileKind::Corrupt);
    Bytes infinite = good; // sound but for a payload value, which loadCache rejects too
    infinite[get32(good, 12) + 2] = 0x00;
    infinite[get32(good, 12) + 3] = 0x7c;
    writeAll(path("inf.prtcache"), resealed(infinite));
    EXPECT_EQ(inspectCache(path("inf.prtcache")).kind, CacheFileKind::Corrupt);

    writeAll(path("text.prtcache"), Bytes{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
    info = inspectCache(path("text.prtcache"));
    EXPECT_EQ(info.kind, CacheFileKind::Foreign);
    EXPECT_NE(info.problem.find("wrong magic"), std::string::npos) << info.problem;
    writeAll(path("empty.prtcache"), {});
    EXPECT_EQ(inspectCache(path("empty.prtcache")).kind, CacheFileKind::Foreign);
    writeAll(path("short.prtcache"), Bytes{'V', 'K', 'P'});
    EXPECT_EQ(inspectCache(path("short.prtcache")).kind, CacheFileKind::Foreign);

    fs::create_directories(path("folder.prtcache"));
    EXPECT_EQ(inspectCache(path("folder.prtcache")).kind, CacheFileKind::Unreadable);
    ASSERT_EQ(::mkfifo(path("fifo.prtcache").c_str(), 0600), 0);
    EXPECT_EQ(inspectCache(path("fifo.prtcache")).kind, CacheFileKind::Unreadable); // and does not block
    EXPECT_EQ(inspectCache(path("none.prtcache")).kind, CacheFileKind::Unreadable);
}

Scene sphereCube() {
    vkprt::Result<Scene> scene = loadScene(PRT_SOURCE_DIR "/scenes/sphere_cube.gltf");
    EXPECT_TRUE(scene.ok()) << scene.error().message;
    return std::move(scene).value();
}

TEST(CacheKey, EqualForTwoLoadsOfOneScene) {
    Scene a = sphereCube(), b = sphereCube();
    ASSERT_FALSE(a.meshes.empty());
    ASSERT_FALSE(a.objects.empty());
    EXPECT_EQ(cacheKey(a, Settings{}), cacheKey(b, Settings{}));
    b.path = "elsewhere.gltf"; // names and paths are not geometry
    b.objects[0].name = "renamed";
    EXPECT_EQ(cacheKey(a, Settings{}), cacheKey(b, Settings{}));
}

TEST(CacheKey, ChangesWhenGeometryMovesByOneUlp) {
    const Scene scene = sphereCube();
    const uint64_t key = cacheKey(scene, Settings{});
    const Mesh& mesh0 = scene.meshes[0];
    const size_t last = mesh0.positions.size() - 1;
    Scene s = scene;
    s.meshes[0].positions[last].y = std::nextafter(s.meshes[0].positions[last].y, 1e9f);
    EXPECT_NE(cacheKey(s, Settings{}), key) << "position";
    s = scene;
    s.meshes[0].normals[0].x = std::nextafter(s.meshes[0].normals[0].x, -1e9f);
    EXPECT_NE(cacheKey(s, Settings{}), key) << "normal";
    s = scene;
    std::swap(s.meshes[0].indices[0], s.meshes[0].indices[1]);
    EXPECT_NE(cacheKey(s, Settings{}), key) << "index order";
    s = scene;
    s.objects[0].worldFromObject[3][0] = std::nextafter(s.objects[0].worldFromObject[3][0], 1e9f);
    EXPECT_NE(cacheKey(s, Settings{}), key) << "translation";
    s = scene;
    s.objects[0].worldFromObject[0][1] = std::nextafter(s.objects[0].worldFromObject[0][1], 1e9f);
    EXPECT_NE(cacheKey(s, Settings{}), key) << "rotation";
    if (scene.meshes.size() > 1) {
        s = scene;
        s.objects[0].mesh = s.objects[0].mesh == 0 ? 1 : 0;
        EXPECT_NE(cacheKey(s, Settings{}), key) << "mesh index";
    }
    s = scene;
    s.objects.pop_back();
    EXPECT_NE(cacheKey(s, Settings{}), key) << "an object fewer";
}

TEST(CacheKey, ChangesWithEverySetting) {
    const Scene scene = sphereCube();
    const Settings base;
    const uint64_t key = cacheKey(scene, base);
    Settings s = base;
    s.bands = 4;
    EXPECT_NE(cacheKey(scene, s), key) << "bands";
    s = base;
    s.samples += 1;
    EXPECT_NE(cacheKey(scene, s), key) << "samples";
    s = base;
    s.seed += 1;
    EXPECT_NE(cacheKey(scene, s), key) << "seed";
    s = base;
    s.halfPrecision = !s.halfPrecision;
    EXPECT_NE(cacheKey(scene, s), key) << "fp16";
}

TEST(CacheKey, IsTheDocumentedFnv1aSequence) {
    // An empty scene: kCacheFormatVersion, mesh count, object count, bands, samples, seed, halfPrecision.
    Bytes b;
    auto u32 = [&](uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i))); };
    auto u64 = [&](uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back(uint8_t(v >> (8 * i))); };
    u32(kCacheFormatVersion);
    u64(0);
    u64(0);
    u32(5);
    u32(1024);
    u32(1);
    u32(0);
    EXPECT_EQ(cacheKey(Scene{}, Settings{.samples = 1024, .bands = 5, .seed = 1}), fnv1a64(b.data(), b.size()));

    // One mesh with one vertex and one object with the identity transform.
    Scene one;
    one.meshes.push_back(Mesh{.positions = {{1.0f, -2.0f, 0.5f}}, .normals = {{0.0f, 1.0f, 0.0f}}, .indices = {0, 0, 0}});
    one.objects.push_back(Object{.mesh = 0});
    b.clear();
    u32(kCacheFormatVersion);
    u64(1);
    u64(1);
    for (float f : {1.0f, -2.0f, 0.5f}) u32(std::bit_cast<uint32_t>(f));
    u64(1);
    for (float f : {0.0f, 1.0f, 0.0f}) u32(std::bit_cast<uint32_t>(f));
    u64(3);
    for (int i = 0; i < 3; ++i) u32(0);
    u64(1);
    u32(0);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) u32(std::bit_cast<uint32_t>(c == r ? 1.0f : 0.0f));
    u32(3);
    u32(64);
    u32(9);
    u32(1);
    EXPECT_EQ(cacheKey(one, Settings{.samples = 64, .bands = 3, .seed = 9, .halfPrecision = true}),
              fnv1a64(b.data(), b.size()));
}

} // namespace
} // namespace vkprt::transfer

namespace vkprt::transfer {
namespace {

// A stopped bake's state of 5 vertices at 3 bands, 2 objects, 40 jobs, 512 samples in ranges of 256.
BakeState fakeState() {
    BakeState s;
    s.samplesPerDispatch = 256;
    s.nextItem = 57;
    s.doneVertexSamples = 1234;
    s.seconds = 3.25;
    uint32_t state = 99;
    for (uint32_t i = 0; i < 5 * 2 * 9; ++i) s.sums.push_back(lcg(state));
    for (uint32_t i = 0; i < 5 * 12; ++i) s.outputs.push_back(lcg(state));
    s.visibility = {3u, 2u};
    for (uint32_t i = 0; i < TRANSFER_RAY_COUNTERS; ++i) s.counters.push_back(i * 3);
    s.counters.push_back(0); // the loop-budget flag
    return s;
}
constexpr BakeStateShape kShape{5 * 2 * 9, 5 * 12, 2, TRANSFER_RAY_COUNTERS + 1, 40};
const Settings kPartialSettings{.samples = 512, .bands = 3, .seed = 7, .halfPrecision = false};

class PartialBakeTest : public test::TempDirTest {
protected:
    PartialLoad load(const std::string& name, uint64_t key = kKey, Settings settings = kPartialSettings,
                     BakeStateShape shape = kShape) {
        return loadPartialBake(path(name), key, settings, 5, 2, shape);
    }
};

// The documented layout: header fields at their offsets, the scene path, the words in order, the checksum; and a
// round trip gives the state back word for word.
TEST_F(PartialBakeTest, LayoutIsTheDocumentedOneAndARoundTripIsExact) {
    const BakeState s = fakeState();
    ASSERT_TRUE(savePartialBake(path("p.partial"), kKey, kPartialSettings, 5, 2, kShape, s, "/x/scene.gltf").ok());
    const Bytes b = readAll(path("p.partial"));
    const std::string scene = cacheScenePath("/x/scene.gltf");
    ASSERT_EQ(b.size(), 96 + scene.size() + 4 * (90 + 60 + 2 + TRANSFER_RAY_COUNTERS + 1) + 8);
    EXPECT_EQ(std::string(b.begin(), b.begin() + 6), "VKPRTR");
    EXPECT_EQ(b[6], 0);
    EXPECT_EQ(b[7], 1);
    EXPECT_EQ(get32(b, 8), kPartialFormatVersion);
    EXPECT_EQ(get32(b, 12), scene.size());
    EXPECT_EQ(get64(b, 16), kKey);
    EXPECT_EQ(get32(b, 24), 3u);
    EXPECT_EQ(get32(b, 28), 512u);
    EXPECT_EQ(get32(b, 32), 7u);
    EXPECT_EQ(get32(b, 36), 0u);
    EXPECT_EQ(get32(b, 40), 5u);
    EXPECT_EQ(get32(b, 44), 2u);
    EXPECT_EQ(get32(b, 48), 256u);
    EXPECT_EQ(get32(b, 52), 0u);
    EXPECT_EQ(get64(b, 56), 57u);
    EXPECT_EQ(get64(b, 64), 1234u);
    EXPECT_EQ(std::bit_cast<double>(get64(b, 72)), 3.25);
    EXPECT_EQ(get32(b, 80), 90u);
    EXPECT_EQ(get32(b, 84), 60u);
    EXPECT_EQ(get32(b, 88), 2u);
    EXPECT_EQ(get32(b, 92), uint32_t(TRANSFER_RAY_COUNTERS + 1));
    EXPECT_EQ(std::string(b.begin() + 96, b.begin() + 96 + scene.size()), scene);
    const size_t words = 96 + scene.size();
    EXPECT_EQ(get32(b, words), s.sums[0]);
    EXPECT_EQ(get32(b, words + 4 * 90), s.outputs[0]);
    EXPECT_EQ(get32(b, words + 4 * 150), 3u);
    EXPECT_EQ(get64(b, b.size() - 8), fnv1a64(b.data(), b.size() - 8));

    const PartialLoad l = load("p.partial");
    ASSERT_EQ(l.state, CacheState::Loaded) << l.message;
    EXPECT_EQ(l.bake.sums, s.sums);
    EXPECT_EQ(l.bake.outputs, s.outputs);
    EXPECT_EQ(l.bake.visibility, s.visibility);
    EXPECT_EQ(l.bake.counters, s.counters);
    EXPECT_EQ(l.bake.nextItem, 57u);
    EXPECT_EQ(l.bake.samplesPerDispatch, 256u);
    EXPECT_EQ(l.bake.doneVertexSamples, 1234u);
    EXPECT_EQ(l.bake.seconds, 3.25);
    EXPECT_EQ(l.scene, scene);
    const CacheFileInfo info = inspectPartialBake(path("p.partial"));
    EXPECT_EQ(info.kind, CacheFileKind::Sound);
    EXPECT_TRUE(info.partial);
    EXPECT_DOUBLE_EQ(info.doneFraction, 1234.0 / (5 * 512));
    EXPECT_EQ(info.scene, scene);
    EXPECT_EQ(partialBakePath("/c/a.prtcache"), "/c/a.prtcache.partial");
    EXPECT_EQ(load("none.partial").state, CacheState::Missing);
    EXPECT_TRUE(load("none.partial").message.empty());
}

// Another bake's partial file is Stale, an unsound one Corrupt, each in one line naming the file; never a crash
// and never a state to resume: every truncation, every flipped byte, hostile fields under a valid checksum.
TEST_F(PartialBakeTest, OtherBakesAreStaleAndUnsoundFilesCorrupt) {
    const BakeState s = fakeState();
    ASSERT_TRUE(savePartialBake(path("p.partial"), kKey, kPartialSettings, 5, 2, kShape, s, "").ok());
    const Bytes whole = readAll(path("p.partial"));
    auto expectLine = [&](const PartialLoad& l, CacheState state, const std::string& what) {
        EXPECT_EQ(l.state, state) << what << ": " << l.message;
        EXPECT_EQ(l.message.rfind(path("p.partial") + ": ", 0), 0u) << l.message;
        EXPECT_EQ(l.message.find('\n'), std::string::npos) << l.message;
        EXPECT_NE(l.message.find("; baking from the start"), std::string::npos) << l.message;
        EXPECT_TRUE(l.bake.sums.empty()) << what;
    };
    expectLine(load("p.partial", kKey + 1), CacheState::Stale, "key");
    Settings other = kPartialSettings;
    other.seed = 8;
    expectLine(load("p.partial", kKey, other), CacheState::Stale, "seed");
    EXPECT_EQ(loadPartialBake(path("p.partial"), kKey, kPartialSettings, 6, 2, kShape).state, CacheState::Stale);
    BakeStateShape shape = kShape;
    shape.outputWords = 5 * 8; // fp16 outputs, say
    expectLine(load("p.partial", kKey, kPartialSettings, shape), CacheState::Corrupt, "shape");
    for (size_t length = 0; length < whole.size(); length += 7) {
        writeAll(path("p.partial"), Bytes(whole.begin(), whole.begin() + length));
        expectLine(load("p.partial"), CacheState::Corrupt, "length " + std::to_string(length));
    }
    for (size_t at = 0; at < whole.size(); ++at) {
        Bytes flipped = whole;
        flipped[at] ^= 0x10;
        writeAll(path("p.partial"), flipped);
        const PartialLoad l = load("p.partial");
        ASSERT_TRUE(l.state == CacheState::Corrupt || l.state == CacheState::Stale) << "byte " << at << ": " << l.message;
    }
    struct Hostile {
        size_t at;
        uint64_t value;
        int bytes;
        const char* what;
    } hostile[] = {{48, 0, 4, "no samples per dispatch"},     {48, 1024, 4, "more per dispatch than samples"},
                   {56, 0, 8, "at the start"},                {56, 80, 8, "past the last item (2 ranges x 40 jobs)"},
                   {64, 5 * 512 + 1, 8, "more work done"},   {52, 1, 4, "reserved"},
                   {36, 2, 4, "unknown flags"},               {24, 0, 4, "no bands"},
                   {80, 91, 4, "a word count off"},           {72, std::bit_cast<uint64_t>(-1.0), 8, "negative time"}};
    for (const Hostile& h : hostile) {
        Bytes b = whole;
        if (h.bytes == 4) put32(b, h.at, uint32_t(h.value));
        else put64(b, h.at, h.value);
        writeAll(path("p.partial"), resealed(b));
        expectLine(load("p.partial"), CacheState::Corrupt, h.what);
    }
    Bytes budget = whole; // the loop-budget flag set: that state is not one to go on from
    put32(budget, budget.size() - 8 - 4, 1);
    writeAll(path("p.partial"), resealed(budget));
    expectLine(load("p.partial"), CacheState::Corrupt, "loop budget");
    writeAll(path("p.partial"), Bytes{'V', 'K', 'P', 'R', 'T', 'C', 0, 1}); // a cache's magic
    expectLine(load("p.partial"), CacheState::Corrupt, "a cache's magic");
    EXPECT_EQ(inspectPartialBake(path("p.partial")).kind, CacheFileKind::Foreign);
    fs::create_directories(path("folder.partial"));
    EXPECT_EQ(loadPartialBake(path("folder.partial"), kKey, kPartialSettings, 5, 2, kShape).state, CacheState::Corrupt);
    BakeState wrong = s;
    wrong.sums.pop_back();
    EXPECT_FALSE(savePartialBake(path("w.partial"), kKey, kPartialSettings, 5, 2, kShape, wrong, "").ok());
    EXPECT_FALSE(fs::exists(path("w.partial")));
}

} // namespace
} // namespace vkprt::transfer
