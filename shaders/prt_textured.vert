#version 460
// prt_textured.vert: prt_shade.vert for the textured display mode: the per-vertex radiance (sum_i L_i T_i x
// baseColorFactor, from compute/prt_radiance.comp) and the texture coordinates, for prt_textured.frag.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"

layout(location = 0) in vec3 inPosition; // object space
layout(location = 1) in vec4 inRadiance; // linear, from the per-vertex radiance buffer; a: COLOR_0's alpha
layout(location = 2) in vec2 inUv;       // glTF TEXCOORD: (0, 0) = the image's top-left texel

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(push_constant) uniform Push { DrawPush draw; };

layout(location = 0) out vec3 outRadiance;
layout(location = 1) out vec2 outUv;
layout(location = 2) out float outAlpha;

void main() {
    outRadiance = inRadiance.rgb;
    outUv = inUv;
    outAlpha = inRadiance.a;
    gl_Position = frame.clipFromWorld * (draw.worldFromObject * vec4(inPosition, 1.0));
}
