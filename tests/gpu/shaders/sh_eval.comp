#version 460
// sh_eval.comp: evaluates the shared SH basis (shaders/shared/sh_basis.h) on the GPU for a list of directions.
#extension GL_GOOGLE_include_directive : require
#include "shared/sh_basis.h"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Dirs { vec4 dirs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Values { float values[]; };
layout(push_constant) uniform Push { uint count; int bands; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= count) return;
    ShBasis b = shEvaluate(dirs[i].xyz, bands);
    for (int k = 0; k < bands * bands; ++k) values[i * bands * bands + k] = b.v[k];
}
