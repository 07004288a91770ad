// The chunk half of the OpenEXR checks (see exr_check.cpp for the whole design): every entry of
// every part's chunk table must point into the file, after the tables, at a chunk with the right
// part number and coordinates and a possible size; part 0's RLE and zlib chunks must decode to
// exactly their size (the library's decoders would read uninitialised memory otherwise).
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <new>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "core/io/exr_checker.h"

namespace envlight::detail {
namespace {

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

}  // namespace

void ExrChecker::checkChunk(uint64_t offset, size_t tablesEnd, int64_t index, int partIndex, const ExrPart& part,
                         const int32_t (&coords)[4], int64_t rawBytes, bool decoded) {
    const std::string what = prefix_ + "chunk " + std::to_string(index) + " of " + std::to_string(part.chunkCount);
    if (offset < tablesEnd || offset >= size_)
        fail(file_, "truncated or corrupt file (" + what + " lies outside the file)");
    if (part.deep) return;  // never decoded; the library reads only its table entry
    ExrReader c(data_, size_, size_t(offset), file_, what);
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

void ExrChecker::checkDecodedSizes(const ExrPart& part) {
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

void ExrChecker::checkChunks(size_t tableOffset, size_t tablesEnd, int partIndex, const ExrPart& part) {
    prefix_ = flags_ & kMultiPartFlag ? "part " + std::to_string(partIndex) + ": " : "";
    ExrReader table(data_, tablesEnd, tableOffset, file_, prefix_ + "chunk table");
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

}  // namespace envlight::detail
