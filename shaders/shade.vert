#version 460
#extension GL_GOOGLE_include_directive : require
#include "raster_layout.h"
// Depth pre-pass and shading pass: world-space position and normal to the fragment shader.
layout(set = 0, binding = 0, std140) uniform FrameBlock { RasterFrame frame; };
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec3 worldPos;
layout(location = 1) out vec3 worldNormal;
// The depth pre-pass and the shading pass (EQUAL depth test) must compute bit-identical depths.
invariant gl_Position;

void main() {
    worldPos = inPosition;
    worldNormal = inNormal;
    gl_Position = frame.viewProj * vec4(inPosition, 1.0);
}
