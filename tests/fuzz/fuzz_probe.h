// tests/fuzz/fuzz_probe.h: the light-probe loader (loadProbe) as `--probe FILE` meets a file, for the .hdr and
// the .exr target (fuzz_hdr.cpp, fuzz_exr.cpp): the input is written with the target's extension. The layout
// asked for comes from the input's length (lat-long when it is 1 modulo 5, angular when 2, else auto).
// Promises checked: an error is one line naming the file; a probe has width * height texels of finite,
// non-negative radiance, and its layout is the one asked for (auto: angular when square, else 2:1 lat-long).
#pragma once

#include "fuzz_common.h"
#include "scene/probe.h"

namespace vkprt::fuzz {

inline int probeInput(const char* extension, const uint8_t* data, size_t size) {
    const std::string path = writeInput(workDir() / (std::string("probe") + extension), data, size);
    const ProbeLayoutRequest request = size % 5 == 1   ? ProbeLayoutRequest::LatLong
                                       : size % 5 == 2 ? ProbeLayoutRequest::Angular
                                                       : ProbeLayoutRequest::Auto;
    Result<Probe> probe = loadProbe(path, request);
    if (!probe) {
        note(probe.error().message);
        requireOneLine(probe.error(), path + ": ");
        return 0;
    }
    const Probe& p = *probe;
    note("loaded: " + std::to_string(p.width) + " x " + std::to_string(p.height));
    require(p.width > 0 && p.height > 0, "a probe without texels");
    require(p.rgb.size() == size_t(p.width) * p.height * 3, "a probe whose texels do not match its size");
    for (float v : p.rgb) require(std::isfinite(v) && v >= 0.0f, "radiance not finite and non-negative");
    switch (request) {
    case ProbeLayoutRequest::LatLong: require(p.layout == ProbeLayout::LatLong, "not the lat-long asked for"); break;
    case ProbeLayoutRequest::Angular: require(p.layout == ProbeLayout::Angular, "not the angular map asked for"); break;
    case ProbeLayoutRequest::Auto:
        require(p.width == p.height ? p.layout == ProbeLayout::Angular
                                    : p.layout == ProbeLayout::LatLong && p.width == 2 * p.height,
                "auto layout not as documented");
        break;
    }
    return 0;
}

} // namespace vkprt::fuzz
