#include "core/io/image_io.h"


#include "core/io/output_file.h"
#include "core/io/stb.h"

namespace envlight {

Rgb8Image::Rgb8Image(int w, int h) : width(w), height(h) {
    if (w <= 0 || h <= 0) throw std::logic_error("image size must be positive");
    pixels.assign(size_t(w) * size_t(h) * 3, 0);
}

namespace {

void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* p = static_cast<const uint8_t*>(data);
    out->insert(out->end(), p, p + size);
}

}  // namespace

std::vector<uint8_t> encodePng(int width, int height, int channels, const uint8_t* data) {
    if (width <= 0 || height <= 0) throw std::logic_error("PNG size must be positive");
    if (channels != 3 && channels != 4) throw std::logic_error("PNG needs 3 (RGB) or 4 (RGBA) channels");
    if (!data) throw std::logic_error("PNG without pixel data");
    if (int64_t(width) * channels > (int64_t(1) << 30) || int64_t(height) > (int64_t(1) << 30))
        throw std::logic_error("PNG too large");
    std::vector<uint8_t> out;
    if (!stbi_write_png_to_func(appendBytes, &out, width, height, channels, data, width * channels) || out.empty())
        throw std::runtime_error("PNG encoding failed");
    return out;
}

void writePng(const std::string& path, int width, int height, int channels, const uint8_t* data) {
    const std::vector<uint8_t> bytes = encodePng(width, height, channels, data);
    writeOutputFile(path, bytes.data(), bytes.size());
}

void writePng(const std::string& path, const Rgb8Image& image) {
    if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 3)
        throw std::logic_error("Rgb8Image pixel buffer does not match its size");
    writePng(path, image.width, image.height, 3, image.pixels.data());
}

}  // namespace envlight
