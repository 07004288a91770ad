#include "core/image/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace envlight {

namespace {
uint8_t srgb8(double x) {
    x = std::clamp(x, 0.0, 1.0);
    const double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    return uint8_t(std::lround(s * 255.0));
}
}  // namespace

Rgb8Image toneMap(const EnvMap& img, double exposure) {
    Rgb8Image out(img.width, img.height);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float* p = img.pixel(x, y);
            out.set(x, y, srgb8(exposure * p[0]), srgb8(exposure * p[1]), srgb8(exposure * p[2]));
        }
    return out;
}

double autoExposure(const EnvMap& img, double percentile) {
    std::vector<double> y;
    y.reserve(img.pixelCount());
    for (size_t i = 0; i < img.pixelCount(); ++i)
        y.push_back(luminance(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]));
    if (y.empty()) return 1.0;
    const size_t k = std::min(y.size() - 1, size_t(std::clamp(percentile, 0.0, 1.0) * double(y.size() - 1)));
    std::nth_element(y.begin(), y.begin() + std::ptrdiff_t(k), y.end());
    return y[k] > 0 ? 0.8 / y[k] : 1.0;
}

Rgb8Image contactSheet(const std::vector<std::vector<const EnvMap*>>& tiles, double exposure, int gap) {
    if (tiles.empty() || tiles[0].empty()) throw std::logic_error("contact sheet: no tiles");
    const size_t cols = tiles[0].size();
    int tw = 0, th = 0;
    for (const auto& row : tiles) {
        if (row.size() != cols) throw std::logic_error("contact sheet: ragged rows");
        for (const EnvMap* t : row) {
            if (!t) continue;
            if (tw == 0) tw = t->width, th = t->height;
            if (t->width != tw || t->height != th) throw std::logic_error("contact sheet: tiles differ in size");
        }
    }
    if (tw == 0) throw std::logic_error("contact sheet: every tile is empty");
    const int W = int(cols) * tw + (int(cols) + 1) * gap, H = int(tiles.size()) * th + (int(tiles.size()) + 1) * gap;
    Rgb8Image out(W, H);
    std::fill(out.pixels.begin(), out.pixels.end(), uint8_t(64));
    for (size_t r = 0; r < tiles.size(); ++r)
        for (size_t c = 0; c < cols; ++c) {
            if (!tiles[r][c]) continue;
            const Rgb8Image t = toneMap(*tiles[r][c], exposure);
            const int x0 = gap + int(c) * (tw + gap), y0 = gap + int(r) * (th + gap);
            for (int y = 0; y < th; ++y)
                std::copy(t.at(0, y), t.at(0, y) + size_t(tw) * 3, out.at(x0, y0 + y));
        }
    return out;
}

}  // namespace envlight
