// Tests of the OpenEXR checks (exr_check.cpp): a hostile file (truncated, a broken chunk
// table, chunks that decode short, a header that asks for huge buffers, unsupported content)
// fails with one clear line before the library can read garbage or allocate without bound.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "core/io/io_test_util.h"

namespace envlight {
namespace {

using namespace exrtest;

class ExrCheck : public TempDirTest {};

TEST_F(ExrCheck, rejectsDeepImage) {
    writeDeepExr(path("deep.exr"), 4, 3, false);
    expectFileError(path("deep.exr"), "deep OpenEXR images (deepscanline) are not supported");
    writeDeepExr(path("deep-multi.exr"), 4, 3, true);
    expectFileError(path("deep-multi.exr"), "deep OpenEXR images (deepscanline) are not supported");
}

TEST_F(ExrCheck, rejectsUnsupportedChannelSetsNamingThem) {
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

TEST_F(ExrCheck, rejectsTruncatedFile) {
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

TEST_F(ExrCheck, rejectsBrokenChunkTables) {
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

TEST_F(ExrCheck, rejectsChunksThatDecodeShort) {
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

TEST_F(ExrCheck, rejectsHugeHeaderBeforeAllocating) {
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

TEST_F(ExrCheck, rejectsFilesThatNeedTooMuchMemoryToDecode) {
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

TEST_F(ExrCheck, rejectsZeroWidthOrHeight) {
    ExrSpec s;
    s.width = 16;
    s.height = 16;
    writeExrFile(path("small.exr"), s, hdrValue);
    Bytes b = readBytes(path("small.exr"));
    const size_t dw = findAttributeValue(b, "dataWindow", "box2i");
    setI32(b, dw + 8, -1);  // max.x < min.x
    expectMemoryError(b, "empty.exr", "zero width or height");
}

TEST_F(ExrCheck, survivesCorruptionOfEveryHeaderByte) {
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

}  // namespace
}  // namespace envlight
