#version 460
// sh_shade.frag: writes the interpolated per-vertex radiance (linear, HDR).
layout(location = 0) in vec3 inRadiance;
layout(location = 0) out vec4 outColor;

void main() { outColor = vec4(inRadiance, 1.0); }
