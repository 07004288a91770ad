// The ray-traced light set (light_render.h) against closed-form answers: exact where the
// renderer is deterministic (delta lights), within derived sampling bounds where it samples.
#include "core/reference/light_render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "core/frame.h"
#include "core/lights/light_test_util.h"
#include "core/reference/reference_test_util.h"
#include "core/sky.h"

namespace envlight {
namespace {

using namespace testutil;  // the scenes and materials these tests build (reference_test_util.h)

// Float output of a double value: within 2 ulps (the renderer sums in double, stores float).
constexpr double kFloatRel = 0x1p-22;

Light lightToward(glm::dvec3 d, double r, double g, double b, Box region = {}) {
    Light L;
    L.direction = glm::normalize(d);
    L.rgb[0] = r, L.rgb[1] = g, L.rgb[2] = b;
    L.region = region;
    return L;
}

// Looking straight down at (x, 0, 0) from height h; image x is world +x, image rows go to -z.
Camera downAt(double x, double h, int w, int hgt, double fov) { return Camera{{x, h, 0}, {x, 0, 0}, {0, 0, -1}, fov, w, hgt}; }

TEST(LightRender, lambertPlaneIsTheSumOfItsLightsCosinesToFloatPrecision) {
    const double rho = 0.5;
    const Scene scene = sceneOf({horizontalQuad(-10, 10, -10, 10, 0)}, {lambert(float(rho))});
    const EnvMap map = testutil::blackMap(16, 8);
    const std::vector<Light> lights = {lightToward({0.3, 1, 0.2}, 2, 1, 0.5), lightToward({-1, 0.5, 0}, 1, 1, 1),
                                       lightToward({0, -1, 0.1}, 5, 5, 5)};  // below the plane: nothing
    const ReferenceImage img = LightSetRenderer(scene, map).render(downAt(0, 3, 32, 32, 30), lights, {});
    double expected[3] = {0, 0, 0};
    for (const Light& L : lights)
        for (int c = 0; c < 3; ++c) expected[c] += rho / kPi * L.rgb[c] * std::max(L.direction.y, 0.0);
    for (size_t k = 0; k < img.alpha.size(); ++k) {
        ASSERT_EQ(img.alpha[k], 1.0f);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(img.rgb.rgb[3 * k + size_t(c)], expected[c], kFloatRel * expected[c]);
    }
    EXPECT_EQ(img.shadowRays, int64_t(img.alpha.size()) * 2);  // the light below casts none
}

// Nearest hit of a ray with a mesh by brute force (Moller-Trumbore in double): the triangle and
// its barycentrics, for a geometric answer independent of Embree.
struct BruteHit {
    size_t triangle = 0;
    double t = 0, b0 = 0, b1 = 0, b2 = 0;
};
std::optional<BruteHit> bruteIntersect(const Mesh& m, glm::dvec3 o, glm::dvec3 d) {
    std::optional<BruteHit> best;
    for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
        const glm::dvec3 p0(m.positions[m.indices[i]]), p1(m.positions[m.indices[i + 1]]), p2(m.positions[m.indices[i + 2]]);
        const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, q = glm::cross(d, e2);
        const double det = glm::dot(e1, q);
        if (std::fabs(det) < 1e-15) continue;
        const glm::dvec3 s = o - p0, r = glm::cross(s, e1);
        const double u = glm::dot(s, q) / det, v = glm::dot(d, r) / det, t = glm::dot(e2, r) / det;
        if (u < 0 || v < 0 || u + v > 1 || t <= 0 || (best && t >= best->t)) continue;
        best = BruteHit{i / 3, t, 1 - u - v, u, v};
    }
    return best;
}

// A convex polyhedron cannot shadow itself from a direction above the facet, so each facet
// seen reflects rho/pi E max(n.l, 0) with n its (flat) normal. Pixels within 1e-3 (barycentric)
// of a facet edge, where float and double may pick neighbouring facets, and at the terminator
// (|n.l| < 1e-4, where the geometric and stored normals may disagree on the sign) are left out.
TEST(LightRender, lambertSphereFacetsMatchTheirAnalyticCosinesToFloatPrecision) {
    const double rho = 0.8;
    const Mesh sphere = flatSphere({0, 0, 0}, 1.0, 12, 24);
    const Scene scene = sceneOf({sphere}, {lambert(float(rho))});
    const EnvMap map = testutil::constantMap(16, 8, 0.25f);
    const Light light = lightToward({1, 1, 1}, 3, 2, 1);
    const Camera cam{{0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 40, 48, 48};
    const ReferenceImage img = LightSetRenderer(scene, map).render(cam, {light}, {});
    int checked = 0, lit = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t k = size_t(y) * size_t(cam.width) + size_t(x);
            const glm::dvec3 d = cameraRayDirection(cam, x + 0.5, y + 0.5);
            const std::optional<BruteHit> h = bruteIntersect(sphere, cam.eye, d);
            if (!h) {
                if (img.alpha[k] == 0.0f) {
                    EXPECT_EQ(img.rgb.rgb[3 * k], 0.25f);  // the background
                }
                continue;
            }
            if (std::min({h->b0, h->b1, h->b2}) < 1e-3) continue;
            glm::dvec3 n = glm::normalize(glm::dvec3(sphere.normals[sphere.indices[3 * h->triangle]]));
            if (glm::dot(n, -d) < 0) n = -n;
            const double nl = glm::dot(n, light.direction);
            if (std::fabs(nl) < 1e-4) continue;
            ASSERT_EQ(img.alpha[k], 1.0f) << x << "," << y;
            for (int c = 0; c < 3; ++c) {
                const double e = rho / kPi * light.rgb[c] * std::max(nl, 0.0);
                EXPECT_NEAR(img.rgb.rgb[3 * k + size_t(c)], e, kFloatRel * e) << x << "," << y;
            }
            ++checked;
            lit += nl > 0;
        }
    EXPECT_GT(checked, 600);
    EXPECT_GT(lit, 200);
    EXPECT_GT(checked - lit, 50);
}

// A 2 x 2 square at height 1 over a ground plane, one light: a ground point p is in shadow
// exactly when p + l / l.y (where its shadow ray crosses y = 1) falls inside the square. Every
// pixel whose centre and four corners agree (away from a one-pixel band around the edges) is
// exactly lit (rho/pi E l.y, the top and the open ground) or exactly 0.
TEST(LightRender, hardShadowOfASquareFallsExactlyWhereGeometrySays) {
    const double rho = 0.5;
    const Scene scene = sceneOf({horizontalQuad(-20, 20, -20, 20, 0), horizontalQuad(-1, 1, -1, 1, 1)}, {lambert(float(rho))});
    const EnvMap map = testutil::blackMap(16, 8);
    const Light light = lightToward({0.4, 1, -0.3}, 1, 1, 1);
    const glm::dvec3 l = light.direction;
    const Camera cam{{4, 6, 5}, {0, 0, 0}, {0, 1, 0}, 40, 64, 48};
    const ReferenceImage img = LightSetRenderer(scene, map).render(cam, {light}, {});
    enum Class { Miss, Lit, Shadow };
    auto classify = [&](double px, double py) {
        const glm::dvec3 d = cameraRayDirection(cam, px, py);
        const glm::dvec3 top = cam.eye + d * ((1 - cam.eye.y) / d.y);
        if (std::fabs(top.x) <= 1 && std::fabs(top.z) <= 1) return Lit;
        const glm::dvec3 p = cam.eye + d * (-cam.eye.y / d.y);
        if (std::fabs(p.x) > 20 || std::fabs(p.z) > 20) return Miss;
        const glm::dvec3 s = p + l / l.y;
        return std::fabs(s.x) < 1 && std::fabs(s.z) < 1 ? Shadow : Lit;
    };
    const double litValue = rho / kPi * l.y;
    int shadowed = 0, litCount = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const Class c = classify(x + 0.5, y + 0.5);
            if (classify(x, y) != c || classify(x + 1, y) != c || classify(x, y + 1) != c || classify(x + 1, y + 1) != c)
                continue;
            const size_t k = size_t(y) * size_t(cam.width) + size_t(x);
            ASSERT_EQ(img.alpha[k], c == Miss ? 0.0f : 1.0f) << x << "," << y;
            if (c == Shadow) {
                EXPECT_EQ(img.rgb.rgb[3 * k], 0.0f) << x << "," << y;
                ++shadowed;
            } else if (c == Lit) {
                EXPECT_NEAR(img.rgb.rgb[3 * k], litValue, kFloatRel * litValue) << x << "," << y;
                ++litCount;
            }
        }
    EXPECT_GT(shadowed, 50);
    EXPECT_GT(litCount, 500);
}

// A plane's edge x = 0 seen straight down through the middle of the centre column of an image
// of odd width: those pixels are half covered. The P stratified sub-pixel points have P equally
// spaced x coordinates, so the count on either side of a straight edge differs from its area
// share by less than one point: alpha and radiance are within 1/P of the covered fraction.
TEST(LightRender, boxFilterOverAHalfCoveredPixelGivesTheCoveredFraction) {
    const double rho = 0.5;
    const Scene scene = sceneOf({horizontalQuad(0, 10, -10, 10, 0)}, {lambert(float(rho))});
    const EnvMap map = testutil::blackMap(16, 8);
    const Light light = lightToward({0.2, 1, 0.1}, 1, 1, 1);
    const double full = rho / kPi * light.direction.y;
    const Camera cam = downAt(0, 3, 33, 8, 30);
    LightRenderOptions o;
    o.filter = PixelFilter::Box;
    o.pixelSamples = 16;
    const ReferenceImage img = LightSetRenderer(scene, map).render(cam, {light}, o);
    const double band = 1.0 / o.pixelSamples;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t k = size_t(y) * size_t(cam.width) + size_t(x);
            const double expected = x < 16 ? 0.0 : x > 16 ? 1.0 : 0.5;
            EXPECT_NEAR(img.alpha[k], expected, x == 16 ? band : 0.0) << x << "," << y;
            EXPECT_NEAR(img.rgb.rgb[3 * k], expected * full, (x == 16 ? band : kFloatRel) * full) << x << "," << y;
        }
}

// A tall wall in the plane x = 0 over z < 0, with a vertical edge on the y axis. From a ground
// point p (p.x > 0) the ray toward (theta, phi), phi in (pi, 2 pi), meets the wall's plane at
// z = p.z + p.x cot(phi), whatever theta: the wall blocks exactly phi > phi_c, cot(phi_c) =
// -p.z / p.x, i.e. a meridian (a great circle through the poles) bounds the shadow.
struct Wall {
    const double rho = 0.6;
    const Scene scene;
    const Camera camera = downAt(1.2, 4, 48, 48, 25);
    Wall() : scene(makeScene()) {}
    Scene makeScene() const {
        Mesh wall;
        wall.positions = {glm::vec3(0, 0, -100), glm::vec3(0, 0, 0), glm::vec3(0, 100, 0), glm::vec3(0, 100, -100)};
        wall.normals.assign(4, glm::vec3(1, 0, 0));
        wall.indices = {0, 1, 2, 0, 2, 3};
        return sceneOf({horizontalQuad(-20, 20, -20, 20, 0), wall}, {lambert(float(rho))});
    }
    // The ground point of pixel (x, y)'s centre ray, and phi_c there.
    glm::dvec3 ground(int x, int y) const {
        const glm::dvec3 d = cameraRayDirection(camera, x + 0.5, y + 0.5);
        return camera.eye + d * (-camera.eye.y / d.y);
    }
    static double phiC(const glm::dvec3& p) { return kPi + std::atan2(1.0, -p.z / p.x); }
    // Over the ground pixels: value = rho/pi E (n.l) fraction(p); per-pixel tolerance tol(f).
    template <class Fraction, class Tolerance>
    void check(const ReferenceImage& img, const Light& light, Fraction fraction, Tolerance tol, double* meanError) const {
        const double full = rho / kPi * light.rgb[0] * light.direction.y;
        int penumbra = 0;
        double errorSum = 0;
        for (int y = 0; y < camera.height; ++y)
            for (int x = 0; x < camera.width; ++x) {
                const size_t k = size_t(y) * size_t(camera.width) + size_t(x);
                const double f = fraction(ground(x, y));
                ASSERT_EQ(img.alpha[k], 1.0f);
                EXPECT_NEAR(img.rgb.rgb[3 * k] / full, f, tol(f) + 1e-6) << x << "," << y;
                errorSum += img.rgb.rgb[3 * k] / full - f;
                penumbra += f > 0.1 && f < 0.9;
            }
        EXPECT_GT(penumbra, 300);
        if (meanError) *meanError = errorSum / (camera.width * camera.height);
    }
};

// Region: the lat-long rectangle of pixels [44, 52) x [10, 14) of a 64 x 32 map of constant
// radiance (phi in [2 pi 44/64, 2 pi 52/64], around 3 pi / 2 = -x). With uniform radiance
// the samples are uniform in solid angle, and solid angle is uniform in phi, so the visible
// fraction is (phi_c - phi0) / (phi1 - phi0), clamped. phi is set by the set's second
// coordinate alone, radicalInverse2(j) + shift: for S a power of two, S equally spaced values,
// so the estimate is within 1/S of it, deterministically.
TEST(LightRender, regionSoftShadowOfAWallEdgeMatchesTheMeridianFraction) {
    const Wall w;
    EnvMap map = testutil::blackMap(64, 32);
    const Box box{44, 10, 52, 14};
    for (int y = box.y0; y < box.y1; ++y)
        for (int x = box.x0; x < box.x1; ++x) map.pixel(x, y)[0] = map.pixel(x, y)[1] = map.pixel(x, y)[2] = 1.0f;
    const Light light = lightToward(directionFromThetaPhi(kPi * 12 / 32, 1.5 * kPi), 1, 1, 1, box);
    LightRenderOptions o;
    o.shape = LightShape::Region;
    o.shadowSamples = 64;
    const ReferenceImage img = LightSetRenderer(w.scene, map).render(w.camera, {light}, o);
    const double phi0 = kTwoPi * box.x0 / 64, phi1 = kTwoPi * box.x1 / 64;
    w.check(
        img, light, [&](const glm::dvec3& p) { return std::clamp((Wall::phiC(p) - phi0) / (phi1 - phi0), 0.0, 1.0); },
        [&](double) { return 1.0 / o.shadowSamples; }, nullptr);
}

// Area of the smaller part of a spherical cap of angular radius a cut by a great circle at
// angular distance delta < a from the cap's centre:
//   A = 2 [acos(sin delta / sin a) - cos a acos(tan delta / tan a)]
// (half the cap, pi (1 - cos a), at delta = 0; 0 at delta = a).
double capSegment(double a, double delta) {
    if (delta >= a) return 0.0;
    return 2.0 * (std::acos(std::sin(delta) / std::sin(a)) - std::cos(a) * std::acos(std::tan(delta) / std::tan(a)));
}

// Disc: the cap around l against the meridian plane phi = phi_c (normal n = (-cos phi_c, 0,
// -sin phi_c), n.d > 0 on the visible side phi < phi_c). Each pixel's estimate is unbiased with
// a standard deviation at most that of S independent rays, sqrt(f (1 - f) / S): 5 of it per pixel,
// and the mean error over the P pixels within 5 sqrt(mean f (1 - f) / (S P)).
TEST(LightRender, discSoftShadowOfAWallEdgeMatchesTheCapSegmentArea) {
    const Wall w;
    const EnvMap map = testutil::blackMap(64, 32);
    const double a = 0.15;
    const Light light = lightToward(directionFromThetaPhi(kPi * 0.36, 1.5 * kPi), 1, 1, 1);
    LightRenderOptions o;
    o.shape = LightShape::Disc;
    o.shadowSamples = 64;
    o.angularRadii = {a};
    const ReferenceImage img = LightSetRenderer(w.scene, map).render(w.camera, {light}, o);
    const double capArea = kTwoPi * (1 - std::cos(a));
    double varSum = 0;
    auto fraction = [&](const glm::dvec3& p) {
        const double pc = Wall::phiC(p);
        const double s = glm::dot(glm::dvec3(-std::cos(pc), 0, -std::sin(pc)), light.direction);
        const double minor = capSegment(a, std::asin(std::fabs(s))) / capArea;
        const double f = s > 0 ? 1 - minor : minor;
        varSum += f * (1 - f);
        return f;
    };
    double meanError = 0;
    w.check(img, light, fraction, [&](double f) { return 5 * std::sqrt(f * (1 - f) / o.shadowSamples); }, &meanError);
    const double P = w.camera.width * w.camera.height;
    EXPECT_NEAR(meanError, 0.0, 5 * std::sqrt(varSum / P / (o.shadowSamples * P)));
}

struct Sky {
    const Scene scene = sceneOf({flatSphere({0, 1, 0}, 1.0, 12, 24), horizontalQuad(-5, 5, -5, 5, 0)}, {lambert(0.8f)});
    const EnvMap map = makeDefaultSky(64, 32);
    const Camera camera{{0, 2, 5}, {0, 0.8, 0}, {0, 1, 0}, 40, 40, 30};
    // The map's 16 x 16 tiles as lights (the upper half's light the scene).
    std::vector<Light> lights() const {
        std::vector<Light> out;
        for (int y = 0; y < 32; y += 16)
            for (int x = 0; x < 64; x += 16)
                out.push_back(lightToward(directionFromThetaPhi(kPi * (y + 8) / 32, kTwoPi * (x + 8) / 64), 1, 0.9, 0.8,
                                          Box{x, y, x + 16, y + 16}));
        return out;
    }
};

TEST(LightRender, sameSeedGivesIdenticalImagesWhateverTheThreadCount) {
    const Sky s;
    const LightSetRenderer r(s.scene, s.map);
    for (const LightShape shape : {LightShape::Point, LightShape::Region, LightShape::Disc}) {
        LightRenderOptions o;
        o.shape = shape;
        o.filter = PixelFilter::Box;
        o.pixelSamples = 4;
        o.shadowSamples = 4;
        o.seed = 5;
        o.threads = 1;
        const ReferenceImage a = r.render(s.camera, s.lights(), o);
        o.threads = 2;
        const ReferenceImage b = r.render(s.camera, s.lights(), o);
        EXPECT_EQ(a.rgb.rgb, b.rgb.rgb) << lightShapeName(shape);
        EXPECT_EQ(a.alpha, b.alpha) << lightShapeName(shape);
        o.seed = 6;
        EXPECT_NE(a.rgb.rgb, r.render(s.camera, s.lights(), o).rgb.rgb) << lightShapeName(shape);
    }
}

TEST(LightRender, refusesBadSampleCountsRadiiAndRegionsOutsideTheMap) {
    const Sky s;
    const LightSetRenderer r(s.scene, s.map);
    const Camera cam{{0, 2, 5}, {0, 0.8, 0}, {0, 1, 0}, 40, 8, 8};
    LightRenderOptions o;
    o.pixelSamples = 0;
    EXPECT_THROW(r.render(cam, s.lights(), o), std::invalid_argument);
    o = {};
    o.shadowSamples = 0;
    EXPECT_THROW(r.render(cam, s.lights(), o), std::invalid_argument);
    o = {};
    o.shape = LightShape::Disc;
    o.angularRadii = {0.1};
    EXPECT_THROW(r.render(cam, s.lights(), o), std::invalid_argument);
    o.angularRadii.assign(s.lights().size(), -0.1);
    EXPECT_THROW(r.render(cam, s.lights(), o), std::invalid_argument);
    o = {};
    o.shape = LightShape::Region;
    std::vector<Light> outside = s.lights();
    outside[1].region = Box{60, 0, 70, 16};
    EXPECT_THROW(r.render(cam, outside, o), std::invalid_argument);
    outside[1].region = Box{};
    EXPECT_THROW(r.render(cam, outside, o), std::invalid_argument);
    // The same lights render as points (no region needed) and as regions when inside.
    o.shape = LightShape::Point;
    EXPECT_NO_THROW(r.render(cam, outside, o));
    o.shape = LightShape::Region;
    EXPECT_NO_THROW(r.render(cam, s.lights(), o));
}

}  // namespace
}  // namespace envlight
