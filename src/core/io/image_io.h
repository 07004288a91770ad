// 8-bit images and PNG output (stb_image_write, compiled privately into image_io.cpp).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace envlight {

// Interleaved RGB, 8 bits per channel, row-major, row 0 at the top.
struct Rgb8Image {
    int width = 0, height = 0;
    std::vector<uint8_t> pixels;  // width * height * 3

    Rgb8Image() = default;
    Rgb8Image(int w, int h);  // black; throws std::invalid_argument unless w, h > 0
    uint8_t* at(int x, int y) { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
    const uint8_t* at(int x, int y) const { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
    void set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
        uint8_t* p = at(x, y);
        p[0] = r, p[1] = g, p[2] = b;
    }
};

// A file we could not write. The message is one line and names the path.
struct ImageWriteError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// PNG bytes of `channels` (3: RGB, 4: RGBA) 8-bit interleaved pixels, rows top to bottom.
// Throws std::invalid_argument for bad sizes, ImageWriteError if encoding fails.
std::vector<uint8_t> encodePng(int width, int height, int channels, const uint8_t* data);

// Writes a PNG atomically: into a temporary file in the same directory, then renamed over
// `path`, so readers never see a partial file; the temporary is removed on failure. Throws
// ImageWriteError.
void writePng(const std::string& path, int width, int height, int channels, const uint8_t* data);
void writePng(const std::string& path, const Rgb8Image& image);

}  // namespace envlight
