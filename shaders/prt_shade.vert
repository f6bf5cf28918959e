#version 460
// prt_shade.vert: precomputed radiance transfer, shaded per vertex: radiance = albedo * sum_i L_i T_i, with
// T the vertex's transfer vector (shaders/shared/transfer_types.h), read straight from the bake's output
// buffer as vertex attributes, and L the lighting rotated into the object's frame (one set per object).
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"

layout(constant_id = 0) const int BANDS = 5;
const int COEFFS = BANDS * BANDS;

layout(location = 0) in vec3 inPosition; // object space
// Always 16 locations (8 bands): interface arrays sized by specialization constants are not dependable, so
// the pipeline feeds the locations past the transfer's last coefficients from a zero buffer with stride 0.
layout(location = 2) in vec4 inTransfer[16];

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_OBJECTS, std430) readonly buffer Objects { ObjectData objects[]; };
layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_LIGHTING, std430) readonly buffer Lighting { vec4 lighting[]; };

layout(location = 0) out vec3 outRadiance;

void main() {
    ObjectData object = objects[gl_InstanceIndex];
    uint base = uint(gl_InstanceIndex) * uint(COEFFS); // this object's lighting, in its frame
    vec3 r = vec3(0.0);
    PRT_UNROLL for (int i = 0; i < COEFFS; ++i) r += lighting[base + uint(i)].rgb * inTransfer[i / 4][i % 4];
    outRadiance = max(r, vec3(0.0)) * object.baseColor.rgb;
    gl_Position = frame.clipFromWorld * (object.worldFromObject * vec4(inPosition, 1.0));
}
