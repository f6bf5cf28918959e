#version 460
// prt_shade.vert: precomputed radiance transfer, shaded per vertex: the radiance compute/prt_radiance.comp
// made for this vertex this frame (albedo * sum_i L_i T_i), passed on for interpolation.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"

layout(location = 0) in vec3 inPosition; // object space
layout(location = 1) in vec4 inRadiance; // linear, from the per-vertex radiance buffer

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(push_constant) uniform Push { DrawPush draw; };

layout(location = 0) out vec3 outRadiance;

void main() {
    outRadiance = inRadiance.rgb;
    gl_Position = frame.clipFromWorld * (draw.worldFromObject * vec4(inPosition, 1.0));
}
