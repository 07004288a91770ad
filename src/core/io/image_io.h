// 8-bit images and PNG output (stb_image_write; the file through core/io/output_file.h).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/output_file.h"

namespace envlight {

// Interleaved RGB, 8 bits per channel, row-major, row 0 at the top.
struct Rgb8Image {
    int width = 0, height = 0;
    std::vector<uint8_t> pixels;  // width * height * 3

    Rgb8Image() = default;
    Rgb8Image(int w, int h);  // black; throws std::logic_error unless w, h > 0
    uint8_t* at(int x, int y) { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
    const uint8_t* at(int x, int y) const { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
    void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
        uint8_t* p = at(x, y);
        p[0] = r, p[1] = g, p[2] = b;
    }
};

// PNG bytes of `channels` (3: RGB, 4: RGBA) 8-bit interleaved pixels, rows top to bottom.
// Throws std::logic_error for bad sizes (a bug in the caller).
std::vector<uint8_t> encodePng(int width, int height, int channels, const uint8_t* data);

// Writes a PNG through OutputFile (core/io/output_file.h: atomic replace, devices and stdout
// written directly, nothing partial on failure). Throws OutputError.
void writePng(const std::string& path, int width, int height, int channels, const uint8_t* data);
void writePng(const std::string& path, const Rgb8Image& image);

}  // namespace envlight
