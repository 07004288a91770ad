#include "core/image/preview.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/frame.h"

namespace envlight {
namespace {

uint8_t encodeSrgb(double linear) {
    const double x = std::clamp(linear, 0.0, 1.0);
    const double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    return uint8_t(std::lround(s * 255.0));
}

}  // namespace

double autoExposure(const EnvMap& map, double percentile, double target) {
    if (map.pixelCount() == 0) return 1.0;
    std::vector<float> lum(map.pixelCount());
    for (size_t i = 0; i < lum.size(); ++i) {
        const float* p = map.rgb.data() + 3 * i;
        lum[i] = float(luminance(p[0], p[1], p[2]));
    }
    const double q = std::clamp(percentile, 0.0, 1.0);
    const size_t k = std::min(lum.size() - 1, size_t(q * double(lum.size() - 1) + 0.5));
    std::nth_element(lum.begin(), lum.begin() + std::ptrdiff_t(k), lum.end());
    double ref = lum[k];
    if (!(ref > 0)) ref = *std::max_element(lum.begin(), lum.end());
    return ref > 0 && std::isfinite(ref) ? target / ref : 1.0;
}

// The box filter's factor f (larger maps are reduced by an integer factor to at most maxWidth)
// and the preview's size.
namespace {
struct PreviewSize {
    int f, W, H;
};
PreviewSize previewSize(const EnvMap& map, const PreviewOptions& opt) {
    const int f = opt.maxWidth > 0 ? std::max(1, (map.width + opt.maxWidth - 1) / opt.maxWidth) : 1;
    return {f, (map.width + f - 1) / f, (map.height + f - 1) / f};
}
}  // namespace

Rgb8Image previewBase(const EnvMap& map, const PreviewOptions& opt) {
    if (map.width <= 0 || map.height <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw std::logic_error("preview of an empty or inconsistent map");
    const auto [f, W, H] = previewSize(map, opt);
    const double exposure = opt.exposure > 0 ? opt.exposure : autoExposure(map, opt.percentile, opt.target);
    Rgb8Image img(W, H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double acc[3] = {0, 0, 0};
            int n = 0;
            for (int v = y * f; v < std::min(map.height, (y + 1) * f); ++v)
                for (int u = x * f; u < std::min(map.width, (x + 1) * f); ++u, ++n)
                    for (int c = 0; c < 3; ++c) acc[c] += map.pixel(u, v)[c];
            uint8_t* p = img.at(x, y);
            for (int c = 0; c < 3; ++c) p[c] = encodeSrgb(acc[c] / n * exposure);
        }
    return img;
}

void drawPreviewLights(Rgb8Image& img, const EnvMap& map, const std::vector<Light>& lights, const PreviewOptions& opt) {
    const auto [f, W, H] = previewSize(map, opt);
    if (img.width != W || img.height != H) throw std::logic_error("drawPreviewLights: not this map's preview");
    if (opt.drawRegions) {
        const uint8_t* c = opt.regionColor;
        for (const Light& l : lights) {
            const Box& b = l.region;
            if (b.empty()) continue;
            const int x0 = b.x0 / f, y0 = b.y0 / f;
            const int x1 = std::min(W - 1, (b.x1 - 1) / f), y1 = std::min(H - 1, (b.y1 - 1) / f);
            if (b.x0 > 0 && x0 < W)
                for (int y = std::max(0, y0); y <= y1; ++y) img.set(x0, y, c[0], c[1], c[2]);
            if (b.y0 > 0 && y0 < H)
                for (int x = std::max(0, x0); x <= x1; ++x) img.set(x, y0, c[0], c[1], c[2]);
        }
    }

    if (opt.drawLights) {
        for (const Light& l : lights) {
            const uint8_t* c = l.luminance > 0 ? opt.lightColor : opt.darkLightColor;
            // Pixel centres sit at (u + 0.5) / W of the angle range.
            const int cx = int(std::floor(l.phi / kTwoPi * W));
            const int cy = std::clamp(int(std::floor(l.theta / kPi * H)), 0, H - 1);
            for (int d = -opt.markerRadius; d <= opt.markerRadius; ++d) {
                const int x = ((cx + d) % W + W) % W;  // wraps across the seam
                img.set(x, cy, c[0], c[1], c[2]);
                const int y = cy + d;
                if (y >= 0 && y < H) img.set(((cx % W) + W) % W, y, c[0], c[1], c[2]);
            }
        }
    }
}

Rgb8Image renderPreview(const EnvMap& map, const std::vector<Light>& lights, const PreviewOptions& opt) {
    Rgb8Image img = previewBase(map, opt);
    drawPreviewLights(img, map, lights, opt);
    return img;
}

}  // namespace envlight
