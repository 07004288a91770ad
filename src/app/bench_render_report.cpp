#include "app/bench_render_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace envlight::app::bench_render {

namespace {

std::string fmt(const char* f, double x) {
    char b[64];
    std::snprintf(b, sizeof b, f, x);
    return b;
}

}  // namespace

const char* rowKindName(RowKind k) {
    switch (k) {
        case RowKind::MedianCut: return "median cut";
        case RowKind::Variance: return "variance";
        case RowKind::MonteCarlo: break;
    }
    return "Monte Carlo";
}

Match matchOf(const std::vector<Rung>& ladder, double target) {
    Match m;
    size_t k = 0;
    while (k < ladder.size() && ladder[k].err > target) ++k;
    if (k == ladder.size()) {
        m.spp = ladder.back().spp;
        m.mcMs = ladder.back().ms;
        return m;
    }
    m.reached = true;
    if (k == 0) {
        m.belowFirst = true;
        m.spp = ladder[0].spp;
        m.mcMs = ladder[0].ms;
        return m;
    }
    const double lo = ladder[k - 1].spp, hi = ladder[k].spp, eLo = ladder[k - 1].err, eHi = ladder[k].err;
    const double t = eLo > eHi ? std::log(eLo / target) / std::log(eLo / eHi) : 1.0;  // in (0, 1]
    m.spp = lo * std::pow(hi / lo, std::clamp(t, 0.0, 1.0));
    const double msLo = ladder[k - 1].ms, msHi = ladder[k].ms;
    m.mcMs = msLo + (msHi - msLo) * (m.spp - lo) / (hi - lo);
    return m;
}

std::string csvReport(const std::vector<SceneReport>& scenes) {
    std::ostringstream csv;
    csv << "scene,method,specular,n,lights_ms,shadow_pass_ms,shading_pass_ms,render_ms,relrmse,relrmse_trimmed,relmse,psnr,"
           "bias,shadow_res,mc_spp,mc_ms,speedup,mc_spp_trimmed,mc_ms_trimmed,speedup_trimmed,uncovered_px,renderer,"
           "lightset_relrmse,shadow_relrmse\n";
    for (const SceneReport& s : scenes)
        for (const Row& r : s.rows) {
            csv << r.scene << "," << rowKindName(r.kind) << "," << r.specular << "," << r.n << "," << r.lightsMs << ","
                << r.shadowMs << "," << r.shadingMs << "," << r.renderMs << "," << r.err.relRmse << "," << r.errTrim.relRmse
                << "," << r.err.relMse << "," << r.err.psnr << "," << r.err.bias << "," << r.shadowRes;
            if (!r.lightSet())
                csv << ",,,,,,,";
            else
                csv << "," << r.match.spp << "," << r.match.mcMs << "," << r.speedup() << "," << r.matchTrim.spp << ","
                    << r.matchTrim.mcMs << "," << r.speedupTrim() << "," << r.uncovered;
            csv << "," << (r.traced ? "ray-traced" : r.raster() ? "raster" : "Monte Carlo") << ",";
            if (r.split) csv << r.lightSetErr.relRmse << "," << r.shadowErr.relRmse;
            else csv << ",";
            csv << "\n";
        }
    return csv.str();
}

std::string markdownReport(const ReportSetup& o, const std::vector<SceneReport>& scenes) {
    auto speedup = [&o](const Match& m, double x) {
        if (o.noSearch) return std::string("-");
        const std::string v = fmt("%.2f", x) + "x";
        return !m.reached ? "> " + v : m.belowFirst ? "< " + v : v;
    };
    std::ostringstream md;
    md << "# envlight bench render\n\n";
    md << "Map `" << o.mapSource << "` (" << o.mapWidth << "x" << o.mapHeight << "), image " << o.width << "x" << o.height
       << ", " << o.pixelFilter << " pixel filter for every renderer, raster on " << o.device << " ("
       << (o.softShadows ? "soft" : "hard") << " shadows, minimum of " << o.repeat
       << " renders), Monte Carlo on the CPU (" << o.estimator
       << ", stratified). Error: relRMSE = sqrt(sum (t-r)^2 / sum r^2) over the geometry pixels against a "
       << o.refSpp << "-spp Monte Carlo reference (`envlight compare --mask geometry`); trimmed: the same without "
          "the reference's brightest 0.1 % of those pixels (so that one glint cannot decide). Raster rows "
          "leave out the reference's geometry pixels the raster does not cover (uncovered px: coverage ties, pixel "
          "centres within the rasterizer's sub-pixel snapping of an edge, where floor meets background). Speedup: Monte "
          "Carlo's time to reach the row's error (spp interpolated between the 1, 2, 4, ... spp renders, "
          "log-log) over the raster's time; > marks a Monte Carlo that stayed above the error up to "
          "--ref-spp. Light generation: SAT "
       << fmt("%.1f", o.satMs) << " ms (" << o.satHow << "), cuts " << o.cutsHow
       << ". Specular: split-sum = the lights' GGX lobes for the map's concentrated part (sun, lamps) and a "
          "GGX-prefiltered map with a BRDF table for the rest (`--specular split-sum`, the renderer's default); "
          "lights = every light's GGX lobe (`--specular lights`, the report's method). Light set / shadow maps: the "
          "row's error split in two (`envlight compare REF TEST TRACED`): the light set ray-traced with exact shadows "
          "against the reference (the light set's own error), and the raster against that ray-traced image (what the "
          "shadow maps add; the ray-traced image shades every light's lobe, so on split-sum rows this part also holds "
          "the difference of the two specular models).\n\n";
    for (const SceneReport& s : scenes) {
        md << "## Scene " << s.label << " (" << s.triangles << " triangles)\n\n";
        md << "Reference: " << fmt("%.1f", s.refMs / 1e3) << " s, its own estimated relRMSE " << fmt("%.2g", s.refNoise)
           << ".\n\n";
        md << "| method | specular | N | raster ms (shadow + shading) | relRMSE | light set / shadow maps | MC spp | "
              "speedup | relRMSE trimmed | MC spp | speedup trimmed | uncovered px |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        // A light-set row's match cells, "spp | speedup | trimmed | spp | speedup", no outer bars.
        auto matchCells = [&](const Row& r) {
            return (o.noSearch ? "-" : fmt("%.0f", r.match.spp)) + " | **" + speedup(r.match, r.speedup()) + "** | " +
                   fmt("%.4f", r.errTrim.relRmse) + " | " + (o.noSearch ? "-" : fmt("%.0f", r.matchTrim.spp)) + " | **" +
                   speedup(r.matchTrim, r.speedupTrim()) + "**";
        };
        for (const Row& r : s.rows) {
            if (!r.raster()) continue;
            md << "| " << rowKindName(r.kind) << " | " << r.specular << " | " << r.n << " | " << fmt("%.1f", r.renderMs)
               << " (" << fmt("%.1f", r.shadowMs) << " + " << fmt("%.1f", r.shadingMs) << ") | "
               << fmt("%.4f", r.err.relRmse) << " | "
               << (r.split ? fmt("%.4f", r.lightSetErr.relRmse) + " / " + fmt("%.4f", r.shadowErr.relRmse) : std::string("-"))
               << " | " << matchCells(r) << " | " << r.uncovered << " |\n";
        }
        if (o.traced) {
            md << "\nThe report's rows: the same light sets ray-traced with exact shadows (" << o.tracedHow
               << "; `envlight reference --lights N`), against the same reference.\n\n"
                  "| method | N | ray-traced ms | relRMSE | MC spp | speedup | relRMSE trimmed | MC spp | speedup trimmed |\n"
                  "|---|---|---|---|---|---|---|---|---|\n";
            for (const Row& r : s.rows)
                if (r.traced)
                    md << "| " << rowKindName(r.kind) << " | " << r.n << " | " << fmt("%.1f", r.renderMs) << " | "
                       << fmt("%.4f", r.err.relRmse) << " | " << matchCells(r) << " |\n";
        }
        md << "\n| Monte Carlo spp | ms | relRMSE | relRMSE trimmed | relMSE |\n|---|---|---|---|---|\n";
        for (const Row& r : s.rows)
            if (!r.raster())
                md << "| " << r.n << " | " << fmt("%.1f", r.renderMs) << " | " << fmt("%.4f", r.err.relRmse) << " | "
                   << fmt("%.4f", r.errTrim.relRmse) << " | " << fmt("%.2e", r.err.relMse) << " |\n";
        if (o.noSearch) md << "\n(--no-search: no speedups measured.)\n";
        md << "\n![contact sheet](contact_" << s.label << ".png)\n\nContact sheet rows: median cut, variance";
        if (o.specularModes.size() > 1) md << " with split-sum specular, then both with the lights' specular";
        else md << " (" << o.specular << " specular)";
        if (o.traced) md << ", both ray-traced";
        md << ", Monte Carlo; columns: N = ";
        for (size_t i = 0; i < o.counts.size(); ++i) md << (i ? ", " : "") << o.counts[i];
        md << "; last column: the reference. One exposure for all tiles.\n\n";
    }
    return md.str();
}

}  // namespace envlight::app::bench_render
