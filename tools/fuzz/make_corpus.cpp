// Writes the fuzzer's seed corpus: tiny files of every kind the loader reads (and a few it
// rejects), so that mutation starts from valid structure. Run once; the seeds are committed.
//   /tmp/build-fuzz/fuzz_make_corpus tools/fuzz/corpus
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfTiledOutputFile.h>
#include <ImfTiledOutputPart.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace {

std::string dir;
std::string out(const char* name) { return dir + "/" + name; }

float value(int c, int x, int y) { return std::ldexp(1.0f + float((x + 2 * y + c) % 4) / 4, (x * 3 + y * 5 + c) % 12 - 4); }

// An image of `w` x `h` with the given channels, all of one type, at data window origin (ox, oy).
struct Image {
    int w = 8, h = 4, ox = 0, oy = 0;
    std::vector<std::string> channels = {"R", "G", "B"};
    Imf::PixelType type = Imf::HALF;
    std::vector<std::vector<char>> data;

    Imf::Header header(Imf::Compression compression) const {
        Imf::Header hd(Imath::Box2i({0, 0}, {w - 1, h - 1}), Imath::Box2i({ox, oy}, {ox + w - 1, oy + h - 1}));
        hd.compression() = compression;
        for (const std::string& c : channels) hd.channels().insert(c, Imf::Channel(type));
        return hd;
    }
    Imf::FrameBuffer frameBuffer() {
        const size_t elem = type == Imf::HALF ? 2 : 4;
        data.assign(channels.size(), std::vector<char>(size_t(w) * size_t(h) * elem));
        Imf::FrameBuffer fb;
        const Imath::Box2i dw({ox, oy}, {ox + w - 1, oy + h - 1});
        for (size_t c = 0; c < channels.size(); ++c) {
            for (int i = 0; i < w * h; ++i) {
                const float v = value(int(c), i % w, i / w);
                char* p = data[c].data() + size_t(i) * elem;
                if (type == Imf::HALF) {
                    const half hv(v);
                    std::memcpy(p, &hv, 2);
                } else if (type == Imf::FLOAT) {
                    std::memcpy(p, &v, 4);
                } else {
                    const unsigned u = unsigned(v * 16);
                    std::memcpy(p, &u, 4);
                }
            }
            fb.insert(channels[c], Imf::Slice::Make(type, data[c].data(), dw, elem, elem * size_t(w)));
        }
        return fb;
    }
    void writeScanline(const char* name, Imf::Compression compression) {
        Imf::OutputFile f(out(name).c_str(), header(compression));
        f.setFrameBuffer(frameBuffer());
        f.writePixels(h);
    }
    void writeTiled(const char* name, Imf::Compression compression, const Imf::TileDescription& td) {
        Imf::Header hd = header(compression);
        hd.setTileDescription(td);
        Imf::TiledOutputFile f(out(name).c_str(), hd);
        const Imf::FrameBuffer fb = frameBuffer();
        for (int ly = 0; ly < f.numYLevels(); ++ly)
            for (int lx = 0; lx < f.numXLevels(); ++lx) {
                if (!f.isValidLevel(lx, ly)) continue;
                f.setFrameBuffer(fb);  // level data: level 0's pixels, which cover every level
                f.writeTiles(0, f.numXTiles(lx) - 1, 0, f.numYTiles(ly) - 1, lx, ly);
            }
    }
};

void writeLumaChroma(const char* name) {
    const int w = 8, h = 4;
    std::vector<Imf::Rgba> px(w * h);
    for (int i = 0; i < w * h; ++i) px[size_t(i)] = Imf::Rgba(value(0, i % w, i / w), value(1, i % w, i / w), value(2, i % w, i / w));
    Imf::RgbaOutputFile f(out(name).c_str(), Imf::Header(w, h), Imf::WRITE_YC);
    f.setFrameBuffer(px.data(), 1, w);
    f.writePixels(h);
}

void writeMultiPart(const char* name) {
    Image a, b;
    Imf::Header h0 = a.header(Imf::ZIP_COMPRESSION), h1 = b.header(Imf::RLE_COMPRESSION);
    h0.setName("a");
    h0.setType(Imf::SCANLINEIMAGE);
    h1.setName("b");
    h1.setType(Imf::TILEDIMAGE);
    h1.setTileDescription(Imf::TileDescription(4, 4));
    const Imf::Header headers[] = {h0, h1};
    Imf::MultiPartOutputFile f(out(name).c_str(), headers, 2);
    Imf::OutputPart p0(f, 0);
    p0.setFrameBuffer(a.frameBuffer());
    p0.writePixels(a.h);
    Imf::TiledOutputPart p1(f, 1);
    p1.setFrameBuffer(b.frameBuffer());
    p1.writeTiles(0, p1.numXTiles() - 1, 0, p1.numYTiles() - 1);
}

void writeDeep(const char* name) {
    Imf::Header h(4, 2);
    h.channels().insert("Z", Imf::Channel(Imf::FLOAT));
    h.setType(Imf::DEEPSCANLINE);
    h.compression() = Imf::ZIPS_COMPRESSION;
    std::vector<unsigned> counts(8, 1);
    std::vector<float> z(8, 1.0f);
    std::vector<float*> ptrs(8);
    for (size_t i = 0; i < 8; ++i) ptrs[i] = &z[i];
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()), 4, 16));
    fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(ptrs.data()), sizeof(float*), 4 * sizeof(float*), 4));
    Imf::DeepScanLineOutputFile f(out(name).c_str(), h);
    f.setFrameBuffer(fb);
    f.writePixels(2);
}

void writeRgbe(const char* name, int w, int h) {
    std::vector<float> px(size_t(w) * size_t(h) * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = value(int(i % 3), int(i / 3) % w, int(i / 3) / w);
    stbi_write_hdr(out(name).c_str(), w, h, 3, px.data());
}

void writeRotatedRgbe(const char* name) {
    std::string s = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+X 3 +Y 2\n";
    for (int k = 0; k < 6; ++k) s += {char(k + 1), char(k), char(6 - k), char(136)};
    std::ofstream(out(name), std::ios::binary) << s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
        return 2;
    }
    dir = argv[1];
    const struct {
        const char* name;
        Imf::Compression c;
    } codecs[] = {{"none", Imf::NO_COMPRESSION}, {"rle", Imf::RLE_COMPRESSION},     {"zips", Imf::ZIPS_COMPRESSION},
                  {"zip", Imf::ZIP_COMPRESSION},  {"piz", Imf::PIZ_COMPRESSION},     {"pxr24", Imf::PXR24_COMPRESSION},
                  {"b44", Imf::B44_COMPRESSION},  {"b44a", Imf::B44A_COMPRESSION},   {"dwaa", Imf::DWAA_COMPRESSION},
                  {"dwab", Imf::DWAB_COMPRESSION}};
    for (const auto& codec : codecs) {
        Image img;
        img.writeScanline((std::string("half-rgb-") + codec.name + ".exr").c_str(), codec.c);
    }
    // Larger than one DCT / B44 / wavelet block, so the codecs' block paths have real data.
    for (const auto& codec : {codecs[4], codecs[6], codecs[9]}) {
        Image img;
        img.w = 40;
        img.h = 24;
        img.writeScanline((std::string("half-rgb-40x24-") + codec.name + ".exr").c_str(), codec.c);
    }
    Image floatDwab;
    floatDwab.w = 40;
    floatDwab.h = 24;
    floatDwab.type = Imf::FLOAT;
    floatDwab.writeScanline("float-rgb-40x24-dwab.exr", Imf::DWAB_COMPRESSION);
    Image rgba;
    rgba.channels = {"R", "G", "B", "A"};
    rgba.type = Imf::FLOAT;
    rgba.writeScanline("float-rgba-zip.exr", Imf::ZIP_COMPRESSION);
    Image y;
    y.channels = {"Y"};
    y.type = Imf::UINT;
    y.writeScanline("uint-y-piz.exr", Imf::PIZ_COMPRESSION);
    Image offset;
    offset.ox = -3;
    offset.oy = 5;
    offset.writeScanline("half-rgb-offset-rle.exr", Imf::RLE_COMPRESSION);
    Image tiled;
    tiled.writeTiled("half-rgb-tiled-mipmap.exr", Imf::ZIP_COMPRESSION, Imf::TileDescription(4, 2, Imf::MIPMAP_LEVELS));
    tiled.writeTiled("half-rgb-tiled-ripmap.exr", Imf::PIZ_COMPRESSION,
                     Imf::TileDescription(3, 3, Imf::RIPMAP_LEVELS, Imf::ROUND_UP));
    Image tiledFloat;
    tiledFloat.type = Imf::FLOAT;
    tiledFloat.writeTiled("float-rgb-tiled-dwaa.exr", Imf::DWAA_COMPRESSION, Imf::TileDescription(8, 8));
    writeLumaChroma("half-yc-zip.exr");
    writeMultiPart("multipart.exr");
    writeDeep("deep.exr");
    writeRgbe("rle.hdr", 16, 3);
    writeRgbe("flat.hdr", 4, 2);
    writeRotatedRgbe("rotated.hdr");
    return 0;
}
