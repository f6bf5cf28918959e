// src/scene/probe.cpp: light-probe loading (decoding is image_io's job), layout choice, clean-up of bad
// texels, nearest sampling and texel solid angles.
#include "scene/probe.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/check.h"
#include "core/file_io.h"
#include "core/log.h"
#include "image/image_io.h"
#include "shared/probe_mapping.h"
#include "shared/probe_quadrature.h"

namespace vkprt {

static_assert(static_cast<uint32_t>(ProbeLayout::LatLong) == PROBE_LAYOUT_LATLONG);
static_assert(static_cast<uint32_t>(ProbeLayout::Angular) == PROBE_LAYOUT_ANGULAR);

namespace {

constexpr double kPi = 3.14159265358979323846;

Result<ImageRgba32f> decodeProbeImage(const std::string& path) {
    std::string ext = fileExtension(path);
    if (ext == ".exr") return readExr(path);
    if (ext == ".hdr" || ext == ".pic") return readHdr(path);
    if (ext.empty()) return fileError(path, "unsupported probe format (no file extension; use .exr or .hdr)");
    // Quote the extension as the user wrote it.
    return fileError(path, "unsupported probe format '" + std::filesystem::path(path).extension().string() +
                               "' (use .exr or .hdr)");
}

Result<ProbeLayout> chooseLayout(const std::string& path, uint32_t width, uint32_t height,
                                 ProbeLayoutRequest request) {
    const bool square = width == height;
    const std::string size = std::to_string(width) + " x " + std::to_string(height);
    switch (request) {
    case ProbeLayoutRequest::LatLong:
        return ProbeLayout::LatLong;
    case ProbeLayoutRequest::Angular:
        if (!square) return fileError(path, size + " is not square, so it cannot be an angular map");
        return ProbeLayout::Angular;
    case ProbeLayoutRequest::Auto:
        break;
    }
    if (square) return ProbeLayout::Angular;
    if (uint64_t(width) == 2 * uint64_t(height)) return ProbeLayout::LatLong;
    return fileError(path, size + " is neither a 2:1 lat-long nor a square angular map; pass --probe-layout "
                                  "latlong|angular");
}

// Drops alpha. Radiance must be finite and non-negative for SH projection, so bad values become 0, with one
// warning per kind of problem and file rather than one per texel.
std::vector<float> cleanRgb(const std::string& path, const std::vector<float>& rgba) {
    const size_t texelCount = rgba.size() / 4;
    std::vector<float> rgb(texelCount * 3);
    size_t nonFiniteCount = 0, negativeCount = 0;
    for (size_t i = 0; i < texelCount; ++i) {
        for (size_t c = 0; c < 3; ++c) {
            float v = rgba[4 * i + c];
            if (!std::isfinite(v)) {
                v = 0.0f;
                ++nonFiniteCount;
            } else if (v < 0.0f) {
                v = 0.0f;
                ++negativeCount;
            }
            rgb[3 * i + c] = v;
        }
    }
    if (nonFiniteCount > 0)
        log::warning(path + ": " + std::to_string(nonFiniteCount) + " NaN or infinite values replaced with 0");
    if (negativeCount > 0) log::warning(path + ": " + std::to_string(negativeCount) + " negative values clamped to 0");
    return rgb;
}

// Texel index of image coordinate `coord` in [0, 1]; lat-long u is periodic, everything else clamps.
uint32_t texelIndex(float coord, uint32_t size, bool wrap) {
    int64_t i = static_cast<int64_t>(std::floor(double(coord) * size));
    if (wrap) {
        i %= int64_t(size);
        return uint32_t(i < 0 ? i + size : i);
    }
    return uint32_t(std::clamp<int64_t>(i, 0, int64_t(size) - 1));
}

double latLongSolidAngle(const Probe& probe, uint32_t y) {
    double theta0 = kPi * y / probe.height;
    double theta1 = kPi * (y + 1) / probe.height;
    return (2.0 * kPi / probe.width) * (std::cos(theta0) - std::cos(theta1));
}

} // namespace

glm::vec3 Probe::texel(uint32_t x, uint32_t y) const {
    PRT_ASSERT(x < width && y < height, "probe texel out of range");
    const size_t i = (size_t(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

glm::vec3 Probe::sampleNearest(glm::vec3 direction) const {
    const float length = glm::length(direction);
    PRT_ASSERT(length > 0.0f && std::isfinite(length), "sampleNearest needs a non-zero, finite direction");
    const glm::vec2 uv = gpu::probeUvFromDirection(direction / length, static_cast<uint32_t>(layout));
    return texel(texelIndex(uv.x, width, layout == ProbeLayout::LatLong), texelIndex(uv.y, height, false));
}

Result<Probe> loadProbe(const std::string& path, ProbeLayoutRequest layoutRequest) {
    Result<ImageRgba32f> image = decodeProbeImage(path);
    if (!image) return image.error();
    const ImageRgba32f& pixels = image.value();
    Result<ProbeLayout> layout = chooseLayout(path, pixels.width, pixels.height, layoutRequest);
    if (!layout) return layout.error();

    Probe probe;
    probe.path = path;
    probe.layout = layout.value();
    probe.width = pixels.width;
    probe.height = pixels.height;
    probe.rgb = cleanRgb(path, pixels.rgba);
    return probe;
}

Probe makeConstantProbe(glm::vec3 radiance, uint32_t width, uint32_t height) {
    PRT_ASSERT(width > 0 && height > 0, "makeConstantProbe: empty size");
    char description[96];
    std::snprintf(description, sizeof description, "constant probe (%g, %g, %g)", radiance.r, radiance.g,
                  radiance.b);
    Probe probe;
    probe.path = description;
    probe.layout = ProbeLayout::LatLong;
    probe.width = width;
    probe.height = height;
    probe.rgb.resize(size_t(width) * height * 3);
    for (size_t i = 0; i < probe.rgb.size(); i += 3) {
        probe.rgb[i] = radiance.r;
        probe.rgb[i + 1] = radiance.g;
        probe.rgb[i + 2] = radiance.b;
    }
    return probe;
}

Probe makeSunSkyProbe(glm::vec3 direction, float angularRadius, glm::vec3 irradiance, glm::vec3 sky, uint32_t width,
                      uint32_t height) {
    PRT_ASSERT(angularRadius > 0.0f && angularRadius < 1.6f, "makeSunSkyProbe: the disc's radius is in (0, pi/2)");
    Probe probe = makeConstantProbe(sky, width, height);
    char description[128];
    std::snprintf(description, sizeof description, "sun (%.3g, %.3g, %.3g), radius %.3g deg, over sky %.3g",
                  direction.x, direction.y, direction.z, angularRadius * 180.0 / 3.14159265358979, sky.g);
    probe.path = description;
    const glm::vec3 d = glm::normalize(direction);
    const double sinA = std::sin(double(angularRadius));
    const glm::vec3 radiance = irradiance / float(3.14159265358979 * sinA * sinA);
    const float cosA = std::cos(angularRadius);
    bool any = false;
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            glm::vec3 dir = gpu::directionFromLatLongUv(glm::vec2((x + 0.5f) / width, (y + 0.5f) / height));
            if (glm::dot(dir, d) < cosA) continue;
            float* t = &probe.rgb[3 * (size_t(y) * width + x)];
            for (int c = 0; c < 3; ++c) t[c] = sky[c] + radiance[c];
            any = true;
        }
    if (!any) { // smaller than a texel: the texel the direction falls in carries the disc's flux
        glm::vec2 uv = gpu::latLongUvFromDirection(d);
        uint32_t x = std::min(uint32_t(uv.x * width), width - 1), y = std::min(uint32_t(uv.y * height), height - 1);
        const double flux = 3.14159265358979 * sinA * sinA; // disc solid angle x its radiance = irradiance
        const float scale = float(flux / probeTexelSolidAngle(probe, x, y));
        float* t = &probe.rgb[3 * (size_t(y) * width + x)];
        for (int c = 0; c < 3; ++c) t[c] = sky[c] + radiance[c] * scale;
    }
    return probe;
}

double probeTexelSolidAngle(const Probe& probe, uint32_t x, uint32_t y) {
    PRT_ASSERT(x < probe.width && y < probe.height, "probeTexelSolidAngle: texel out of range");
    return probe.layout == ProbeLayout::Angular ? gpu::angularTexelSolidAngle(x, y, probe.width, probe.height)
                                                : latLongSolidAngle(probe, y);
}

std::array<TexelPoint, 4> probeTexelQuadrature(const Probe& probe, uint32_t x, uint32_t y) {
    constexpr double kNode = 0.57735026918962576; // 1/sqrt(3): 2-point Gauss-Legendre on [-1, 1]
    std::array<TexelPoint, 4> out;
    const double total = probeTexelSolidAngle(probe, x, y);
    if (probe.layout == ProbeLayout::LatLong) {
        const double z0 = std::cos(kPi * y / probe.height), z1 = std::cos(kPi * (y + 1) / probe.height);
        for (int i = 0; i < 4; ++i) {
            double z = 0.5 * (z0 + z1) + ((i & 1) ? 0.5 : -0.5) * (z1 - z0) * kNode;
            double u = (x + 0.5 + ((i & 2) ? 0.5 : -0.5) * kNode) / probe.width;
            double v = std::acos(std::clamp(z, -1.0, 1.0)) / kPi;
            out[i] = {gpu::directionFromLatLongUv(glm::vec2(float(u), float(v))), 0.25 * total};
        }
        return out;
    }
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) {
        glm::vec4 p = gpu::angularTexelGaussPoint(x, y, probe.width, probe.height, i);
        out[i] = {glm::vec3(p), p.w};
        sum += p.w;
    }
    if (sum <= 0.0) { // a rim texel whose Gauss points all fall outside the disc: its centre carries it
        glm::vec2 centre((x + 0.5f) / probe.width, (y + 0.5f) / probe.height);
        out[0] = {gpu::directionFromAngularUv(centre), total};
        for (int i = 1; i < 4; ++i) out[i] = {out[0].direction, 0.0};
        return out;
    }
    for (TexelPoint& p : out) p.weight *= total / sum;
    return out;
}

Result<ProbeLayout> parseProbeLayout(std::string_view name) {
    std::string lower(name);
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (lower == "latlong") return ProbeLayout::LatLong;
    if (lower == "angular") return ProbeLayout::Angular;
    return Error{"--probe-layout: unknown layout '" + std::string(name) + "' (use auto, latlong or angular)"};
}

} // namespace vkprt
