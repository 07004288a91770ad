// Structural checks of an OpenEXR file, before the OpenEXR library sees it.
//
// Debian 12 ships OpenEXR 3.1.5, whose readers trust much of what a file declares: a chunkCount
// attribute sizes an allocation, a broken chunk table triggers a "reconstruction" scan, and the
// decoders have known bugs on malformed input. So every header attribute, the data window, the
// channel list, the chunk offset tables and the position and size of every chunk are checked
// here against the bytes actually present; only files that pass reach the library. The rules
// follow "OpenEXR File Layout" (openexr.com) and the constraints of the library's
// Header::sanityCheck, so a file the library would reject is rejected here with a clearer
// message, and a truncated file is always rejected (never decoded with missing chunks).
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <new>
#include <set>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "core/io/envmap_io_detail.h"

namespace envlight::detail {
namespace {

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

int linesPerChunk(int compression) {
    switch (compression) {
    case 3: case 5: return 16;                   // ZIP, PXR24
    case 4: case 6: case 7: case 8: return 32;  // PIZ, B44, B44A, DWAA
    case 9: return 256;                          // DWAB
    default: return 1;                           // none, RLE, ZIPS
    }
}

int typeSize(int type) { return type == kExrHalf ? 2 : 4; }
int64_t floorDiv(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
int floorLog2(int64_t x) { return int(std::bit_width(uint64_t(x))) - 1; }
int ceilLog2(int64_t x) { return x <= 1 ? 0 : int(std::bit_width(uint64_t(x - 1))); }

// The size of mip/rip level `level` along an axis of `extent` pixels (TiledMisc's levelSize).
int64_t levelExtent(int64_t extent, int level, bool roundUp) {
    const int64_t b = int64_t(1) << level;
    int64_t s = extent / b;
    if (roundUp && s * b < extent) ++s;
    return std::max<int64_t>(s, 1);
}
int64_t tilesAlong(int64_t extent, uint32_t tileSide) { return (extent + tileSide - 1) / tileSide; }

// Inflates a zlib stream without keeping the output, to measure it; false if the stream is
// corrupt or ends early. Stops once the output passes `limit` (then `out` > limit).
bool zlibOutputSize(const uint8_t* in, size_t size, int64_t limit, int64_t& out) {
    z_stream zs{};
    if (inflateInit(&zs) != Z_OK) throw std::bad_alloc();
    zs.next_in = const_cast<Bytef*>(in);
    zs.avail_in = uInt(size);
    Bytef scratch[1 << 14];
    int rc = Z_OK;
    out = 0;
    while (rc == Z_OK && out <= limit) {
        zs.next_out = scratch;
        zs.avail_out = sizeof scratch;
        rc = inflate(&zs, Z_NO_FLUSH);
        out += int64_t(sizeof scratch - zs.avail_out);
        if (rc == Z_BUF_ERROR && zs.avail_in == 0) break;  // the stream ends early
    }
    inflateEnd(&zs);
    return rc == Z_STREAM_END || out > limit;
}

bool measurable(int compression) {
    return compression == kRleCompression || compression == kZipsCompression || compression == kZipCompression;
}

// The number of bytes `packed` decodes to (false if it cannot be decoded at all). The library's
// RLE and zlib decoders accept data that decodes to fewer bytes than the chunk holds and then
// read the rest of their output buffer uninitialised; the other codecs check sizes themselves.
bool decodedSize(int compression, const uint8_t* packed, size_t size, int64_t limit, int64_t& out) {
    out = 0;
    if (compression != kRleCompression) return zlibOutputSize(packed, size, limit, out);
    // ImfRle.cpp: a negative count n is followed by -n literal bytes, else one byte repeated n + 1 times.
    for (size_t i = 0; i < size;) {
        const int count = int8_t(packed[i]);
        const size_t literal = count < 0 ? size_t(-count) : 1;
        if (literal > size - i - 1) return false;
        i += 1 + literal;
        out += count < 0 ? -count : count + 1;
    }
    return true;
}

// Little-endian reads of the byte range [pos, end); running short is reported as truncation.
class Reader {
public:
    Reader(const uint8_t* data, size_t end, size_t pos, const std::string& file, std::string what)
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

// The types OpenEXR 3.1 decodes itself, with their fixed sizes (0: variable, checked by
// checkValue). Other types become opaque bytes in the library, which only needs a sane size.
const std::map<std::string, uint32_t>& knownTypes() {
    static const std::map<std::string, uint32_t> types = {
        {"box2i", 16},    {"box2f", 16},     {"chromaticities", 32}, {"compression", 1},
        {"double", 8},    {"envmap", 1},     {"float", 4},           {"int", 4},
        {"keycode", 28},  {"lineOrder", 1},  {"m33f", 36},           {"m33d", 72},
        {"m44f", 64},     {"m44d", 128},     {"rational", 8},        {"tiledesc", 9},
        {"timecode", 8},  {"v2i", 8},        {"v2f", 8},             {"v2d", 16},
        {"v3i", 12},      {"v3f", 12},       {"v3d", 24},            {"deepImageState", 1},
        {"chlist", 0},    {"string", 0},     {"stringvector", 0},    {"floatvector", 0},
        {"preview", 0},   {"idmanifest", 0},
    };
    return types;
}

struct Attribute {
    std::string type;
    size_t offset = 0;  // of the value
    uint32_t size = 0;
};

struct Box {
    int32_t minX, minY, maxX, maxY;
};

// Reads and checks the headers and chunk tables of one file.
class Checker {
public:
    Checker(const uint8_t* data, size_t size, const std::string& file, uint32_t flags, const LoadOptions& options)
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
    Reader valueReader(const std::string& attrName, const Attribute& a) const {
        return Reader(data_, a.offset + a.size, a.offset, file_, prefix_ + "attribute " + attrName);
    }
    void checkValue(const std::string& attrName, const Attribute& a) const;
    const Attribute* find(const std::string& attrName, const char* type, bool required) const;
    Box box(const std::string& attrName) const;
    void readChannels(const Attribute& a, std::vector<ExrChannel>& out) const;
    void checkLimits(const ExrPart& part) const;
    void checkChunk(uint64_t offset, size_t tablesEnd, int64_t index, int partIndex, const ExrPart& part,
                    const int32_t (&coords)[4], int64_t rawBytes, bool decoded);


    const uint8_t* data_;
    size_t size_;
    const std::string& file_;
    uint32_t flags_;
    size_t maxNameLength_;
    const LoadOptions& options_;
    std::map<std::string, Attribute> attrs_;  // of the header being read
    std::string prefix_;                      // "part N: " in multi-part files
    struct Pending {
        int64_t index;
        const uint8_t* data;
        size_t size;
        int64_t rawBytes;
    };
    std::vector<Pending> pending_;  // part 0's chunks whose decoded size is still to be measured
};

void Checker::checkValue(const std::string& attrName, const Attribute& a) const {
    const auto known = knownTypes().find(a.type);
    if (known == knownTypes().end()) return;
    const std::string what = prefix_ + "attribute " + attrName + " (" + a.type + ")";
    if (known->second != 0 && a.size != known->second)
        fail(file_, what + " has " + std::to_string(a.size) + " bytes, expected " + std::to_string(known->second));
    Reader r = valueReader(attrName, a);
    if (a.type == "compression") {
        if (r.u8() >= kCompressionCount) fail(file_, what + " names an unknown compression method");
    } else if (a.type == "lineOrder") {
        if (r.u8() > 2) fail(file_, what + " has an unknown value");
    } else if (a.type == "tiledesc") {
        r.skip(8);
        const uint8_t mode = r.u8();
        if ((mode & 0x0f) > 2 || (mode >> 4) > 1) fail(file_, what + " has an unknown level or rounding mode");
    } else if (a.type == "stringvector") {
        while (r.remaining() > 0) {
            const int32_t n = r.i32();
            if (n < 0 || uint64_t(n) > r.remaining()) fail(file_, what + " is malformed");
            r.skip(uint64_t(n));
        }
    } else if (a.type == "floatvector") {
        if (a.size % 4) fail(file_, what + " is malformed");
    } else if (a.type == "preview") {
        const uint64_t w = r.u32(), h = r.u32();
        if (w > 0x7fffffff || h > 0x7fffffff || w * h * 4 + 8 != a.size) fail(file_, what + " is malformed");
    } else if (a.type == "idmanifest") {
        if (a.size < 4) fail(file_, what + " is malformed");
    } else if (a.type == "chlist") {
        std::vector<ExrChannel> ignored;
        readChannels(a, ignored);
    }
}

void Checker::readChannels(const Attribute& a, std::vector<ExrChannel>& out) const {
    Reader r = valueReader("channels", a);
    const std::string what = prefix_ + "channel list";
    std::set<std::string> seen;
    for (;;) {
        std::string channelName = r.name(maxNameLength_, "channel name");
        if (channelName.empty()) break;
        ExrChannel c;
        c.type = r.i32();
        r.skip(4);  // pLinear and three reserved bytes
        c.xSampling = r.i32();
        c.ySampling = r.i32();
        if (c.type < kExrUint || c.type > kExrFloat)
            fail(file_, what + ": channel " + channelName + " has an unknown pixel type");
        if (c.xSampling < 1 || c.ySampling < 1)
            fail(file_, what + ": channel " + channelName + " has an invalid subsampling factor");
        if (!seen.insert(channelName).second) fail(file_, what + ": channel " + channelName + " is listed twice");
        c.name = std::move(channelName);
        out.push_back(std::move(c));
    }
    if (r.remaining() != 0) fail(file_, what + " has trailing bytes");
}

const Attribute* Checker::find(const std::string& attrName, const char* type, bool required) const {
    const auto it = attrs_.find(attrName);
    if (it == attrs_.end()) {
        // The library would silently substitute a default, e.g. a 64 x 64 data window.
        if (required) fail(file_, prefix_ + "required attribute " + attrName + " is missing");
        return nullptr;
    }
    if (it->second.type != type)
        fail(file_, prefix_ + "attribute " + attrName + " has type " + it->second.type + ", expected " + type);
    return &it->second;
}

Box Checker::box(const std::string& attrName) const {
    Reader r = valueReader(attrName, *find(attrName, "box2i", true));
    Box b{};
    b.minX = r.i32();
    b.minY = r.i32();
    b.maxX = r.i32();
    b.maxY = r.i32();
    if (b.maxX < b.minX || b.maxY < b.minY)
        fail(file_, prefix_ + attrName + " is empty (zero width or height: " + std::to_string(int64_t(b.maxX) - b.minX + 1) +
                        " x " + std::to_string(int64_t(b.maxY) - b.minY + 1) + ")");
    for (int32_t v : {b.minX, b.minY, b.maxX, b.maxY})
        if (v < -kMaxCoordinate || v > kMaxCoordinate)
            fail(file_, prefix_ + attrName + " coordinates are out of range (" + std::to_string(v) + ")");
    return b;
}

bool Checker::readHeader(size_t& pos, int partIndex, ExrPart& part) {
    attrs_.clear();
    prefix_ = flags_ & kMultiPartFlag ? "part " + std::to_string(partIndex) + ": " : "";
    Reader r(data_, size_, pos, file_, "header");
    if (flags_ & kMultiPartFlag) {
        r.need(1);
        if (data_[pos] == 0) {
            pos += 1;
            return false;
        }
    }
    for (;;) {
        std::string attrName = r.name(maxNameLength_, "attribute name");
        if (attrName.empty()) break;
        Attribute a;
        a.type = r.name(maxNameLength_, "attribute type name");
        if (a.type.empty()) fail(file_, prefix_ + "attribute " + attrName + " has no type");
        const int32_t n = r.i32();
        if (n < 0) fail(file_, prefix_ + "attribute " + attrName + " has a negative size");
        a.size = uint32_t(n);
        a.offset = r.pos();
        r.skip(a.size);
        checkValue(attrName, a);
        if (!attrs_.emplace(attrName, a).second) fail(file_, prefix_ + "attribute " + attrName + " appears twice");
    }
    pos = r.pos();

    // What kind of part: multi-part files say it in "type", single-part ones in the flags.
    const Attribute* type = find("type", "string", (flags_ & kMultiPartFlag) != 0);
    if (type) part.type.assign(reinterpret_cast<const char*>(data_ + type->offset), type->size);
    if (flags_ & kMultiPartFlag) {
        part.tiled = part.type == "tiledimage" || part.type == "deeptile";
        part.deep = part.type == "deepscanline" || part.type == "deeptile";
        if (!part.tiled && !part.deep && part.type != "scanlineimage")
            fail(file_, prefix_ + "unknown part type \"" + part.type + "\"");
    } else {
        part.tiled = (flags_ & kTiledFlag) != 0;
        part.deep = (flags_ & kNonImageFlag) != 0;
        const char* implied = part.deep ? (part.tiled ? "deeptile" : "deepscanline")
                                        : (part.tiled ? "tiledimage" : "scanlineimage");
        if (type && part.type != implied)
            fail(file_, "the type attribute (\"" + part.type + "\") contradicts the version flags");
        part.type = implied;
    }
    if (part.deep && partIndex == 0)
        fail(file_, "deep OpenEXR images (" + part.type + ") are not supported; flatten it to a regular image first");

    readChannels(*find("channels", "chlist", true), part.channels);
    part.compression = valueReader("compression", *find("compression", "compression", true)).u8();
    const uint8_t lineOrder = valueReader("lineOrder", *find("lineOrder", "lineOrder", true)).u8();
    if (!part.tiled && lineOrder == 2) fail(file_, prefix_ + "random line order is only valid in tiled images");
    const Box dw = box("dataWindow");
    box("displayWindow");
    part.minX = dw.minX;
    part.minY = dw.minY;
    part.maxX = dw.maxX;
    part.maxY = dw.maxY;
    find("pixelAspectRatio", "float", false);
    find("screenWindowCenter", "v2f", false);
    find("screenWindowWidth", "float", false);

    if (part.tiled) {
        Reader t = valueReader("tiles", *find("tiles", "tiledesc", true));
        part.tileWidth = t.u32();
        part.tileHeight = t.u32();
        const uint8_t mode = t.u8();
        part.levelMode = mode & 0x0f;
        part.roundUp = (mode >> 4) == 1;
        if (part.tileWidth < 1 || part.tileHeight < 1 || part.tileWidth > kMaxTileSide || part.tileHeight > kMaxTileSide)
            fail(file_, prefix_ + "invalid tile size " + std::to_string(part.tileWidth) + " x " +
                            std::to_string(part.tileHeight));
        auto log2 = [&](int64_t v) { return part.roundUp ? ceilLog2(v) : floorLog2(v); };
        if (part.levelMode == 1) {
            part.levelsX = part.levelsY = log2(std::max(part.width(), part.height())) + 1;
        } else if (part.levelMode == 2) {
            part.levelsX = log2(part.width()) + 1;
            part.levelsY = log2(part.height()) + 1;
        }
    }

    for (const ExrChannel& c : part.channels) {
        // Header::sanityCheck's rule: the sampling grid must tile the data window exactly.
        const bool fits = part.tiled ? c.xSampling == 1 && c.ySampling == 1
                                     : part.minX % c.xSampling == 0 && part.minY % c.ySampling == 0 &&
                                           part.width() % c.xSampling == 0 && part.height() % c.ySampling == 0;
        if (!fits) fail(file_, prefix_ + "channel " + c.name + " has subsampling that does not fit the data window");
    }

    // Part 0 is the map: its size limits come before anything is computed from its size.
    if (partIndex == 0) checkLimits(part);

    // The chunk count as the library computes it. Every chunk needs an 8-byte table entry, so a
    // count beyond size/8 cannot be genuine; checking it here keeps the library's table small.
    const int64_t tableCap = int64_t(size_ / 8);
    int64_t chunks = 0;
    if (!part.tiled) {
        chunks = (part.height() + linesPerChunk(part.compression) - 1) / linesPerChunk(part.compression);
    } else {
        for (int ly = 0; ly < part.levelsY && chunks <= tableCap; ++ly)
            for (int lx = 0; lx < part.levelsX && chunks <= tableCap; ++lx) {
                if (part.levelMode == 1 && lx != ly) continue;
                chunks += tilesAlong(levelExtent(part.width(), lx, part.roundUp), part.tileWidth) *
                          tilesAlong(levelExtent(part.height(), ly, part.roundUp), part.tileHeight);
            }
    }
    if (chunks > tableCap) fail(file_, prefix_ + "truncated or corrupt file (chunk table larger than the file)");
    part.chunkCount = chunks;
    // The library sizes its chunk table from this attribute if it is present.
    if (const Attribute* cc = find("chunkCount", "int", false))
        if (valueReader("chunkCount", *cc).i32() != chunks)
            fail(file_, prefix_ + "chunkCount attribute disagrees with the data window and tiling");
    return true;
}

void Checker::checkLimits(const ExrPart& part) const {
    checkMapSize(part.width(), part.height(), file_, options_);
    // What the library allocates to decode, from the header alone: the uncompressed image (all
    // channels, not only the ones we read), its line or tile buffers (one chunk, sized for a full
    // chunk of lines or a full tile even at the image's edge), and for tiled files a row of
    // tiles across the whole width in our three float channels.
    const int64_t budget = kMaxBytesPerPixel * std::max<int64_t>(options_.maxPixels, int64_t(1) << 20);
    const int64_t chunkBudget = std::min<int64_t>(budget, kMaxChunkBytes);
    int64_t image = 0, line = 0, pixel = 0;
    for (const ExrChannel& c : part.channels) {
        const int64_t row = (part.width() / c.xSampling) * typeSize(c.type);
        image = std::min(kSaturated, image + row * (part.height() / c.ySampling));
        line = std::min(kSaturated, line + row);
        pixel += typeSize(c.type);
    }
    const int64_t chunk = part.tiled ? std::min(kSaturated, int64_t(part.tileWidth) * part.tileHeight * pixel)
                                     : std::min(kSaturated, line * linesPerChunk(part.compression));
    const int64_t tileRow = part.tiled ? part.width() * part.tileHeight * 3 * int64_t(sizeof(float)) : 0;
    auto mib = [](int64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
    if (image > budget)
        fail(file_, std::to_string(part.channels.size()) + " channels of " + std::to_string(part.width()) + " x " +
                        std::to_string(part.height()) + " pixels hold " + mib(image) +
                        ", more than the pixel limit allows (" + mib(budget) + ")");
    if (chunk > chunkBudget || tileRow > chunkBudget)
        fail(file_, std::string(part.tiled ? "tiles of " + std::to_string(part.tileWidth) + " x " +
                                                 std::to_string(part.tileHeight) + " pixels"
                                           : "chunks of " + std::to_string(linesPerChunk(part.compression)) +
                                                 " lines") +
                        " need " + mib(std::max(chunk, tileRow)) + " to decode, more than the limit of " +
                        mib(chunkBudget));
}

void Checker::checkChunk(uint64_t offset, size_t tablesEnd, int64_t index, int partIndex, const ExrPart& part,
                         const int32_t (&coords)[4], int64_t rawBytes, bool decoded) {
    const std::string what = prefix_ + "chunk " + std::to_string(index) + " of " + std::to_string(part.chunkCount);
    if (offset < tablesEnd || offset >= size_)
        fail(file_, "truncated or corrupt file (" + what + " lies outside the file)");
    if (part.deep) return;  // never decoded; the library reads only its table entry
    Reader c(data_, size_, size_t(offset), file_, what);
    if ((flags_ & kMultiPartFlag) && c.i32() != partIndex) fail(file_, what + " belongs to another part");
    for (int i = 0; i < (part.tiled ? 4 : 1); ++i)
        if (c.i32() != coords[i]) fail(file_, what + " has the wrong coordinates");
    const int32_t packed = c.i32();
    // An empty compressed chunk "decompresses" to nothing in several of the library's codecs,
    // which then use their uninitialised output buffer as pixels.
    if (packed < 0 || packed > rawBytes || (packed == 0 && rawBytes > 0) ||
        (part.compression == kNoCompression && packed != rawBytes))
        fail(file_, what + " has an impossible size (" + std::to_string(packed) + " bytes for " +
                        std::to_string(rawBytes) + " uncompressed)");
    c.need(uint64_t(packed));
    // (A chunk is stored uncompressed when compression would not have made it smaller.)
    if (decoded && packed < rawBytes && measurable(part.compression))
        pending_.push_back({index, data_ + c.pos(), size_t(packed), rawBytes});
}

void Checker::checkDecodedSizes(const ExrPart& part) {
    // Measuring means decompressing, about as costly as the decode itself, so it runs on all
    // cores; chunks are independent. The first bad chunk (lowest index) is reported.
    std::atomic<size_t> next{0};
    std::atomic<int64_t> firstBad{std::numeric_limits<int64_t>::max()};
    auto work = [&] {
        for (size_t i; (i = next++) < pending_.size();) {
            const Pending& p = pending_[i];
            int64_t out = 0;
            bool ok = false;
            try {
                ok = decodedSize(part.compression, p.data, p.size, p.rawBytes, out) && out == p.rawBytes;
            } catch (...) {
            }
            for (int64_t bad = firstBad; !ok && p.index < bad && !firstBad.compare_exchange_weak(bad, p.index);) {
            }
        }
    };
    const size_t threads = std::min<size_t>({std::max(1u, std::thread::hardware_concurrency()), size_t(8),
                                             pending_.size() / 16 + 1});
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t) {
        try {
            pool.emplace_back(work);
        } catch (const std::system_error&) {
            break;  // fewer threads, same result
        }
    }
    work();
    for (std::thread& t : pool) t.join();
    if (firstBad == std::numeric_limits<int64_t>::max()) return;
    const auto p = std::find_if(pending_.begin(), pending_.end(), [&](const Pending& q) { return q.index == firstBad; });
    int64_t out = 0;
    const bool decodable = decodedSize(part.compression, p->data, p->size, p->rawBytes, out);
    fail(file_, std::string(flags_ & kMultiPartFlag ? "part 0: " : "") + "chunk " + std::to_string(p->index) + " of " + std::to_string(part.chunkCount) + " holds corrupt " +
                    exrCompressionName(part.compression) + " data (" +
                    (decodable ? "decompresses to " + std::to_string(out) + " bytes" : std::string("undecodable")) +
                    ", expected " + std::to_string(p->rawBytes) + ")");
}

void Checker::checkChunks(size_t tableOffset, size_t tablesEnd, int partIndex, const ExrPart& part) {
    prefix_ = flags_ & kMultiPartFlag ? "part " + std::to_string(partIndex) + ": " : "";
    Reader table(data_, tablesEnd, tableOffset, file_, prefix_ + "chunk table");
    int64_t bytesPerPixel = 0;
    for (const ExrChannel& c : part.channels) bytesPerPixel += typeSize(c.type);
    int64_t index = 0;
    if (!part.tiled) {
        const int lines = linesPerChunk(part.compression);
        for (; index < part.chunkCount; ++index) {
            const int64_t y0 = part.minY + index * lines;
            const int64_t y1 = std::min<int64_t>(part.maxY, y0 + lines - 1);
            int64_t raw = 0;
            for (const ExrChannel& c : part.channels) {
                // Rows y of [y0, y1] with y % ySampling == 0 hold samples of this channel.
                const int64_t rows = floorDiv(y1, c.ySampling) - floorDiv(y0 - 1, c.ySampling);
                raw = std::min(kSaturated, raw + rows * (part.width() / c.xSampling) * typeSize(c.type));
            }
            const int32_t coords[4] = {int32_t(y0), 0, 0, 0};
            checkChunk(table.u64(), tablesEnd, index, partIndex, part, coords, raw, partIndex == 0);
        }
        return;
    }
    // Tiled: the table lists levels (rip levels y-major), then tile rows, then tiles.
    for (int ly = 0; ly < part.levelsY; ++ly)
        for (int lx = 0; lx < part.levelsX; ++lx) {
            if (part.levelMode == 1 && lx != ly) continue;
            const int64_t w = levelExtent(part.width(), lx, part.roundUp);
            const int64_t h = levelExtent(part.height(), ly, part.roundUp);
            for (int64_t ty = 0; ty < tilesAlong(h, part.tileHeight); ++ty)
                for (int64_t tx = 0; tx < tilesAlong(w, part.tileWidth); ++tx, ++index) {
                    const int64_t tw = std::min<int64_t>(part.tileWidth, w - tx * part.tileWidth);
                    const int64_t th = std::min<int64_t>(part.tileHeight, h - ty * part.tileHeight);
                    const int64_t raw = std::min(kSaturated, tw * th * bytesPerPixel);
                    const int32_t coords[4] = {int32_t(tx), int32_t(ty), lx, ly};
                    // Only level 0 of part 0 is ever decoded.
                    checkChunk(table.u64(), tablesEnd, index, partIndex, part, coords, raw,
                               partIndex == 0 && lx == 0 && ly == 0);
                }
        }
}

}  // namespace

const ExrChannel* ExrPart::channel(const std::string& channelName) const {
    for (const ExrChannel& c : channels)
        if (c.name == channelName) return &c;
    return nullptr;
}

const char* exrCompressionName(int compression) {
    static const char* const names[kCompressionCount] = {"uncompressed", "RLE",  "ZIPS", "ZIP",  "PIZ",
                                                         "PXR24",        "B44",  "B44A", "DWAA", "DWAB"};
    return compression >= 0 && compression < kCompressionCount ? names[compression] : "unknown";
}

ExrLayout checkExrStructure(const uint8_t* data, size_t size, const std::string& name, const LoadOptions& options) {
    Reader start(data, size, 0, name, "OpenEXR header");
    start.skip(4);  // the magic number, checked by the caller
    const uint32_t version = start.u32();
    const uint32_t flags = version & ~kVersionMask;
    if ((version & kVersionMask) != 2)
        fail(name, "unsupported OpenEXR file format version " + std::to_string(version & kVersionMask));
    if (flags & ~(kTiledFlag | kLongNamesFlag | kNonImageFlag | kMultiPartFlag))
        fail(name, "unknown OpenEXR version flags 0x" + [&] {
            char buf[16];
            std::snprintf(buf, sizeof buf, "%x", flags);
            return std::string(buf);
        }());
    ExrLayout layout;
    layout.multiPart = (flags & kMultiPartFlag) != 0;
    if (layout.multiPart && (flags & (kTiledFlag | kNonImageFlag)))
        fail(name, "invalid OpenEXR version flags (single-part flags in a multi-part file)");

    Checker checker(data, size, name, flags, options);
    size_t pos = start.pos();
    for (;;) {
        ExrPart part;
        if (!checker.readHeader(pos, int(layout.parts.size()), part)) break;
        layout.parts.push_back(std::move(part));
        if (!layout.multiPart) break;
        if (layout.parts.size() > size / 64) fail(name, "corrupt OpenEXR file (too many parts for its size)");
    }
    if (layout.parts.empty()) fail(name, "OpenEXR file has no parts");

    size_t tablesEnd = pos;
    for (const ExrPart& part : layout.parts) {
        if (uint64_t(part.chunkCount) * 8 > size - tablesEnd)
            fail(name, "truncated file (the chunk table ends after the file)");
        tablesEnd += size_t(part.chunkCount) * 8;
    }
    size_t tableOffset = pos;
    for (size_t i = 0; i < layout.parts.size(); ++i) {
        checker.checkChunks(tableOffset, tablesEnd, int(i), layout.parts[i]);
        tableOffset += size_t(layout.parts[i].chunkCount) * 8;
    }
    checker.checkDecodedSizes(layout.parts[0]);
    return layout;
}

}  // namespace envlight::detail
