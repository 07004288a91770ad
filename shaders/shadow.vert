#version 460
// Shadow pass: depth only (no fragment shader), one render pass per light layer. The light's
// orthographic projection comes as a push constant; slope-scaled depth bias is set on the
// pipeline (raster_pipelines.cpp).
layout(location = 0) in vec3 inPosition;
layout(push_constant) uniform Push { mat4 shadowClip; } pc;

void main() { gl_Position = pc.shadowClip * vec4(inPosition, 1.0); }
