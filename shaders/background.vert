#version 460
// background.vert: one triangle covering the screen at the far plane.
layout(location = 0) out vec2 outNdc;

void main() {
    vec2 ndc = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2)) * 2.0 - 1.0;
    outNdc = ndc;
    gl_Position = vec4(ndc, 1.0, 1.0);
}
