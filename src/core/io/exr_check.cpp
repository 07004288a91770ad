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
//
// This file: the file's version and headers (every attribute, the channel list, data window,
// tiling and the size limits); exr_chunks.cpp: the chunk tables and every chunk.
#include <algorithm>
#include <bit>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/io/exr_checker.h"

namespace envlight::detail {
namespace {

int floorLog2(int64_t x) { return int(std::bit_width(uint64_t(x))) - 1; }
int ceilLog2(int64_t x) { return x <= 1 ? 0 : int(std::bit_width(uint64_t(x - 1))); }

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

}  // namespace

void ExrChecker::checkValue(const std::string& attrName, const ExrAttribute& a) const {
    const auto known = knownTypes().find(a.type);
    if (known == knownTypes().end()) return;
    const std::string what = prefix_ + "attribute " + attrName + " (" + a.type + ")";
    if (known->second != 0 && a.size != known->second)
        fail(file_, what + " has " + std::to_string(a.size) + " bytes, expected " + std::to_string(known->second));
    ExrReader r = valueReader(attrName, a);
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

void ExrChecker::readChannels(const ExrAttribute& a, std::vector<ExrChannel>& out) const {
    ExrReader r = valueReader("channels", a);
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

const ExrAttribute* ExrChecker::find(const std::string& attrName, const char* type, bool required) const {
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

ExrBox ExrChecker::box(const std::string& attrName) const {
    ExrReader r = valueReader(attrName, *find(attrName, "box2i", true));
    ExrBox b{};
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

bool ExrChecker::readHeader(size_t& pos, int partIndex, ExrPart& part) {
    attrs_.clear();
    prefix_ = flags_ & kMultiPartFlag ? "part " + std::to_string(partIndex) + ": " : "";
    ExrReader r(data_, size_, pos, file_, "header");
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
        ExrAttribute a;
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
    const ExrAttribute* type = find("type", "string", (flags_ & kMultiPartFlag) != 0);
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
    const ExrBox dw = box("dataWindow");
    box("displayWindow");
    part.minX = dw.minX;
    part.minY = dw.minY;
    part.maxX = dw.maxX;
    part.maxY = dw.maxY;
    find("pixelAspectRatio", "float", false);
    find("screenWindowCenter", "v2f", false);
    find("screenWindowWidth", "float", false);

    if (part.tiled) {
        ExrReader t = valueReader("tiles", *find("tiles", "tiledesc", true));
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
    if (const ExrAttribute* cc = find("chunkCount", "int", false))
        if (valueReader("chunkCount", *cc).i32() != chunks)
            fail(file_, prefix_ + "chunkCount attribute disagrees with the data window and tiling");
    return true;
}

void ExrChecker::checkLimits(const ExrPart& part) const {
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
    ExrReader start(data, size, 0, name, "OpenEXR header");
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

    ExrChecker checker(data, size, name, flags, options);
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
