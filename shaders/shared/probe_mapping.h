// shaders/shared/probe_mapping.h: where a direction lands in a light-probe image, for GLSL and C++ alike.
// Directions are in the scene's axes (glTF: right-handed, +y up, -z forward). Image coordinates (u, v) run
// over [0, 1]: u to the right, v downward (row 0 is the top row of the file).
//  - Lat-long (equirectangular): u = 0.5 + atan2(x, -z) / (2 pi), v = acos(y) / pi. Row 0 looks straight up,
//    the image centre looks along -z, u grows toward +x.
//  - Angular map (Debevec): the disc inscribed in a square image; its centre looks along -z, its rim along +z;
//    the distance from the centre, 0..1, is (angle from -z) / pi; right is +x, up is +y.
#ifndef PRT_PROBE_MAPPING_H
#define PRT_PROBE_MAPPING_H
#include "shared/prelude.h"

#define PROBE_LAYOUT_LATLONG 0u
#define PROBE_LAYOUT_ANGULAR 1u

PRT_NAMESPACE_BEGIN

PRT_CONST float PRT_PI = 3.14159265358979323846f;

PRT_FN vec2 latLongUvFromDirection(vec3 d) {
    return vec2(0.5f + atan(d.x, -d.z) * (0.5f / PRT_PI), acos(clamp(d.y, -1.0f, 1.0f)) / PRT_PI);
}

// atan2(y, x) by the minimax polynomial of Abramowitz and Stegun 4.4.49 on [0, 1] (|error| <= 2e-8, plus
// float rounding) and octant folding: what the background shader uses per pixel.
PRT_FN float atan2Fast(float y, float x) {
    float ax = abs(x), ay = abs(y);
    float hi = max(ax, ay), lo = min(ax, ay);
    float a = hi > 0.0f ? lo / hi : 0.0f;
    float s = a * a;
    float r = a * (1.0f + s * (-0.3333314528f + s * (0.1999355085f + s * (-0.1420889944f + s * (0.1065626393f +
              s * (-0.0752896400f + s * (0.0429096138f + s * (-0.0161657367f + s * 0.0028662257f))))))));
    if (ay > ax) r = 0.5f * PRT_PI - r;
    if (x < 0.0f) r = PRT_PI - r;
    return y < 0.0f ? -r : r;
}

// latLongUvFromDirection of normalize(r) through atan2Fast (acos(y) = atan2(sqrt(x^2 + z^2), y) for a unit
// vector), for any non-zero r.
PRT_FN vec2 latLongUvFromRayFast(vec3 r) {
    return vec2(0.5f + atan2Fast(r.x, -r.z) * (0.5f / PRT_PI), atan2Fast(sqrt(r.x * r.x + r.z * r.z), r.y) / PRT_PI);
}

PRT_FN vec3 directionFromLatLongUv(vec2 uv) {
    float phi = (uv.x - 0.5f) * (2.0f * PRT_PI);
    float theta = uv.y * PRT_PI;
    float s = sin(theta);
    return vec3(s * sin(phi), cos(theta), -s * cos(phi));
}

PRT_FN vec2 angularUvFromDirection(vec3 d) {
    float planar = sqrt(d.x * d.x + d.y * d.y);
    float r = acos(clamp(-d.z, -1.0f, 1.0f)) / PRT_PI; // 0 at -z, 1 at +z
    if (planar < 1e-8f) return d.z > 0.0f ? vec2(1.0f, 0.5f) : vec2(0.5f, 0.5f); // +z: any rim point; -z: centre
    float scale = r / planar;
    return vec2(0.5f + 0.5f * d.x * scale, 0.5f - 0.5f * d.y * scale);
}

// Directions outside the inscribed disc (r > 1) are clamped to its rim, which looks along +z.
PRT_FN vec3 directionFromAngularUv(vec2 uv) {
    float a = 2.0f * uv.x - 1.0f;
    float b = 1.0f - 2.0f * uv.y;
    float r = sqrt(a * a + b * b);
    float theta = PRT_PI * min(r, 1.0f);
    float s = r > 1e-8f ? sin(theta) / r : 0.0f;
    return vec3(a * s, b * s, -cos(theta));
}

PRT_FN vec2 probeUvFromDirection(vec3 d, uint probeLayout) {
    return probeLayout == PROBE_LAYOUT_ANGULAR ? angularUvFromDirection(d) : latLongUvFromDirection(d);
}

PRT_NAMESPACE_END
#endif
