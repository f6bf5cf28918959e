// src/core/paths.cpp: the build-tree or installed layout, told apart by where the executable lies.
#include "core/paths.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace vkprt::paths {
namespace fs = std::filesystem;

namespace {

const char* spirvOverride() {
    const char* dir = std::getenv("VKPRT_SPIRV_DIR");
    return dir && *dir ? dir : nullptr;
}

// <exe folder>/PRT_DATA_FROM_BIN, normalised ("/opt/vkprt/bin/../share/vkprt" -> "/opt/vkprt/share/vkprt").
Result<std::string> installedRoot() {
    Result<std::string> exe = executable();
    if (!exe) return exe.error();
    return (fs::path(*exe).parent_path() / PRT_DATA_FROM_BIN).lexically_normal().string();
}

} // namespace

Result<std::string> executable() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return Error{"/proc/self/exe: cannot read the executable's path (" + ec.message() +
                         "), so vkprt cannot find its SPIR-V and data"};
    return exe.string();
}

bool inBuildTree() {
    Result<std::string> exe = executable();
    if (!exe) return false;
    std::error_code ec;
    fs::path build = fs::weakly_canonical(PRT_BINARY_DIR, ec);
    if (ec) build = fs::path(PRT_BINARY_DIR).lexically_normal();
    fs::path dir = fs::path(*exe).parent_path();
    auto [b, d] = std::mismatch(build.begin(), build.end(), dir.begin(), dir.end());
    return b == build.end() || (std::next(b) == build.end() && b->empty()); // a trailing "/" gives one empty part
}

Result<std::string> dataRoot() {
    if (inBuildTree()) return std::string(PRT_SOURCE_DIR);
    return installedRoot();
}

Result<std::string> spirvDir() {
    if (const char* dir = spirvOverride()) return std::string(dir);
    if (inBuildTree()) return std::string(PRT_SPIRV_DIR);
    Result<std::string> root = installedRoot();
    if (!root) return root.error();
    return (fs::path(*root) / "spirv").string();
}

std::string spirvOrigin() {
    if (spirvOverride()) return "VKPRT_SPIRV_DIR names the SPIR-V folder";
    if (inBuildTree()) return "a vkprt in its build tree reads the build's SPIR-V: rebuild it, or set VKPRT_SPIRV_DIR";
    return std::string("a vkprt outside its build tree reads ") + PRT_DATA_FROM_BIN +
           "/spirv from its own folder, as `cmake --install` lays it out; or set VKPRT_SPIRV_DIR";
}

std::string dataOrigin() {
    if (inBuildTree()) return "a vkprt in its build tree reads the source tree";
    return std::string("a vkprt outside its build tree reads ") + PRT_DATA_FROM_BIN +
           " from its own folder, as `cmake --install` lays it out";
}

Result<std::string> dataFile(const std::string& relative) {
    Result<std::string> root = dataRoot();
    if (!root) return root.error();
    fs::path path = fs::path(*root) / relative;
    std::error_code ec;
    if (!fs::exists(path, ec)) return Error{path.string() + ": bundled data not found (" + dataOrigin() + ")"};
    return path.string();
}

Result<std::string> resolveDataPath(const std::string& relative) {
    std::error_code ec;
    if (fs::exists(relative, ec)) return relative;
    return dataFile(relative);
}

} // namespace vkprt::paths
