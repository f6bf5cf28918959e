#version 460
// background.frag: the light probe seen from the camera, looked up along each pixel's world-space view ray.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"
#include "shared/probe_mapping.h"

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_PROBE) uniform sampler2D probe;

layout(location = 0) in vec2 inNdc;
layout(location = 0) out vec4 outColor;

void main() {
    vec4 nearPoint = frame.worldFromClip * vec4(inNdc, 0.0, 1.0);
    vec4 farPoint = frame.worldFromClip * vec4(inNdc, 1.0, 1.0);
    vec3 dir = normalize(farPoint.xyz / farPoint.w - nearPoint.xyz / nearPoint.w);
    vec2 uv = probeUvFromDirection(mat3(frame.probeFromWorld) * dir, frame.probeLayout);
    // Explicit LOD: the lat-long seam would otherwise make the derivatives (and the mip choice) jump.
    outColor = vec4(textureLod(probe, uv, 0.0).rgb * frame.backgroundScale, 1.0);
}
