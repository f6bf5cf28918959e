// src/app/cache_command.cpp: `vkprt cache list|clear`: the bake cache folder's files, what each was baked from
// and by whom, and deleting them. What a file is comes from transfer::inspectCache (src/transfer/cache.h).
#include "app/command_common.h"
#include "app/command_list.h"

#include <signal.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "core/json.h"
#include "core/log.h"
#include "transfer/cache.h"

namespace vkprt::app {

const cli::Command kCacheSpec = {
    "cache", "list|clear", 1, 1, "list the bake cache's files, or delete them",
    "list: one line per cache file (*.prtcache) in the cache folder: its name and size, the scene file it was\n"
    "baked from and whether that still exists, samples, bands and seed, which vkprt baked it on which device;\n"
    "and per partial bake (*.prtcache.partial: a stopped bake's finished part, which the next bake of the same\n"
    "scene and settings resumes) its share of the bake; old-format, corrupt and foreign files are listed as\n"
    "such, and temporary files of a write in progress or left by a crash. The last line counts them.\n"
    "clear: deletes the vkprt cache files and partial bakes there (those that start with their magic: sound,\n"
    "old-format or corrupt) and the temporary files of processes that are gone, or with --scene only the caches\n"
    "of SCENE, and prints each one it deleted; nothing else\n"
    "in the folder is touched. A folder that does not exist or cannot be read is an error (exit status 2)."};

namespace {
namespace fs = std::filesystem;
using transfer::CacheFileInfo;
using transfer::CacheFileKind;

std::string sizeText(uint64_t bytes) {
    char text[32];
    if (bytes < 1024)
        std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
    else if (bytes < (1u << 20))
        std::snprintf(text, sizeof text, "%.1f KiB", double(bytes) / 1024.0);
    else
        std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / double(1u << 20));
    return text;
}

// A recorded path on a text line: its control characters as '?', so that a line stays one line (--json has them
// exactly).
using log::printable;

// What a file is, after its name and size on the line `cache list` prints.
std::string describe(const CacheFileInfo& info) {
    if (info.partial && info.kind == CacheFileKind::Sound) {
        std::error_code ec;
        const bool exists = !info.scene.empty() && fs::exists(info.scene, ec);
        char done[32];
        std::snprintf(done, sizeof done, "%d%%", int(info.doneFraction * 100.0));
        const transfer::Settings& s = info.settings;
        return std::string("partial bake, ") + done + " done (the next bake resumes it), " +
               (info.scene.empty() ? std::string("scene not recorded") :
                                     "scene " + printable(info.scene) + (exists ? " (exists)" : " (missing)")) +
               ", " + std::to_string(s.samples) + " samples, " + std::to_string(s.bands) + " bands, seed " +
               std::to_string(s.seed) + (s.halfPrecision ? ", fp16" : "") + ", " + std::to_string(info.vertexCount) +
               " vertices";
    }
    const std::string what = info.partial ? "partial bake" : "cache";
    switch (info.kind) {
    case CacheFileKind::Sound: {
        std::error_code ec;
        const bool exists = !info.scene.empty() && fs::exists(info.scene, ec);
        const transfer::Settings& s = info.settings;
        return (info.scene.empty() ? std::string("scene not recorded") :
                                     "scene " + printable(info.scene) + (exists ? " (exists)" : " (missing)")) +
               ", " + std::to_string(s.samples) + " samples, " + std::to_string(s.bands) + " bands, seed " +
               std::to_string(s.seed) + (s.halfPrecision ? ", fp16" : "") + ", " + std::to_string(info.vertexCount) +
               " vertices, baked by " + info.writer + " on " + info.device;
    }
    case CacheFileKind::OldFormat: return "stale: written by an older vkprt (" + info.problem + "), no longer read";
    case CacheFileKind::Corrupt: return (info.partial ? "corrupt partial bake (" : "corrupt (") + info.problem + ")";
    case CacheFileKind::Foreign: return "not a vkprt " + what + " (" + info.problem + ")";
    case CacheFileKind::Unreadable: return "unreadable (" + info.problem + ")";
    }
    return "";
}

// A file `cache clear` may delete: it starts with the cache's magic.
bool isVkprtCache(const CacheFileInfo& info) {
    return info.kind == CacheFileKind::Sound || info.kind == CacheFileKind::OldFormat ||
           info.kind == CacheFileKind::Corrupt;
}

// The process id in a temporary file's name (writeFileAtomically: ".<stem>.tmp<pid>.prtcache" and
// ".<stem>.prtcache.tmp<pid>.partial"), or 0 when `file` is not named so.
long temporaryOwner(const fs::path& file) {
    const std::string name = file.filename().string();
    if (name.empty() || name[0] != '.') return 0;
    const size_t at = name.rfind(".tmp");
    if (at == std::string::npos) return 0;
    size_t end = at + 4;
    while (end < name.size() && std::isdigit(uint8_t(name[end]))) ++end;
    if (end == at + 4 || end >= name.size() || name[end] != '.') return 0;
    return std::strtol(name.c_str() + at + 4, nullptr, 10);
}

// Whether process `pid` is running (signal 0: it exists, ours or another user's).
bool running(long pid) { return ::kill(pid_t(pid), 0) == 0 || errno == EPERM; }

// What a file of cacheFiles() is: a cache or a partial bake, by its name.
CacheFileInfo inspect(const fs::path& file) {
    return file.extension() == ".partial" ? transfer::inspectPartialBake(file.string())
                                          : transfer::inspectCache(file.string());
}

// The *.prtcache and *.prtcache.partial files in `dir` (not its subfolders; not symbolic links, which may point
// anywhere), by name.
Result<std::vector<fs::path>> cacheFiles(const std::string& dir) {
    std::error_code ec;
    const fs::file_status status = fs::status(dir, ec);
    if (status.type() == fs::file_type::not_found) return fileError(dir, "no such cache folder");
    if (ec) return fileError(dir, "cannot read the cache folder: " + ec.message());
    if (!fs::is_directory(status)) return fileError(dir, "not a folder");
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code typeError;
        const fs::path& path = it->path();
        const bool named = path.extension() == ".prtcache" ||
                           (path.extension() == ".partial" && path.stem().extension() == ".prtcache") ||
                           (path.extension() == ".partial" && temporaryOwner(path) != 0 &&
                            path.stem().stem().extension() == ".prtcache");
        if (named && it->is_regular_file(typeError) && !it->is_symlink(typeError)) files.push_back(path);
    }
    if (ec) return fileError(dir, "cannot read the cache folder: " + ec.message());
    std::sort(files.begin(), files.end());
    return files;
}

class CacheFront final : public Front {
public:
    CacheFront() {
        cacheDir_ = defaultCacheDir();
        options_.group("cache");
        options_.text("--cache", "DIR", "the cache folder (as render's --cache)", cacheDir_).defaultText =
            "$XDG_CACHE_HOME/vkprt";
        options_.text("--scene", "SCENE", "only the caches baked from this scene file (any spelling of its path)",
                      scene_, "every cache");
        options_.flag("--json", "list: print the files as one JSON object on the last line of stdout", json_);
    }
    int run(const std::vector<std::string>& positional) override;

private:
    // Whether a sound file's recorded scene is the one --scene names (always, without --scene).
    bool selected(const CacheFileInfo& info) const {
        return scene_.empty() || (info.kind == CacheFileKind::Sound && info.scene == transfer::cacheScenePath(scene_));
    }
    int list(const std::vector<fs::path>& files) const;
    int clear(const std::vector<fs::path>& files) const;

    std::string cacheDir_;
    std::string scene_;
    bool json_ = false;
};

const char* stateName(CacheFileKind k) {
    switch (k) {
    case CacheFileKind::Sound: return "sound";
    case CacheFileKind::OldFormat: return "old-format";
    case CacheFileKind::Corrupt: return "corrupt";
    case CacheFileKind::Foreign: return "foreign";
    case CacheFileKind::Unreadable: return "unreadable";
    }
    return "unknown";
}

// One file of `cache list --json`.
void fileJson(json::Writer& w, const fs::path& file, const CacheFileInfo& info) {
    w.beginObject();
    w.field("file", file.filename().string())
        .field("path", file.string())
        .field("kind", info.partial ? "partial" : "cache")
        .field("state", stateName(info.kind))
        .field("bytes", info.sizeBytes);
    if (info.kind == CacheFileKind::Sound) {
        std::error_code ec;
        w.key("scene");
        if (info.scene.empty()) w.null();
        else w.value(info.scene);
        w.field("scene_exists", !info.scene.empty() && fs::exists(info.scene, ec))
            .field("samples", info.settings.samples)
            .field("bands", info.settings.bands)
            .field("seed", info.settings.seed)
            .field("half_precision", info.settings.halfPrecision)
            .field("vertices", info.vertexCount);
        if (info.partial) w.field("done_fraction", info.doneFraction);
        else w.field("writer", info.writer).field("device", info.device);
    } else {
        w.field("problem", info.problem);
    }
    w.endObject();
}

int CacheFront::run(const std::vector<std::string>& positional) {
    applyVerbosity(device_);
    const std::string& action = positional[0];
    if (action != "list" && action != "clear")
        return userError(Error{"cache: '" + action + "' is not list or clear (see `vkprt cache --help`)"});
    Result<std::vector<fs::path>> files = cacheFiles(cacheDir_);
    if (!files) return userError(files.error());
    return action == "list" ? list(*files) : clear(*files);
}

int CacheFront::list(const std::vector<fs::path>& files) const {
    size_t count = 0;
    uint64_t totalBytes = 0;
    json::Writer w;
    w.beginObject().field("folder", cacheDir_).key("files").beginArray();
    for (const fs::path& file : files) {
        if (const long pid = temporaryOwner(file)) { // a write in progress, or one a crash left
            if (!scene_.empty()) continue;
            std::error_code ec;
            const uint64_t bytes = fs::file_size(file, ec);
            const bool live = running(pid);
            const std::string what = live ? "temporary file being written by process " + std::to_string(pid)
                                          : "temporary file left by process " + std::to_string(pid) +
                                                ", which is gone (cache clear deletes it)";
            std::printf("%s: %s, %s\n", file.filename().string().c_str(), sizeText(ec ? 0 : bytes).c_str(), what.c_str());
            w.beginObject()
                .field("file", file.filename().string())
                .field("path", file.string())
                .field("kind", "temporary")
                .field("state", live ? "writing" : "left")
                .field("pid", pid)
                .field("bytes", ec ? uint64_t(0) : bytes)
                .endObject();
            ++count;
            totalBytes += ec ? 0 : bytes;
            continue;
        }
        const CacheFileInfo info = inspect(file);
        if (!selected(info)) continue;
        std::printf("%s: %s, %s\n", file.filename().string().c_str(), sizeText(info.sizeBytes).c_str(),
                    describe(info).c_str());
        fileJson(w, file, info);
        ++count;
        totalBytes += info.sizeBytes;
    }
    std::printf("%s: %zu file%s, %s\n", cacheDir_.c_str(), count, count == 1 ? "" : "s", sizeText(totalBytes).c_str());
    w.endArray().field("count", count).field("bytes", totalBytes).endObject();
    if (json_) std::printf("%s\n", w.text().c_str());
    return kExitOk;
}

int CacheFront::clear(const std::vector<fs::path>& files) const {
    size_t count = 0;
    uint64_t totalBytes = 0;
    int status = kExitOk;
    for (const fs::path& file : files) {
        const std::string name = file.filename().string();
        if (const long pid = temporaryOwner(file)) { // a crash's leftover goes; a write in progress stays
            std::error_code ec;
            if (!scene_.empty() || running(pid)) continue;
            const uint64_t bytes = fs::file_size(file, ec);
            if (fs::remove(file, ec) && !ec) {
                std::printf("deleted %s: left by process %ld, which is gone\n", name.c_str(), pid);
                ++count;
                totalBytes += bytes;
            }
            continue;
        }
        const CacheFileInfo info = inspect(file);
        if (!isVkprtCache(info)) {
            if (scene_.empty()) std::printf("kept %s: %s\n", name.c_str(), describe(info).c_str());
            continue;
        }
        if (!selected(info)) continue;
        std::error_code ec;
        if (!fs::remove(file, ec) || ec) {
            std::fprintf(stderr, "vkprt: %s: cannot delete: %s\n", file.string().c_str(),
                         ec ? ec.message().c_str() : "it vanished");
            status = kExitFailure;
            continue;
        }
        const bool named = info.kind == CacheFileKind::Sound && !info.scene.empty();
        const std::string what = named ? (info.partial ? "partial bake of scene " : "scene ") + printable(info.scene) : describe(info);
        std::printf("deleted %s: %s\n", name.c_str(), what.c_str());
        ++count;
        totalBytes += info.sizeBytes;
    }
    std::printf("%s: deleted %zu cache file%s, %s\n", cacheDir_.c_str(), count, count == 1 ? "" : "s",
                sizeText(totalBytes).c_str());
    return status;
}

} // namespace

std::unique_ptr<Front> makeCacheFront() { return std::make_unique<CacheFront>(); }

} // namespace vkprt::app
