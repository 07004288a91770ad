// File forging for the loader tests (src/core/io/*_test.cpp) and the fuzzer's seed corpus
// (tools/fuzz/make_corpus.cpp): OpenEXR files of any channel set, pixel type, compression,
// data window and tiling written with the OpenEXR library, luma-chroma and deep files, flat
// Radiance files, and byte patching of the results. No gtest here (the corpus tool has none);
// the assertions live in io_test_util.h.
#pragma once

#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfDeepScanLineOutputPart.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfRgbaYca.h>
#include <ImfTiledOutputFile.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "core/envmap.h"

namespace envlight::exrtest {

using Bytes = std::vector<uint8_t>;

inline Bytes readBytes(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
inline void writeBytes(const std::string& p, const Bytes& b) {
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// value(channel, x, y), x and y relative to the data window's origin.
using ValueFn = std::function<float(int c, int x, int y)>;

// A deterministic high-dynamic-range pattern: 2^-8 .. 2^11.5 in half steps of the exponent,
// times a few mantissa bits, varying by channel. Values are exact in half.
inline float hdrValue(int c, int x, int y) {
    const int k = (x * 7 + y * 13 + c * 5) % 40;
    return std::ldexp(1.0f + float((x + 3 * y + c) % 8) / 8.0f, k / 2 - 8);
}
// Small integers, exact in every pixel type.
inline float integerValue(int c, int x, int y) { return float((x * 3 + y * 5 + c * 11) % 1000); }
// Smooth and positive: what lossy codecs are designed for.
inline float smoothValue(int c, int x, int y) {
    return 4.0f + 2.0f * std::sin(0.11f * float(x) + float(c)) * std::cos(0.07f * float(y) - 0.5f * float(c));
}

struct ChannelSpec {
    std::string name;
    Imf::PixelType type = Imf::HALF;
    int sampling = 1;
};

struct ExrSpec {
    int width = 37, height = 21;
    int originX = 0, originY = 0;  // data window origin; the display window stays at (0, 0)
    int displayWidth = 0, displayHeight = 0;  // 0: max(size, 8)
    std::vector<ChannelSpec> channels = {{"R"}, {"G"}, {"B"}};
    Imf::Compression compression = Imf::ZIP_COMPRESSION;
    Imf::LineOrder lineOrder = Imf::INCREASING_Y;
    bool tiled = false;
    Imf::TileDescription tiles;
};

// Pixel storage in each channel's own type: OpenEXR writers do not convert types.
struct ChannelBuffer {
    Imf::PixelType type;
    std::vector<char> data;
    size_t elem() const { return type == Imf::HALF ? 2 : 4; }
};

// Fills a buffer for the box's pixels (sampled every `sampling`), value(c, x - originX, y - originY).
inline ChannelBuffer fillChannel(const ChannelSpec& ch, int c, const Imath::Box2i& box, int originX, int originY,
                                 const ValueFn& value) {
    ChannelBuffer b{ch.type, {}};
    const int w = (box.max.x - box.min.x + 1) / ch.sampling, h = (box.max.y - box.min.y + 1) / ch.sampling;
    b.data.resize(size_t(w) * size_t(h) * b.elem());
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const float v = value(c, box.min.x + i * ch.sampling - originX, box.min.y + j * ch.sampling - originY);
            char* dst = b.data.data() + (size_t(j) * size_t(w) + size_t(i)) * b.elem();
            if (ch.type == Imf::HALF) {
                const half hv(v);
                std::memcpy(dst, &hv, 2);
            } else if (ch.type == Imf::FLOAT) {
                std::memcpy(dst, &v, 4);
            } else {
                const unsigned u = unsigned(v);
                std::memcpy(dst, &u, 4);
            }
        }
    return b;
}

inline Imf::Header makeHeader(const ExrSpec& s) {
    const int dw = s.displayWidth > 0 ? s.displayWidth : std::max(s.width, 8);
    const int dh = s.displayHeight > 0 ? s.displayHeight : std::max(s.height, 8);
    const Imath::Box2i display({0, 0}, {dw - 1, dh - 1});
    const Imath::Box2i data({s.originX, s.originY}, {s.originX + s.width - 1, s.originY + s.height - 1});
    Imf::Header h(display, data);
    h.compression() = s.compression;
    h.lineOrder() = s.lineOrder;
    for (const ChannelSpec& c : s.channels) h.channels().insert(c.name, Imf::Channel(c.type, c.sampling, c.sampling));
    if (s.tiled) h.setTileDescription(s.tiles);
    return h;
}

// The frame buffer for `box` (a level's data window) over `buffers`.
inline Imf::FrameBuffer frameBuffer(const ExrSpec& s, std::vector<ChannelBuffer>& buffers, const Imath::Box2i& box) {
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < s.channels.size(); ++c) {
        const ChannelSpec& ch = s.channels[c];
        const size_t w = size_t(box.max.x - box.min.x + 1) / size_t(ch.sampling);
        fb.insert(ch.name, Imf::Slice::Make(ch.type, buffers[c].data.data(), box, buffers[c].elem(),
                                            w * buffers[c].elem(), ch.sampling, ch.sampling));
    }
    return fb;
}

inline std::vector<ChannelBuffer> fillChannels(const ExrSpec& s, const Imath::Box2i& box, const ValueFn& value) {
    std::vector<ChannelBuffer> b;
    for (size_t c = 0; c < s.channels.size(); ++c)
        b.push_back(fillChannel(s.channels[c], int(c), box, s.originX, s.originY, value));
    return b;
}

// Writes `s` with pixels value(c, x, y). The lower levels of a tiled file hold `lowerLevels`
// at their own coordinates; by default the constant 0.125, so that reading one by mistake shows.
inline void writeExrFile(const std::string& file, const ExrSpec& s, const ValueFn& value,
                         const ValueFn& lowerLevels = [](int, int, int) { return 0.125f; }) {
    const Imf::Header h = makeHeader(s);
    if (!s.tiled) {
        Imf::OutputFile out(file.c_str(), h);
        std::vector<ChannelBuffer> b = fillChannels(s, h.dataWindow(), value);
        out.setFrameBuffer(frameBuffer(s, b, h.dataWindow()));
        out.writePixels(s.height);
        return;
    }
    Imf::TiledOutputFile out(file.c_str(), h);
    for (int ly = 0; ly < out.numYLevels(); ++ly)
        for (int lx = 0; lx < out.numXLevels(); ++lx) {
            if (!out.isValidLevel(lx, ly)) continue;
            const Imath::Box2i box = out.dataWindowForLevel(lx, ly);
            std::vector<ChannelBuffer> b = fillChannels(s, box, lx == 0 && ly == 0 ? value : lowerLevels);
            out.setFrameBuffer(frameBuffer(s, b, box));
            out.writeTiles(0, out.numXTiles(lx) - 1, 0, out.numYTiles(ly) - 1, lx, ly);
        }
}

// What a value becomes when stored in a channel of this type.
inline float stored(Imf::PixelType t, float v) {
    return t == Imf::HALF ? float(half(v)) : t == Imf::UINT ? float(unsigned(v)) : v;
}

// The map a loader should return for a file of `w` x `h` pixels value(c, x, y) of type `t`.
inline EnvMap expectedMap(int w, int h, const ValueFn& value, Imf::PixelType t) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(m.pixelCount() * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) m.pixel(x, y)[c] = stored(t, value(c, x, y));
    return m;
}

// hdrValue scaled off the half grid, as a float map.
inline EnvMap hdrPattern(int w, int h) {
    return expectedMap(w, h, [](int c, int x, int y) { return hdrValue(c, x, y) * 0.37f; }, Imf::FLOAT);
}

inline std::array<double, 3> channelMeans(const EnvMap& m) {
    std::array<double, 3> s{0, 0, 0};
    for (size_t i = 0; i < m.rgb.size(); ++i) s[i % 3] += m.rgb[i];
    for (double& v : s) v /= double(m.pixelCount());
    return s;
}

// RGB -> Y, RY, BY as Imf::RgbaYca does it (Rec. 709 primaries unless the file says otherwise).
// With `fullPrecision`, RgbaOutputFile keeps all 10 significand bits of Y and chroma rather than
// its default 7 and 5 (a rounding that improves compression).
inline void writeLumaChroma(const std::string& file, int w, int h, const ValueFn& rgb, bool subsampled,
                            bool fullPrecision = true, int originX = 0, int originY = 0) {
    const Imath::V3f yw = Imf::RgbaYca::computeYw(Imf::Chromaticities());
    if (subsampled) {
        // RgbaOutputFile does the conversion and the 2x2 chroma filtering itself.
        const Imf::Header header(Imath::Box2i({0, 0}, {w - 1, h - 1}),
                                 Imath::Box2i({originX, originY}, {originX + w - 1, originY + h - 1}));
        Imf::RgbaOutputFile out(file.c_str(), header, Imf::WRITE_YC);
        if (fullPrecision) out.setYCRounding(10, 10);
        std::vector<Imf::Rgba> px(size_t(w) * size_t(h));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                px[size_t(y) * size_t(w) + size_t(x)] = Imf::Rgba(rgb(0, x, y), rgb(1, x, y), rgb(2, x, y), 1.0f);
        // Where pixel (0, 0) would be, computed on integers (it may lie outside the buffer).
        const uintptr_t offset = uintptr_t(int64_t(originY) * w + originX) * sizeof(Imf::Rgba);
        out.setFrameBuffer(reinterpret_cast<Imf::Rgba*>(reinterpret_cast<uintptr_t>(px.data()) - offset), 1, size_t(w));
        out.writePixels(h);
        return;
    }
    ExrSpec s;
    s.width = w;
    s.height = h;
    s.channels = {{"BY"}, {"RY"}, {"Y"}};
    writeExrFile(file, s, [&](int c, int x, int y) {
        const float r = rgb(0, x, y), g = rgb(1, x, y), b = rgb(2, x, y);
        const float lum = r * yw.x + g * yw.y + b * yw.z;
        return c == 0 ? (b - lum) / lum : c == 1 ? (r - lum) / lum : lum;
    });
}

// A deep scanline file of `w` x `h` pixels, one Z sample each; in a multi-part file with
// `multiPart`.
inline void writeDeepExr(const std::string& file, int w, int h, bool multiPart) {
    Imf::Header hd(w, h);
    hd.channels().insert("Z", Imf::Channel(Imf::FLOAT));
    hd.setType(Imf::DEEPSCANLINE);
    hd.compression() = Imf::ZIPS_COMPRESSION;
    const size_t n = size_t(w) * size_t(h);
    std::vector<unsigned> counts(n, 1);
    std::vector<float> z(n, 1.0f);
    std::vector<float*> ptrs(n);
    for (size_t i = 0; i < n; ++i) ptrs[i] = &z[i];
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()), sizeof(unsigned),
                                         size_t(w) * sizeof(unsigned)));
    fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(ptrs.data()), sizeof(float*),
                                  size_t(w) * sizeof(float*), sizeof(float)));
    if (!multiPart) {
        Imf::DeepScanLineOutputFile out(file.c_str(), hd);
        out.setFrameBuffer(fb);
        out.writePixels(h);
        return;
    }
    hd.setName("deep");
    Imf::MultiPartOutputFile out(file.c_str(), &hd, 1);
    Imf::DeepScanLineOutputPart part(out, 0);
    part.setFrameBuffer(fb);
    part.writePixels(h);
}

// A flat (uncompressed) Radiance file with the given resolution line, holding `pixels` in
// file order (scanline by scanline).
inline Bytes flatRgbe(const std::string& magic, const std::string& resolution,
                      const std::vector<std::array<uint8_t, 4>>& pixels) {
    const std::string header = magic + "\n# made by a test\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n" + resolution + "\n";
    Bytes b(header.begin(), header.end());
    for (const auto& p : pixels) b.insert(b.end(), p.begin(), p.end());
    return b;
}

// Little-endian fields of a file in memory.
inline uint64_t u64At(const Bytes& b, size_t at) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + size_t(i)];
    return v;
}
inline void setU64(Bytes& b, size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) b[at + size_t(i)] = uint8_t(v >> (8 * i));
}
inline void setI32(Bytes& b, size_t at, int32_t v) {
    for (int i = 0; i < 4; ++i) b[at + size_t(i)] = uint8_t(uint32_t(v) >> (8 * i));
}

}  // namespace envlight::exrtest
