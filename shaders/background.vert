#version 460
// One triangle covering the screen at depth 0 (the far plane of the reversed-Z projection); the
// depth test (GREATER_OR_EQUAL against a cleared 0) keeps it only where no geometry was drawn.
void main() {
    const vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
