#version 460
#extension GL_GOOGLE_include_directive : require
#include "raster_layout.h"
// The environment map seen through the camera: the reference renderer's camera ray
// (cameraRayDirection in core/reference/reference.cpp) through this pixel's centre, looked up in the lat-long frame of core/frame.h with
// bilinear filtering between texel centres, repeating in phi and clamped in theta (the sampler,
// raster_pipelines.cpp): nearest texels show as blocks at the viewer's field of view. Alpha 0
// marks background pixels.
layout(set = 0, binding = 0, std140) uniform FrameBlock { RasterFrame frame; };
layout(set = 0, binding = 4) uniform sampler2D envMap;
layout(location = 0) out vec4 outColor;

const float PI = 3.14159265358979323846;

void main() {
    const vec2 p = gl_FragCoord.xy;
    const vec2 s = vec2(2.0 * p.x * frame.viewportInvSize.x - 1.0, 1.0 - 2.0 * p.y * frame.viewportInvSize.y);
    const vec3 d = normalize(frame.camForward.xyz + s.x * frame.camRight.xyz + s.y * frame.camUp.xyz);
    const float theta = acos(clamp(d.y, -1.0, 1.0));
    float phi = atan(d.x, -d.z);
    if (phi < 0.0) phi += 2.0 * PI;
    // Texel u covers phi in [2 pi u / W, 2 pi (u + 1) / W), its centre at coordinate (u + 1/2) / W.
    outColor = vec4(textureLod(envMap, vec2(phi / (2.0 * PI), theta / PI), 0.0).rgb, 0.0);
}
