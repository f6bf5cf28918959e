#version 460
// layout_echo.comp: reads every field of the structs shared with C++ and writes them out as a flat list of
// 32-bit words in declaration order, so that tests/gpu/layout_test.cpp can check both languages agree.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"
#include "shared/tonemap_types.h"
#include "shared/converge_filter_types.h"

layout(local_size_x = 1) in;
layout(set = 0, binding = 0, std140) uniform Frame { FrameUniforms frame; };
layout(set = 0, binding = 1, std430) readonly buffer Objects { ObjectData objects[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Out { uint words[]; };
// Every push block shared with C++ that holds only 32-bit scalars, one after the other (std430: no padding).
layout(push_constant) uniform Push {
    ToneMapParams tone;
    RadiancePush radiance;
    FilterPush filterPush;
};

uint n = 0;
void putF(float f) { words[n++] = floatBitsToUint(f); }
void putU(uint u) { words[n++] = u; }
void putM(mat4 m) { for (int c = 0; c < 4; ++c) for (int r = 0; r < 4; ++r) putF(m[c][r]); }
void putV(vec4 v) { for (int i = 0; i < 4; ++i) putF(v[i]); }

void main() {
    putM(frame.clipFromWorld);
    putM(frame.worldFromClip);
    putM(frame.probeFromWorld);
    for (int i = 0; i < SHADE_LIGHT_COEFFS; ++i) putV(frame.irradiance[i]);
    putU(frame.probeLayout);
    putF(frame.backgroundScale);
    putF(frame.exposureScale);
    putU(frame.toneCurve);
    for (int k = 0; k < 2; ++k) {
        putM(objects[k].worldFromObject);
        putM(objects[k].normalWorldFromObject);
        putV(objects[k].baseColor);
        putV(objects[k].baseColorFactor);
        putU(objects[k].meshFirstVertex);
        putU(objects[k].objectFirstVertex);
        putU(objects[k].colorFirstVertex);
        putU(objects[k].colorStride);
    }
    putU(tone.width);
    putU(tone.height);
    putF(tone.scale);
    putU(tone.curve);
    putU(radiance.firstVertex);
    putU(radiance.vertexCount);
    putU(radiance.visualize);
    putF(radiance.ambient);
    putU(radiance.ranged);
    putU(radiance.pad0);
    putU(radiance.pad1);
    putU(radiance.pad2);
    putU(filterPush.samples);
    putU(filterPush.rangeBase);
}
