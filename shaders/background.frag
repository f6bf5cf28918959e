#version 460
// background.frag: the light probe seen from the camera, looked up along each pixel's world-space view ray.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"
#include "shared/probe_mapping.h"
#include "shared/shade_output.h"

layout(constant_id = 1) const int OUTPUT = SHADE_OUTPUT_HDR;
layout(constant_id = 2) const uint CURVE = TONEMAP_CLAMP; // the tone curve (TONEMAP_*) of display output

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_PROBE) uniform sampler2D probe;

layout(location = 0) noperspective in vec3 inRay; // the view ray in the probe's axes, not normalised
layout(location = 0) out vec4 outColor;

void main() {
    // Lat-long through the polynomial atan (probe_mapping.h), which needs no unit vector: the library's atan and
    // acos cost lavapipe a third of this shader, and the polynomial is within 1e-7 radians.
    vec2 uv = frame.probeLayout == PROBE_LAYOUT_LATLONG ? latLongUvFromRayFast(inRay)
                                                       : angularUvFromDirection(normalize(inRay));
    // Explicit LOD: the lat-long seam would otherwise make the derivatives (and the mip choice) jump.
    outColor = shadeOutput(textureLod(probe, uv, 0.0).rgb * frame.backgroundScale, OUTPUT, frame.exposureScale,
                           CURVE);
}
