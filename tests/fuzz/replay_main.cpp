// tests/fuzz/replay_main.cpp: main() for a fuzz target built without libFuzzer: runs LLVMFuzzerTestOneInput
// on every file named, or in a folder named (not recursing, in name order), and says how many it ran. A crash
// or a broken promise (fuzz::require) aborts, which fails the ctest test fuzz_replay_<target>. The first folder
// is the target's seed corpus and must hold inputs (so that a corpus that went missing is noticed); later ones
// (the past findings) may be empty or absent.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_common.h"

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    size_t ran = 0;
    for (int a = 1; a < argc; ++a) {
        std::vector<fs::path> files;
        if (a > 1 && !fs::exists(argv[a])) continue;
        if (fs::is_directory(argv[a])) {
            for (const fs::directory_entry& e : fs::directory_iterator(argv[a]))
                if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
            std::sort(files.begin(), files.end());
            if (files.empty() && a == 1) {
                std::fprintf(stderr, "replay: %s holds no input\n", argv[a]);
                return 1;
            }
        } else if (fs::is_regular_file(argv[a])) {
            files.push_back(argv[a]);
        } else {
            std::fprintf(stderr, "replay: %s: no such file or folder\n", argv[a]);
            return 1;
        }
        for (const fs::path& f : files) {
            std::ifstream in(f, std::ios::binary);
            std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            std::fprintf(stderr, "replay: %s (%zu bytes)\n", f.c_str(), bytes.size());
            LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
            ++ran;
        }
    }
    std::printf("replay: %zu inputs, no finding\n", ran);
    return 0;
}
