// tests/fuzz/fuzz_hdr.cpp: Radiance .hdr probes through loadProbe (tests/fuzz/fuzz_probe.h).
#include "fuzz_probe.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    return vkprt::fuzz::probeInput(".hdr", data, size);
}
