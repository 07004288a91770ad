// `envlight compare REF TEST [TRACED]`: relative RMSE, PSNR and bias of a render against a reference
// (metric definitions in core/image/image_compare.h). Exit codes follow image-diff tools, unlike the
// rest of the CLI: 0 within tolerance, 1 beyond it, 2 on any error (unreadable file, size
// mismatch, no mask, usage).
//
// With TRACED (the same light set ray-traced, `envlight reference --lights N`), TEST's error is
// also split in two: the light set's own error (TRACED against REF) and what the raster adds to
// it, its shadow maps' error (TEST against TRACED), each under every metric. relRMSE is a norm
// ratio, so the parts bound the whole: |t - r| <= |s - r| + |t - s| gives
//     relRMSE(TEST, REF) <= relRMSE(TRACED, REF) + relRMSE(TEST, TRACED) |s| / |r|
// (s = TRACED), and |s| / |r| is printed too. The verdict stays TEST against REF.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/image/image_compare.h"
#include "core/io/file_read.h"
#include "core/io/image_io.h"

namespace envlight::app {

namespace {

struct CompareOptions {
    std::string reference, test, traced;
    std::string mask = "all";
    std::string metric = "relrmse";
    double tolerance = NAN;  // NaN: the metric's default
    std::string errorMap;    // PNG of where TEST departs from REF (image_compare.h errorMap)
    double errorScale = 0.1;
};

// |a| / |b| over the masked pixels (all channels), the factor of the bound in the header.
double normRatio(const EnvMap& a, const EnvMap& b, const std::vector<uint8_t>& mask) {
    double sa = 0, sb = 0;
    for (size_t p = 0; p < a.pixelCount(); ++p) {
        if (!mask.empty() && !mask[p]) continue;
        for (int c = 0; c < 3; ++c) {
            sa += double(a.rgb[3 * p + c]) * a.rgb[3 * p + c];
            sb += double(b.rgb[3 * p + c]) * b.rgb[3 * p + c];
        }
    }
    return std::sqrt(sa / sb);
}

constexpr int kCompareWithin = 0, kCompareBeyond = 1, kCompareError = 2;

double defaultTolerance(const std::string& metric) {
    if (metric == "psnr") return 30.0;   // dB, at least
    if (metric == "bias") return 0.01;   // |bias|, at most
    if (metric == "relmse") return 1e-3; // relMSE, at most
    return 0.05;                         // relRMSE, at most
}

int runCompare(const CompareOptions& o, const GlobalOptions& g) {
    if (!o.errorMap.empty()) {
        if (lowerExtension(o.errorMap) != ".png") throw InputError("--error-map: " + o.errorMap + ": must end in .png");
        std::vector<std::string> inputs{o.reference, o.test};
        if (!o.traced.empty()) inputs.push_back(o.traced);
        checkOutputs({o.errorMap}, inputs);
    }
    LoadOptions lo;
    lo.clampInfinite = g.clampInf;
    lo.maxPixels = g.maxPixels;
    const RgbaImage ref = readExrRgba(o.reference, lo);
    const RgbaImage test = readExrRgba(o.test, lo);
    // REF's size is every other image's.
    auto checkSize = [&](const RgbaImage& other, const std::string& path) {
        if (ref.rgb.width != other.rgb.width || ref.rgb.height != other.rgb.height)
            throw InputError("size mismatch: " + o.reference + " is " + std::to_string(ref.rgb.width) + "x" +
                             std::to_string(ref.rgb.height) + ", " + path + " is " + std::to_string(other.rgb.width) +
                             "x" + std::to_string(other.rgb.height));
    };
    checkSize(test, o.test);
    std::vector<uint8_t> mask;
    if (o.mask == "geometry") {
        const std::vector<float>& a = !ref.alpha.empty() ? ref.alpha : test.alpha;
        if (a.empty())
            throw InputError("--mask geometry needs an alpha channel (A) in " + o.reference + " or " + o.test +
                             " (envlight reference writes one)");
        mask.resize(a.size());
        for (size_t i = 0; i < a.size(); ++i) mask[i] = a[i] > 0.5f;
    }
    const ImageMetrics m = compareImages(ref.rgb, test.rgb, mask);
    if (m.pixels == 0) throw InputError("the mask selects no pixels");
    // Read and checked before anything is printed, so that an error leaves no half report.
    RgbaImage traced;
    if (!o.traced.empty()) {
        traced = readExrRgba(o.traced, lo);
        checkSize(traced, o.traced);
    }
    const double tol = std::isnan(o.tolerance) ? defaultTolerance(o.metric) : o.tolerance;
    std::printf("relrmse %.6g\n", m.relRmse);
    std::printf("psnr %.4f\n", m.psnr);
    std::printf("bias %.6g\n", m.bias);
    std::printf("relmse %.6g\n", m.relMse);
    std::printf("pixels %lld\n", (long long)m.pixels);
    std::printf("mask %s\n", o.mask.c_str());
    if (!o.errorMap.empty()) {
        writePng(o.errorMap, errorMap(ref.rgb, test.rgb, mask, o.errorScale));
        std::printf("error_map %s\n", printable(o.errorMap).c_str());
    }
    if (!o.traced.empty()) {
        const ImageMetrics ls = compareImages(ref.rgb, traced.rgb, mask);
        const ImageMetrics sh = compareImages(traced.rgb, test.rgb, mask);
        auto print = [](const char* part, const ImageMetrics& x) {
            std::printf("%s_relrmse %.6g\n%s_psnr %.4f\n%s_bias %.6g\n%s_relmse %.6g\n", part, x.relRmse, part, x.psnr, part,
                        x.bias, part, x.relMse);
        };
        print("lightset", ls);  // TRACED against REF
        print("shadow", sh);    // TEST against TRACED
        std::printf("traced_over_ref_norm %.6g\n", normRatio(traced.rgb, ref.rgb, mask));
    }
    // NaN in TEST (set to 0 by the loader, counted here) is a defect of the render: never "within".
    const int64_t testNan = test.repairs.nan;
    if (ref.repairs.any()) std::fprintf(stderr, "envlight: %s: %s\n", printable(o.reference).c_str(), ref.repairs.summary().c_str());
    if (test.repairs.any()) std::fprintf(stderr, "envlight: %s: %s\n", printable(o.test).c_str(), test.repairs.summary().c_str());
    if (traced.repairs.any())
        std::fprintf(stderr, "envlight: %s: %s\n", printable(o.traced).c_str(), traced.repairs.summary().c_str());
    bool within;
    if (o.metric == "psnr") within = m.psnr >= tol;
    else if (o.metric == "bias") within = std::fabs(m.bias) <= tol;
    else if (o.metric == "relmse") within = m.relMse <= tol;
    else within = m.relRmse <= tol;  // NaN (all-black reference) compares false: beyond
    within = within && testNan == 0;
    std::printf("%s %s %s %g\n", o.metric.c_str(), within ? "within" : "beyond",
                o.metric == "psnr" ? ">=" : "<=", tol);
    std::fflush(stdout);
    return within ? kCompareWithin : kCompareBeyond;
}

}  // namespace

void addCompareCommand(CLI::App& app, GlobalOptions& g, int& exitCode) {
    static CompareOptions o;
    auto* cmd = app.add_subcommand(
        "compare",
        "Compare TEST.exr against REF.exr (and split its error with TRACED.exr): relrmse = sqrt(sum (t-r)^2 / sum r^2), psnr = 10 log10(max(r)^2 / MSE), "
        "bias = sum (t-r) / sum r, relmse = mean (t-r)^2 / (r^2 + 0.01). Exit 0 within tolerance, 1 beyond, 2 on error");
    cmd->add_option("REF", o.reference, "Reference image (.exr; its alpha channel is the geometry mask)")->required();
    cmd->add_option("TEST", o.test, "Image to compare (.exr)")->required();
    cmd->add_option("TRACED", o.traced,
                    "Optional: TEST's light set ray-traced (envlight reference --lights N): also prints TEST's error split "
                    "into the light set's (TRACED vs REF, lightset_*) and the shadow maps' (TEST vs TRACED, shadow_*)");
    cmd->add_option("--mask", o.mask, "all pixels, or geometry only (alpha > 0.5 of REF, else of TEST)")
        ->check(CLI::IsMember({"all", "geometry"}))
        ->capture_default_str();
    cmd->add_option("--metric", o.metric, "Metric the tolerance applies to")
        ->check(CLI::IsMember({"relrmse", "psnr", "bias", "relmse"}))
        ->capture_default_str();
    cmd->add_option("--tolerance", o.tolerance,
                    "relrmse: at most (default 0.05); psnr: at least, dB (default 30); bias: |bias| at most (default "
                    "0.01); relmse: at most (default 0.001)")
        ->check(finiteNumber());
    cmd->add_option("--error-map", o.errorMap,
                    "Write a PNG of where TEST departs from REF: (Y(TEST) - Y(REF)) / mean Y(REF) over the mask, red "
                    "brighter, blue darker, full at --error-scale");
    cmd->add_option("--error-scale", o.errorScale, "The error map's full colour, as a share of the mean luminance")
        ->check(CLI::PositiveNumber)
        ->check(finiteNumber())
        ->capture_default_str();
    cmd->callback([&g, &exitCode] {
        // Every failure is exit 2 here (image-diff convention), so map exceptions ourselves.
        try {
            exitCode = runCompare(o, g);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "envlight: compare: %s\n", e.what());
            exitCode = kCompareError;
        }
    });
}

}  // namespace envlight::app
