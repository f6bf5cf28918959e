#version 460
// tonemap.comp: linear HDR image -> 8-bit sRGB pixels packed as RGBA8 in a storage buffer (row 0 = top).
// Tone map: multiply by 2^exposure, clamp to [0, 1], then the sRGB transfer function (IEC 61966-2-1).
#extension GL_GOOGLE_include_directive : require
#include "shared/tonemap_types.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D hdr;
layout(set = 0, binding = 1, std430) writeonly buffer Pixels { uint pixels[]; };
layout(push_constant) uniform Push { ToneMapParams params; };

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (p.x >= params.width || p.y >= params.height) return;
    vec3 c = texelFetch(hdr, ivec2(p), 0).rgb * params.scale;
    c = toneMapCurve(c, params.curve);
    pixels[p.y * params.width + p.x] = packUnorm4x8(vec4(linearToSrgb(clamp(c, 0.0, 1.0)), 1.0));
}
