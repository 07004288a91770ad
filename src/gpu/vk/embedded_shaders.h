// The SPIR-V of every shader in shaders/, compiled at build time and linked into envlight_gpu
// (the table is generated from cmake/embedded_shaders.cpp.in). Looked up by file name through
// createShaderModule (gpu/vk/shaders.h).
#pragma once

#include <cstddef>
#include <cstdint>

namespace envlight::gpu {

struct EmbeddedShader {
    const char* name;      // file name in shaders/, e.g. "sat_chunks.comp"
    const uint32_t* code;  // SPIR-V words
    size_t bytes;
};
extern const EmbeddedShader kEmbeddedShaders[];
extern const size_t kEmbeddedShaderCount;

}  // namespace envlight::gpu
