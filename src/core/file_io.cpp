// src/core/file_io.cpp: whole-file reads and atomic writes (POSIX: open, fsync, rename).
#include "core/file_io.h"

#include <fcntl.h>
#include <signal.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/fault.h"

namespace vkprt {

Result<std::vector<uint8_t>> readFileBytes(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return fileError(path, "file not found");
    if (std::filesystem::is_directory(path, ec)) return fileError(path, "is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) return fileError(path, std::string("cannot open: ") + std::strerror(errno));
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) return fileError(path, "read error");
    return bytes;
}

namespace {
bool fsyncPath(const std::string& path, bool directory) {
    int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0) return false;
    bool ok = ::fsync(fd) == 0 || errno == EINVAL; // some file systems cannot fsync folders
    ::close(fd);
    return ok;
}
} // namespace

Status writeFileAtomically(const std::string& path,
                           const std::function<Status(const std::string& tmpPath)>& write) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path target(path);
    fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    fs::create_directories(folder, ec);
    if (ec) return fileError(path, "cannot create folder " + folder.string() + ": " + ec.message());
    // The temporary name keeps the real extension last so that writers that look at it still work.
    std::string tmpName = ".";
    tmpName += target.stem().string();
    tmpName += ".tmp" + std::to_string(::getpid());
    tmpName += target.extension().string();
    std::string tmp = (folder / tmpName).string();
    Status status;
    try {
        status = write(tmp);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    if (!status) {
        fs::remove(tmp, ec);
        return status;
    }
    if (!fsyncPath(tmp, false)) {
        fs::remove(tmp, ec);
        return fileError(path, std::string("cannot sync the written file: ") + std::strerror(errno));
    }
    if (fault::hit("kill-before-rename")) ::kill(::getpid(), SIGKILL); // VKPRT_FAULT (core/fault.h): a crash here
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        return fileError(path, "cannot rename the temporary file into place: " + ec.message());
    }
    fsyncPath(folder.string(), true);
    return {};
}

Status writeBytesAtomically(const std::string& path, const void* data, size_t sizeBytes) {
    return writeFileAtomically(path, [&](const std::string& tmp) -> Status {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) return fileError(path, std::string("cannot write: ") + std::strerror(errno));
        size_t written = std::fwrite(data, 1, sizeBytes, f);
        bool ok = written == sizeBytes && std::fflush(f) == 0;
        ok = (std::fclose(f) == 0) && ok;
        if (!ok) return fileError(path, std::string("write failed: ") + std::strerror(errno));
        return {};
    });
}

std::string fileExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

} // namespace vkprt

namespace vkprt {
uint64_t hostResidentBytes() {
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0;
    unsigned long long size = 0, resident = 0;
    const int n = std::fscanf(f, "%llu %llu", &size, &resident);
    std::fclose(f);
    return n == 2 ? uint64_t(resident) * uint64_t(::sysconf(_SC_PAGESIZE)) : 0;
}

#if defined(PRT_SANITIZE)
// The sanitizer runtime's (sanitizer/allocator_interface.h, which GCC does not ship).
extern "C" size_t __sanitizer_get_current_allocated_bytes();
#endif

uint64_t hostHeapBytes() {
#if defined(PRT_SANITIZE)
    return __sanitizer_get_current_allocated_bytes(); // the sanitizer's allocator replaces glibc's
#elif defined(__GLIBC__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 33)
    const struct mallinfo2 m = ::mallinfo2();
    return uint64_t(m.uordblks) + uint64_t(m.hblkhd);
#else
    return 0;
#endif
}
} // namespace vkprt
