// Radiance RGBE (.hdr / .pic) reading, decoded by stb_image.
//
// stb_image trusts the file: it allocates whatever the resolution line says, it reads zeros past
// the end of a truncated file (so a cut file "loads" with black rows), and a zero-length run at
// the end of the data makes it loop forever. So the header is parsed and the whole scanline
// stream is walked here first (sizes, run lengths, completeness); stb then decodes a copy of the
// data behind a canonical header that we wrote, so it parses exactly what was checked.
#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/envmap_io_detail.h"

#include "core/io/stb.h"

namespace envlight::detail {
namespace {

// The resolution line, e.g. "-Y 512 +X 1024": scanlines run along the second axis, and there are
// `count[0]` of them.
struct Resolution {
    char sign[2] = {'-', '+'};
    char axis[2] = {'Y', 'X'};
    int64_t count[2] = {0, 0};
    bool standard() const { return sign[0] == '-' && axis[0] == 'Y' && sign[1] == '+' && axis[1] == 'X'; }
    int64_t width() const { return axis[0] == 'X' ? count[0] : count[1]; }
    int64_t height() const { return axis[0] == 'Y' ? count[0] : count[1]; }
    std::string text() const {
        return std::string{sign[0], axis[0], ' '} + std::to_string(count[0]) + " " + sign[1] + axis[1] + " " +
               std::to_string(count[1]);
    }
};

struct RgbeHeader {
    Resolution resolution;
    size_t dataOffset = 0;
};

// Parses "-Y 512 +X 1024" (also any other of the eight orientations); false if malformed.
bool parseResolution(std::string_view line, Resolution& res) {
    size_t i = 0;
    auto spaces = [&] {
        const size_t start = i;
        while (i < line.size() && line[i] == ' ') ++i;
        return i > start;
    };
    for (int k = 0; k < 2; ++k) {
        if (k == 1 && !spaces()) return false;
        if (i + 2 > line.size()) return false;
        res.sign[k] = line[i];
        res.axis[k] = line[i + 1];
        if ((res.sign[k] != '-' && res.sign[k] != '+') || (res.axis[k] != 'X' && res.axis[k] != 'Y')) return false;
        i += 2;
        if (!spaces()) return false;
        int64_t n = 0;
        size_t digits = 0;
        for (; i < line.size() && line[i] >= '0' && line[i] <= '9'; ++i, ++digits) {
            if (digits >= 10) return false;  // far beyond any limit; stops overflow
            n = n * 10 + (line[i] - '0');
        }
        if (digits == 0) return false;
        res.count[k] = n;
    }
    spaces();
    return i == line.size() && res.axis[0] != res.axis[1];
}

RgbeHeader parseHeader(const uint8_t* data, size_t size, const std::string& name) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    size_t pos = 0;
    // Returns the next line without its "\n" (and a "\r" before it, from Windows tools).
    auto nextLine = [&](const char* what) {
        const size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) fail(name, std::string("truncated Radiance header (") + what + ")");
        std::string_view line = text.substr(pos, end - pos);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        pos = end + 1;
        return line;
    };
    nextLine("no end of the first line");
    for (;;) {
        const std::string_view line = nextLine("no blank line after the header");
        if (line.empty()) break;
        if (line.substr(0, 7) == "FORMAT=") {
            const std::string_view format = line.substr(7);
            if (format == "32-bit_rle_xyze")
                fail(name, "Radiance XYZE files are not supported (only RGBE); convert it to RGBE first");
            if (format != "32-bit_rle_rgbe")
                fail(name, "unknown Radiance pixel format \"" + std::string(format.substr(0, 40)) + "\"");
        }
    }
    RgbeHeader h;
    const std::string_view line = nextLine("no resolution line");
    if (!parseResolution(line, h.resolution))
        fail(name, "malformed Radiance resolution line \"" + std::string(line.substr(0, 40)) +
                       "\" (expected e.g. \"-Y 512 +X 1024\")");
    h.dataOffset = pos;
    return h;
}

// Walks the pixel data exactly as stb_image will read it, and fails unless every scanline is
// present and well formed.
void checkScanlines(const uint8_t* data, size_t size, const RgbeHeader& h, const std::string& name) {
    const int64_t scanlines = h.resolution.count[0];
    const int64_t length = h.resolution.count[1];
    const uint8_t* p = data + h.dataOffset;
    const uint8_t* const end = data + size;
    auto truncated = [&](int64_t scanline) {
        fail(name, "truncated Radiance file (pixel data ends in scanline " + std::to_string(scanline) + " of " +
                       std::to_string(scanlines) + ")");
    };
    auto flat = [&] {
        // Uncompressed: four bytes a pixel. (Old-style run-length files are shorter, so they end
        // up here too; stb_image does not decode them.)
        const uint64_t need = uint64_t(scanlines) * uint64_t(length) * 4;
        if (need > uint64_t(end - p)) truncated(int64_t(uint64_t(end - p) / 4 / uint64_t(length)));
    };
    // stb_image (like Radiance) only run-length decodes scanlines of 8 to 32767 pixels.
    if (length < 8 || length >= 32768) return flat();
    for (int64_t s = 0; s < scanlines; ++s) {
        if (end - p < 4) truncated(s);
        if (p[0] != 2 || p[1] != 2 || (p[2] & 0x80)) {
            if (s == 0) return flat();
            fail(name, "Radiance file mixes run-length-encoded and flat scanlines (scanline " + std::to_string(s) +
                           "), which is not supported");
        }
        const int64_t declared = (int64_t(p[2]) << 8) | p[3];
        if (declared != length)
            fail(name, "corrupt Radiance file (scanline " + std::to_string(s) + " claims " + std::to_string(declared) +
                           " pixels, expected " + std::to_string(length) + ")");
        p += 4;
        for (int component = 0; component < 4; ++component) {
            for (int64_t i = 0; i < length;) {
                if (p == end) truncated(s);
                const int count = *p++;
                const bool run = count > 128;
                const int64_t n = run ? count - 128 : count;
                if (n == 0 || n > length - i)
                    fail(name, "corrupt Radiance run-length data in scanline " + std::to_string(s));
                const int64_t bytes = run ? 1 : n;
                if (end - p < bytes) truncated(s);
                p += bytes;
                i += n;
            }
        }
    }
}

}  // namespace

LoadedMap loadHdr(const uint8_t* data, size_t size, const std::string& name, const LoadOptions& options) {
    const RgbeHeader h = parseHeader(data, size, name);
    const Resolution& res = h.resolution;
    checkMapSize(res.width(), res.height(), name, options);
    checkScanlines(data, size, h, name);

    // stb_image reads only "-Y n +X m"; other orientations are decoded as that shape (scanline
    // order) and then put in place below. Either way it parses a header we wrote.
    const std::string header =
        "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(res.count[0]) + " +X " + std::to_string(res.count[1]) + "\n";
    if (size - h.dataOffset > size_t(0x7fffffff) - header.size())
        fail(name, "Radiance file too large to decode (over 2 GiB of pixel data)");
    std::vector<uint8_t> canonical(header.size() + (size - h.dataOffset));
    std::memcpy(canonical.data(), header.data(), header.size());
    std::memcpy(canonical.data() + header.size(), data + h.dataOffset, size - h.dataOffset);

    int w = 0, hgt = 0, comp = 0;
    // stbi_loadf on an HDR file returns the RGBE values as they are (mantissa * 2^(e - 136)):
    // stbi_hdr_to_ldr_gamma/scale apply only to LDR <-> HDR conversions, never used here. An
    // EXPOSURE line is ignored, as renderers do: the stored values are the map's radiance.
    std::unique_ptr<float, void (*)(void*)> pixels(
        stbi_loadf_from_memory(canonical.data(), int(canonical.size()), &w, &hgt, &comp, 3),
        &stbi_image_free);
    if (!pixels) fail(name, std::string("cannot decode the Radiance file (") + stbi_failure_reason() + ")");
    if (w != res.count[1] || hgt != res.count[0]) fail(name, "Radiance decoder returned an unexpected size");

    LoadedMap loaded;
    EnvMap& map = loaded.map;
    map.width = int(res.width());
    map.height = int(res.height());
    map.rgb.resize(map.pixelCount() * 3);
    const float* src = pixels.get();
    if (res.standard()) {
        std::copy(src, src + map.rgb.size(), map.rgb.begin());
    } else {
        // Decoded element (i, j) is the j-th pixel of the i-th scanline. In Radiance, "-Y" means
        // the first scanline is the top row and "+X" that pixels run left to right.
        auto place = [&](int k, int64_t index, int64_t& x, int64_t& y) {
            const int64_t n = res.count[k];
            if (res.axis[k] == 'X') x = res.sign[k] == '+' ? index : n - 1 - index;
            else y = res.sign[k] == '-' ? index : n - 1 - index;
        };
        for (int64_t i = 0; i < res.count[0]; ++i)
            for (int64_t j = 0; j < res.count[1]; ++j) {
                int64_t x = 0, y = 0;
                place(0, i, x, y);
                place(1, j, x, y);
                std::copy_n(src + (i * res.count[1] + j) * 3, 3, map.pixel(int(x), int(y)));
            }
    }
    loaded.format = "Radiance RGBE " + std::to_string(map.width) + "x" + std::to_string(map.height);
    if (!res.standard()) loaded.format += " (stored as \"" + res.text() + "\")";
    return loaded;
}

}  // namespace envlight::detail
