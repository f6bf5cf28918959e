// tests/fuzz/fuzz_common.h: what the fuzz targets share. Each target (tests/fuzz/fuzz_*.cpp) is one libFuzzer
// entry point, LLVMFuzzerTestOneInput, over one of vkprt's parsers as a user meets it: the loaders read files,
// so the input is written to a file first and the loader is given its path.
//
// A target fails (abort, which libFuzzer reports as a finding and the replay test as a failure) on a crash, a
// sanitizer report, or a broken promise of the parser it drives: an error that is not one line naming the file,
// or a result that breaks the invariants its users rely on (fuzz::require).
//
// Built two ways (tests/fuzz/CMakeLists.txt): with clang and -fsanitize=fuzzer for tools/fuzz, and with the
// project's compiler and replay_main.cpp, as the ctest tests fuzz_replay_<target> that run every committed seed
// and every past finding (tests/fuzz/corpus/, tests/fuzz/regressions/) through the target in `make test`.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "gltf_builder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace vkprt::fuzz {

// The process's scratch folder (test::scratchDir: under $TMPDIR, which tools/fuzz points at /dev/shm when there is
// one, or /tmp; removed at exit).
inline const std::filesystem::path& workDir() { return test::scratchDir("vkprt-fuzz-"); }

// Writes the input to `path` (replacing it) and returns the path.
inline std::string writeInput(const std::filesystem::path& path, const uint8_t* data, size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
        std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
        std::abort();
    }
    return path.string();
}

// A broken promise: printed and aborted on, so that libFuzzer keeps the input as a finding.
inline void require(bool ok, const std::string& what) {
    if (ok) return;
    std::fprintf(stderr, "fuzz: broken promise: %s\n", what.c_str());
    std::abort();
}

// Every error vkprt reports is one non-empty line; a file's error starts with the file's path.
inline void requireOneLine(const Error& e, const std::string& startsWith = "") {
    require(!e.message.empty(), "an empty error message");
    require(e.message.find('\n') == std::string::npos && e.message.find('\r') == std::string::npos,
            "an error of more than one line: " + e.message);
    require(e.message.compare(0, startsWith.size(), startsWith) == 0,
            "an error that does not start with '" + startsWith + "': " + e.message);
}

// With VKPRT_FUZZ_VERBOSE set, one line per input saying what the parser made of it (to see which seeds load).
inline void note(const std::string& outcome) {
    static const bool verbose = std::getenv("VKPRT_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "  -> %s\n", outcome.c_str());
}

inline bool finite(float v) { return std::isfinite(v); }

} // namespace vkprt::fuzz
