// `envlight bench render`'s results and what is made of them, apart from the measuring
// (cmd_bench_render.cpp): the rows, Monte Carlo's equal-error match for a raster row, and the
// CSV and Markdown reports. Plain structs and free functions, so that they can be tested on
// hand-made rows (bench_render_report_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image/image_compare.h"

namespace envlight::app::bench_render {

// What made a row: one of the two light sets (rendered by the raster, or ray-traced: Row::traced),
// or Monte Carlo.
enum class RowKind { MedianCut, Variance, MonteCarlo };

// As the reports and the contact sheet name it: "median cut", "variance", "Monte Carlo".
const char* rowKindName(RowKind k);

// Monte Carlo's time to reach one raster row's error under one metric.
struct Match {
    double spp = 0, mcMs = 0;  // interpolated between the ladder's rungs (matchOf)
    bool reached = false;      // false: not within the ladder's cap; spp, mcMs are the cap's
    bool belowFirst = false;   // already 1 spp is below the target: mcMs is an upper bound
};

struct Row {
    std::string scene;
    RowKind kind = RowKind::MonteCarlo;
    std::string specular;  // raster rows: split-sum or lights (gpu::RasterOptions::splitSum)
    int n = 0;
    double lightsMs = 0;  // cuts + lights (the SAT is per map, reported once)
    double shadowMs = 0, shadingMs = 0, renderMs = 0;
    ImageMetrics err, errTrim;  // all geometry pixels; without the reference's brightest 0.1 %
    int64_t uncovered = 0;      // raster rows: the reference's geometry pixels the raster leaves
                                // uncovered (coverage ties), out of err and errTrim
    int shadowRes = 0;
    Match match, matchTrim;     // light-set rows (raster and ray-traced) only
    // The light set ray-traced with exact shadows (core/reference/light_render.h): the report's
    // own method (pbrt's distant lights), not the raster.
    bool traced = false;
    // Raster rows whose light set was also ray-traced: the error split in two (`envlight compare
    // REF TEST TRACED`): the light set's own (ray-traced against the reference) and the shadow
    // maps' (raster against ray-traced, over the pixels both cover).
    bool split = false;
    ImageMetrics lightSetErr, shadowErr;
    bool raster() const { return kind != RowKind::MonteCarlo && !traced; }
    bool lightSet() const { return kind != RowKind::MonteCarlo; }
    double speedup() const { return match.mcMs / renderMs; }
    double speedupTrim() const { return matchTrim.mcMs / renderMs; }
};

// One rung of the Monte Carlo ladder (1, 2, 4, ... spp): its error under one metric and its
// wall time.
struct Rung {
    int spp = 0;
    double err = 0, ms = 0;
};

// Monte Carlo's spp and time at the error `target`, from a ladder in increasing spp: the first
// rung at or below the target and the one before it bracket it; between them log(error) is
// interpolated linearly in log(spp) (the error of an unbiased estimator falls as spp^-k, and
// over one doubling a power law fits) and the time linearly in spp (each sample costs the
// same). A target already met by the first rung gives that rung (belowFirst); one never met
// gives the last rung (not reached). The ladder must not be empty.
Match matchOf(const std::vector<Rung>& ladder, double target);

// One scene's rows, raster rows first, and its reference.
struct SceneReport {
    std::string label;
    size_t triangles = 0;
    double refMs = 0, refNoise = 0;  // the reference's time and its own estimated relRMSE
    std::vector<Row> rows;
};

// The run's settings, as the Markdown's introduction states them.
struct ReportSetup {
    std::string mapSource;
    int mapWidth = 0, mapHeight = 0;
    int width = 0, height = 0;  // the image
    std::string device;
    bool softShadows = false;
    int repeat = 0;
    std::string estimator;  // estimatorName
    int refSpp = 0;
    double satMs = 0;
    std::string satHow, cutsHow;
    bool noSearch = false;                   // no speedups measured
    std::string specular;                    // --specular as given
    std::vector<std::string> specularModes;  // the raster rows' settings, in contact-sheet order
    std::vector<int> counts;
    std::string pixelFilter = "centre";  // every renderer's (pixelFilterName)
    bool traced = false;        // ray-traced rows measured (not --no-traced)
    std::string tracedHow;      // how they were rendered: light shape, pixel filter
};

// bench_render.csv: one row per render; the match columns are empty on Monte Carlo rows, the split
// columns on rows without a split. `renderer`: raster, ray-traced or Monte Carlo.
std::string csvReport(const std::vector<SceneReport>& scenes);

// bench_render.md (also printed): per scene, the raster rows with their speedups and split
// errors, the ray-traced rows (the report's table), the Monte Carlo rows, then the contact sheet.
std::string markdownReport(const ReportSetup& setup, const std::vector<SceneReport>& scenes);

}  // namespace envlight::app::bench_render
