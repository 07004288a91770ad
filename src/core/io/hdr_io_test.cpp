// Tests of the Radiance reader (hdr_io.cpp): files written by stb_image_write and forged by
// hand, every orientation, and hostile files.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "core/io/io_test_util.h"

#include "core/io/stb.h"

namespace envlight {
namespace {

using namespace exrtest;

class Hdr : public TempDirTest {};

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

}  // namespace
}  // namespace envlight
