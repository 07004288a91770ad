#include "core/render/split_sum.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "core/frame.h"
#include "core/image/map_filter.h"
#include "core/lights/cuts.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/rng.h"
#include "core/render/brdf.h"
#include "core/sky.h"

namespace envlight {
namespace {

// The lobe's albedo with F0 = F90 = 1 (A + B) and with F0 = 0, F90 = 1 (B) by quadrature of
// brdf.h's brdfCos over the hemisphere (theta, phi midpoint grid, fine near the mirror
// direction by brute resolution): an independent evaluation of the LUT's integrals.
void quadrature(double nv, double rough, double& a, double& b) {
    const glm::dvec3 n(0, 0, 1), v(std::sqrt(1 - nv * nv), 0, nv);
    ShadingParams one{}, fres{};
    one.alpha = fres.alpha = std::max(rough * rough, kMinAlpha);
    one.f0 = glm::dvec3(1.0);
    one.f90 = 1.0;
    fres.f0 = glm::dvec3(0.0);
    fres.f90 = 1.0;
    ShadingTerms spec;
    spec.diffuse = false;
    const int nt = 800, np = 1600;
    double s1 = 0, sb = 0;
    for (int i = 0; i < nt; ++i) {
        const double t0 = 0.5 * kPi * i / nt, t1 = 0.5 * kPi * (i + 1) / nt, th = 0.5 * (t0 + t1);
        const double dOmega = (std::cos(t0) - std::cos(t1)) * kTwoPi / np;
        for (int j = 0; j < np; ++j) {
            const double ph = kTwoPi * (j + 0.5) / np;
            const glm::dvec3 l(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
            s1 += brdfCos(one, n, v, l, spec).x * dOmega;
            sb += brdfCos(fres, n, v, l, spec).x * dOmega;
        }
    }
    a = s1 - sb;
    b = sb;
}

TEST(SplitSum, brdfLutAgreesWithQuadratureOfTheBrdfWithinItsStandardError) {
    const BrdfLut lut = computeBrdfLut(8, 1024);
    ASSERT_EQ(lut.ab.size(), 8u * 8u * 2u);
    // Rough and medium lobes (the quadrature grid resolves them; a mirror needs no LUT test:
    // A + B -> F at the mirror direction). Tolerance: 4 standard errors of the (stratified,
    // so conservatively estimated) sample mean plus 2e-3 for the quadrature.
    for (int j : {2, 4, 7})
        for (int i : {0, 3, 7}) {
            const double nv = (i + 0.5) / 8, rough = (j + 0.5) / 8;
            double a, b;
            quadrature(nv, rough, a, b);
            const size_t k = 2 * (size_t(j) * 8 + size_t(i));
            EXPECT_NEAR(lut.ab[k], a, 4 * lut.se[k] + 2e-3) << "n.v " << nv << " roughness " << rough;
            EXPECT_NEAR(lut.ab[k + 1], b, 4 * lut.se[k + 1] + 2e-3) << "n.v " << nv << " roughness " << rough;
            EXPECT_LE(lut.ab[k] + lut.ab[k + 1], 1.0 + 1e-3);  // energy: at most all of it
        }
}

EnvMap smoothMap(int w, int h) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(m.pixelCount() * 3);
    const glm::dvec3 sun = glm::normalize(glm::dvec3(0.3, 0.8, -0.5));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = directionFromThetaPhi(pixelTheta(y, h), pixelPhi(x, w));
            const double lobe = std::exp(4.0 * (glm::dot(d, sun) - 1.0));
            float* p = m.pixel(x, y);
            p[0] = float(0.2 + 3.0 * lobe + 0.1 * d.x);
            p[1] = float(0.3 + 2.0 * lobe + 0.2 * d.y * d.y);
            p[2] = float(0.5 + 1.0 * lobe);
        }
    return m;
}

// Levels [first, levels) of pm at the given texels (as fractions of the level's size, plus an
// offset) against prefilteredRadianceBruteForce of ref, each channel within bound (relative).
struct Texel {
    double fx, fy;
    int dx, dy;
};
void expectLevelsMatchBruteForce(const PrefilteredMap& pm, const EnvMap& ref, int first, const std::vector<Texel>& texels,
                                 double bound) {
    const int levels = int(pm.levels.size());
    for (int k = first; k < levels; ++k) {
        const EnvMap& lv = pm.levels[size_t(k)];
        for (const Texel& t : texels) {
            const int x = int(t.fx * lv.width) + t.dx, y = int(t.fy * lv.height) + t.dy;
            const glm::dvec3 r = directionFromThetaPhi(pixelTheta(y, lv.height), pixelPhi(x, lv.width));
            const glm::dvec3 want = prefilteredRadianceBruteForce(ref, r, double(k) / (levels - 1));
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(lv.pixel(x, y)[c], want[c], bound * want[c]) << "level " << k << " texel " << x << "," << y;
            }
        }
    }
}

TEST(SplitSum, prefilteredLevelsAgreeWithBruteForceIntegrationOfTheMap) {
    const EnvMap map = smoothMap(128, 64);
    const PrefilteredMap pm = prefilterEnvironment(map, 128, 6, 256);
    ASSERT_EQ(pm.levels.size(), 6u);
    EXPECT_EQ(pm.levels[0].width, 128);
    EXPECT_EQ(pm.levels[5].width, 8);
    // Level 0 is the map itself.
    EXPECT_EQ(pm.levels[0].rgb, map.rgb);
    // Levels 2..5 (roughness 0.4..1) at a few texels: 256 Hammersley samples with filtered
    // lookups against the exact weighted sum over every pixel. The map varies on the scale of
    // its 0.5-rad lobe, so the lookups' blur and the sampling error stay small; the
    // bound, 1 %, fails on any change that doubles it.
    expectLevelsMatchBruteForce(pm, map, 2, {{0, 0, 1, 1}, {1.0 / 3, 0.5, 0, 0}, {1, 1, -1, -2}}, 0.01);
    // A constant map stays constant at every level (the normalised weights sum to 1).
    EnvMap flat = map;
    std::fill(flat.rgb.begin(), flat.rgb.end(), 2.5f);
    const PrefilteredMap pf = prefilterEnvironment(flat, 64, 4, 16);
    for (const EnvMap& lv : pf.levels)
        for (float v : lv.rgb) ASSERT_NEAR(v, 2.5f, 1e-5f);
    EXPECT_THROW(prefilterEnvironment(smoothMap(8, 4)), std::invalid_argument);
}

}  // namespace
}  // namespace envlight

namespace envlight {
namespace {

double lowIntegral(const EnvMap& m, double T) {  // sum of Y(L_lo) dOmega, straight from the definition
    double s = 0;
    for (int y = 0; y < m.height; ++y) {
        const double dOmega = pixelSolidAngleExact(y, m.width, m.height);
        for (int x = 0; x < m.width; ++x) {
            const float* p = m.pixel(x, y);
            s += std::min(luminance(p[0], p[1], p[2]), T) * dOmega;
        }
    }
    return s;
}

// L_lo keeps every pixel at or below T unchanged and takes the rest down to luminance T with its
// colour; resampled (8192 x 4096 to 1024 x 512, whole rows per output row) it keeps the
// integral: each output pixel is the solid-angle-weighted mean of the pixels it covers, whose
// solid angles add up to its own. Tolerances: float storage (1e-6 relative per pixel, summed).
TEST(SplitSum, smoothPartClipsAtTheThresholdKeepsColourAndPreservesTheIntegralWhenResampled) {
    const EnvMap sky = makeDefaultSky(1024, 512);
    const double T = concentratedThreshold(sky);
    EXPECT_GT(T, 10.0);        // above the sky's gradients (at most ~3 here)
    EXPECT_LT(T, 5.0e4 / 10);  // far below the sun
    const EnvMap lo = smoothPart(sky, T, 1024);
    ASSERT_EQ(lo.width, 1024);
    ASSERT_EQ(lo.height, 512);
    int clipped = 0;
    for (size_t k = 0; k < sky.pixelCount(); ++k) {
        const float* p = &sky.rgb[3 * k];
        const float* q = &lo.rgb[3 * k];
        const double Y = luminance(p[0], p[1], p[2]);
        if (Y <= T) {
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(q[c], p[c], 1e-6 * p[c]);
        } else {
            ++clipped;
            ASSERT_NEAR(luminance(q[0], q[1], q[2]), T, 1e-5 * T);
            ASSERT_NEAR(q[0] / q[1], p[0] / p[1], 1e-5);
        }
    }
    EXPECT_GT(clipped, 0);                  // the sun
    EXPECT_LT(clipped, int(sky.pixelCount() / 1000));  // and nothing else

    const EnvMap big = makeDefaultSky(8192, 4096);
    const double Tb = concentratedThreshold(big);
    EXPECT_NEAR(Tb, T, 1e-2 * T);  // the sun's energy is nearly resolution-independent (sky.h)
    const EnvMap small = smoothPart(big, Tb, 1024);
    ASSERT_EQ(small.width, 1024);
    ASSERT_EQ(small.height, 512);
    const double want = lowIntegral(big, Tb), got = lowIntegral(small, INFINITY);
    EXPECT_NEAR(got, want, 1e-5 * want);
}

// h_i against a direct sum over each region's pixels, and the property that makes the split
// exact: the regions tile the map, so sum_i h_i E_i (E_i the region's energy) is L_hi's integral.
TEST(SplitSum, concentratedFractionsAreEachRegionsShareOfTheHighPartAndAddUpToIt) {
    const EnvMap sky = makeDefaultSky(512, 256);
    const double T = concentratedThreshold(sky);
    const SummedAreaTable sat = buildSatFast(sky);
    PartitionOptions o;
    o.method = Method::Variance;
    o.count = 16;
    const std::vector<Light> lights = computeLights(sat, partitionMap(sat, o).leaves);
    bool consistent = false;
    const std::vector<float> h = concentratedFractions(sky, T, lights, consistent);
    ASSERT_TRUE(consistent);
    ASSERT_EQ(h.size(), lights.size());
    double hiAll = 0, hiLights = 0;
    int withSun = 0;
    for (size_t i = 0; i < lights.size(); ++i) {
        const Box& b = lights[i].region;
        double hi = 0, all = 0;
        for (int y = b.y0; y < b.y1; ++y)
            for (int x = b.x0; x < b.x1; ++x) {
                const float* p = sky.pixel(x, y);
                const double Y = luminance(p[0], p[1], p[2]), dOmega = pixelSolidAngleExact(y, sky.width, sky.height);
                hi += std::max(0.0, Y - T) * dOmega;
                all += Y * dOmega;
            }
        EXPECT_NEAR(h[i], hi / all, 1e-6) << "light " << i;
        hiLights += h[i] * all;
        if (h[i] > 0) ++withSun;
    }
    for (int y = 0; y < sky.height; ++y)
        for (int x = 0; x < sky.width; ++x) {
            const float* p = sky.pixel(x, y);
            hiAll += std::max(0.0, luminance(p[0], p[1], p[2]) - T) * pixelSolidAngleExact(y, sky.width, sky.height);
        }
    EXPECT_NEAR(hiLights, hiAll, 1e-5 * hiAll);
    EXPECT_GE(withSun, 1);
    EXPECT_LE(withSun, 4);  // the sun's region and at most a few neighbours
    // The concentrated part's own radius: the sun's disk (sky.h: 0.02 rad), within a pixel
    // (0.012 rad here) and the offset of the light's direction from the sun's centre.
    std::vector<float> radius;
    ConcentratedPixels(sky, T).fractions(sky, lights, consistent, &radius);
    for (size_t i = 0; i < lights.size(); ++i) {
        if (h[i] >= 0.5f) {
            EXPECT_NEAR(radius[i], 0.02, 0.012) << "light " << i;
        }
        if (h[i] == 0.0f) {
            EXPECT_EQ(radius[i], 0.0f);
        }
    }
    // A light whose region is not in the map: inconsistent, share 1.
    std::vector<Light> bad = lights;
    bad[0].region = Box{0, 0, sky.width + 1, 4};
    const std::vector<float> hb = concentratedFractions(sky, T, bad, consistent);
    EXPECT_FALSE(consistent);
    EXPECT_EQ(hb[0], 1.0f);
}

// The renderer's chain for an 8192 x 4096 map: L_lo resampled to 1024 wide, then prefiltered
// with the renderer's samples (32 at level 1, twice as many per level up), against brute force
// over a 2048-wide L_lo (whose integral the test above ties to the full map) at the rough
// levels, where 2048 columns resolve the lobe many times over. The clipped sun stays in L_lo as
// a small disk of luminance T, the hardest case for the sampled levels: bound 3.5 % (split_sum.h's
// claim).
TEST(SplitSum, prefilteredChainOfAnEightKMapAgreesWithBruteForce) {
    const EnvMap big = makeDefaultSky(8192, 4096);
    const double T = concentratedThreshold(big);
    const PrefilteredMap pm = prefilterEnvironment(smoothPart(big, T, 1024), 1024, 6, 32);
    ASSERT_EQ(pm.levels.size(), 6u);
    EXPECT_EQ(pm.levels[0].width, 1024);
    const EnvMap ref = smoothPart(big, T, 2048);
    expectLevelsMatchBruteForce(pm, ref, 3, {{0.25, 1.0 / 3, 0, 0}, {0.5, 0.5, 3, -2}}, 0.035);
}

// fractions' lobes: a light's L_hi as the uniform ellipse with its pixels' mean and covariance.
// A black map but for a bright ellipse of semi-axes 0.06 and 0.02 rad (its major axis turned
// 30 degrees from the tangent basis) around c, seen from a light 0.01 rad off c: the centre must
// be c within 1e-3 rad, the semi-axes their lengths within 4 % and 12 % (the minor axis spans
// about 7 pixels of 0.006 rad), the major axis along the ellipse's within 0.03 rad; a disc of
// radius 0.04 gives two axes of 0.04 within 6 %.
// A black 1024 x 512 map but for a uniform elliptic sun of luminance 1000 about c: semi-axes A
// along `major` and B along `minor` (unit, tangent at c), in the gnomonic plane at c.
EnvMap ellipseSunMap(const glm::dvec3& c, const glm::dvec3& major, const glm::dvec3& minor, double A, double B) {
    EnvMap map;
    map.width = 1024;
    map.height = 512;
    map.rgb.assign(map.pixelCount() * 3, 0.0f);
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            const glm::dvec3 d = directionFromThetaPhi(pixelTheta(y, map.height), pixelPhi(x, map.width));
            const double cz = glm::dot(d, c);
            if (cz <= 0) continue;
            const double u = glm::dot(d, major) / cz, v = glm::dot(d, minor) / cz;
            if ((u / A) * (u / A) + (v / B) * (v / B) <= 1.0)
                for (int k = 0; k < 3; ++k) map.pixel(x, y)[k] = 1000.0f;
        }
    return map;
}

// hiCells: 24 cells of equal weight, so the mean of their centroids is the points' weighted mean
// (shade.frag weights every point alike); a point straddling cuts is shared, so one point alone
// fills every cell; nothing in, nothing out. Random weighted clouds, and two points of unequal weight.
TEST(SplitSum, hiCellsHaveEqualWeightSoTheirMeanIsThePointsWeightedMean) {
    EXPECT_TRUE(hiCells({}).empty());
    const std::vector<glm::dvec2> one = hiCells({{0.25, -0.5, 2.0}});
    ASSERT_EQ(one.size(), size_t(kHiPoints));
    for (const glm::dvec2& c : one) EXPECT_EQ(c, glm::dvec2(0.25, -0.5));
    Pcg32 rng(11, 0);
    for (int n : {2, 5, 24, 1000, 100000}) {
        std::vector<WeightedPoint> pts;
        glm::dvec2 mean(0.0);
        double total = 0;
        for (int k = 0; k < n; ++k) {
            const WeightedPoint p{rng.uniform() * 2 - 1, rng.uniform() * 0.1, n == 2 ? 1.0 + 2.0 * k : rng.uniform() + 1e-3};
            pts.push_back(p);
            mean += p.w * glm::dvec2(p.x, p.y), total += p.w;
        }
        mean /= total;
        const std::vector<glm::dvec2> cells = hiCells(pts);
        ASSERT_EQ(cells.size(), size_t(kHiPoints));
        glm::dvec2 m(0.0);
        for (const glm::dvec2& c : cells) m += c / double(kHiPoints);
        EXPECT_NEAR(m.x, mean.x, 1e-9) << n;
        EXPECT_NEAR(m.y, mean.y, 1e-9) << n;
    }
}

// hiQuadrature's points keep the input's weighted mean and its variance along each principal
// axis (the stretch), so the total variance exactly; the covariance's cross term in that frame,
// 0 for the input, stays small for the cells (here within 0.1 % of the variance): on a random
// anisotropic, rotated cloud, and on one made of two far clumps (two pieces of a sun in one
// map). 24 equal points give themselves back.
TEST(SplitSum, hiQuadratureKeepsTheMeanAndCovarianceOfItsInput) {
    EXPECT_TRUE(hiQuadrature({}).points.empty());
    Pcg32 rng(5, 0);
    for (int cloud = 0; cloud < 2; ++cloud) {
        std::vector<WeightedPoint> pts;
        for (int k = 0; k < 5000; ++k) {
            double x = (rng.uniform() * 2 - 1) * 0.03, y = (rng.uniform() * 2 - 1) * 0.01;
            if (cloud == 1) x = (k % 2 ? 0.02 : -0.02) + x * 0.1;
            const double c = std::cos(0.7), s = std::sin(0.7);
            pts.push_back({c * x - s * y + 0.1, s * x + c * y - 0.2, rng.uniform() + 0.1});
        }
        double w = 0, mx = 0, my = 0;
        for (const WeightedPoint& p : pts) w += p.w, mx += p.w * p.x, my += p.w * p.y;
        mx /= w, my /= w;
        double cxx = 0, cxy = 0, cyy = 0;
        for (const WeightedPoint& p : pts)
            cxx += p.w * (p.x - mx) * (p.x - mx) / w, cxy += p.w * (p.x - mx) * (p.y - my) / w, cyy += p.w * (p.y - my) * (p.y - my) / w;
        const PlaneQuadrature q = hiQuadrature(pts);
        ASSERT_EQ(q.points.size(), size_t(kHiPoints));
        double qx = 0, qy = 0, qxx = 0, qxy = 0, qyy = 0;
        for (const glm::dvec2& p : q.points) qx += p.x / kHiPoints, qy += p.y / kHiPoints;
        for (const glm::dvec2& p : q.points)
            qxx += (p.x - qx) * (p.x - qx) / kHiPoints, qxy += (p.x - qx) * (p.y - qy) / kHiPoints, qyy += (p.y - qy) * (p.y - qy) / kHiPoints;
        const double scale = cxx + cyy;
        EXPECT_NEAR(qx, mx, 1e-9) << cloud;
        EXPECT_NEAR(qy, my, 1e-9) << cloud;
        EXPECT_NEAR(qxx + qyy, cxx + cyy, 1e-9 * scale) << cloud;
        EXPECT_NEAR(qxx, cxx, 2e-3 * scale) << cloud;
        EXPECT_NEAR(qxy, cxy, 2e-3 * scale) << cloud;
        EXPECT_NEAR(qyy, cyy, 2e-3 * scale) << cloud;
        EXPECT_NEAR(q.majorVariance, 0.5 * (cxx + cyy) + std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy), 1e-12);
        // The same points again, equal weight: the rule gives them back.
        std::vector<WeightedPoint> again;
        for (const glm::dvec2& p : q.points) again.push_back({p.x, p.y, 1.0});
        std::vector<glm::dvec2> a = hiQuadrature(again).points, b = q.points;
        auto less = [](const glm::dvec2& u, const glm::dvec2& v) { return u.x < v.x || (u.x == v.x && u.y < v.y); };
        std::sort(a.begin(), a.end(), less);
        std::sort(b.begin(), b.end(), less);
        ASSERT_EQ(a.size(), b.size());
        for (size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(glm::length(a[k] - b[k]), 0.0, 1e-9 * std::sqrt(scale)) << cloud << " " << k;
    }
}

// A light holding more than 65536 L_hi pixels (a bright polar cap of 40 rows at 2048 x 1024:
// 81920 of them) has them binned before the cells: its points stay unit and at the cap's
// centroid, the pole.
TEST(SplitSum, highPointsOfALightWithManyPixelsStayUnitAtTheirCentroid) {
    EnvMap cap;
    cap.width = 2048;
    cap.height = 1024;
    cap.rgb.assign(cap.pixelCount() * 3, 0.01f);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < cap.width; ++x)
            for (int k = 0; k < 3; ++k) cap.pixel(x, y)[k] = 100.0f;
    Light top;
    top.direction = glm::dvec3(0, 1, 0);
    top.region = Box{0, 0, cap.width, cap.height / 2};
    bool consistent = false;
    std::vector<HiLobe> lobes;
    ConcentratedPixels(cap, concentratedThreshold(cap)).fractions(cap, {top}, consistent, nullptr, &lobes);
    ASSERT_TRUE(consistent);
    glm::dvec3 sum(0.0);
    for (const glm::vec3& p : lobes[0].points) {
        EXPECT_NEAR(glm::length(glm::dvec3(p)), 1.0, 1e-6);
        sum += glm::dvec3(p);
    }
    EXPECT_GT(glm::normalize(sum).y, std::cos(0.01));
}

// The L_hi of a uniform elliptic sun (0.06 x 0.02 rad, turned by 30 degrees; and a disc of 0.04
// rad), the light's direction 0.01 rad off its centre: the extent is the major semi-axis; the
// points are unit, inside the ellipse (one pixel's margin), their mean its centre, and their
// spread the pixels' along both axes (the stretch; within 0.5 %, where the centroids alone fall
// 2-4 % short) and little across, so the rule integrates quadratics (shade.frag discGgx).
TEST(SplitSum, highLobesHaveTheExtentAndPointsOfTheHighPixelsMeanAndCovariance) {
    const glm::dvec3 c = glm::normalize(glm::dvec3(0.3, 0.5, 0.8));
    glm::dvec3 t1, t2;
    orthonormalBasis(c, t1, t2);
    const double turn = kPi / 6, pixel = 2 * kPi / 1024;
    const glm::dvec3 major = std::cos(turn) * t1 + std::sin(turn) * t2, minor = -std::sin(turn) * t1 + std::cos(turn) * t2;
    for (const auto& [A, B] : {std::pair{0.06, 0.02}, std::pair{0.04, 0.04}}) {
        const EnvMap map = ellipseSunMap(c, major, minor, A, B);
        Light L;
        L.direction = glm::normalize(c + 0.01 * t2);
        L.region = Box{0, 0, map.width, map.height};
        bool consistent = false;
        std::vector<HiLobe> lobes;
        const std::vector<float> h = ConcentratedPixels(map, concentratedThreshold(map)).fractions(map, {L}, consistent, nullptr, &lobes);
        ASSERT_TRUE(consistent);
        ASSERT_GT(h[0], 0.99f);
        glm::dvec2 mean(0.0);
        double suu = 0, svv = 0, suv = 0;
        for (const glm::vec3& pf : lobes[0].points) {
            const glm::dvec3 p(pf);
            EXPECT_NEAR(glm::length(p), 1.0, 1e-6);
            const double cz = glm::dot(p, c), u = glm::dot(p, major) / cz, v = glm::dot(p, minor) / cz;
            EXPECT_LE((u / (A + pixel)) * (u / (A + pixel)) + (v / (B + pixel)) * (v / (B + pixel)), 1.0);
            mean += glm::dvec2(u, v) / double(kHiPoints);
            suu += u * u / kHiPoints, svv += v * v / kHiPoints, suv += u * v / kHiPoints;
        }
        suu -= mean.x * mean.x, svv -= mean.y * mean.y, suv -= mean.x * mean.y;
        const double correlation = suv / std::sqrt(suu * svv);
        // The pixels' own spread, weighted as L_hi (Y - T) dOmega, in the same coordinates.
        const double T = concentratedThreshold(map);
        double pw = 0, pu = 0, pv = 0, puu = 0, pvv = 0;
        for (int y = 0; y < map.height; ++y)
            for (int x = 0; x < map.width; ++x) {
                const float* q = map.pixel(x, y);
                const double Y = luminance(q[0], q[1], q[2]);
                if (!(Y > T)) continue;
                const glm::dvec3 d = directionFromThetaPhi(pixelTheta(y, map.height), pixelPhi(x, map.width));
                const double w = (Y - T) * pixelSolidAngleExact(y, map.width, map.height), cz = glm::dot(d, c);
                const double u = glm::dot(d, major) / cz, v = glm::dot(d, minor) / cz;
                pw += w, pu += w * u, pv += w * v, puu += w * u * u, pvv += w * v * v;
            }
        const double sdU = std::sqrt(puu / pw - (pu / pw) * (pu / pw)), sdV = std::sqrt(pvv / pw - (pv / pw) * (pv / pw));
        SCOPED_TRACE("ellipse " + std::to_string(A) + " x " + std::to_string(B) + " rad");
        EXPECT_LT(glm::length(mean), 1e-3);
        EXPECT_NEAR(lobes[0].extent, 2 * std::max(sdU, sdV), 0.005 * lobes[0].extent);
        EXPECT_NEAR(lobes[0].extent, A, 0.06 * A);  // the pixels' ellipse is the drawn one
        // The stretch: without it the points' sd falls a few per cent short of the pixels'.
        EXPECT_NEAR(std::sqrt(suu), sdU, 0.005 * sdU);
        EXPECT_NEAR(std::sqrt(svv), sdV, 0.005 * sdV);
        if (A > B) {
            EXPECT_LT(std::abs(correlation), 0.05);  // the turned ellipse's orientation kept
        }
    }
}

}  // namespace
}  // namespace envlight
