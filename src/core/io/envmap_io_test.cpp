// Tests of the map loaders and writer. Every test file except the four real maps in tests/data
// is generated here, with the OpenEXR writers and stb_image_write, into a temporary directory.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfDeepScanLineOutputPart.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfRgbaYca.h>
#include <ImfTiledOutputFile.h>
#include <ImfTiledOutputPart.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <zlib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "core/io/envmap_io.h"

// A private copy of the writer (static functions), so no other test's copy can collide.
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace envlight {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

// ---------------------------------------------------------------------------------------------
// Helpers

// A fresh directory per test, removed afterwards.
class TempDirTest : public ::testing::Test {
protected:
    void SetUp() override {
        static int counter = 0;
        dir_ = fs::temp_directory_path() /
               ("envlight-io-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    std::string path(const std::string& file) const { return (dir_ / file).string(); }
    fs::path dir_;
};

class Loader : public TempDirTest {};
class Exr : public TempDirTest {};
class Hdr : public TempDirTest {};

Bytes readBytes(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void writeBytes(const std::string& p, const Bytes& b) {
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// Runs `load`, which must throw InputError with a one-line message that names `name` and
// contains `expected`; returns the message.
std::string expectInputError(const std::function<void()>& load, const std::string& name, const std::string& expected) {
    try {
        load();
    } catch (const InputError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        EXPECT_NE(msg.find(name), std::string::npos) << "message does not name the file: " << msg;
        EXPECT_NE(msg.find(expected), std::string::npos) << "expected \"" << expected << "\" in: " << msg;
        return msg;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than InputError: " << e.what();
        return {};
    }
    ADD_FAILURE() << "loaded without error; expected \"" << expected << "\"";
    return {};
}
std::string expectFileError(const std::string& file, const std::string& expected, const LoadOptions& o = {}) {
    return expectInputError([&] { loadEnvMap(file, o); }, file, expected);
}
std::string expectMemoryError(const Bytes& b, const std::string& name, const std::string& expected,
                              const LoadOptions& o = {}) {
    return expectInputError([&] { loadEnvMapFromMemory(b.data(), b.size(), name, o); }, name, expected);
}

// A deterministic high-dynamic-range pattern: 2^-8 .. 2^11.5 in half steps of the exponent,
// times a few mantissa bits, varying by channel. Values are exact in half.
float hdrValue(int c, int x, int y) {
    const int k = (x * 7 + y * 13 + c * 5) % 40;
    return std::ldexp(1.0f + float((x + 3 * y + c) % 8) / 8.0f, k / 2 - 8);
}
// Small integers, exact in every pixel type.
float integerValue(int c, int x, int y) { return float((x * 3 + y * 5 + c * 11) % 1000); }
// Smooth and positive: what lossy codecs are designed for.
float smoothValue(int c, int x, int y) {
    return 4.0f + 2.0f * std::sin(0.11f * float(x) + float(c)) * std::cos(0.07f * float(y) - 0.5f * float(c));
}

using ValueFn = std::function<float(int c, int x, int y)>;

struct ChannelSpec {
    std::string name;
    Imf::PixelType type = Imf::HALF;
    int sampling = 1;
};

struct ExrSpec {
    int width = 37, height = 21;
    int originX = 0, originY = 0;  // data window origin; the display window stays at (0, 0)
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
ChannelBuffer fillChannel(const ChannelSpec& ch, int c, const Imath::Box2i& box, int originX, int originY,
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

Imf::Header makeHeader(const ExrSpec& s) {
    const Imath::Box2i display({0, 0}, {std::max(s.width, 8) - 1, std::max(s.height, 8) - 1});
    const Imath::Box2i data({s.originX, s.originY}, {s.originX + s.width - 1, s.originY + s.height - 1});
    Imf::Header h(display, data);
    h.compression() = s.compression;
    h.lineOrder() = s.lineOrder;
    for (const ChannelSpec& c : s.channels) h.channels().insert(c.name, Imf::Channel(c.type, c.sampling, c.sampling));
    if (s.tiled) h.setTileDescription(s.tiles);
    return h;
}

// The frame buffer for `box` (a level's data window) over `buffers`.
Imf::FrameBuffer frameBuffer(const ExrSpec& s, std::vector<ChannelBuffer>& buffers, const Imath::Box2i& box) {
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < s.channels.size(); ++c) {
        const ChannelSpec& ch = s.channels[c];
        const size_t w = size_t(box.max.x - box.min.x + 1) / size_t(ch.sampling);
        fb.insert(ch.name, Imf::Slice::Make(ch.type, buffers[c].data.data(), box, buffers[c].elem(),
                                            w * buffers[c].elem(), ch.sampling, ch.sampling));
    }
    return fb;
}

void writeExrFile(const std::string& file, const ExrSpec& s, const ValueFn& value) {
    const Imf::Header h = makeHeader(s);
    auto buffersFor = [&](const Imath::Box2i& box) {
        std::vector<ChannelBuffer> b;
        for (size_t c = 0; c < s.channels.size(); ++c)
            b.push_back(fillChannel(s.channels[c], int(c), box, s.originX, s.originY, value));
        return b;
    };
    if (!s.tiled) {
        Imf::OutputFile out(file.c_str(), h);
        std::vector<ChannelBuffer> b = buffersFor(h.dataWindow());
        out.setFrameBuffer(frameBuffer(s, b, h.dataWindow()));
        out.writePixels(s.height);
        return;
    }
    Imf::TiledOutputFile out(file.c_str(), h);
    for (int ly = 0; ly < out.numYLevels(); ++ly)
        for (int lx = 0; lx < out.numXLevels(); ++lx) {
            if (!out.isValidLevel(lx, ly)) continue;
            const Imath::Box2i box = out.dataWindowForLevel(lx, ly);
            // Lower levels hold another value, so that reading one by mistake shows.
            std::vector<ChannelBuffer> b = buffersFor(box);
            if (lx != 0 || ly != 0)
                for (size_t c = 0; c < s.channels.size(); ++c)
                    b[c] = fillChannel(s.channels[c], int(c), box, s.originX, s.originY,
                                       [](int, int, int) { return 0.125f; });
            out.setFrameBuffer(frameBuffer(s, b, box));
            out.writeTiles(0, out.numXTiles(lx) - 1, 0, out.numYTiles(ly) - 1, lx, ly);
        }
}

// What a value becomes when stored in a channel of this type.
float stored(Imf::PixelType t, float v) {
    return t == Imf::HALF ? float(half(v)) : t == Imf::UINT ? float(unsigned(v)) : v;
}

EnvMap expectedMap(int w, int h, const ValueFn& value, Imf::PixelType t) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(m.pixelCount() * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) m.pixel(x, y)[c] = stored(t, value(c, x, y));
    return m;
}

// Number of values differing by more than relTol * |expected| (0: exact), with the first few reported.
void expectPixelsNear(const EnvMap& got, const EnvMap& want, double relTol, const std::string& what) {
    ASSERT_EQ(got.width, want.width) << what;
    ASSERT_EQ(got.height, want.height) << what;
    ASSERT_EQ(got.rgb.size(), want.rgb.size()) << what;
    int bad = 0;
    for (size_t i = 0; i < got.rgb.size(); ++i) {
        const double tol = relTol * std::fabs(want.rgb[i]);
        if (!(std::fabs(double(got.rgb[i]) - want.rgb[i]) <= tol)) {
            if (++bad <= 3)
                ADD_FAILURE() << what << ": value " << i << " (pixel " << i / 3 % size_t(got.width) << ", "
                              << i / 3 / size_t(got.width) << ") is " << got.rgb[i] << ", expected " << want.rgb[i];
        }
    }
    EXPECT_EQ(bad, 0) << what;
}

std::array<double, 3> channelMeans(const EnvMap& m) {
    std::array<double, 3> s{0, 0, 0};
    for (size_t i = 0; i < m.rgb.size(); ++i) s[i % 3] += m.rgb[i];
    for (double& v : s) v /= double(m.pixelCount());
    return s;
}

// A little-endian u64 at `at`.
uint64_t u64At(const Bytes& b, size_t at) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + size_t(i)];
    return v;
}
void setU64(Bytes& b, size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) b[at + size_t(i)] = uint8_t(v >> (8 * i));
}
// The chunk table of a single-part file written by OpenEXR: it directly follows the header,
// so its first entry points just past its own end.
size_t findChunkTable(const Bytes& b, size_t chunks) {
    for (size_t p = 8; p + 8 <= b.size(); ++p)
        if (u64At(b, p) == p + 8 * chunks) return p;
    ADD_FAILURE() << "chunk table not found";
    return 0;
}
// Where the value of the header attribute `name` starts.
size_t findAttributeValue(const Bytes& b, const std::string& name, const std::string& type) {
    std::string key = name;
    key += '\0';
    key += type;
    key += '\0';
    const auto it = std::search(b.begin(), b.end(), key.begin(), key.end());
    if (it == b.end()) {
        ADD_FAILURE() << "attribute " << name << " not found";
        return 0;
    }
    return size_t(it - b.begin()) + key.size() + 4;
}
void setI32(Bytes& b, size_t at, int32_t v) {
    for (int i = 0; i < 4; ++i) b[at + size_t(i)] = uint8_t(uint32_t(v) >> (8 * i));
}

const char* const kRealMaps[] = {"city.exr", "forest.exr", "interior.exr", "studio.exr"};
std::string realMap(const char* file) { return std::string(ENVLIGHT_TEST_DATA) + "/" + file; }

// ---------------------------------------------------------------------------------------------
// OpenEXR reading

// The map as the OpenEXR library itself reads it (R, G, B as float), for comparison.
std::vector<float> readWithLibrary(const std::string& file) {
    Imf::InputFile in(file.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    const size_t w = size_t(dw.max.x - dw.min.x + 1), h = size_t(dw.max.y - dw.min.y + 1);
    std::vector<float> p(w * h * 3);
    Imf::FrameBuffer fb;
    for (int c = 0; c < 3; ++c)
        fb.insert(c == 0 ? "R" : c == 1 ? "G" : "B",
                  Imf::Slice::Make(Imf::FLOAT, p.data() + c, dw, 3 * sizeof(float), 3 * sizeof(float) * w));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return p;
}

TEST_F(Loader, readsAllFourDwabMapsWithRepairCounts) {
    for (const char* file : kRealMaps) {
        SCOPED_TRACE(file);
        const LoadedMap m = loadEnvMap(realMap(file));
        EXPECT_EQ(m.map.width, 1024);
        EXPECT_EQ(m.map.height, 512);
        EXPECT_EQ(m.map.source, realMap(file));
        // (tests/data/LICENSE.txt calls them half float; the files hold float channels.)
        EXPECT_EQ(m.format, "OpenEXR float RGB DWAB scanline 1024x512");
        // DWAB's ringing leaves small negative values: from 3 (studio) to about 9000 (interior).
        // The repairs are exactly the library's negative values, and nothing else changed.
        const std::vector<float> raw = readWithLibrary(realMap(file));
        ASSERT_EQ(raw.size(), m.map.rgb.size());
        int64_t negative = 0;
        for (size_t i = 0; i < raw.size(); ++i) {
            ASSERT_FALSE(std::isnan(raw[i]));
            negative += raw[i] < 0;
            ASSERT_EQ(m.map.rgb[i], raw[i] < 0 ? 0.0f : raw[i]) << i;
        }
        EXPECT_GT(m.repairs.negative, 0);
        EXPECT_EQ(m.repairs.negative, negative);
        EXPECT_EQ(m.repairs.nan, 0);
        EXPECT_EQ(m.repairs.infinite, 0);
        double brightest = 0;
        for (float v : m.map.rgb) {
            ASSERT_TRUE(std::isfinite(v));
            ASSERT_GE(v, 0.0f);
            brightest = std::max(brightest, double(v));
        }
        EXPECT_GT(brightest, 100.0);  // HDR maps with a bright light source, not display-referred
        EXPECT_LE(brightest, 65504.0);
    }
}

TEST_F(Loader, everyCompressionAndPixelTypeRoundTrips) {
    struct Codec {
        Imf::Compression c;
        const char* name;
    };
    const Codec codecs[] = {{Imf::NO_COMPRESSION, "uncompressed"}, {Imf::RLE_COMPRESSION, "RLE"},
                            {Imf::ZIPS_COMPRESSION, "ZIPS"},        {Imf::ZIP_COMPRESSION, "ZIP"},
                            {Imf::PIZ_COMPRESSION, "PIZ"},          {Imf::PXR24_COMPRESSION, "PXR24"},
                            {Imf::B44_COMPRESSION, "B44"},          {Imf::B44A_COMPRESSION, "B44A"},
                            {Imf::DWAA_COMPRESSION, "DWAA"},        {Imf::DWAB_COMPRESSION, "DWAB"}};
    for (const Codec& codec : codecs)
        for (Imf::PixelType type : {Imf::HALF, Imf::FLOAT, Imf::UINT}) {
            const char* typeName = type == Imf::HALF ? "half" : type == Imf::FLOAT ? "float" : "uint";
            const std::string what = std::string(codec.name) + " " + typeName;
            SCOPED_TRACE(what);
            // Lossless: everything but PXR24 on float (24-bit floats), B44 on half (4x4 blocks
            // with 6-bit deltas) and DWA on half and float (quantised DCT). DWA and B44 leave
            // uint channels alone; B44 stores float channels as they are.
            const bool lossy = (codec.c == Imf::PXR24_COMPRESSION && type == Imf::FLOAT) ||
                               ((codec.c == Imf::B44_COMPRESSION || codec.c == Imf::B44A_COMPRESSION) &&
                                type == Imf::HALF) ||
                               ((codec.c == Imf::DWAA_COMPRESSION || codec.c == Imf::DWAB_COMPRESSION) &&
                                type != Imf::UINT);
            const ValueFn value = type == Imf::UINT ? ValueFn(integerValue) : lossy ? ValueFn(smoothValue) : ValueFn(hdrValue);
            ExrSpec s;
            s.width = 70;  // more than one DWA block and B44 block across, a partial one at the end
            s.height = 45;
            s.compression = codec.c;
            s.channels = {{"R", type}, {"G", type}, {"B", type}};
            const std::string file = path(std::string(codec.name) + "-" + typeName + ".exr");
            writeExrFile(file, s, value);
            const LoadedMap m = loadEnvMap(file);
            EXPECT_EQ(m.format, std::string("OpenEXR ") + typeName + " RGB " + codec.name + " scanline 70x45");
            const EnvMap want = expectedMap(s.width, s.height, value, type);
            if (!lossy) {
                expectPixelsNear(m.map, want, 0.0, what);
                continue;
            }
            if (codec.c == Imf::PXR24_COMPRESSION) {
                // 24-bit floats keep 15 mantissa bits: relative error below 2^-15 (rounded).
                expectPixelsNear(m.map, want, std::ldexp(1.0, -15), what);
                continue;
            }
            // Block codecs: per-pixel errors are not bounded tightly, but they must preserve each
            // channel's mean (the energy the light extraction sees) to well under 1%.
            const auto got = channelMeans(m.map), ref = channelMeans(want);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[size_t(c)], ref[size_t(c)], 0.005 * ref[size_t(c)]) << "channel " << c;
            expectPixelsNear(m.map, want, 0.25, what);  // and no pixel is wildly off
        }
}

TEST_F(Loader, rgbaIgnoresAlpha) {
    ExrSpec s;
    s.channels = {{"R"}, {"G"}, {"B"}, {"A"}};
    const ValueFn value = [](int c, int x, int y) { return c == 3 ? 0.25f : hdrValue(c, x, y); };
    writeExrFile(path("rgba.exr"), s, value);
    const LoadedMap m = loadEnvMap(path("rgba.exr"));
    EXPECT_EQ(m.format, "OpenEXR half RGBA ZIP scanline 37x21");
    expectPixelsNear(m.map, expectedMap(s.width, s.height, hdrValue, Imf::HALF), 0.0, "RGBA");
}

TEST_F(Loader, extraChannelsAreIgnored) {
    ExrSpec s;
    s.channels = {{"B", Imf::FLOAT}, {"G", Imf::FLOAT}, {"R", Imf::FLOAT}, {"Z", Imf::FLOAT}, {"normal.x"}};
    writeExrFile(path("aovs.exr"), s, hdrValue);
    // Channel c of the spec got hdrValue(c, ...): B is 0, G is 1, R is 2.
    const ValueFn swapped = [](int c, int x, int y) { return hdrValue(2 - c, x, y); };
    expectPixelsNear(loadEnvMap(path("aovs.exr")).map, expectedMap(s.width, s.height, swapped, Imf::FLOAT), 0.0,
                     "AOVs");
}

TEST_F(Loader, yOnlyMapBecomesGrey) {
    for (Imf::PixelType type : {Imf::HALF, Imf::FLOAT, Imf::UINT}) {
        ExrSpec s;
        s.channels = {{"Y", type}};
        const ValueFn value = type == Imf::UINT ? ValueFn(integerValue) : ValueFn(hdrValue);
        writeExrFile(path("y.exr"), s, value);
        const LoadedMap m = loadEnvMap(path("y.exr"));
        EXPECT_NE(m.format.find(" Y ZIP scanline 37x21"), std::string::npos) << m.format;
        const ValueFn grey = [&](int, int x, int y) { return value(0, x, y); };
        expectPixelsNear(m.map, expectedMap(s.width, s.height, grey, type), 0.0, "Y");
    }
}

TEST_F(Loader, yOnlyWithAlphaIsGreyToo) {
    ExrSpec s;
    s.channels = {{"A"}, {"Y"}};
    const ValueFn value = [](int c, int x, int y) { return c == 0 ? 1.0f : hdrValue(0, x, y); };
    writeExrFile(path("ya.exr"), s, value);
    const ValueFn grey = [](int, int x, int y) { return hdrValue(0, x, y); };
    expectPixelsNear(loadEnvMap(path("ya.exr")).map, expectedMap(s.width, s.height, grey, Imf::HALF), 0.0, "YA");
}

// RGB -> Y, RY, BY as Imf::RgbaYca does it (Rec. 709 primaries unless the file says otherwise).
// With `fullPrecision`, RgbaOutputFile keeps all 10 significand bits of Y and chroma rather than
// its default 7 and 5 (a rounding that improves compression).
void writeLumaChroma(const std::string& file, int w, int h, const ValueFn& rgb, bool subsampled,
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

TEST_F(Loader, lumaChromaRoundTrips) {
    const int w = 38, h = 22;  // even: chroma is sampled on every other pixel and line
    // Constant hue, luminance over the whole HDR range: chroma subsampling loses nothing, so
    // what remains is half precision, compounded through Y, RY, BY and back (a few 2^-11).
    const ValueFn constantHue = [](int c, int x, int y) {
        const float tint[3] = {1.0f, 0.6f, 0.3f};
        return tint[c] * hdrValue(0, x, y);
    };
    const double halfTol = 8 * std::ldexp(1.0, -11);
    for (bool subsampled : {true, false}) {
        SCOPED_TRACE(subsampled ? "2x2 chroma" : "full-resolution chroma");
        writeLumaChroma(path("yc.exr"), w, h, constantHue, subsampled);
        const LoadedMap m = loadEnvMap(path("yc.exr"));
        EXPECT_EQ(m.format, "OpenEXR half luminance-chroma ZIP scanline 38x22");
        expectPixelsNear(m.map, expectedMap(w, h, constantHue, Imf::FLOAT), halfTol, "constant hue");
    }
    // A smooth change of hue, written with the default rounding (Y to 7 bits, 2^-8 relative,
    // chroma to 5 bits): the chroma channels are used (the result is not grey), and subsampled
    // chroma is reconstructed to within a few percent.
    const ValueFn hues = [](int c, int x, int y) { return smoothValue(c, x, y); };
    writeLumaChroma(path("yc2.exr"), w, h, hues, true, false);
    expectPixelsNear(loadEnvMap(path("yc2.exr")).map, expectedMap(w, h, hues, Imf::FLOAT), 0.05, "smooth hues");
    writeLumaChroma(path("yc3.exr"), w, h, hues, false);
    expectPixelsNear(loadEnvMap(path("yc3.exr")).map, expectedMap(w, h, hues, Imf::FLOAT), halfTol, "full chroma");
    // Subsampled chroma with a data window away from the origin (on even coordinates, as the
    // 2x2 sampling requires).
    writeLumaChroma(path("yc4.exr"), w, h, constantHue, true, true, -4, 6);
    expectPixelsNear(loadEnvMap(path("yc4.exr")).map, expectedMap(w, h, constantHue, Imf::FLOAT), halfTol, "offset");
}

TEST_F(Loader, dataWindowNotAtOrigin) {
    for (bool tiled : {false, true}) {
        ExrSpec s;
        s.originX = -5;
        s.originY = 10;
        s.tiled = tiled;
        s.tiles = Imf::TileDescription(16, 8);
        s.compression = Imf::PIZ_COMPRESSION;
        writeExrFile(path("dw.exr"), s, hdrValue);
        const LoadedMap m = loadEnvMap(path("dw.exr"));
        // The map is the data window, whatever the display window says.
        EXPECT_EQ(m.map.width, 37);
        EXPECT_EQ(m.map.height, 21);
        expectPixelsNear(m.map, expectedMap(s.width, s.height, hdrValue, Imf::HALF), 0.0, tiled ? "tiled" : "scanline");
    }
}

TEST_F(Loader, tiledMatchesScanline) {
    ExrSpec s;
    s.width = 45;  // not a multiple of the tile size, so edge tiles are partial
    s.height = 27;
    writeExrFile(path("scanline.exr"), s, hdrValue);
    const EnvMap scan = loadEnvMap(path("scanline.exr")).map;
    const Imf::TileDescription descs[] = {
        {16, 8, Imf::ONE_LEVEL},
        {16, 16, Imf::MIPMAP_LEVELS, Imf::ROUND_DOWN},
        {8, 16, Imf::MIPMAP_LEVELS, Imf::ROUND_UP},
        {32, 4, Imf::RIPMAP_LEVELS, Imf::ROUND_DOWN},
        {7, 5, Imf::RIPMAP_LEVELS, Imf::ROUND_UP},
        {64, 64, Imf::ONE_LEVEL},  // one tile larger than the image
    };
    for (const Imf::TileDescription& d : descs)
        for (Imf::LineOrder order : {Imf::INCREASING_Y, Imf::RANDOM_Y}) {
            SCOPED_TRACE(std::to_string(d.xSize) + "x" + std::to_string(d.ySize) + " mode " + std::to_string(d.mode) +
                         " rounding " + std::to_string(d.roundingMode) + " order " + std::to_string(order));
            s.tiled = true;
            s.tiles = d;
            s.lineOrder = order;
            writeExrFile(path("tiled.exr"), s, hdrValue);
            const LoadedMap m = loadEnvMap(path("tiled.exr"));
            EXPECT_EQ(m.format, "OpenEXR half RGB ZIP tiled 45x27");
            expectPixelsNear(m.map, scan, 0.0, "tiled");
        }
}

TEST_F(Loader, decreasingLineOrderReadsTheSameImage) {
    ExrSpec s;
    s.lineOrder = Imf::DECREASING_Y;
    s.compression = Imf::ZIP_COMPRESSION;
    s.height = 40;  // several 16-line chunks
    writeExrFile(path("down.exr"), s, hdrValue);
    expectPixelsNear(loadEnvMap(path("down.exr")).map, expectedMap(s.width, s.height, hdrValue, Imf::HALF), 0.0,
                     "decreasing y");
}

TEST_F(Loader, multiPartFileUsesPartZero) {
    const int w = 20, h = 12;
    Imf::Header h0(w, h), h1(w, h);
    h0.setName("beauty");
    h0.setType(Imf::SCANLINEIMAGE);
    h1.setName("other");
    h1.setType(Imf::TILEDIMAGE);
    h1.setTileDescription(Imf::TileDescription(8, 8));
    for (Imf::Header* hd : {&h0, &h1})
        for (const char* c : {"R", "G", "B"}) hd->channels().insert(c, Imf::Channel(Imf::FLOAT));
    std::vector<float> p0(size_t(w) * h * 3), p1(size_t(w) * h * 3, 99.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) p0[(size_t(y) * w + size_t(x)) * 3 + size_t(c)] = hdrValue(c, x, y);
    auto fb = [&](std::vector<float>& p) {
        Imf::FrameBuffer f;
        for (int c = 0; c < 3; ++c)
            f.insert(c == 0 ? "R" : c == 1 ? "G" : "B",
                     Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(p.data() + c), 12, 12 * size_t(w)));
        return f;
    };
    {
        const Imf::Header headers[] = {h0, h1};
        Imf::MultiPartOutputFile out(path("multi.exr").c_str(), headers, 2);
        Imf::OutputPart part0(out, 0);
        part0.setFrameBuffer(fb(p0));
        part0.writePixels(h);
        Imf::TiledOutputPart part1(out, 1);
        part1.setFrameBuffer(fb(p1));
        part1.writeTiles(0, part1.numXTiles() - 1, 0, part1.numYTiles() - 1);
    }
    const LoadedMap m = loadEnvMap(path("multi.exr"));
    EXPECT_EQ(m.format, "OpenEXR float RGB ZIP scanline 20x12 (part 0 of 2)");
    expectPixelsNear(m.map, expectedMap(w, h, hdrValue, Imf::FLOAT), 0.0, "part 0");
}

TEST_F(Loader, rejectsDeepImage) {
    auto writeDeep = [&](const std::string& file, bool multiPart) {
        Imf::Header h(4, 3);
        h.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        h.setType(Imf::DEEPSCANLINE);
        h.compression() = Imf::ZIPS_COMPRESSION;
        std::vector<unsigned> counts(12, 1);
        std::vector<float> z(12, 1.0f);
        std::vector<float*> ptrs(12);
        for (size_t i = 0; i < 12; ++i) ptrs[i] = &z[i];
        Imf::DeepFrameBuffer fb;
        fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()), sizeof(unsigned),
                                             4 * sizeof(unsigned)));
        fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(ptrs.data()), sizeof(float*),
                                      4 * sizeof(float*), sizeof(float)));
        if (!multiPart) {
            Imf::DeepScanLineOutputFile out(file.c_str(), h);
            out.setFrameBuffer(fb);
            out.writePixels(3);
            return;
        }
        h.setName("deep");
        Imf::MultiPartOutputFile out(file.c_str(), &h, 1);
        Imf::DeepScanLineOutputPart part(out, 0);
        part.setFrameBuffer(fb);
        part.writePixels(3);
    };
    writeDeep(path("deep.exr"), false);
    expectFileError(path("deep.exr"), "deep OpenEXR images (deepscanline) are not supported");
    writeDeep(path("deep-multi.exr"), true);
    expectFileError(path("deep-multi.exr"), "deep OpenEXR images (deepscanline) are not supported");
}

TEST_F(Loader, rejectsUnsupportedChannelSetsNamingThem) {
    ExrSpec s;
    s.channels = {{"Z", Imf::FLOAT}, {"A"}};
    writeExrFile(path("az.exr"), s, hdrValue);
    expectFileError(path("az.exr"), "found channels: A, Z");
    s.channels = {{"R"}, {"G"}};
    writeExrFile(path("rg.exr"), s, hdrValue);
    expectFileError(path("rg.exr"), "found channels: G, R");
    s.channels = {{"diffuse.R"}, {"diffuse.G"}, {"diffuse.B"}};
    writeExrFile(path("layer.exr"), s, hdrValue);
    expectFileError(path("layer.exr"), "found channels: diffuse.B, diffuse.G, diffuse.R");
    s.channels = {{"A\nB"}, {"\x7f"}};  // names are bytes: control characters are escaped
    writeExrFile(path("ctrl.exr"), s, hdrValue);
    expectFileError(path("ctrl.exr"), "found channels: A\\x0aB, \\x7f");
    s.channels = {{"Y"}, {"RY", Imf::HALF, 2}};  // half a luminance-chroma set
    s.width = 38;
    s.height = 22;
    writeExrFile(path("yry.exr"), s, hdrValue);
    expectFileError(path("yry.exr"), "found channels: RY, Y");
}

TEST_F(Loader, rejectsTruncatedFile) {
    // Every kind of file, cut anywhere: in the header, the chunk table, or the pixel data.
    ExrSpec scan;
    scan.height = 64;  // four ZIP chunks
    writeExrFile(path("scan.exr"), scan, hdrValue);
    ExrSpec tiled = scan;
    tiled.tiled = true;
    tiled.tiles = Imf::TileDescription(16, 16, Imf::MIPMAP_LEVELS);
    writeExrFile(path("tiled.exr"), tiled, hdrValue);
    ExrSpec raw = scan;
    raw.compression = Imf::NO_COMPRESSION;
    writeExrFile(path("raw.exr"), raw, hdrValue);
    writeLumaChroma(path("yc.exr"), 38, 22, smoothValue, true);

    for (const std::string& file :
         {path("scan.exr"), path("tiled.exr"), path("raw.exr"), path("yc.exr"), realMap("studio.exr")}) {
        const Bytes full = readBytes(file);
        ASSERT_GT(full.size(), 100u);
        std::vector<size_t> cuts = {1, 4, 8, 20, full.size() / 10, full.size() / 4, full.size() / 2,
                                    full.size() * 9 / 10, full.size() - 2, full.size() - 1};
        for (size_t cut : cuts) {
            SCOPED_TRACE(file + " cut at " + std::to_string(cut) + " of " + std::to_string(full.size()));
            const Bytes part(full.begin(), full.begin() + std::ptrdiff_t(cut));
            expectMemoryError(part, "cut.exr", "cut.exr: ");
        }
        // Through the file path too, for one cut.
        writeBytes(path("cut.exr"), Bytes(full.begin(), full.begin() + std::ptrdiff_t(full.size() / 2)));
        expectFileError(path("cut.exr"), "truncated");
    }
}

TEST_F(Loader, rejectsBrokenChunkTables) {
    ExrSpec s;
    s.height = 64;  // four ZIP chunks
    writeExrFile(path("t.exr"), s, hdrValue);
    const Bytes good = readBytes(path("t.exr"));
    const size_t table = findChunkTable(good, 4);
    // The library would "reconstruct" a table with zero or wild entries by scanning the file;
    // we refuse such files instead.
    Bytes zero = good;
    setU64(zero, table + 8, 0);
    expectMemoryError(zero, "zero.exr", "chunk 1 of 4 lies outside the file");
    Bytes wild = good;
    setU64(wild, table + 16, uint64_t(1) << 62);
    expectMemoryError(wild, "wild.exr", "chunk 2 of 4 lies outside the file");
    Bytes swapped = good;
    setU64(swapped, table, u64At(good, table + 8));
    setU64(swapped, table + 8, u64At(good, table));
    expectMemoryError(swapped, "swapped.exr", "chunk 0 of 4 has the wrong coordinates");
    Bytes oversized = good;
    const size_t chunk3 = size_t(u64At(good, table + 24));
    setI32(oversized, chunk3 + 4, 1 << 30);
    expectMemoryError(oversized, "oversized.exr", "chunk 3 of 4 has an impossible size");
}

TEST_F(Loader, rejectsChunksThatDecodeShort) {
    // OpenEXR 3.1's RLE and zlib decoders accept data that decodes to fewer bytes than a chunk
    // holds, and an empty chunk; they then return uninitialised memory as pixels (valgrind
    // shows it). Declaring the B channel float instead of half makes every chunk too short.
    for (Imf::Compression c : {Imf::RLE_COMPRESSION, Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION}) {
        SCOPED_TRACE(c);
        ExrSpec s;
        s.height = 16;
        s.compression = c;
        writeExrFile(path("short.exr"), s, hdrValue);
        Bytes b = readBytes(path("short.exr"));
        const size_t channels = findAttributeValue(b, "channels", "chlist");
        ASSERT_EQ(b[channels], 'B');
        setI32(b, channels + 2, Imf::FLOAT);
        expectMemoryError(b, "short.exr", c == Imf::RLE_COMPRESSION ? "holds corrupt RLE data (decompresses to "
                                                                    : "data (decompresses to ");
    }
    // Many chunks (measured on several threads): the first bad one is reported.
    {
        ExrSpec s;
        s.height = 16 * 40;
        writeExrFile(path("many.exr"), s, hdrValue);
        Bytes b = readBytes(path("many.exr"));
        const size_t table = findChunkTable(b, 40);
        for (size_t chunk : {31u, 25u, 38u}) {
            // A valid zlib stream of 10 bytes in place of the chunk's data.
            const size_t at = size_t(u64At(b, table + 8 * chunk));
            const Bytef raw[10] = {};
            uLongf n = 64;
            Bytef z[64];
            ASSERT_EQ(compress(z, &n, raw, sizeof raw), Z_OK);
            setI32(b, at + 4, int32_t(n));
            std::copy(z, z + n, b.begin() + std::ptrdiff_t(at + 8));
        }
        expectMemoryError(b, "many.exr", "chunk 25 of 40 holds corrupt ZIP data (decompresses to 10 bytes, expected 3552)");
    }
    ExrSpec s;
    s.compression = Imf::PIZ_COMPRESSION;
    writeExrFile(path("piz.exr"), s, hdrValue);
    Bytes b = readBytes(path("piz.exr"));
    const size_t table = findChunkTable(b, 1);
    setI32(b, size_t(u64At(b, table)) + 4, 0);
    expectMemoryError(b, "empty-chunk.exr", "chunk 0 of 1 has an impossible size (0 bytes for");
}

TEST_F(Loader, rejectsHugeHeaderBeforeAllocating) {
    ExrSpec s;
    s.width = 16;
    s.height = 16;
    s.compression = Imf::NO_COMPRESSION;
    writeExrFile(path("small.exr"), s, hdrValue);
    const Bytes good = readBytes(path("small.exr"));
    const size_t dw = findAttributeValue(good, "dataWindow", "box2i");

    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    const auto start = std::chrono::steady_clock::now();
    // 100000 x 100000: over the default limit of 2^28 pixels.
    Bytes huge = good;
    setI32(huge, dw + 8, 99999);
    setI32(huge, dw + 12, 99999);
    expectMemoryError(huge, "huge.exr", "image size 100000 x 100000 is more than the limit of 268435456 pixels");
    // Wider than any map may be along one axis, though few pixels.
    Bytes wide = good;
    setI32(wide, dw + 8, (1 << 25) - 1);
    setI32(wide, dw + 12, 0);
    expectMemoryError(wide, "wide.exr", "pixels along an axis");
    // 16000 x 16000 is within the limit (a 3 GB float buffer), but the file has no room for its
    // 16000 chunks: rejected from the header alone, nothing allocated.
    Bytes big = good;
    setI32(big, dw + 8, 15999);
    setI32(big, dw + 12, 15999);
    expectMemoryError(big, "big.exr", "truncated or corrupt file");
    // The caller's limit applies the same way.
    LoadOptions tight;
    tight.maxPixels = 255;
    expectMemoryError(good, "small.exr", "more than the limit of 255 pixels", tight);
    // Coordinates near the int limits, which overflow the library's arithmetic.
    Bytes far = good;
    setI32(far, dw, -2147483647);
    setI32(far, dw + 8, -2147483647 + 15);
    expectMemoryError(far, "far.exr", "coordinates are out of range");

    // Tiles whose decode buffers would be huge, though the image is small.
    {
        ExrSpec t = s;
        t.tiled = true;
        t.tiles = Imf::TileDescription(8, 8);
        writeExrFile(path("tiles.exr"), t, hdrValue);
        Bytes b = readBytes(path("tiles.exr"));
        const size_t td = findAttributeValue(b, "tiles", "tiledesc");
        setI32(b, td, 65536);
        setI32(b, td + 4, 65536);
        expectMemoryError(b, "tiles.exr", "tiles of 65536 x 65536 pixels need 24576 MiB to decode, more than the limit");
    }

    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 100 * 1024) << "peak memory grew by " << after.ru_maxrss - before.ru_maxrss << " KiB";
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST_F(Loader, rejectsFilesThatNeedTooMuchMemoryToDecode) {
    // 40 float channels, 4096 x 1: little data, but the library sizes its buffers for a whole
    // DWAB chunk of 256 lines, 160 MiB, which is more than a limit of 4096 pixels allows.
    ExrSpec s;
    s.width = 4096;
    s.height = 1;
    s.compression = Imf::DWAB_COMPRESSION;
    s.channels = {{"R", Imf::FLOAT}, {"G", Imf::FLOAT}, {"B", Imf::FLOAT}};
    for (int i = 0; i < 37; ++i) s.channels.push_back({"aov" + std::to_string(i), Imf::FLOAT});
    writeExrFile(path("aovs.exr"), s, [](int, int, int) { return 1.0f; });
    LoadOptions small;
    small.maxPixels = 4096;
    expectFileError(path("aovs.exr"), "chunks of 256 lines need 160 MiB to decode, more than the limit of 64 MiB",
                    small);
    EXPECT_EQ(loadEnvMap(path("aovs.exr")).map.width, 4096);  // fine with the default limit
    // And the image itself: 40 float channels of 4096 x 512 are 320 MiB.
    s.height = 512;
    s.compression = Imf::ZIP_COMPRESSION;
    writeExrFile(path("tall.exr"), s, [](int, int, int) { return 1.0f; });
    small.maxPixels = 4096 * 512;
    expectFileError(path("tall.exr"), "40 channels of 4096 x 512 pixels hold 320 MiB, more than the pixel limit allows (128 MiB)",
                    small);
}

TEST_F(Loader, rejectsZeroWidthOrHeight) {
    ExrSpec s;
    s.width = 16;
    s.height = 16;
    writeExrFile(path("small.exr"), s, hdrValue);
    Bytes b = readBytes(path("small.exr"));
    const size_t dw = findAttributeValue(b, "dataWindow", "box2i");
    setI32(b, dw + 8, -1);  // max.x < min.x
    expectMemoryError(b, "empty.exr", "zero width or height");
}

TEST_F(Loader, survivesCorruptionOfEveryHeaderByte) {
    // A small deterministic fuzz of the header: each byte set to a few values. Every result must
    // either load or fail with a proper InputError; nothing else may escape.
    ExrSpec s;
    s.width = 9;
    s.height = 7;
    s.tiled = true;
    s.tiles = Imf::TileDescription(4, 4, Imf::MIPMAP_LEVELS);
    writeExrFile(path("tiny.exr"), s, hdrValue);
    const Bytes good = readBytes(path("tiny.exr"));
    const size_t headerEnd = std::min<size_t>(good.size(), 400);
    int loaded = 0, rejected = 0;
    for (size_t i = 0; i < headerEnd; ++i)
        for (uint8_t v : {uint8_t(0), uint8_t(0xff), uint8_t(good[i] ^ 0x01), uint8_t(good[i] + 0x40)}) {
            Bytes b = good;
            b[i] = v;
            try {
                const LoadedMap m = loadEnvMapFromMemory(b.data(), b.size(), "fuzz.exr");
                EXPECT_EQ(m.map.rgb.size(), m.map.pixelCount() * 3);
                ++loaded;
            } catch (const InputError& e) {
                EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
                EXPECT_EQ(std::string(e.what()).rfind("fuzz.exr: ", 0), 0u) << e.what();
                ++rejected;
            }
        }
    EXPECT_GT(loaded, 0);
    EXPECT_GT(rejected, 0);
}

TEST_F(Loader, infinityIsAnErrorUnlessClamped) {
    ExrSpec s;
    s.width = 8;
    s.height = 4;
    const ValueFn value = [](int c, int x, int y) {
        if (y == 1 && x < 3 && c == 0) return std::numeric_limits<float>::infinity();
        return c == 0 ? float(x + 1) : 1.0f;
    };
    writeExrFile(path("inf.exr"), s, value);
    expectFileError(path("inf.exr"),
                    "3 pixels are +Inf (a half-float overflow?); rerun with --clamp-inf to clamp them to the largest "
                    "finite value");
    LoadOptions clamp;
    clamp.clampInfinite = true;
    const LoadedMap m = loadEnvMap(path("inf.exr"), clamp);
    EXPECT_EQ(m.repairs.infinite, 3);
    EXPECT_EQ(m.map.pixel(0, 1)[0], 8.0f);  // the largest finite red value
    EXPECT_EQ(m.map.pixel(0, 1)[1], 1.0f);
}

TEST_F(Loader, rejectsNonImageBytes) {
    const std::string text = "hello, world";
    expectMemoryError(Bytes(text.begin(), text.end()), "notes.txt",
                      "notes.txt: not an OpenEXR or Radiance HDR image (starts with 0x68 0x65 0x6c 0x6c)");
    const Bytes png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    expectMemoryError(png, "photo.exr", "(starts with 0x89 0x50 0x4e 0x47, a PNG file?)");
    expectMemoryError(Bytes{0x76, 0x2f}, "short.exr", "starts with 0x76 0x2f)");
    // The magic number alone, and a wrong version.
    expectMemoryError(Bytes{0x76, 0x2f, 0x31, 0x01}, "magic.exr", "truncated");
    expectMemoryError(Bytes{0x76, 0x2f, 0x31, 0x01, 3, 0, 0, 0}, "v3.exr", "unsupported OpenEXR file format version 3");
}

TEST_F(Loader, rejectsMissingEmptyAndSpecialFiles) {
    expectFileError(path("nothing-here.exr"), "no such file");
    writeBytes(path("empty.exr"), {});
    expectFileError(path("empty.exr"), "empty file");
    expectMemoryError({}, "empty-memory", "empty file");
    fs::create_directory(path("dir.exr"));
    expectFileError(path("dir.exr"), "is a directory");
    ASSERT_EQ(::mkfifo(path("fifo.exr").c_str(), 0600), 0);
    expectFileError(path("fifo.exr"), "not a regular file");
    // Unreadable: meaningful only where permissions apply (not as root).
    writeExrFile(path("locked.exr"), ExrSpec{}, hdrValue);
    ::chmod(path("locked.exr").c_str(), 0);
    if (::geteuid() != 0) {
        expectFileError(path("locked.exr"), "cannot open the file (Permission denied)");
    }
}

TEST_F(Loader, dispatchesByContentNotExtension) {
    writeExrFile(path("really-exr.hdr"), ExrSpec{}, hdrValue);
    EXPECT_EQ(loadEnvMap(path("really-exr.hdr")).format, "OpenEXR half RGB ZIP scanline 37x21");
    std::vector<float> px(8 * 2 * 3, 1.0f);
    ASSERT_NE(stbi_write_hdr(path("really-hdr.exr").c_str(), 8, 2, 3, px.data()), 0);
    EXPECT_EQ(loadEnvMap(path("really-hdr.exr")).format, "Radiance RGBE 8x2");
}

// ---------------------------------------------------------------------------------------------
// Radiance reading

EnvMap hdrPattern(int w, int h) {
    return expectedMap(w, h, [](int c, int x, int y) { return hdrValue(c, x, y) * 0.37f; }, Imf::FLOAT);
}

// RGBE keeps 8 mantissa bits of the pixel's largest component, truncated: each component is
// within max(r, g, b) * 2^-7 of its value.
void expectRgbeNear(const EnvMap& got, const EnvMap& want) {
    ASSERT_EQ(got.width, want.width);
    ASSERT_EQ(got.height, want.height);
    for (int y = 0; y < want.height; ++y)
        for (int x = 0; x < want.width; ++x) {
            const float* g = got.pixel(x, y);
            const float* w = want.pixel(x, y);
            const float m = std::max({w[0], w[1], w[2]});
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(g[c], w[c], m * std::ldexp(1.0f, -7)) << x << ", " << y << " c" << c;
        }
}

TEST_F(Hdr, readsRgbeWrittenByStbWithinRgbePrecision) {
    // stb writes run-length-encoded scanlines for widths 8 .. 32767 and flat ones otherwise.
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{64, 32}, {5, 3}, {8, 1}, {300, 7}}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
        const EnvMap want = hdrPattern(w, h);
        ASSERT_NE(stbi_write_hdr(path("p.hdr").c_str(), w, h, 3, want.rgb.data()), 0);
        const LoadedMap m = loadEnvMap(path("p.hdr"));
        EXPECT_EQ(m.format, "Radiance RGBE " + std::to_string(w) + "x" + std::to_string(h));
        EXPECT_EQ(m.map.source, path("p.hdr"));
        expectRgbeNear(m.map, want);
    }
}

TEST_F(Hdr, valuesAreLinearAndUnscaled) {
    // Powers of two and short mantissas are exact in RGBE: no gamma, no scale may touch them.
    EnvMap want;
    want.width = 8;
    want.height = 1;
    want.rgb = {1.0f, 0.5f, 0.25f, 1000.0f, 500.0f, 4.0f, 0.001953125f, 0.0f, 0.0f, 65536.0f, 0, 0,
                3.0f,  3.0f, 3.0f,  0.75f,   0.375f, 0.1875f, 1.5f, 1.5f, 1.5f, 0.125f, 0.125f, 0.125f};
    ASSERT_NE(stbi_write_hdr(path("exact.hdr").c_str(), 8, 1, 3, want.rgb.data()), 0);
    const EnvMap got = loadEnvMap(path("exact.hdr")).map;
    for (size_t i = 0; i < want.rgb.size(); ++i) EXPECT_EQ(got.rgb[i], want.rgb[i]) << i;
}

// A flat (uncompressed) Radiance file with the given resolution line, holding `pixels` in
// file order (scanline by scanline).
Bytes flatRgbe(const std::string& magic, const std::string& resolution, const std::vector<std::array<uint8_t, 4>>& pixels) {
    const std::string header = magic + "\n# made by a test\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n" + resolution + "\n";
    Bytes b(header.begin(), header.end());
    for (const auto& p : pixels) b.insert(b.end(), p.begin(), p.end());
    return b;
}

TEST_F(Hdr, handlesAllEightOrientations) {
    // Pixel k of the file (scanline order) is encoded as mantissa k+1 in red; the expected image
    // position follows from the resolution line (Radiance: -Y starts at the top, +X at the left).
    const int w = 3, h = 2;
    std::vector<std::array<uint8_t, 4>> px;
    for (int k = 0; k < w * h; ++k) px.push_back({uint8_t(k + 1), 0, 0, 128 + 8});  // value k + 1
    struct Case {
        const char* line;
        int at[6][2];  // (x, y) of file pixel k
    };
    const Case cases[] = {
        {"-Y 2 +X 3", {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}}},
        {"+Y 2 +X 3", {{0, 1}, {1, 1}, {2, 1}, {0, 0}, {1, 0}, {2, 0}}},
        {"-Y 2 -X 3", {{2, 0}, {1, 0}, {0, 0}, {2, 1}, {1, 1}, {0, 1}}},
        {"+Y 2 -X 3", {{2, 1}, {1, 1}, {0, 1}, {2, 0}, {1, 0}, {0, 0}}},
        {"+X 3 -Y 2", {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}, {2, 1}}},
        {"+X 3 +Y 2", {{0, 1}, {0, 0}, {1, 1}, {1, 0}, {2, 1}, {2, 0}}},
        {"-X 3 -Y 2", {{2, 0}, {2, 1}, {1, 0}, {1, 1}, {0, 0}, {0, 1}}},
        {"-X 3 +Y 2", {{2, 1}, {2, 0}, {1, 1}, {1, 0}, {0, 1}, {0, 0}}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.line);
        const Bytes file = flatRgbe("#?RADIANCE", c.line, px);
        const LoadedMap m = loadEnvMapFromMemory(file.data(), file.size(), "o.hdr");
        ASSERT_EQ(m.map.width, w);
        ASSERT_EQ(m.map.height, h);
        for (int k = 0; k < w * h; ++k) EXPECT_EQ(m.map.pixel(c.at[k][0], c.at[k][1])[0], float(k + 1)) << "pixel " << k;
        if (std::string(c.line) != "-Y 2 +X 3") {
            EXPECT_NE(m.format.find(c.line), std::string::npos) << m.format;
        }
    }
}

TEST_F(Hdr, acceptsRgbeMagicAndMissingFormatLine) {
    std::vector<std::array<uint8_t, 4>> px(4, {128, 128, 128, 129});  // 0.5 * 2^1 = 1.0
    Bytes b = flatRgbe("#?RGBE", "-Y 1 +X 4", px);
    EXPECT_EQ(loadEnvMapFromMemory(b.data(), b.size(), "rgbe.hdr").map.rgb[0], 1.0f);
    const std::string bare = "#?RADIANCE\n\n-Y 1 +X 4\n";
    Bytes c(bare.begin(), bare.end());
    for (const auto& p : px) c.insert(c.end(), p.begin(), p.end());
    EXPECT_EQ(loadEnvMapFromMemory(c.data(), c.size(), "bare.hdr").map.rgb[0], 1.0f);
}

TEST_F(Hdr, rejectsTruncatedAtAnyCut) {
    const EnvMap want = hdrPattern(64, 16);
    ASSERT_NE(stbi_write_hdr(path("rle.hdr").c_str(), 64, 16, 3, want.rgb.data()), 0);
    const EnvMap flat = hdrPattern(5, 4);
    ASSERT_NE(stbi_write_hdr(path("flat.hdr").c_str(), 5, 4, 3, flat.rgb.data()), 0);
    for (const std::string& file : {path("rle.hdr"), path("flat.hdr")}) {
        const Bytes full = readBytes(file);
        for (size_t cut = 1; cut < full.size(); cut += (cut < 80 ? 1 : 37)) {
            SCOPED_TRACE(file + " cut at " + std::to_string(cut));
            expectMemoryError(Bytes(full.begin(), full.begin() + std::ptrdiff_t(cut)), "cut.hdr", "cut.hdr: ");
        }
        expectMemoryError(Bytes(full.begin(), full.end() - 1), "cut.hdr", "truncated Radiance file");
    }
}

TEST_F(Hdr, rejectsCorruptRunLengthData) {
    const EnvMap want = hdrPattern(16, 2);
    ASSERT_NE(stbi_write_hdr(path("rle.hdr").c_str(), 16, 2, 3, want.rgb.data()), 0);
    const Bytes good = readBytes(path("rle.hdr"));
    const std::string res = "-Y 2 +X 16\n";
    const size_t data = size_t(std::search(good.begin(), good.end(), res.begin(), res.end()) - good.begin()) + res.size();
    // A zero-length run as the last code: stb_image would spin forever on the zeros past the end.
    Bytes zero(good.begin(), good.begin() + std::ptrdiff_t(data));
    const uint8_t line[] = {2, 2, 0, 16, 0};
    zero.insert(zero.end(), std::begin(line), std::end(line));
    const auto start = std::chrono::steady_clock::now();
    expectMemoryError(zero, "zero-run.hdr", "corrupt Radiance run-length data in scanline 0");
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
    // A run longer than the scanline.
    Bytes overrun(good.begin(), good.begin() + std::ptrdiff_t(data));
    const uint8_t bad[] = {2, 2, 0, 16, 128 + 17, 1};
    overrun.insert(overrun.end(), std::begin(bad), std::end(bad));
    expectMemoryError(overrun, "overrun.hdr", "corrupt Radiance run-length data");
    // A scanline that claims another length.
    Bytes length = good;
    length[data + 3] = 15;
    expectMemoryError(length, "length.hdr", "claims 15 pixels, expected 16");
}

TEST_F(Hdr, rejectsBadHeaders) {
    auto header = [](const std::string& s) { return Bytes(s.begin(), s.end()); };
    expectMemoryError(header("#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 2 +X 2\n"), "xyz.hdr",
                      "Radiance XYZE files are not supported");
    expectMemoryError(header("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +Y 2\n"), "yy.hdr",
                      "malformed Radiance resolution line \"-Y 2 +Y 2\"");
    expectMemoryError(header("#?RADIANCE\n\n-Y nan +X 2\n"), "nan.hdr", "malformed Radiance resolution line");
    expectMemoryError(header("#?RADIANCE\n\n-Y -2 +X 2\n"), "neg.hdr", "malformed Radiance resolution line");
    expectMemoryError(header("#?RADIANCE\n\n-Y 99999999999 +X 2\n"), "long.hdr", "malformed Radiance resolution line");
    expectMemoryError(header("#?RADIANCE\n\n-Y 0 +X 2\n"), "zero.hdr", "zero width or height");
    expectMemoryError(header("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n"), "nohead.hdr", "truncated Radiance header");
    expectMemoryError(header("#?RADIANCE"), "magic.hdr", "truncated Radiance header");
    expectMemoryError(header("#?RADIANCE\n\n-Y 2 +X 2"), "nores.hdr", "truncated Radiance header");
}

TEST_F(Hdr, rejectsHugeHeaderBeforeAllocating) {
    auto header = [](const std::string& s) { return Bytes(s.begin(), s.end()); };
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    expectMemoryError(header("#?RADIANCE\n\n-Y 100000 +X 100000\n\x02\x02"), "huge.hdr",
                      "image size 100000 x 100000 is more than the limit");
    // Within the limit, but with no pixel data: nothing is allocated before that is found.
    expectMemoryError(header("#?RADIANCE\n\n-Y 16000 +X 16000\n\x02\x02\x3e\x80\x01"), "big.hdr",
                      "truncated Radiance file");
    expectMemoryError(header("#?RADIANCE\n\n-Y 16000 +X 16000\n"), "big2.hdr", "truncated Radiance file");
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 100 * 1024);
}

// ---------------------------------------------------------------------------------------------
// Repairs

EnvMap mapOf(std::vector<float> values, int w) {
    EnvMap m;
    m.width = w;
    m.height = int(values.size() / 3 / size_t(w));
    m.rgb = std::move(values);
    return m;
}

TEST(Repair, negativeAndNanBecomeZeroWithCounts) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    EnvMap m = mapOf({-1.0f, 2.0f, nan, -0.0f, -inf, 3.0f, 1e-30f, -1e-30f, 5.0f}, 3);
    const RepairReport r = repairPixels(m, false, "m");
    EXPECT_EQ(r.negative, 3);  // -1, -Inf (negative, not infinite), -1e-30
    EXPECT_EQ(r.nan, 1);
    EXPECT_EQ(r.infinite, 0);
    EXPECT_TRUE(r.any());
    const std::vector<float> want = {0, 2, 0, -0.0f, 0, 3, 1e-30f, 0, 5};
    for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(m.rgb[i], want[i]) << i;
}

TEST(Repair, infinityIsAnErrorUnlessClamped) {
    const float inf = std::numeric_limits<float>::infinity();
    EnvMap m = mapOf({inf, 1, 1, 1, inf, 1, 2, 2, 2, inf, inf, 1}, 2);
    const EnvMap original = m;
    expectInputError([&] { repairPixels(m, false, "sky.exr"); }, "sky.exr",
                     "sky.exr: 3 pixels are +Inf (a half-float overflow?); rerun with --clamp-inf to clamp them to "
                     "the largest finite value");
    EnvMap one = mapOf({inf, 1, 1}, 1);
    expectInputError([&] { repairPixels(one, false, "one.exr"); }, "one.exr", "one.exr: 1 pixel is +Inf");
    EXPECT_EQ(m.rgb, original.rgb);  // a failed repair changes nothing
}

TEST(Repair, clampUsesLargestFiniteValueOfEachChannel) {
    const float inf = std::numeric_limits<float>::infinity();
    // Red's largest finite value is 7, green's 3; blue has no positive finite value: 65504.
    EnvMap m = mapOf({inf, 1, 0, 7, inf, -2, 5, 3, inf, inf, inf, inf}, 2);
    const RepairReport r = repairPixels(m, true, "m");
    EXPECT_EQ(r.infinite, 6);
    EXPECT_EQ(r.negative, 1);
    const std::vector<float> want = {7, 1, 0, 7, 3, 0, 5, 3, 65504, 7, 3, 65504};
    EXPECT_EQ(m.rgb, want);
}

TEST(Repair, summaryIsOneShortLine) {
    RepairReport r;
    EXPECT_FALSE(r.any());
    EXPECT_EQ(r.summary(), "no values repaired");
    r.negative = 312;
    EXPECT_EQ(r.summary(), "repaired 312 negative values and 0 NaN (set to 0), clamped 0 infinite values");
    r.negative = 1;
    r.nan = 2;
    r.infinite = 1;
    EXPECT_EQ(r.summary(), "repaired 1 negative value and 2 NaN (set to 0), clamped 1 infinite value");
}

TEST(Repair, rejectsInconsistentMap) {
    EnvMap m = mapOf({1, 2, 3}, 1);
    m.width = 2;
    EXPECT_THROW(repairPixels(m, false, "m"), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// OpenEXR writing

std::vector<std::string> filesIn(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

TEST_F(Exr, writeIsAtomicAndRoundTripsExactly) {
    EnvMap m = hdrPattern(33, 17);
    m.rgb[5] = 123456.789f;  // beyond half: the file is float
    m.rgb[7] = 1e-20f;
    writeExr(path("out.exr"), m);
    const LoadedMap back = loadEnvMap(path("out.exr"));
    EXPECT_EQ(back.format, "OpenEXR float RGB ZIP scanline 33x17");
    EXPECT_EQ(back.map.rgb, m.rgb);
    EXPECT_EQ(filesIn(dir_), std::vector<std::string>{"out.exr"});  // no temporary left behind

    // Overwriting replaces the whole file in one step.
    const EnvMap other = hdrPattern(8, 4);
    writeExr(path("out.exr"), other);
    EXPECT_EQ(loadEnvMap(path("out.exr")).map.rgb, other.rgb);
    EXPECT_EQ(filesIn(dir_), std::vector<std::string>{"out.exr"});
    // With the usual permissions (umask applied), not a temporary file's 0600.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    EXPECT_EQ(fs::status(path("out.exr")).permissions(), fs::perms(0666 & ~mask));
}

TEST_F(Exr, writeFailureLeavesNoPartialFile) {
    const EnvMap m = hdrPattern(64, 64);
    expectInputError([&] { writeExr(path("missing-dir/out.exr"), m); }, "missing-dir/out.exr",
                     "cannot create a temporary file");
    // The target is a directory: the rename fails after a complete write; the temporary goes.
    fs::create_directory(path("taken.exr"));
    expectInputError([&] { writeExr(path("taken.exr"), m); }, "taken.exr", "cannot rename");
    EXPECT_EQ(filesIn(dir_), std::vector<std::string>{"taken.exr"});

    // The disk "fills up" in the middle of writing (a file size limit): the old file survives.
    writeExr(path("keep.exr"), hdrPattern(4, 4));
    const Bytes before = readBytes(path("keep.exr"));
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    auto oldHandler = ::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 2000;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string msg;
    try {
        writeExr(path("keep.exr"), hdrPattern(256, 128));
    } catch (const InputError& e) {
        msg = e.what();
    }
    setrlimit(RLIMIT_FSIZE, &old);
    ::signal(SIGXFSZ, oldHandler);
    EXPECT_NE(msg.find("keep.exr: cannot write: "), std::string::npos) << msg;
    EXPECT_EQ(readBytes(path("keep.exr")), before);
    EXPECT_EQ(filesIn(dir_), (std::vector<std::string>{"keep.exr", "taken.exr"}));
}

TEST_F(Exr, writeRejectsEmptyOrInconsistentMap) {
    EnvMap empty;
    expectInputError([&] { writeExr(path("e.exr"), empty); }, "e.exr", "cannot write an empty or inconsistent map");
    EnvMap bad = hdrPattern(4, 4);
    bad.rgb.pop_back();
    expectInputError([&] { writeExr(path("b.exr"), bad); }, "b.exr", "cannot write an empty or inconsistent map");
    EXPECT_TRUE(filesIn(dir_).empty());
}

}  // namespace
}  // namespace envlight
