#version 460
// background.vert: one triangle covering the screen at the far plane, with each corner's view ray in the
// probe's axes. For a pinhole camera the (unnormalised) ray is linear in screen position, so interpolating it
// without perspective gives every pixel its exact ray, and the fragment shader does no matrix work.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(location = 0) noperspective out vec3 outRay;

void main() {
    vec2 ndc = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2)) * 2.0 - 1.0;
    vec4 nearPoint = frame.worldFromClip * vec4(ndc, 0.0, 1.0);
    vec4 farPoint = frame.worldFromClip * vec4(ndc, 1.0, 1.0);
    outRay = mat3(frame.probeFromWorld) * (farPoint.xyz / farPoint.w - nearPoint.xyz / nearPoint.w);
    gl_Position = vec4(ndc, 1.0, 1.0);
}
