// Writes the fuzzer's seed corpus: tiny files of every kind the loader reads (and a few it
// rejects), so that mutation starts from valid structure. Run once; the seeds are committed.
//   /tmp/build-fuzz/fuzz_make_corpus tools/fuzz/corpus
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfTiledOutputPart.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/io/exr_test_util.h"

#include "core/io/stb.h"

namespace {

std::string dir;
std::string out(const char* name) { return dir + "/" + name; }

float value(int c, int x, int y) { return std::ldexp(1.0f + float((x + 2 * y + c) % 4) / 4, (x * 3 + y * 5 + c) % 12 - 4); }

using namespace envlight::exrtest;

// An image of `w` x `h` with the given channels, all of one type, at data window origin (ox, oy),
// in the tests' forging (src/core/io/exr_test_util.h); level data of tiled files are level 0's.
struct Image {
    int w = 8, h = 4, ox = 0, oy = 0;
    std::vector<std::string> channels = {"R", "G", "B"};
    Imf::PixelType type = Imf::HALF;

    ExrSpec spec(Imf::Compression compression) const {
        ExrSpec s;
        s.width = s.displayWidth = w;
        s.height = s.displayHeight = h;
        s.originX = ox;
        s.originY = oy;
        s.channels.clear();
        for (const std::string& c : channels) s.channels.push_back({c, type});
        s.compression = compression;
        return s;
    }
    float pixel(int c, int x, int y) const { return type == Imf::UINT ? value(c, x, y) * 16 : value(c, x, y); }
    void writeScanline(const char* name, Imf::Compression compression) const {
        writeExrFile(out(name), spec(compression), [this](int c, int x, int y) { return pixel(c, x, y); });
    }
    void writeTiled(const char* name, Imf::Compression compression, const Imf::TileDescription& td) const {
        ExrSpec s = spec(compression);
        s.tiled = true;
        s.tiles = td;
        const ValueFn v = [this](int c, int x, int y) { return pixel(c, x, y); };
        writeExrFile(out(name), s, v, v);
    }
};

void writeYc(const char* name) { writeLumaChroma(out(name), 8, 4, value, true, false); }

void writeMultiPart(const char* name) {
    const Image a, b;
    ExrSpec s0 = a.spec(Imf::ZIP_COMPRESSION), s1 = b.spec(Imf::RLE_COMPRESSION);
    Imf::Header h0 = makeHeader(s0), h1 = makeHeader(s1);
    h0.setName("a");
    h0.setType(Imf::SCANLINEIMAGE);
    h1.setName("b");
    h1.setType(Imf::TILEDIMAGE);
    h1.setTileDescription(Imf::TileDescription(4, 4));
    const Imf::Header headers[] = {h0, h1};
    Imf::MultiPartOutputFile f(out(name).c_str(), headers, 2);
    const Imath::Box2i dw = h0.dataWindow();
    std::vector<ChannelBuffer> b0 = fillChannels(s0, dw, value), b1 = fillChannels(s1, dw, value);
    Imf::OutputPart p0(f, 0);
    p0.setFrameBuffer(frameBuffer(s0, b0, dw));
    p0.writePixels(a.h);
    Imf::TiledOutputPart p1(f, 1);
    p1.setFrameBuffer(frameBuffer(s1, b1, dw));
    p1.writeTiles(0, p1.numXTiles() - 1, 0, p1.numYTiles() - 1);
}

void writeDeep(const char* name) { writeDeepExr(out(name), 4, 2, false); }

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
    writeYc("half-yc-zip.exr");
    writeMultiPart("multipart.exr");
    writeDeep("deep.exr");
    writeRgbe("rle.hdr", 16, 3);
    writeRgbe("flat.hdr", 4, 2);
    writeRotatedRgbe("rotated.hdr");
    return 0;
}
