#include "core/render/split_sum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "core/frame.h"
#include "core/image/map_filter.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/render/brdf.h"

namespace envlight {

namespace {

const float* lookup(const EnvMap& m, const glm::dvec3& d) {
    int x, y;
    pixelOfDirection(d, m.width, m.height, x, y);
    return m.pixel(x, y);
}

// Splits `sorted` into `parts` runs of equal weight in order, a point straddling a cut shared by
// weight between the runs on either side.
std::vector<std::vector<WeightedPoint>> equalWeightRuns(const std::vector<WeightedPoint>& sorted, int parts) {
    double total = 0;
    for (const WeightedPoint& p : sorted) total += p.w;
    const double step = total / parts;
    std::vector<std::vector<WeightedPoint>> out(static_cast<size_t>(parts));
    int run = 0;
    double filled = 0;
    for (const WeightedPoint& p : sorted) {
        double w = p.w;
        while (w > 0) {
            if (run < parts - 1 && filled >= step * (1.0 - 1e-12)) {
                ++run, filled = 0;
                continue;
            }
            const double take = run < parts - 1 ? std::min(w, step - filled) : w;
            out[size_t(run)].push_back({p.x, p.y, take});
            filled += take;
            w -= take;
        }
    }
    return out;
}

// The points summed into a bins x bins grid over their bounding box: per occupied bin, their
// total weight at their weighted centroid.
std::vector<WeightedPoint> binned(const std::vector<WeightedPoint>& pts, int bins) {
    glm::dvec2 lo(INFINITY), hi(-INFINITY);
    for (const WeightedPoint& p : pts) lo = glm::min(lo, glm::dvec2(p.x, p.y)), hi = glm::max(hi, glm::dvec2(p.x, p.y));
    const glm::dvec2 scale = double(bins) / glm::max(hi - lo, glm::dvec2(1e-300));
    std::vector<WeightedPoint> sum(size_t(bins) * size_t(bins));
    for (const WeightedPoint& p : pts) {
        const int bx = std::clamp(int((p.x - lo.x) * scale.x), 0, bins - 1), by = std::clamp(int((p.y - lo.y) * scale.y), 0, bins - 1);
        WeightedPoint& b = sum[size_t(by) * size_t(bins) + size_t(bx)];
        b.x += p.w * p.x, b.y += p.w * p.y, b.w += p.w;
    }
    std::vector<WeightedPoint> out;
    for (const WeightedPoint& b : sum)
        if (b.w > 0) out.push_back({b.x / b.w, b.y / b.w, b.w});
    return out;
}

}  // namespace

std::vector<glm::dvec2> hiCells(std::vector<WeightedPoint> pts) {
    double total = 0;
    for (const WeightedPoint& p : pts) total += p.w;
    if (!(total > 0)) return {};
    constexpr int kSlabs = 6, kPerSlab = kHiPoints / kSlabs;
    static_assert(kSlabs * kPerSlab == kHiPoints);
    std::sort(pts.begin(), pts.end(), [](const WeightedPoint& a, const WeightedPoint& b) { return a.x < b.x; });
    std::vector<glm::dvec2> cells;
    for (std::vector<WeightedPoint>& slab : equalWeightRuns(pts, kSlabs)) {
        std::sort(slab.begin(), slab.end(), [](const WeightedPoint& a, const WeightedPoint& b) { return a.y < b.y; });
        for (const std::vector<WeightedPoint>& cell : equalWeightRuns(slab, kPerSlab)) {
            glm::dvec2 m(0.0);
            double w = 0;
            for (const WeightedPoint& p : cell) m += p.w * glm::dvec2(p.x, p.y), w += p.w;
            // A cell left empty by rounding at the very end takes its neighbour's centroid.
            cells.push_back(w > 0 ? m / w : cells.empty() ? glm::dvec2(pts.front().x, pts.front().y) : cells.back());
        }
    }
    return cells;
}

PlaneQuadrature hiQuadrature(std::vector<WeightedPoint> pts) {
    PlaneQuadrature q;
    double w = 0, m1[2] = {0, 0}, m2[3] = {0, 0, 0};
    for (const WeightedPoint& p : pts) {
        w += p.w;
        m1[0] += p.w * p.x, m1[1] += p.w * p.y;
        m2[0] += p.w * p.x * p.x, m2[1] += p.w * p.x * p.y, m2[2] += p.w * p.y * p.y;
    }
    if (!(w > 0)) return q;
    const double mx = m1[0] / w, my = m1[1] / w;
    const double cxx = std::max(m2[0] / w - mx * mx, 0.0), cyy = std::max(m2[2] / w - my * my, 0.0), cxy = m2[1] / w - mx * my;
    // Principal axes of the 2x2 covariance: eigenvalues l1 >= l2, eigenvector (ux, uy) of l1.
    const double half = 0.5 * (cxx + cyy), root = std::sqrt(std::max(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy, 0.0));
    const double l1 = half + root, l2 = std::max(half - root, 0.0);
    double ux = 1, uy = 0;
    if (root > 1e-12 * std::max(half, 1e-300)) {
        ux = cxy, uy = l1 - cxx;
        if (std::abs(ux) + std::abs(uy) < 1e-300) ux = 1, uy = 0;  // cxx is the larger axis
        const double n = std::hypot(ux, uy);
        ux /= n, uy /= n;
    }
    q.majorVariance = l1;
    // The cells in the principal frame (slabs along the major axis), binned first on a 256^2
    // grid over their bounds where there are more points than that (a bright sky cap on an 8k
    // map: millions of pixels), so that the sorts stay short.
    for (WeightedPoint& p : pts) p = {ux * p.x + uy * p.y, -uy * p.x + ux * p.y, p.w};
    if (pts.size() > 65536) pts = binned(pts, 256);
    std::vector<glm::dvec2> cells = hiCells(std::move(pts));
    // A cell's centroid drops the spread within the cell, so the points alone are narrower than
    // the input (a disc sun's glint comes out bright on a lobe as wide as the sun). Stretched about the mean
    // along each principal axis to the input's variance (l1, l2), the rule integrates the
    // quadratics along those axes exactly, as an ellipse would (the cross term nearly: the
    // cells' stratification keeps it small), and still follows the input's shape beyond that
    // (split_sum_test.cpp and raster_split_sum_test.cpp bound the result). The centroids' variance is at most the
    // input's (total variance = between cells + within), so the stretch is at least 1; at most
    // 2 where rounding leaves an axis with almost no spread.
    const glm::dvec2 mean(ux * mx + uy * my, -uy * mx + ux * my);
    glm::dvec2 var(0.0);
    for (const glm::dvec2& c : cells) var += (c - mean) * (c - mean);
    var /= double(std::max<size_t>(cells.size(), 1));
    const glm::dvec2 stretch(var.x > 0 ? std::clamp(std::sqrt(l1 / var.x), 1.0, 2.0) : 1.0,
                             var.y > 0 ? std::clamp(std::sqrt(l2 / var.y), 1.0, 2.0) : 1.0);
    for (const glm::dvec2& c0 : cells) {
        const glm::dvec2 c = mean + (c0 - mean) * stretch;
        q.points.push_back({ux * c.x - uy * c.y, uy * c.x + ux * c.y});
    }
    return q;
}

BrdfLut computeBrdfLut(int size, int samples) {
    if (size < 2 || samples < 16) throw std::invalid_argument("BRDF LUT: size >= 2 and samples >= 16");
    BrdfLut lut;
    lut.size = size;
    lut.ab.assign(size_t(size) * size_t(size) * 2, 0.0f);
    lut.se.assign(lut.ab.size(), 0.0f);
    const glm::dvec3 n(0, 0, 1), t(1, 0, 0), b(0, 1, 0);
    for (int j = 0; j < size; ++j) {
        const double rough = (j + 0.5) / size, alpha = std::max(rough * rough, kMinAlpha);
        for (int i = 0; i < size; ++i) {
            const double nv = (i + 0.5) / size;
            const glm::dvec3 v(std::sqrt(1.0 - nv * nv), 0.0, nv);
            // With l from a GGX half-vector (density D (n.h) / (4 v.h) in l), the integrand
            // D Vis (n.l) x {1 - w, w} over that density is Vis (n.l) 4 (v.h) / (n.h) x {1 - w, w}.
            double sa = 0, sb = 0, qa = 0, qb = 0;
            for (int s = 0; s < samples; ++s) {
                const glm::dvec3 h = ggxHalfVector(alpha, (s + 0.5) / samples, radicalInverse2(uint32_t(s)), t, b, n);
                const double vh = glm::dot(v, h);
                const glm::dvec3 l = 2.0 * vh * h - v;
                double a = 0, bb = 0;
                if (l.z > 0.0 && vh > 0.0) {
                    const double g = smithVisCorrelated(l.z, nv, alpha) * l.z * 4.0 * vh / h.z;
                    const double w = pow5(1.0 - vh);
                    a = g * (1.0 - w);
                    bb = g * w;
                }
                sa += a, sb += bb, qa += a * a, qb += bb * bb;
            }
            const size_t k = 2 * (size_t(j) * size_t(size) + size_t(i));
            const double ma = sa / samples, mb = sb / samples;
            lut.ab[k] = float(ma);
            lut.ab[k + 1] = float(mb);
            lut.se[k] = float(std::sqrt(std::max(0.0, qa / samples - ma * ma) / samples));
            lut.se[k + 1] = float(std::sqrt(std::max(0.0, qb / samples - mb * mb) / samples));
        }
    }
    return lut;
}

PrefilteredMap prefilterEnvironment(const EnvMap& map, int baseWidth, int levels, int samples) {
    if (map.width < 16 || map.height < 8 || map.rgb.size() != map.pixelCount() * 3)
        throw std::invalid_argument("prefilterEnvironment: the map must be at least 16 x 8");
    if (levels < 2 || samples < 1 || baseWidth < 16) throw std::invalid_argument("prefilterEnvironment: bad arguments");
    // Box-filtered source chain from the (resampled) base: chain[m] has width base.width >> m.
    std::vector<EnvMap> chain{map.width > baseWidth ? smoothPart(map, INFINITY, baseWidth) : map};
    while (chain.back().width > 8 && chain.back().height > 4) chain.push_back(halveMap(chain.back()));
    const size_t base = 0;
    const double omegaP = (kTwoPi / chain[0].width) * (kPi / chain[0].height);
    PrefilteredMap out;
    out.levels.push_back(chain[base]);
    for (int k = 1; k < levels; ++k) {
        const double rough = double(k) / (levels - 1), alpha = std::max(rough * rough, kMinAlpha);
        // Twice the samples per level (a quarter of the texels): the same cost per level, and
        // wide lobes, whose samples look up coarse levels, keep a small bright patch sharp.
        const int S = samples << std::min(k - 1, 8);
        EnvMap lv;
        lv.width = std::max(8, chain[base].width >> k);
        lv.height = std::max(4, lv.width / 2);
        lv.source = map.source;
        lv.rgb.assign(lv.pixelCount() * 3, 0.0f);
        // With n = v = r, a sample's l, n.l and source level depend on the texel only through
        // the frame (t, b, r): one table per level, in the frame's coordinates.
        struct Sample {
            glm::dvec3 l;  // (t, b, r) coordinates
            size_t level;
        };
        std::vector<Sample> table;
        for (int s = 0; s < S; ++s) {
            const glm::dvec3 h = ggxHalfVector(alpha, (s + 0.5) / S, radicalInverse2(uint32_t(s)), {1, 0, 0}, {0, 1, 0},
                                                  {0, 0, 1});
            const glm::dvec3 l = 2.0 * h.z * h - glm::dvec3(0, 0, 1);
            if (l.z <= 0.0) continue;
            // Solid angle of this sample, 1 / (S pdf), pdf = D (n.h) / (4 v.h) = D / 4; the source
            // level whose equatorial texel is as large.
            const double omegaS = 4.0 / (S * ggxD(h.z, alpha));
            const double m = std::clamp(0.5 * std::log2(omegaS / omegaP) + 1.0, 0.0, double(chain.size() - 1));
            table.push_back({l, size_t(std::lround(m))});
        }
        parallelRows(lv.height, [&](int y) {
            for (int x = 0; x < lv.width; ++x) {
                const glm::dvec3 r = directionFromThetaPhi(pixelTheta(y, lv.height), pixelPhi(x, lv.width));
                glm::dvec3 t, b;
                orthonormalBasis(r, t, b);
                glm::dvec3 sum(0.0);
                double wsum = 0;
                for (const Sample& smp : table) {
                    const float* p = lookup(chain[smp.level], t * smp.l.x + b * smp.l.y + r * smp.l.z);
                    sum += smp.l.z * glm::dvec3(p[0], p[1], p[2]);
                    wsum += smp.l.z;
                }
                float* o = lv.pixel(x, y);
                for (int c = 0; c < 3; ++c) o[c] = wsum > 0 ? float(sum[c] / wsum) : 0.0f;
            }
        });
        out.levels.push_back(std::move(lv));
    }
    return out;
}

double concentratedThreshold(const EnvMap& map) {
    double sum = 0;
    for (int y = 0; y < map.height; ++y) {
        const double dOmega = pixelSolidAngleExact(y, map.width, map.height);
        double row = 0;
        for (int x = 0; x < map.width; ++x) {
            const float* p = map.pixel(x, y);
            row += std::max(0.0, luminance(p[0], p[1], p[2]));
        }
        sum += row * dOmega;
    }
    return kConcentratedRatio * sum / (4.0 * kPi);
}


ConcentratedPixels::ConcentratedPixels(const EnvMap& map, double threshold) {
    cols_.resize(size_t(std::max(map.height, 0)));
    hiY_.resize(cols_.size());
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            const float* p = map.pixel(x, y);
            const double Y = luminance(p[0], p[1], p[2]);
            if (!(Y > threshold)) continue;
            cols_[size_t(y)].push_back(x);
            hiY_[size_t(y)].push_back(Y - threshold);
        }
}

std::vector<float> ConcentratedPixels::fractions(const EnvMap& map, const std::vector<Light>& lights,
                                                 bool& consistent, std::vector<float>* radius,
                                                 std::vector<HiLobe>* lobes) const {
    consistent = true;
    const std::vector<std::vector<int>>& cols = cols_;
    const std::vector<std::vector<double>>& hiY = hiY_;
    if (cols.size() != size_t(std::max(map.height, 0))) throw std::invalid_argument("ConcentratedPixels: another map");
    std::vector<float> out(lights.size(), 0.0f);
    if (radius) radius->assign(lights.size(), 0.0f);
    if (lobes) lobes->assign(lights.size(), HiLobe{});
    for (size_t i = 0; i < lights.size(); ++i) {
        const Box& b = lights[i].region;
        if (b.empty() || b.x0 < 0 || b.y0 < 0 || b.x1 > map.width || b.y1 > map.height) {
            consistent = false;
            out[i] = 1.0f;
            continue;
        }
        const glm::dvec3 dir = glm::normalize(lights[i].direction);
        double hi = 0, hiA2 = 0;
        // The L_hi pixels in the gnomonic plane at dir (basis t1, t2), for the lobe.
        glm::dvec3 t1, t2;
        orthonormalBasis(dir, t1, t2);
        std::vector<WeightedPoint> plane;
        for (int y = b.y0; y < b.y1; ++y) {
            const std::vector<int>& c = cols[size_t(y)];
            if (c.empty()) continue;
            const double dOmega = pixelSolidAngleExact(y, map.width, map.height), theta = pixelTheta(y, map.height);
            const size_t e = size_t(std::lower_bound(c.begin(), c.end(), b.x1) - c.begin());
            for (size_t k = size_t(std::lower_bound(c.begin(), c.end(), b.x0) - c.begin()); k < e; ++k) {
                const double w = hiY[size_t(y)][k] * dOmega;
                hi += w;
                if (radius || lobes) {
                    const glm::dvec3 d = directionFromThetaPhi(theta, pixelPhi(c[k], map.width));
                    const double a = std::acos(std::clamp(glm::dot(d, dir), -1.0, 1.0));
                    hiA2 += w * a * a;
                    const double cz = glm::dot(d, dir);
                    if (cz > 0.1) {  // within 84 degrees: the plane holds the pixel
                        const double px = glm::dot(d, t1) / cz, py = glm::dot(d, t2) / cz;
                        if (lobes) plane.push_back({px, py, w});
                    }
                }
            }
        }
        if (!(hi > 0)) continue;
        double all = 0;
        for (int y = b.y0; y < b.y1; ++y) {
            double row = 0;
            for (int x = b.x0; x < b.x1; ++x) {
                const float* p = map.pixel(x, y);
                row += std::max(0.0, luminance(p[0], p[1], p[2]));
            }
            all += row * pixelSolidAngleExact(y, map.width, map.height);
        }
        out[i] = float(std::clamp(hi / all, 0.0, 1.0));
        if (radius) (*radius)[i] = float(std::sqrt(2.0 * hiA2 / hi));
        if (lobes && !plane.empty()) {
            const PlaneQuadrature q = hiQuadrature(std::move(plane));
            HiLobe& L = (*lobes)[i];
            L.extent = float(2.0 * std::sqrt(q.majorVariance));
            for (size_t k = 0; k < q.points.size() && k < L.points.size(); ++k)
                L.points[k] = glm::vec3(glm::normalize(dir + q.points[k].x * t1 + q.points[k].y * t2));
        }
    }
    return out;
}

std::vector<float> concentratedFractions(const EnvMap& map, double threshold, const std::vector<Light>& lights,
                                         bool& consistent) {
    return ConcentratedPixels(map, threshold).fractions(map, lights, consistent);
}

glm::dvec3 prefilteredRadianceBruteForce(const EnvMap& map, const glm::dvec3& rIn, double roughness) {
    const glm::dvec3 r = glm::normalize(rIn);
    const double alpha = std::max(roughness * roughness, kMinAlpha);
    glm::dvec3 sum(0.0);
    double wsum = 0;
    for (int y = 0; y < map.height; ++y) {
        const double dOmega = pixelSolidAngleExact(y, map.width, map.height), theta = pixelTheta(y, map.height);
        for (int x = 0; x < map.width; ++x) {
            const glm::dvec3 l = directionFromThetaPhi(theta, pixelPhi(x, map.width));
            const double nl = glm::dot(r, l);
            if (nl <= 0.0) continue;
            const glm::dvec3 h = glm::normalize(l + r);
            const double w = ggxD(glm::dot(r, h), alpha) * 0.25 * nl * dOmega;
            const float* p = map.pixel(x, y);
            sum += w * glm::dvec3(p[0], p[1], p[2]);
            wsum += w;
        }
    }
    return wsum > 0 ? sum / wsum : glm::dvec3(0.0);
}

}  // namespace envlight
