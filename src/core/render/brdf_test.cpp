#include "core/render/brdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace envlight {
namespace {

// Midpoint quadrature over the hemisphere around +Y in (cos theta, phi), dOmega = dcos dphi.
template <class F>
double hemisphereIntegral(F&& f, int n = 400) {
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double c = (i + 0.5) / n;
        const double s = std::sqrt(1 - c * c);
        for (int j = 0; j < 2 * n; ++j) {
            const double ph = kTwoPi * (j + 0.5) / (2 * n);
            sum += f(glm::dvec3(s * std::cos(ph), c, s * std::sin(ph)));
        }
    }
    return sum * (1.0 / n) * (kTwoPi / (2 * n));
}

ShadingParams paramsOf(glm::vec3 baseColor, float roughness, float metallic) {
    Material m;
    m.baseColor = baseColor;
    m.roughness = roughness;
    m.metallic = metallic;
    return shadingParams(m);
}

TEST(Brdf, ggxDistributionIsNormalisedOverProjectedMicrofacetArea) {
    // integral of D(h) (n.h) dh = 1 for every alpha (the definition of a microfacet NDF).
    // Quadrature error: D is smooth for alpha >= 0.3 at this resolution (checked at 1e-3).
    for (double alpha : {0.3, 0.6, 1.0}) {
        const double I = hemisphereIntegral([&](const glm::dvec3& h) { return ggxD(h.y, alpha) * h.y; });
        EXPECT_NEAR(I, 1.0, 1e-3) << alpha;
    }
}

TEST(Brdf, lambertTermAloneIntegratesToTheAlbedo) {
    Material m;
    m.baseColor = glm::vec3(0.7f);
    const ShadingParams p = shadingParams(m);
    const glm::dvec3 n(0, 1, 0), v = glm::normalize(glm::dvec3(0.3, 1, 0.2));
    const double I =
        hemisphereIntegral([&](const glm::dvec3& l) { return brdfCos(p, n, v, l, {true, false}).x; });
    EXPECT_NEAR(I, 0.7, 1e-5);
}

TEST(Brdf, isReciprocalAndZeroBelowTheHorizon) {
    const ShadingParams p = paramsOf(glm::vec3(0.9f, 0.5f, 0.2f), 0.4f, 0.5f);
    const glm::dvec3 n(0, 1, 0);
    const glm::dvec3 a = glm::normalize(glm::dvec3(0.4, 0.8, -0.1)), b = glm::normalize(glm::dvec3(-0.6, 0.5, 0.3));
    // f(a, b) = f(b, a): compare f cos / cos.
    const glm::dvec3 fab = brdfCos(p, n, b, a) / a.y, fba = brdfCos(p, n, a, b) / b.y;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(fab[c], fba[c], 1e-12 * fab[c]);
    EXPECT_EQ(brdfCos(p, n, a, glm::dvec3(0, -1, 0)).x, 0.0);
}

TEST(Brdf, whiteMetalReflectsAtMostAllOfAUniformEnvironment) {
    // Directional albedo of a white metal (F0 = 1): the height-correlated Smith term only loses
    // energy (no multiple scattering), so 0 < albedo <= 1, and close to 1 for smooth-ish
    // surfaces seen head-on (> 0.9 for alpha = 0.3^2: the lost energy grows with roughness).
    const ShadingParams p = paramsOf(glm::vec3(1.0f), 0.3f, 1.0f);
    const glm::dvec3 n(0, 1, 0), v(0, 1, 0);
    const double a = hemisphereIntegral([&](const glm::dvec3& l) { return brdfCos(p, n, v, l).x; }, 800);
    EXPECT_LE(a, 1.0 + 1e-3);
    EXPECT_GT(a, 0.9);
}


TEST(Brdf, sampledDirectionsWithTheirPdfEstimateTheQuadratureAlbedo) {
    // E over l ~ brdfSample of brdfCos(l) / brdfPdf(l) equals the integral of brdfCos over the
    // directions the sampler can produce (all of the upper hemisphere: the cosine lobe covers
    // it), i.e. the directional albedo. Checks that brdfPdf is the density brdfSample draws from.
    // Samples are bounded by 1/qd (diffuse: fcos / (qd cos/pi) = rho/qd... plus the lobe); the
    // 5-sigma band uses the measured standard error.
    const ShadingParams p = paramsOf(glm::vec3(0.6f, 0.5f, 0.4f), 0.5f, 0.3f);
    const glm::dvec3 n(0, 1, 0), v = glm::normalize(glm::dvec3(0.5, 0.7, 0.1));
    const double exact = hemisphereIntegral([&](const glm::dvec3& l) { return brdfCos(p, n, v, l).y; }, 800);
    std::mt19937_64 g(11);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const int N = 200000;
    double s1 = 0, s2 = 0;
    for (int i = 0; i < N; ++i) {
        const glm::dvec3 l = brdfSample(p, n, v, U(g), U(g), U(g));
        const double pdf = brdfPdf(p, n, v, l);
        const double x = pdf > 0 ? brdfCos(p, n, v, l).y / pdf : 0.0;
        s1 += x, s2 += x * x;
    }
    const double mean = s1 / N, se = std::sqrt((s2 / N - mean * mean) / N);
    EXPECT_NEAR(mean, exact, 5 * se + 1e-3 * exact);  // + the quadrature's own error
}

// A pure Lambert material (specular 0, metallic 0: MTL illum 0/1 or Ks 0 0 0, glTF
// specularFactor 0) is exactly the diffuse term: f cos = albedo / pi cos for every pair of
// directions, its whole-hemisphere integral is the albedo, and it is only ever cosine-sampled.
TEST(Brdf, pureLambertMaterialIsExactlyTheDiffuseTermAndIsOnlyCosineSampled) {
    Material m;
    m.baseColor = glm::vec3(0.7f, 0.5f, 0.3f);
    m.roughness = 0.2f;  // would be a sharp highlight if the lobe were there
    m.specular = 0.0f;
    const ShadingParams p = shadingParams(m);
    EXPECT_FALSE(hasSpecularLobe(p));
    const glm::dvec3 n(0, 1, 0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 200; ++k) {
        const glm::dvec3 v = brdfSample(p, n, n, 0.0, u(rng), u(rng));  // some upper-hemisphere v
        const glm::dvec3 l = brdfSample(p, n, v, u(rng), u(rng), u(rng));
        const glm::dvec3 f = brdfCos(p, n, v, l);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(f[c], brdfCos(p, n, v, l, {true, false})[c]);
        EXPECT_NEAR(f.x, 0.7 / kPi * l.y, 1e-7);  // the float albedo, to float precision
        EXPECT_NEAR(brdfPdf(p, n, v, l), l.y / kPi, 1e-15);  // the cosine lobe alone
    }
    const glm::dvec3 v = glm::normalize(glm::dvec3(0.9, 0.2, 0.1));  // grazing: where Fresnel would grow
    const double I = hemisphereIntegral([&](const glm::dvec3& l) { return brdfCos(p, n, v, l).y; });
    EXPECT_NEAR(I, double(0.5f), 1e-5);
}

// specular weighs only the dielectric part's Fresnel: F(specular) - F(0) is linear in it, and
// specular = 1 is the usual F0 = mix(0.04, base, metallic), F90 = 1 (the model before the weight).
TEST(Brdf, specularWeightScalesTheDielectricFresnelOnlyAndOneIsTheUsualCoat) {
    Material m;
    m.baseColor = glm::vec3(0.9f, 0.6f, 0.3f);
    m.roughness = 0.5f;
    m.metallic = 0.25f;
    const glm::dvec3 n(0, 1, 0), v = glm::normalize(glm::dvec3(0.5, 0.7, 0.1)), l = glm::normalize(glm::dvec3(-0.3, 0.8, 0.2));
    auto spec = [&](float s) {
        Material q = m;
        q.specular = s;
        return brdfCos(shadingParams(q), n, v, l, {false, true});
    };
    const glm::dvec3 s0 = spec(0.0f), sh = spec(0.5f), s1 = spec(1.0f);
    for (int c = 0; c < 3; ++c) {
        EXPECT_GT(s0[c], 0.0);  // the metal part stays
        EXPECT_NEAR(sh[c] - s0[c], 0.5 * (s1[c] - s0[c]), 1e-12);
    }
    const ShadingParams p1 = shadingParams(m);
    const double metallic = 0.25;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p1.f0[c], 0.04 * (1 - metallic) + double(m.baseColor[c]) * metallic, 1e-7);
    EXPECT_EQ(p1.f90, 1.0);
}

}  // namespace
}  // namespace envlight
