// tests/fuzz/fuzz_cache.cpp: the bake cache's readers (transfer/cache.h) as `vkprt bake` and `vkprt cache list`
// meet a file: inspectCache then loadCache for a cache file, inspectPartialBake then loadPartialBake for a
// partial bake (chosen by the magic). A mutation would almost never keep the FNV-1a checksum right, so inputs of
// even length have it recomputed first, and the readers' checks past the checksum are driven too.
// Promises checked: every message is one line starting with the path; a file inspectCache calls sound loads
// (with its own key, settings and counts) and holds vertexCount * bands^2 finite coefficients and
// objectCount * visibilityWords visibility words; a loaded partial bake has the sizes its header gives.
#include <cstring>
#include <vector>

#include "fuzz_common.h"
#include "transfer/cache.h"

using namespace vkprt;
using namespace vkprt::transfer;

namespace {

uint64_t fnv1a(const uint8_t* p, size_t n) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

template <class T>
T readLe(const std::vector<uint8_t>& b, size_t offset) {
    T v = 0;
    for (size_t i = 0; i < sizeof(T) && offset + i < b.size(); ++i) v |= T(b[offset + i]) << (8 * i);
    return v;
}

void requireMessage(const std::string& message, const std::string& path) {
    if (message.empty()) return;
    fuzz::requireOneLine(Error{message}, path + ": ");
}

void cacheFile(const std::string& path, const std::vector<uint8_t>& bytes) {
    const CacheFileInfo info = inspectCache(path);
    fuzz::require(info.kind != CacheFileKind::Unreadable, "a written file reported unreadable: " + info.problem);
    fuzz::require(info.problem.find('\n') == std::string::npos, "a problem of more than one line");
    fuzz::note(info.kind == CacheFileKind::Sound ? "sound cache" : "not sound: " + info.problem);
    if (info.kind != CacheFileKind::Sound) {
        const CacheLoad load = loadCache(path, 0, Settings{}, 0, 0);
        fuzz::require(load.state != CacheState::Loaded, "loadCache loaded a file inspectCache calls unsound");
        requireMessage(load.message, path);
        return;
    }
    const uint64_t key = readLe<uint64_t>(bytes, 16);
    const CacheLoad load = loadCache(path, key, info.settings, info.vertexCount, info.objectCount);
    requireMessage(load.message, path);
    fuzz::require(load.state == CacheState::Loaded, "inspectCache calls it sound, loadCache does not: " + load.message);
    const transfer::Result& r = load.result;
    const size_t perVertex = size_t(info.settings.bands) * info.settings.bands;
    fuzz::require(r.bands == info.settings.bands && r.vertexCount == info.vertexCount, "the header's sizes not kept");
    fuzz::require(r.coefficients.size() == size_t(info.vertexCount) * perVertex, "a coefficient count not as the header");
    for (float c : r.coefficients) fuzz::require(std::isfinite(c), "a coefficient not finite");
    fuzz::require(r.visibilityWords == (info.objectCount + 31) / 32 &&
                      r.visibility.size() == size_t(info.objectCount) * r.visibilityWords,
                  "visibility not objectCount x ceil(objectCount / 32) words");
    // Another key or vertex count is another scene's file: stale, never loaded.
    fuzz::require(loadCache(path, key ^ 1, info.settings, info.vertexCount, info.objectCount).state == CacheState::Stale,
                  "a cache loaded under another key");
}

void partialFile(const std::string& path, const std::vector<uint8_t>& bytes) {
    const CacheFileInfo info = inspectPartialBake(path);
    fuzz::require(info.partial && info.kind != CacheFileKind::Unreadable, "a written partial bake unreadable");
    BakeStateShape shape{readLe<uint32_t>(bytes, 80), readLe<uint32_t>(bytes, 84), readLe<uint32_t>(bytes, 88),
                         readLe<uint32_t>(bytes, 92), (uint64_t(info.vertexCount) + 63) / 64};
    const PartialLoad load = loadPartialBake(path, readLe<uint64_t>(bytes, 16), info.settings, info.vertexCount,
                                             info.objectCount, shape);
    requireMessage(load.message, path);
    fuzz::note(load.state == CacheState::Loaded ? "partial bake loaded" : "partial bake not loaded: " + load.message);
    if (info.kind != CacheFileKind::Sound) {
        fuzz::require(load.state != CacheState::Loaded, "loadPartialBake loaded a file inspectPartialBake calls unsound");
        return;
    }
    if (load.state != CacheState::Loaded) return; // sound, but not of this shape's bake (jobCount is a guess)
    const BakeState& b = load.bake;
    fuzz::require(b.sums.size() == shape.sumWords && b.outputs.size() == shape.outputWords &&
                      b.visibility.size() == shape.visibilityWords && b.counters.size() == shape.counterWords,
                  "a partial bake's words not as its header");
    fuzz::require(b.doneVertexSamples <= uint64_t(info.vertexCount) * info.settings.samples,
                  "more work done than the bake has");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<uint8_t> bytes(data, data + size);
    if (size >= 8 && size % 2 == 0) {
        const uint64_t sum = fnv1a(bytes.data(), size - 8);
        for (int i = 0; i < 8; ++i) bytes[size - 8 + i] = uint8_t(sum >> (8 * i));
    }
    const bool partial = size >= 6 && std::memcmp(data, "VKPRTR", 6) == 0;
    const std::string path = fuzz::writeInput(fuzz::workDir() / (partial ? "x.prtcache.partial" : "x.prtcache"),
                                              bytes.data(), bytes.size());
    if (partial) partialFile(path, bytes);
    else cacheFile(path, bytes);
    return 0;
}
