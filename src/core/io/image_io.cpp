#include "core/io/image_io.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <unistd.h>

// Private copy of stb_image_write: static linkage, so it can never clash with another
// translation unit's copy. It is third-party code; silence what our warning set finds in it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace envlight {

Rgb8Image::Rgb8Image(int w, int h) : width(w), height(h) {
    if (w <= 0 || h <= 0) throw std::invalid_argument("image size must be positive");
    pixels.assign(size_t(w) * size_t(h) * 3, 0);
}

namespace {

void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* p = static_cast<const uint8_t*>(data);
    out->insert(out->end(), p, p + size);
}

std::string temporaryName(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    return path + ".tmp-" + std::to_string(long(::getpid())) + "-" + std::to_string(counter++);
}

// Temporary file in the same directory (so the rename stays on one file system), then rename.
void writeFileAtomically(const std::string& path, const std::vector<uint8_t>& bytes, const char* what) {
    const std::string tmp = temporaryName(path);
    auto fail = [&](int err) {
        std::remove(tmp.c_str());
        throw ImageWriteError(std::string("cannot write ") + what + " '" + path + "': " + std::strerror(err));
    };
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) fail(errno);
    const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int writeErr = errno;
    const bool flushed = std::fflush(f) == 0;
    const int flushErr = errno;
    const bool closed = std::fclose(f) == 0;
    const int closeErr = errno;
    if (!wrote) fail(writeErr ? writeErr : EIO);
    if (!flushed) fail(flushErr ? flushErr : EIO);
    if (!closed) fail(closeErr ? closeErr : EIO);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(errno);
}

}  // namespace

std::vector<uint8_t> encodePng(int width, int height, int channels, const uint8_t* data) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("PNG size must be positive");
    if (channels != 3 && channels != 4) throw std::invalid_argument("PNG needs 3 (RGB) or 4 (RGBA) channels");
    if (!data) throw std::invalid_argument("PNG without pixel data");
    if (int64_t(width) * channels > (int64_t(1) << 30) || int64_t(height) > (int64_t(1) << 30))
        throw std::invalid_argument("PNG too large");
    std::vector<uint8_t> out;
    if (!stbi_write_png_to_func(appendBytes, &out, width, height, channels, data, width * channels) || out.empty())
        throw ImageWriteError("PNG encoding failed");
    return out;
}

void writePng(const std::string& path, int width, int height, int channels, const uint8_t* data) {
    writeFileAtomically(path, encodePng(width, height, channels, data), "PNG");
}

void writePng(const std::string& path, const Rgb8Image& image) {
    if (image.pixels.size() != size_t(image.width) * size_t(image.height) * 3)
        throw std::invalid_argument("Rgb8Image pixel buffer does not match its size");
    writePng(path, image.width, image.height, 3, image.pixels.data());
}

}  // namespace envlight
