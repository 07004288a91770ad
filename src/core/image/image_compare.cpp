#include "core/image/image_compare.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfThreading.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace envlight {

ImageMetrics compareImages(const EnvMap& ref, const EnvMap& test, const std::vector<uint8_t>& mask) {
    if (ref.width != test.width || ref.height != test.height)
        throw std::logic_error("image sizes differ: " + std::to_string(ref.width) + "x" +
                                    std::to_string(ref.height) + " vs " + std::to_string(test.width) + "x" +
                                    std::to_string(test.height));
    if (ref.rgb.size() != ref.pixelCount() * 3 || test.rgb.size() != test.pixelCount() * 3)
        throw std::logic_error("inconsistent image buffers");
    if (!mask.empty() && mask.size() != ref.pixelCount())
        throw std::logic_error("mask size differs from the image size");
    // long double sums: millions of terms of very different magnitudes (a sun next to shadow).
    long double sumD2 = 0, sumR2 = 0, sumD = 0, sumR = 0, sumRel = 0;
    double peak = 0;
    int64_t n = 0;
    for (size_t p = 0; p < ref.pixelCount(); ++p) {
        if (!mask.empty() && !mask[p]) continue;
        ++n;
        for (int c = 0; c < 3; ++c) {
            const double r = ref.rgb[3 * p + size_t(c)], t = test.rgb[3 * p + size_t(c)];
            const double d = t - r;
            sumD2 += (long double)d * d;
            sumR2 += (long double)r * r;
            sumD += d;
            sumR += r;
            sumRel += (long double)d * d / ((long double)r * r + kRelMseEpsilon);
            peak = std::max(peak, r);
        }
    }
    ImageMetrics m;
    m.pixels = n;
    m.peak = peak;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (n == 0) {
        m.relRmse = m.psnr = m.bias = m.mse = m.relMse = nan;
        return m;
    }
    m.mse = double(sumD2 / (3.0L * n));
    m.relMse = double(sumRel / (3.0L * n));
    m.relRmse = sumR2 > 0 ? double(std::sqrt(sumD2 / sumR2)) : nan;
    m.bias = sumR > 0 ? double(sumD / sumR) : nan;
    m.psnr = m.mse > 0 ? 10.0 * std::log10(peak * peak / m.mse) : std::numeric_limits<double>::infinity();
    return m;
}

std::vector<uint8_t> withoutBrightestPixels(const EnvMap& ref, const std::vector<uint8_t>& mask, double fraction) {
    if (!(fraction >= 0.0 && fraction < 1.0)) throw std::logic_error("fraction of pixels must be in [0, 1)");
    if (!mask.empty() && mask.size() != ref.pixelCount())
        throw std::logic_error("mask size differs from the image size");
    std::vector<uint8_t> out = mask.empty() ? std::vector<uint8_t>(ref.pixelCount(), 1) : mask;
    std::vector<std::pair<double, size_t>> lum;  // (-Y, index): sorting ascending puts the brightest first
    for (size_t p = 0; p < ref.pixelCount(); ++p)
        if (out[p])
            lum.emplace_back(-(0.2126 * ref.rgb[3 * p] + 0.7152 * ref.rgb[3 * p + 1] + 0.0722 * ref.rgb[3 * p + 2]), p);
    const size_t drop = std::min(lum.size(), size_t(std::ceil(fraction * double(lum.size()))));
    if (drop == 0) return out;
    std::nth_element(lum.begin(), lum.begin() + std::ptrdiff_t(drop - 1), lum.end());
    for (size_t k = 0; k < drop; ++k) out[lum[k].second] = 0;
    return out;
}

std::vector<uint8_t> withTestCoverage(const std::vector<uint8_t>& mask, const std::vector<float>& testAlpha,
                                      int64_t* uncovered) {
    if (mask.size() != testAlpha.size()) throw std::logic_error("mask size differs from the alpha channel's");
    std::vector<uint8_t> out(mask.size());
    int64_t off = 0;
    for (size_t p = 0; p < mask.size(); ++p) {
        out[p] = mask[p] && testAlpha[p] > 0.5f;
        off += mask[p] && !out[p];
    }
    if (uncovered) *uncovered = off;
    return out;
}

RgbaImage readExrRgba(const std::string& path, const LoadOptions& options) {
    RgbaImage img;
    LoadedMap lm = loadEnvMap(path, options);  // vets the file; throws InputError
    img.rgb = std::move(lm.map);
    img.repairs = lm.repairs;
    if (lm.format.find("OpenEXR") == std::string::npos) return img;  // .hdr: no alpha
    try {
        Imf::InputFile file(path.c_str(), Imf::globalThreadCount());
        if (!file.header().channels().findChannel("A")) return img;
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        if (w != img.rgb.width || h != img.rgb.height) throw InputError(path + ": alpha channel size differs from RGB");
        img.alpha.assign(size_t(w) * size_t(h), 0.0f);
        Imf::FrameBuffer fb;
        fb.insert("A", Imf::Slice::Make(Imf::FLOAT, img.alpha.data(), dw, sizeof(float), size_t(w) * sizeof(float)));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        std::string msg = e.what();
        std::replace(msg.begin(), msg.end(), '\n', ' ');
        throw InputError(path + ": cannot read the alpha channel: " + msg);
    }
    for (float& a : img.alpha)
        if (!std::isfinite(a)) a = 0.0f;
    return img;
}

Rgb8Image errorMap(const EnvMap& reference, const EnvMap& test, const std::vector<uint8_t>& mask, double scale) {
    if (reference.width != test.width || reference.height != test.height || (!mask.empty() && mask.size() != reference.pixelCount()))
        throw std::logic_error("errorMap: image sizes differ");
    const size_t n = reference.pixelCount();
    auto in = [&](size_t p) { return mask.empty() || mask[p] != 0; };
    auto Y = [](const EnvMap& m, size_t p) { return luminance(m.rgb[3 * p], m.rgb[3 * p + 1], m.rgb[3 * p + 2]); };
    double sum = 0;
    size_t count = 0;
    for (size_t p = 0; p < n; ++p)
        if (in(p)) sum += Y(reference, p), ++count;
    if (count == 0) throw std::logic_error("errorMap: the mask selects no pixels");
    const double mean = sum / double(count);
    Rgb8Image out(reference.width, reference.height);
    for (size_t p = 0; p < n; ++p) {
        uint8_t* c = out.pixels.data() + 3 * p;
        if (!in(p)) {
            c[0] = c[1] = c[2] = 40;
            continue;
        }
        const double e = mean > 0 ? (Y(test, p) - Y(reference, p)) / (mean * scale) : 0.0;
        const uint8_t v = uint8_t(std::lround(255.0 * std::min(1.0, std::fabs(e))));
        c[0] = e > 0 ? v : 0;
        c[1] = 0;
        c[2] = e < 0 ? v : 0;
    }
    return out;
}

}  // namespace envlight
