#version 460
// prt_textured.frag: the interpolated per-vertex radiance times the object's base-colour texture (sRGB
// texels, so the sampler returns linear values), written as sh_shade.frag does (shared/shade_output.h). A cut-out
// (alphaMode MASK) shows nothing where alpha (the texture's x baseColorFactor's x COLOR_0's) is below its cutoff, as its
// shadows let light through there (shared/alpha_mask.h; the display filters the texture, the rays take the
// nearest texel).
#extension GL_GOOGLE_include_directive : require
#include "shared/shade_output.h"

layout(constant_id = 1) const int OUTPUT = SHADE_OUTPUT_HDR;
layout(constant_id = 2) const uint CURVE = TONEMAP_CLAMP; // the tone curve (TONEMAP_*) of display output
layout(constant_id = 3) const bool CUTOUT = false;         // the object is a cut-out: fragments may be discarded
layout(set = SHADE_SET_FRAME, binding = SHADE_BINDING_FRAME, std140) uniform Frame { FrameUniforms frame; };
layout(set = SHADE_SET_MATERIAL, binding = MATERIAL_BINDING_BASE_COLOR) uniform sampler2D baseColor;
layout(location = 0) in vec3 inRadiance;
layout(push_constant) uniform Push { DrawPush draw; };
layout(location = 1) in vec2 inUv;
layout(location = 2) in float inAlpha; // COLOR_0's alpha, interpolated (1 without one)
layout(location = 0) out vec4 outColor;

void main() {
    vec4 texel = texture(baseColor, inUv);
    if (CUTOUT && texel.a * draw.alphaMask.y * inAlpha < draw.alphaMask.x) discard;
    outColor = shadeOutput(inRadiance * texel.rgb, OUTPUT, frame.exposureScale, CURVE);
}
