// shaders/shared/tonemap_types.h: the tone map used for 8-bit output, shared by compute/tonemap.comp and the
// CPU (tests, and EXR -> PNG conversion). Linear scene radiance -> display value in [0, 1] -> sRGB.
#ifndef PRT_TONEMAP_TYPES_H
#define PRT_TONEMAP_TYPES_H
#include "shared/prelude.h"

#define TONEMAP_CLAMP 0u    // x, clipped at 1
#define TONEMAP_REINHARD 1u // x / (1 + x)
#define TONEMAP_ACES 2u     // Narkowicz's fit of the ACES filmic curve (2015)

PRT_NAMESPACE_BEGIN

struct ToneMapParams {
    uint width;
    uint height;
    float scale; // 2^exposure
    uint curve;  // TONEMAP_*
};

PRT_FN vec3 toneMapCurve(vec3 x, uint curve) {
    if (curve == TONEMAP_REINHARD) return x / (vec3(1.0f) + x);
    if (curve == TONEMAP_ACES)
        return clamp((x * (2.51f * x + vec3(0.03f))) / (x * (2.43f * x + vec3(0.59f)) + vec3(0.14f)), vec3(0.0f),
                     vec3(1.0f));
    return x;
}

PRT_FN float linearToSrgbChannel(float x) {
    return x <= 0.0031308f ? 12.92f * x : 1.055f * pow(x, 1.0f / 2.4f) - 0.055f;
}

// The inverse: an sRGB-encoded value in [0, 1] to linear (textures decoded on the CPU; the GPU's _SRGB
// formats do the same).
PRT_FN float srgbToLinearChannel(float x) {
    return x <= 0.04045f ? x / 12.92f : pow((x + 0.055f) / 1.055f, 2.4f);
}

PRT_FN vec3 linearToSrgb(vec3 c) {
    return vec3(linearToSrgbChannel(c.x), linearToSrgbChannel(c.y), linearToSrgbChannel(c.z));
}

PRT_NAMESPACE_END
#endif
