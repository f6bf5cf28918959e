#version 460
// sh_shade.vert: per-vertex diffuse SH shading (the PRT method shades in the vertex shader). Today: the
// unshadowed irradiance of the probe times the base colour and the vertex colour; gl_InstanceIndex selects the object.
#extension GL_GOOGLE_include_directive : require
#include "shared/frame_types.h"
#include "shared/sh_basis.h"

layout(location = 0) in vec3 inPosition; // object space
layout(location = 1) in vec3 inNormal;   // object space

layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_OBJECTS, std430) readonly buffer Objects { ObjectData objects[]; };
layout(set = SHADE_SET_SCENE, binding = SCENE_BINDING_COLORS, std430) readonly buffer Colors { uint colors[]; };
layout(push_constant) uniform Push { DrawPush draw; };

layout(location = 0) out vec3 outRadiance;

void main() {
    ObjectData object = objects[gl_InstanceIndex];
    vec4 world = draw.worldFromObject * vec4(inPosition, 1.0);
    vec3 n = normalize(mat3(object.normalWorldFromObject) * inNormal);
    ShBasis y = shEvaluate(n, 3);
    vec3 e = vec3(0.0);
    for (int i = 0; i < SHADE_LIGHT_COEFFS; ++i) e += frame.irradiance[i].rgb * y.v[i];
    // gl_VertexIndex is mesh-local: each draw binds its mesh's range of the vertex buffers (vertexOffset 0).
    vec3 vertexColor = unpackVertexColor(colors[object.colorFirstVertex + object.colorStride * uint(gl_VertexIndex)]);
    outRadiance = max(e, vec3(0.0)) * object.baseColor.rgb * vertexColor;
    gl_Position = frame.clipFromWorld * world;
}
