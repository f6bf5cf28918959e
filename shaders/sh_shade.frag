#version 460
// sh_shade.frag: writes the interpolated per-vertex radiance: linear HDR, or tone-mapped for display
// (shared/shade_output.h).
#extension GL_GOOGLE_include_directive : require
#include "shared/shade_output.h"

layout(constant_id = 1) const int OUTPUT = SHADE_OUTPUT_HDR;
layout(constant_id = 2) const uint CURVE = TONEMAP_CLAMP; // the tone curve (TONEMAP_*) of display output
layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(location = 0) in vec3 inRadiance;
layout(location = 0) out vec4 outColor;

void main() { outColor = shadeOutput(inRadiance, OUTPUT, frame.exposureScale, CURVE); }
