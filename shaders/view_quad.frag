#version 460
// RGBA8 texels that are already display-encoded (sRGB bytes): copied to the UNORM swapchain.
layout(set = 0, binding = 0) uniform sampler2D image;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
void main() {
    color = vec4(texture(image, uv).rgb, 1.0);
}
