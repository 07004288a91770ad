// `envlight bench render`'s equal-error match (matchOf: the spp and time at which Monte Carlo
// reaches a raster row's error, from its ladder of renders) and its reports, on hand-made rows.
#include "app/bench_render_report.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace envlight::app::bench_render {
namespace {

// 1, 2, 4, ... spp up to cap (cap itself the last rung, as the bench's search stops there),
// error c spp^-k, time a spp + b.
std::vector<Rung> powerLawLadder(int cap, double c, double k, double a = 0.25, double b = 2.0) {
    std::vector<Rung> out;
    for (int spp = 1;; spp = std::min(2 * spp, cap)) {
        out.push_back({spp, c * std::pow(spp, -k), a * spp + b});
        if (spp >= cap) break;
    }
    return out;
}

// On a ladder whose error is a power law in spp, the log-log interpolation is exact: any error
// between two rungs gives back the spp that has it, and the time, linear in spp, that spp's.
TEST(BenchRenderMatch, aPowerLawLadderGivesBackTheSppOfAnyErrorBetweenItsRungs) {
    for (int cap : {1024, 600})  // 600: a last doubling cut short by the cap
        for (double k : {0.5, 0.75, 1.0})
            for (double s : {1.3, 3.0, 5.5, 100.0, 513.0, 599.0}) {
                SCOPED_TRACE("cap " + std::to_string(cap) + " k " + std::to_string(k) + " spp " + std::to_string(s));
                const Match m = matchOf(powerLawLadder(cap, 0.8, k), 0.8 * std::pow(s, -k));
                EXPECT_TRUE(m.reached);
                EXPECT_FALSE(m.belowFirst);
                EXPECT_NEAR(m.spp, s, 1e-9 * s);
                EXPECT_NEAR(m.mcMs, 0.25 * s + 2.0, 1e-9 * s);
            }
}

// A target equal to a rung's error is met at that rung, exactly.
TEST(BenchRenderMatch, anErrorOnARungIsMetAtThatRungExactly) {
    const std::vector<Rung> ladder = powerLawLadder(64, 0.5, 0.5);
    for (size_t k = 1; k < ladder.size(); ++k) {
        const Match m = matchOf(ladder, ladder[k].err);
        EXPECT_TRUE(m.reached) << k;
        EXPECT_FALSE(m.belowFirst) << k;
        EXPECT_DOUBLE_EQ(m.spp, ladder[k].spp) << k;
        EXPECT_DOUBLE_EQ(m.mcMs, ladder[k].ms) << k;
    }
}

// Already the first rung (1 spp) at or below the target: that rung, marked as a bound (Monte
// Carlo might have needed less), whatever the rest of the ladder.
TEST(BenchRenderMatch, anErrorTheFirstRungMeetsGivesTheFirstRungAsABound) {
    const std::vector<Rung> ladder = powerLawLadder(64, 0.5, 0.5);
    for (double target : {0.5, 0.7, 1e9}) {
        const Match m = matchOf(ladder, target);
        EXPECT_TRUE(m.reached) << target;
        EXPECT_TRUE(m.belowFirst) << target;
        EXPECT_EQ(m.spp, 1.0) << target;
        EXPECT_EQ(m.mcMs, ladder[0].ms) << target;
    }
}

// No rung at or below the target (the ladder stopped at its cap): the cap's spp and time,
// marked as not reached.
TEST(BenchRenderMatch, anErrorNoRungMeetsGivesTheLastRungAsNotReached) {
    for (int cap : {1, 64, 100}) {
        const std::vector<Rung> ladder = powerLawLadder(cap, 0.5, 0.5);
        const Match m = matchOf(ladder, 0.999 * ladder.back().err);
        EXPECT_FALSE(m.reached) << cap;
        EXPECT_FALSE(m.belowFirst) << cap;
        EXPECT_EQ(m.spp, double(cap));
        EXPECT_EQ(m.mcMs, ladder.back().ms);
    }
}

// Monte Carlo's errors are noisy: the first rung at or below the target decides, and the
// match lies between it and the rung before, however the later rungs go.
TEST(BenchRenderMatch, theFirstRungAtOrBelowTheTargetDecidesOnANoisyLadder) {
    const std::vector<Rung> ladder{{1, 0.5, 10}, {2, 0.3, 20}, {4, 0.45, 40}, {8, 0.2, 80}};
    const Match m = matchOf(ladder, 0.4);
    EXPECT_TRUE(m.reached);
    EXPECT_GT(m.spp, 1.0);
    EXPECT_LT(m.spp, 2.0);
    EXPECT_NEAR(m.spp, std::pow(2.0, std::log(0.5 / 0.4) / std::log(0.5 / 0.3)), 1e-12);
    EXPECT_NEAR(m.mcMs, 10 * m.spp, 1e-9);
    // A lower target moves the match to later rungs, never earlier.
    double last = 0;
    for (double target : {0.49, 0.4, 0.3, 0.25, 0.2}) {
        const double spp = matchOf(ladder, target).spp;
        EXPECT_GE(spp, last) << target;
        last = spp;
    }
}

Row rasterRow(RowKind kind, Match match) {
    Row r;
    r.scene = "s";
    r.kind = kind;
    r.specular = "lights";
    r.n = 4;
    r.renderMs = 2;
    r.match = r.matchTrim = match;
    return r;
}

std::vector<SceneReport> handMadeScenes() {
    Match below, never;
    below.reached = below.belowFirst = true;
    below.spp = 1, below.mcMs = 3;
    never.spp = 64, never.mcMs = 50;
    SceneReport s;
    s.label = "s";
    s.triangles = 12;
    s.rows = {rasterRow(RowKind::MedianCut, below), rasterRow(RowKind::Variance, never)};
    Row mc;
    mc.scene = "s";
    mc.n = 4;
    s.rows.push_back(mc);
    return {s};
}

// The CSV: every line has the header's columns; Monte Carlo rows leave the match columns empty.
TEST(BenchRenderReport, csvRowsHaveTheHeadersColumnsAndMonteCarloRowsNoMatch) {
    std::istringstream in(csvReport(handMadeScenes()));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    ASSERT_EQ(lines.size(), 4u);
    auto columns = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
    for (const std::string& l : lines) EXPECT_EQ(columns(l), columns(lines[0])) << l;
    EXPECT_EQ(lines[1].rfind("s,median cut,lights,4,", 0), 0u) << lines[1];
    EXPECT_EQ(lines[2].rfind("s,variance,lights,4,", 0), 0u) << lines[2];
    EXPECT_EQ(lines[3].rfind("s,Monte Carlo,,4,", 0), 0u) << lines[3];
    EXPECT_EQ(lines[3].find(",,,,,,,,Monte Carlo,,"), lines[3].size() - std::string(",,,,,,,,Monte Carlo,,").size()) << lines[3];
}

// A ray-traced row is a light-set row with its own match, and a raster row with a split carries
// both parts; the CSV names the renderer and the Markdown has the report's table.
TEST(BenchRenderReport, rayTracedRowsAndSplitErrorsReachBothReports) {
    std::vector<SceneReport> scenes = handMadeScenes();
    Row& raster = scenes[0].rows[0];
    raster.split = true;
    raster.lightSetErr.relRmse = 0.0125;
    raster.shadowErr.relRmse = 0.0075;
    Row traced = raster;
    traced.traced = true;
    traced.split = false;
    traced.renderMs = 8;
    traced.err.relRmse = 0.0125;
    EXPECT_TRUE(traced.lightSet());
    EXPECT_FALSE(traced.raster());
    scenes[0].rows.push_back(traced);
    std::istringstream in(csvReport(scenes));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    ASSERT_EQ(lines.size(), 5u);
    EXPECT_NE(lines[1].find(",raster,0.0125,0.0075"), std::string::npos) << lines[1];
    EXPECT_NE(lines[2].find(",raster,,"), std::string::npos) << lines[2];
    EXPECT_NE(lines[4].find(",ray-traced,,"), std::string::npos) << lines[4];
    ReportSetup setup;
    setup.specular = "lights";
    setup.specularModes = {"lights"};
    setup.counts = {4};
    setup.traced = true;
    setup.tracedHow = "point lights, centre pixel filter";
    const std::string md = markdownReport(setup, scenes);
    EXPECT_NE(md.find("| 0.0000 | 0.0125 / 0.0075 | 1 | **< 1.50x** |"), std::string::npos) << md;
    EXPECT_NE(md.find("ray-traced with exact shadows (point lights, centre pixel filter;"), std::string::npos) << md;
    EXPECT_NE(md.find("| median cut | 4 | 8.0 | 0.0125 | 1 | **< 0.38x** |"), std::string::npos) << md;
    EXPECT_NE(md.find("variance (lights specular), both ray-traced, Monte Carlo;"), std::string::npos) << md;
}

// The Markdown marks a speedup that is only a bound: "<" where 1 spp already met the error,
// ">" where Monte Carlo never did; --no-search shows none.
TEST(BenchRenderReport, markdownMarksSpeedupsThatAreBounds) {
    ReportSetup setup;
    setup.specular = "lights";
    setup.specularModes = {"lights"};
    setup.counts = {4};
    const std::string md = markdownReport(setup, handMadeScenes());
    EXPECT_NE(md.find("| median cut | lights | 4 | 2.0 (0.0 + 0.0) | 0.0000 | - | 1 | **< 1.50x** |"), std::string::npos) << md;
    EXPECT_NE(md.find("| variance | lights | 4 | 2.0 (0.0 + 0.0) | 0.0000 | - | 64 | **> 25.00x** |"), std::string::npos) << md;
    EXPECT_NE(md.find("\n| 4 | 0.0 | 0.0000 | 0.0000 | 0.00e+00 |\n"), std::string::npos) << md;
    EXPECT_NE(md.find("Contact sheet rows: median cut, variance (lights specular), Monte Carlo; columns: N = 4;"),
              std::string::npos) << md;
    setup.noSearch = true;
    const std::string none = markdownReport(setup, handMadeScenes());
    EXPECT_NE(none.find("| median cut | lights | 4 | 2.0 (0.0 + 0.0) | 0.0000 | - | - | **-** |"), std::string::npos) << none;
    EXPECT_NE(none.find("(--no-search: no speedups measured.)"), std::string::npos);
}

}  // namespace
}  // namespace envlight::app::bench_render
