// The project's one configuration of stb_image (decoding: Radiance HDR for core/io/hdr_io.cpp,
// PNG for the tests that read our outputs back) and stb_image_write (PNG encoding for
// core/io/image_io.cpp, HDR for test fixtures). Compiled once, in stb.cpp; include this header,
// never the stb headers directly, so every user sees the same settings.
#pragma once

#define STBI_ONLY_HDR
#define STBI_ONLY_PNG
#define STBI_MAX_DIMENSIONS (1 << 24)

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#include <stb_image.h>
#include <stb_image_write.h>
#pragma GCC diagnostic pop
