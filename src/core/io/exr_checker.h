// Internals of the OpenEXR checks, shared by exr_check.cpp (headers, attributes and size
// limits) and exr_chunks.cpp (chunk tables, chunk positions and decoded sizes): the file layout's
// constants, a bounds-checked little-endian reader, and the checker both halves fill in.
// Not part of any API: only those two files include it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/io/envmap_io_detail.h"

namespace envlight::detail {

constexpr uint32_t kVersionMask = 0xff;
constexpr uint32_t kTiledFlag = 0x200;
constexpr uint32_t kLongNamesFlag = 0x400;
constexpr uint32_t kNonImageFlag = 0x800;  // deep data, in a single-part file
constexpr uint32_t kMultiPartFlag = 0x1000;
constexpr int kCompressionCount = 10;  // none .. DWAB, all that OpenEXR 3.1 knows
constexpr int kNoCompression = 0;
constexpr int kRleCompression = 1;
constexpr int kZipsCompression = 2;
constexpr int kZipCompression = 3;
// Coordinates beyond this overflow the library's int arithmetic (max - min + 1, min * stride).
constexpr int64_t kMaxCoordinate = int64_t(1) << 30;
// Uncompressed bytes per pixel (of maxPixels) accepted over all of part 0's channels: RGBA float
// is 16, a render with a dozen float AOVs about 64. Bounds what the library allocates to decode.
constexpr int64_t kMaxBytesPerPixel = 64;
// And per chunk (the library keeps one or more such buffers, and its codecs as many again): a
// 16384-wide RGBA float DWAB chunk of 256 lines is 64 MiB.
constexpr int64_t kMaxChunkBytes = int64_t(1) << 30;
constexpr int64_t kSaturated = int64_t(1) << 62;

inline int linesPerChunk(int compression) {
    switch (compression) {
    case 3: case 5: return 16;                   // ZIP, PXR24
    case 4: case 6: case 7: case 8: return 32;  // PIZ, B44, B44A, DWAA
    case 9: return 256;                          // DWAB
    default: return 1;                           // none, RLE, ZIPS
    }
}

inline int typeSize(int type) { return type == kExrHalf ? 2 : 4; }
inline int64_t floorDiv(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// The size of mip/rip level `level` along an axis of `extent` pixels (TiledMisc's levelSize).
inline int64_t levelExtent(int64_t extent, int level, bool roundUp) {
    const int64_t b = int64_t(1) << level;
    int64_t s = extent / b;
    if (roundUp && s * b < extent) ++s;
    return std::max<int64_t>(s, 1);
}
inline int64_t tilesAlong(int64_t extent, uint32_t tileSide) { return (extent + tileSide - 1) / tileSide; }

// Little-endian reads of the byte range [pos, end); running short is reported as truncation.
class ExrReader {
public:
    ExrReader(const uint8_t* data, size_t end, size_t pos, const std::string& file, std::string what)
        : data_(data), end_(end), pos_(pos), file_(file), what_(std::move(what)) {}

    size_t pos() const { return pos_; }
    size_t remaining() const { return end_ - pos_; }
    void need(uint64_t n) const {
        if (n > remaining()) fail(file_, "truncated or corrupt file (" + what_ + " ends early)");
    }
    void skip(uint64_t n) {
        need(n);
        pos_ += size_t(n);
    }
    uint8_t u8() {
        need(1);
        return data_[pos_++];
    }
    uint32_t u32() {
        need(4);
        uint32_t v = 0;
        for (size_t i = 4; i-- > 0;) v = (v << 8) | data_[pos_ + i];
        pos_ += 4;
        return v;
    }
    int32_t i32() { return int32_t(u32()); }
    uint64_t u64() {
        const uint64_t lo = u32();
        return lo | (uint64_t(u32()) << 32);
    }
    // A NUL-terminated name of at most maxLength characters; "" ends a list.
    std::string name(size_t maxLength, const char* what) {
        const size_t limit = std::min(remaining(), maxLength + 1);
        const void* nul = std::memchr(data_ + pos_, 0, limit);
        if (!nul) {
            need(limit + 1);  // throws if the file ends first; otherwise the name is too long
            fail(file_, std::string(what) + " longer than " + std::to_string(maxLength) + " characters");
        }
        const size_t n = size_t(static_cast<const uint8_t*>(nul) - (data_ + pos_));
        std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
        pos_ += n + 1;
        return s;
    }

private:
    const uint8_t* data_;
    size_t end_, pos_;
    const std::string& file_;
    std::string what_;
};

struct ExrAttribute {
    std::string type;
    size_t offset = 0;  // of the value
    uint32_t size = 0;
};

struct ExrBox {
    int32_t minX, minY, maxX, maxY;
};

// Reads and checks the headers and chunk tables of one file.
class ExrChecker {
public:
    ExrChecker(const uint8_t* data, size_t size, const std::string& file, uint32_t flags, const LoadOptions& options)
        : data_(data), size_(size), file_(file), flags_(flags), maxNameLength_(flags & kLongNamesFlag ? 255 : 31),
          options_(options) {}

    // Reads the header at `pos`; returns false (consuming its one byte) for the empty header that
    // ends a multi-part file's header list.
    bool readHeader(size_t& pos, int partIndex, ExrPart& part);
    // Checks the part's chunk table at `tableOffset` and every chunk it points to.
    void checkChunks(size_t tableOffset, size_t tablesEnd, int partIndex, const ExrPart& part);
    // Then checks that part 0's RLE and zlib chunks decode to exactly their size.
    void checkDecodedSizes(const ExrPart& part);

private:
    ExrReader valueReader(const std::string& attrName, const ExrAttribute& a) const {
        return ExrReader(data_, a.offset + a.size, a.offset, file_, prefix_ + "attribute " + attrName);
    }
    void checkValue(const std::string& attrName, const ExrAttribute& a) const;
    const ExrAttribute* find(const std::string& attrName, const char* type, bool required) const;
    ExrBox box(const std::string& attrName) const;
    void readChannels(const ExrAttribute& a, std::vector<ExrChannel>& out) const;
    void checkLimits(const ExrPart& part) const;
    void checkChunk(uint64_t offset, size_t tablesEnd, int64_t index, int partIndex, const ExrPart& part,
                    const int32_t (&coords)[4], int64_t rawBytes, bool decoded);

    const uint8_t* data_;
    size_t size_;
    const std::string& file_;
    uint32_t flags_;
    size_t maxNameLength_;
    const LoadOptions& options_;
    std::map<std::string, ExrAttribute> attrs_;  // of the header being read
    std::string prefix_;                         // "part N: " in multi-part files
    struct Pending {
        int64_t index;
        const uint8_t* data;
        size_t size;
        int64_t rawBytes;
    };
    std::vector<Pending> pending_;  // part 0's chunks whose decoded size is still to be measured
};

}  // namespace envlight::detail
