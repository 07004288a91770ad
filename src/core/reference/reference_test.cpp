// The reference renderer against closed-form answers. Every tolerance is a multiple (5) of a
// standard deviation derived from the estimator (reference.h / env_sampler.h), never tuned.
#include "core/reference/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/lights/light_test_util.h"
#include "core/reference/reference_test_util.h"
#include "core/sky.h"

namespace envlight {
namespace {

using testutil::flatSphere;
using testutil::horizontalQuad;
using testutil::lambert;
using testutil::sceneOf;

constexpr ShadingTerms kDiffuseOnly{true, false};

Camera smallCamera(glm::dvec3 eye, glm::dvec3 target, int w, int h, double fov = 40) {
    return Camera{eye, target, {0, 1, 0}, fov, w, h};
}

struct PixelStats {
    int n = 0;
    double mean = 0, maxAbsDev = 0, var = 0;
};

// Over the pixels with alpha == 1 (geometry), channel 0, deviations from `expected`.
PixelStats geometryStats(const ReferenceImage& img, double expected) {
    PixelStats s;
    double sum = 0, sum2 = 0;
    for (size_t k = 0; k < img.alpha.size(); ++k) {
        if (img.alpha[k] != 1.0f) continue;
        const double x = img.rgb.rgb[3 * k];
        ++s.n;
        sum += x;
        sum2 += x * x;
        s.maxAbsDev = std::max(s.maxAbsDev, std::fabs(x - expected));
    }
    s.mean = s.n ? sum / s.n : 0;
    s.var = s.n > 1 ? (sum2 - s.n * s.mean * s.mean) / (s.n - 1) : 0;
    return s;
}

TEST(Reference, cameraRayThroughTheImageCentreIsTheViewDirectionAndEdgesSpanTheFov) {
    const Camera c = smallCamera({1, 2, 3}, {1, 2, -1}, 64, 32, 60);
    const glm::dvec3 centre = cameraRayDirection(c, 32, 16);
    EXPECT_NEAR(centre.z, -1.0, 1e-15);
    const glm::dvec3 top = cameraRayDirection(c, 32, 0), right = cameraRayDirection(c, 64, 16);
    EXPECT_NEAR(std::atan2(top.y, -top.z), kPi / 6, 1e-12);  // half the vertical fov, up
    // Horizontal: tan(half) = aspect * tan(30 deg); row 0 up, column W to the right (+X here).
    EXPECT_NEAR(right.x / -right.z, 2.0 * std::tan(kPi / 6), 1e-12);
}

// Furnace: a white Lambert sphere alone in a map of constant radiance 1 reflects radiance
// exactly its albedo rho. With the map's (uniform) importance sampling, pdf = 1/(4 pi) and a
// sample is X = (rho/pi) cos+ * 1 / pdf = 4 rho max(cos, 0), cos uniform in [-1, 1] on the
// sphere: E X = 4 rho (1/4) = rho, E X^2 = 16 rho^2 (1/2)(1/3) = 8 rho^2 / 3, so
// Var X = 5 rho^2 / 3 and a pixel of S independent samples has sd rho sqrt(5 / (3 S)).
struct Furnace {
    static constexpr double rho = 0.8;
    static constexpr int spp = 16;
    const Scene scene = sceneOf({flatSphere({0, 0, 0}, 1.0, 24, 48)}, {lambert(float(rho))});
    const EnvMap map = testutil::constantMap(16, 8, 1.0f);
    const ReferenceRenderer renderer{scene, map};
    const double sdPixel = rho * std::sqrt(5.0 / (3.0 * spp));

    ReferenceImage render(PixelSampler sampler) const {
        ReferenceOptions o;
        o.spp = spp;
        o.sampler = sampler;
        o.terms = kDiffuseOnly;
        return renderer.render(smallCamera({0, 0, 4}, {0, 0, 0}, 64, 48), o);
    }
};

TEST(Reference, furnaceWhiteLambertSphereReflectsItsAlbedoWithinFiveSigma) {
    const Furnace f;
    const double rho = f.rho, sdPixel = f.sdPixel;
    const ReferenceImage img = f.render(PixelSampler::Independent);
    const PixelStats s = geometryStats(img, rho);
    ASSERT_GT(s.n, 500);
    EXPECT_NEAR(s.mean, rho, 5.0 * sdPixel / std::sqrt(double(s.n)));
    EXPECT_LT(s.maxAbsDev, 5.0 * sdPixel);
    // The per-pixel spread is the derived one: sample variance of n normal-ish values is within
    // 5 of its standard errors sd^2 sqrt(2/(n-1)) of sd^2 (Var X is exact, so this checks the
    // estimator's second moment, not only its mean).
    EXPECT_NEAR(s.var, sdPixel * sdPixel, 5.0 * sdPixel * sdPixel * std::sqrt(2.0 / (s.n - 1)));
    // Background: the map's radiance exactly.
    for (size_t k = 0; k < img.alpha.size(); ++k)
        if (img.alpha[k] == 0.0f) {
            ASSERT_EQ(img.rgb.rgb[3 * k], 1.0f);
        }
}

// The stratified sampler estimates the same integral (mean within the independent 5-sigma
// bound, which holds since its per-pixel variance is not larger) with less spread.
TEST(Reference, furnaceStratifiedIsUnbiasedAndLessNoisyThanIndependent) {
    const Furnace f;
    const PixelStats st = geometryStats(f.render(PixelSampler::Stratified), f.rho);
    const PixelStats in = geometryStats(f.render(PixelSampler::Independent), f.rho);
    EXPECT_NEAR(st.mean, f.rho, 5.0 * f.sdPixel / std::sqrt(double(st.n)));
    EXPECT_LT(st.var, in.var);
}

Camera lookingDownAtOrigin(int w, int h) { return smallCamera({0, 3, 0.001}, {0, 0, 0}, w, h, 30); }

// Non-uniform importance: upper half of the map 1, lower half 0. An up-facing Lambert plane
// sees exactly the upper hemisphere: L = rho. All samples land above the horizon (pdf =
// 1/(2 pi) there), X = (rho/pi) cos * 2 pi = 2 rho cos with cos uniform in [0, 1]:
// Var X = 4 rho^2/3 - rho^2 = rho^2 / 3.
TEST(Reference, upperHalfMapLightsAnUpFacingPlaneToItsAlbedo) {
    const double rho = 0.5;
    const Scene scene = sceneOf({horizontalQuad(-10, 10, -10, 10, 0)}, {lambert(float(rho))});
    EnvMap map = testutil::constantMap(16, 8, 1.0f);
    for (int v = 4; v < 8; ++v)
        for (int u = 0; u < 16; ++u) map.pixel(u, v)[0] = map.pixel(u, v)[1] = map.pixel(u, v)[2] = 0.0f;
    const ReferenceRenderer r(scene, map);
    ReferenceOptions o;
    o.spp = 16;
    o.sampler = PixelSampler::Independent;
    o.terms = kDiffuseOnly;
    const PixelStats s = geometryStats(r.render(lookingDownAtOrigin(32, 32), o), rho);
    ASSERT_EQ(s.n, 32 * 32);
    const double sdPixel = rho * std::sqrt(1.0 / (3.0 * o.spp));
    EXPECT_NEAR(s.mean, rho, 5.0 * sdPixel / std::sqrt(double(s.n)));
    EXPECT_LT(s.maxAbsDev, 5.0 * sdPixel);
}

// High dynamic range: a dim sky of radiance b with a 2x1-pixel "sun" of radiance 1000 b above
// an up-facing plane. For n = +Y the cosine-weighted solid angle of the lat-long rectangle
// theta in [ta, tb] (above the horizon), phi-width dphi, is dphi (sin^2 tb - sin^2 ta) / 2, and
// the whole upper hemisphere's is pi, so
//   E = b pi + (1000 b - b) dphi (sin^2 tb - sin^2 ta) / 2,  L = rho E / pi.
// For a grey map X = (rho/pi) cos T (radiance cancels against pdf = Y/T) lies in
// [0, rho T / pi]: Var X <= (rho T / (2 pi))^2 (Popoviciu).
TEST(Reference, brightSunPatchOverAPlaneMatchesTheAnalyticIrradiance) {
    const double rho = 0.6, b = 0.1, sun = 1000 * b;
    const int W = 32, H = 16, u0 = 10, v0 = 3;
    EnvMap map = testutil::constantMap(W, H, float(b));
    for (int u = u0; u < u0 + 2; ++u) map.pixel(u, v0)[0] = map.pixel(u, v0)[1] = map.pixel(u, v0)[2] = float(sun);
    const Scene scene = sceneOf({horizontalQuad(-10, 10, -10, 10, 0)}, {lambert(float(rho))});
    const ReferenceRenderer r(scene, map);
    const double ta = kPi * v0 / H, tb = kPi * (v0 + 1) / H, dphi = 2 * kTwoPi / W;
    const double E = b * kPi + (sun - b) * dphi * (std::pow(std::sin(tb), 2) - std::pow(std::sin(ta), 2)) / 2;
    const double expected = rho * E / kPi;
    ReferenceOptions o;
    o.spp = 16;
    o.sampler = PixelSampler::Independent;
    o.terms = kDiffuseOnly;
    const PixelStats s = geometryStats(r.render(lookingDownAtOrigin(32, 32), o), expected);
    const double sdPixel = rho * r.sampler().total() / (2 * kPi) / std::sqrt(double(o.spp));
    EXPECT_NEAR(s.mean, expected, 5.0 * sdPixel / std::sqrt(double(s.n)));
    EXPECT_LT(s.maxAbsDev, 5.0 * sdPixel);
}

// Point-to-rectangle form factor (Howell's catalogue, B-3 of "A Catalog of Radiation Heat
// Transfer Configuration Factors"): from a point to a parallel rectangle of sides a, b at height
// h with one corner straight above it, with X = a/h, Y = b/h,
//   F = (1/2pi) [ X/sqrt(1+X^2) atan(Y/sqrt(1+X^2)) + Y/sqrt(1+Y^2) atan(X/sqrt(1+Y^2)) ].
// It is odd in X and in Y, so any rectangle follows by signed superposition of four corners.
double cornerFormFactor(double X, double Y) {
    return (X / std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) +
            Y / std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y))) /
           kTwoPi;
}
double rectangleFormFactor(double px, double pz, double x0, double x1, double z0, double z1, double h) {
    auto c = [&](double x, double z) { return cornerFormFactor((x - px) / h, (z - pz) / h); };
    return c(x1, z1) - c(x0, z1) - c(x1, z0) + c(x0, z0);
}

// Visibility: a table top (square, side 2, height 1) over a Lambert ground in a constant map.
// Direct lighting only, so the occluder blocks a fraction F (its form factor, the cosine-
// weighted solid angle / pi) of the sky: L = rho (1 - F). Samples are X = 4 rho cos+ V, so
// Var X <= E X^2 <= 8 rho^2 / 3 (as the furnace, V^2 <= 1).
TEST(Reference, pointUnderAnOccluderIsDarkerByTheOccludersFormFactor) {
    const double rho = 0.8;
    const Scene scene = sceneOf({horizontalQuad(-20, 20, -20, 20, 0), horizontalQuad(-1, 1, -1, 1, 1)},
                                {lambert(float(rho))});
    const EnvMap map = testutil::constantMap(16, 8, 1.0f);
    const ReferenceRenderer r(scene, map);
    ReferenceOptions o;
    o.spp = 4096;
    o.sampler = PixelSampler::Independent;
    o.terms = kDiffuseOnly;
    const double sd = rho * std::sqrt(8.0 / 3.0 / o.spp);
    const glm::dvec3 eye(0, 0.3, 6);
    for (const glm::dvec3 target : {glm::dvec3(0, 0, 0), glm::dvec3(0.5, 0, 0.8), glm::dvec3(-2.5, 0, 0)}) {
        bool hit = false;
        const glm::dvec3 d = glm::normalize(target - eye);
        const glm::dvec3 L = r.radiance(eye, d, 1, o, &hit);
        ASSERT_TRUE(hit);
        // The actual hit point (float intersection): within 1e-5 of target, far below the
        // form factor's scale; use the target.
        const double F = rectangleFormFactor(target.x, target.z, -1, 1, -1, 1, 1.0);
        EXPECT_NEAR(L.x, rho * (1 - F), 5 * sd) << target.x << "," << target.z << " F=" << F;
        if (target.x == 0) {
            EXPECT_LT(L.x, rho * (1 - 0.5 * F));  // clearly darker than the open ground
        }
    }
}

TEST(Reference, sameSeedGivesIdenticalImagesWhateverTheThreadCount) {
    const Scene scene = sceneOf({flatSphere({0, 1, 0}, 1.0, 12, 24), horizontalQuad(-5, 5, -5, 5, 0)},
                                {lambert(0.8f)});
    const EnvMap map = makeDefaultSky(64, 32);
    const ReferenceRenderer r(scene, map);
    ReferenceOptions o;
    o.spp = 4;
    o.seed = 42;
    o.threads = 1;
    const Camera cam = smallCamera({0, 2, 5}, {0, 0.8, 0}, 40, 30);
    const ReferenceImage a = r.render(cam, o);
    o.threads = 2;
    const ReferenceImage b = r.render(cam, o);
    EXPECT_EQ(a.rgb.rgb, b.rgb.rgb);
    EXPECT_EQ(a.alpha, b.alpha);
    o.seed = 43;
    const ReferenceImage c = r.render(cam, o);
    EXPECT_NE(a.rgb.rgb, c.rgb.rgb);
}

// Squared error summed over channels, per pixel, against `ref`.
std::vector<double> pixelSquaredErrors(const ReferenceImage& img, const ReferenceImage& ref) {
    std::vector<double> q(img.alpha.size(), 0.0);
    for (size_t k = 0; k < q.size(); ++k)
        for (int c = 0; c < 3; ++c) {
            const double d = double(img.rgb.rgb[3 * k + size_t(c)]) - ref.rgb.rgb[3 * k + size_t(c)];
            q[k] += d * d;
        }
    return q;
}

// Convergence: with independent samples each pixel's estimate has variance sigma_p^2 / S, so
// the expected squared error against a reference of R samples (independent seed) is
//   E sum_p (t - r)^2 = sum_p sigma_p^2 (1/S + 1/R),
// and the ratio of RMS errors at S = 16 and 256 is sqrt((1/16 + 1/R) / (1/256 + 1/R)): 4 for
// R -> inf, 3.79 for R = 2048. Band: each summed squared error is a mean of per-pixel terms q_p
// with standard error sd(q)/sqrt(P) (measured); the delta method gives
// sd(ln ratio) = (1/2) sqrt(se_a^2/a^2 + se_b^2/b^2) (independence ignored: the shared reference
// correlates a and b positively, which only narrows the true spread), and the test allows 5 of it.
TEST(Reference, errorFallsAsOneOverSqrtSppAgainstAHighSppReference) {
    const Scene scene = sceneOf({flatSphere({0, 1, 0}, 1.0, 12, 24), horizontalQuad(-5, 5, -5, 5, 0)},
                                {lambert(0.8f)});
    const EnvMap map = makeDefaultSky(64, 32);
    const ReferenceRenderer r(scene, map);
    const Camera cam = smallCamera({0, 2, 5}, {0, 0.8, 0}, 48, 36);
    ReferenceOptions o;
    o.sampler = PixelSampler::Independent;
    o.terms = kDiffuseOnly;
    const int R = 2048;
    o.spp = R;
    o.seed = 1;
    const ReferenceImage ref = r.render(cam, o);
    auto meanAndSe = [](const std::vector<double>& q, double& mean, double& se) {
        mean = std::accumulate(q.begin(), q.end(), 0.0) / double(q.size());
        double v = 0;
        for (double x : q) v += (x - mean) * (x - mean);
        se = std::sqrt(v / double(q.size() - 1) / double(q.size()));
    };
    double a, sea, b, seb;
    o.seed = 2, o.spp = 16;
    meanAndSe(pixelSquaredErrors(r.render(cam, o), ref), a, sea);
    o.seed = 3, o.spp = 256;
    meanAndSe(pixelSquaredErrors(r.render(cam, o), ref), b, seb);
    const double expected = std::sqrt((1.0 / 16 + 1.0 / R) / (1.0 / 256 + 1.0 / R));
    const double measured = std::sqrt(a / b);
    const double sdLog = 0.5 * std::sqrt(sea * sea / (a * a) + seb * seb / (b * b));
    EXPECT_NEAR(std::log(measured), std::log(expected), 5 * sdLog);
}

// MIS (reference.h) against light sampling alone on a glossy scene in the sky map: both are
// unbiased, so the per-pixel differences average to 0 within 5 of their measured standard
// errors; and MIS's diffuse furnace still gives the albedo (band from the measured spread).
TEST(Reference, misAndLightSamplingAgreeAndMisFurnaceGivesTheAlbedo) {
    Material gold;
    gold.baseColor = glm::vec3(1.0f, 0.8f, 0.4f);
    gold.metallic = 1.0f;
    gold.roughness = 0.3f;
    const Scene scene = sceneOf({flatSphere({0, 1, 0}, 1.0, 16, 32), horizontalQuad(-5, 5, -5, 5, 0)}, {gold});
    const EnvMap map = makeDefaultSky(64, 32);
    const ReferenceRenderer r(scene, map);
    const Camera cam = smallCamera({0, 2, 5}, {0, 0.8, 0}, 40, 30);
    ReferenceOptions o;
    o.spp = 64;
    o.sampler = PixelSampler::Independent;
    const ReferenceImage light = r.render(cam, o);
    o.estimator = Estimator::Mis;
    o.seed = 9;
    const ReferenceImage mis = r.render(cam, o);
    double s1 = 0, s2 = 0;
    int n = 0;
    for (size_t k = 0; k < light.alpha.size(); ++k) {
        if (light.alpha[k] != 1.0f) continue;
        const double d = double(mis.rgb.rgb[3 * k + 1]) - light.rgb.rgb[3 * k + 1];
        s1 += d, s2 += d * d, ++n;
    }
    const double mean = s1 / n, se = std::sqrt((s2 / n - mean * mean) / (n - 1));
    EXPECT_NEAR(mean, 0.0, 5 * se);

    const Scene white = sceneOf({flatSphere({0, 0, 0}, 1.0, 24, 48)}, {lambert(0.8f)});
    const EnvMap constant = testutil::constantMap(16, 8, 1.0f);
    const ReferenceRenderer rw(white, constant);
    o.spp = 16;
    o.terms = kDiffuseOnly;
    const PixelStats st = geometryStats(rw.render(smallCamera({0, 0, 4}, {0, 0, 0}, 64, 48), o), 0.8);
    EXPECT_NEAR(st.mean, 0.8, 5 * std::sqrt(st.var / st.n));
}

// A pure Lambert material (Material::specular = 0) is honoured by the reference itself, with
// both terms on: in the furnace it reflects exactly its albedo (the derived 5-sigma band of the
// furnace test above, light sampling; and the measured one with MIS), and each estimator's image
// is bit-identical to the one with the specular term switched off, since the lobe is neither
// evaluated nor sampled. The same material with the usual F0 = 0.04 coat reflects visibly more
// (its specular albedo, several per cent): the bias a diffuse-only comparison would see.
TEST(Reference, furnacePureLambertMaterialReflectsExactlyItsAlbedoWithBothTermsOn) {
    const double rho = 0.8;
    const EnvMap map = testutil::constantMap(16, 8, 1.0f);
    const Camera cam = smallCamera({0, 0, 4}, {0, 0, 0}, 64, 48);
    const Scene lambertScene = sceneOf({flatSphere({0, 0, 0}, 1.0, 24, 48)}, {lambert(float(rho))});
    Material coated = lambert(float(rho));
    coated.specular = 1.0f;
    const Scene coatedScene = sceneOf({flatSphere({0, 0, 0}, 1.0, 24, 48)}, {coated});
    const ReferenceRenderer r(lambertScene, map), rc(coatedScene, map);
    for (const Estimator e : {Estimator::Light, Estimator::Mis}) {
        ReferenceOptions o;
        o.spp = 16;
        o.sampler = PixelSampler::Independent;
        o.estimator = e;
        const ReferenceImage both = r.render(cam, o);
        o.terms = kDiffuseOnly;
        const ReferenceImage diffuseOnly = r.render(cam, o);
        EXPECT_EQ(both.rgb.rgb, diffuseOnly.rgb.rgb) << "estimator " << int(e);
        const PixelStats s = geometryStats(both, rho);
        ASSERT_GT(s.n, 500);
        const double se = e == Estimator::Light ? rho * std::sqrt(5.0 / (3.0 * o.spp)) / std::sqrt(double(s.n))
                                                : std::sqrt(s.var / s.n);
        EXPECT_NEAR(s.mean, rho, 5.0 * se) << "estimator " << int(e);
        o.terms = {};
        const PixelStats c = geometryStats(rc.render(cam, o), rho);
        EXPECT_GT(c.mean, rho * 1.02) << "the coat's specular albedo";
    }
}

// PixelFilter::Box over the edge x = 0 of a plane, seen straight down through the middle of the
// centre column (odd width): the S sub-pixel points have S equally spaced x coordinates, so the
// hits are within one of S / 2 (alpha within 1/S of 1/2). In a constant map of radiance 1 a hit
// sample is X = 4 rho max(cos, 0) (the furnace above: mean rho, variance 5 rho^2 / 3) and a miss
// is exactly 1, so given the hits h, L = (sum X + S - h) / S has mean (h rho + S - h) / S and
// sd sqrt(h 5/3) rho / S; fully covered pixels average rho.
TEST(Reference, boxFilterAveragesOverThePixelAreaWithoutBias) {
    const double rho = 0.5;
    const Scene scene = sceneOf({horizontalQuad(0, 10, -10, 10, 0)}, {lambert(float(rho))});
    const EnvMap map = testutil::constantMap(16, 8, 1.0f);
    const ReferenceRenderer r(scene, map);
    ReferenceOptions o;
    o.spp = 16;
    o.terms = kDiffuseOnly;
    o.filter = PixelFilter::Box;
    const Camera cam{{0, 3, 0}, {0, 0, 0}, {0, 0, -1}, 30, 33, 8};
    const ReferenceImage img = r.render(cam, o);
    const double sdX = rho * std::sqrt(5.0 / 3.0);
    double sum = 0;
    int n = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t k = size_t(y) * size_t(cam.width) + size_t(x);
            const double L = img.rgb.rgb[3 * k], h = img.alpha[k] * o.spp;
            if (x < 16) {
                EXPECT_EQ(img.alpha[k], 0.0f);
                EXPECT_EQ(L, 1.0);
            } else if (x == 16) {
                EXPECT_NEAR(img.alpha[k], 0.5, 1.0 / o.spp);
                EXPECT_NEAR(L, (h * rho + o.spp - h) / o.spp, 5 * std::sqrt(h) * sdX / o.spp);
            } else {
                EXPECT_EQ(img.alpha[k], 1.0f);
                sum += L, ++n;
            }
        }
    EXPECT_NEAR(sum / n, rho, 5 * sdX / std::sqrt(double(o.spp) * n));
}

TEST(Reference, rejectsZeroSpp) {
    const Scene scene = sceneOf({horizontalQuad(-1, 1, -1, 1, 0)}, {lambert(0.5f)});
    const EnvMap map = testutil::constantMap(8, 4, 1.0f);
    const ReferenceRenderer r(scene, map);
    ReferenceOptions o;
    o.spp = 0;
    EXPECT_THROW(r.render(lookingDownAtOrigin(4, 4), o), std::logic_error);
}

}  // namespace
}  // namespace envlight
