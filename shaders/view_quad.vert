#version 460
// The viewer's textured rectangles (the rendered scene, the map thumbnail), drawn inside the
// Dear ImGui pass: two triangles spanning rect (NDC x0, y0, x1, y1) with texture coordinates uv.
layout(push_constant) uniform Quad {
    vec4 rect;
    vec4 uv;
} q;
layout(location = 0) out vec2 outUv;
void main() {
    // 0 1 2 / 2 1 3 over the corners (0,0) (1,0) (0,1) (1,1)
    const int corner[6] = int[6](0, 1, 2, 2, 1, 3);
    const int c = corner[gl_VertexIndex];
    const vec2 t = vec2(c & 1, c >> 1);
    outUv = mix(q.uv.xy, q.uv.zw, t);
    gl_Position = vec4(mix(q.rect.xy, q.rect.zw, t), 0.0, 1.0);
}
