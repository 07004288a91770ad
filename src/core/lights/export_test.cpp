// Every export parsed back: directions and magnitudes survive, and each format's own rules
// (glTF KHR_lights_punctual colour range, node -Z, unit quaternions) hold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string_view>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/lights/cuts.h"
#include "core/lights/export.h"

#include "core/frame.h"
#include "core/io/envmap_io.h"
#include "core/lights/irradiance.h"
#include "core/lights/light_test_util.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight {
namespace {

using nlohmann::json;

struct Fixture {
    ExportInfo info;
    std::vector<Light> lights;
};

const Fixture& skyLights() {
    static const Fixture f = [] {
        Fixture x;
        const EnvMap map = makeDefaultSky(128, 64);
        const SummedAreaTable sat = buildSatReference(map);
        PartitionOptions o;
        o.method = Method::Variance;
        o.split = Split::Greedy;
        o.count = 40;
        x.lights = computeLights(sat, partitionMap(sat, o).leaves);
        // A zero light too (exports must cope with black regions).
        Light black = x.lights.back();
        black.rgb[0] = black.rgb[1] = black.rgb[2] = black.luminance = 0;
        x.lights.push_back(black);
        x.info.source = map.source + " -- with \"quotes\" & <brackets>";
        x.info.width = 128;
        x.info.height = 64;
        x.info.method = o.method;
        x.info.split = o.split;
        x.info.countRequested = 40;
        return x;
    }();
    return f;
}

double relDiff(double a, double b) { return std::fabs(a - b) / std::max({std::fabs(a), std::fabs(b), 1e-300}); }

// Rotates v by the unit quaternion q = [x, y, z, w]: v' = v + 2w (u x v) + 2 u x (u x v).
glm::dvec3 rotate(const std::array<double, 4>& q, const glm::dvec3& v) {
    const glm::dvec3 u{q[0], q[1], q[2]};
    const glm::dvec3 t = 2.0 * glm::cross(u, v);
    return v + q[3] * t + glm::cross(u, t);
}

TEST(Export, jsonRoundTripsEveryField) {
    const Fixture& f = skyLights();
    const std::string text = exportJson(f.info, f.lights);
    const json j = json::parse(text);
    EXPECT_EQ(j["format"], "envlight-lights");
    EXPECT_EQ(j["width"], 128);
    EXPECT_EQ(j["method"], "variance");
    EXPECT_EQ(j["split"], "greedy");
    EXPECT_EQ(j["centroid"], "sphere");
    EXPECT_EQ(j["weighting"], "exact");
    EXPECT_EQ(j["count_requested"], 40);
    EXPECT_EQ(j["count_produced"], f.lights.size());
    EXPECT_EQ(j["source"], f.info.source);
    const std::vector<Light> back = parseLightsJson(text);
    ASSERT_EQ(back.size(), f.lights.size());
    double total = 0;
    for (size_t i = 0; i < back.size(); ++i) {
        const Light &a = f.lights[i], &b = back[i];
        EXPECT_EQ(a.direction, b.direction);  // round-trip precision: bit-exact
        for (int c = 0; c < 3; ++c) EXPECT_EQ(a.rgb[c], b.rgb[c]);
        EXPECT_EQ(a.luminance, b.luminance);
        EXPECT_EQ(a.solidAngle, b.solidAngle);
        EXPECT_EQ(a.region, b.region);
        EXPECT_EQ(a.theta, b.theta);
        EXPECT_EQ(a.phi, b.phi);
        EXPECT_EQ(a.thetaMax, b.thetaMax);
        EXPECT_EQ(a.phiMin, b.phiMin);
        total += a.rgb[1];
    }
    EXPECT_NEAR(j["totals"]["rgb"][1].get<double>(), total, 1e-12 * total);
    EXPECT_THROW(parseLightsJson("{\"format\": \"other\"}"), InputError);
    EXPECT_THROW(parseLightsJson("not json"), InputError);
}

TEST(Export, jsonSurvivesANonUtf8Source) {
    ExportInfo info = skyLights().info;
    info.source = "map\xff\xfe.exr";
    const json j = json::parse(exportJson(info, skyLights().lights));
    // Invalid bytes become U+FFFD.
    EXPECT_EQ(j["source"].get<std::string>(), "map\xef\xbf\xbd\xef\xbf\xbd.exr");
}

// USD text: one DistantLight per light with the angle = 2 x the given radius in degrees (or the
// region's disk without radii), normalize on, color x intensity = rgb x lux per unit, and an
// orient quaternion (w first) equal to glTF's rotation; a hostile source cannot end the doc string.
TEST(Export, usdaWritesOneDistantLightPerLightWithItsAngularDiameter) {
    Fixture f = skyLights();
    f.info.source = "evil\" name\\.exr";
    for (size_t i = 0; i < f.lights.size(); ++i) f.info.angularRadii.push_back(0.01 + 0.001 * double(i));
    const std::string s = exportUsda(f.info, f.lights, 683.0);
    EXPECT_EQ(s.rfind("#usda 1.0\n", 0), 0u);
    EXPECT_NE(s.find("evil\\\" name\\\\.exr"), std::string::npos);
    size_t at = 0;
    for (size_t i = 0; i < f.lights.size(); ++i) {
        at = s.find("def DistantLight", at + 1);
        ASSERT_NE(at, std::string::npos) << i;
        double angle = 0, c[3], intensity = 0, q[4];
        ASSERT_EQ(std::sscanf(s.c_str() + s.find("float inputs:angle = ", at), "float inputs:angle = %lf", &angle), 1);
        ASSERT_EQ(std::sscanf(s.c_str() + s.find("color3f", at), "color3f inputs:color = (%lf, %lf, %lf)", &c[0], &c[1], &c[2]), 3);
        ASSERT_EQ(std::sscanf(s.c_str() + s.find("float inputs:intensity", at), "float inputs:intensity = %lf", &intensity), 1);
        ASSERT_EQ(std::sscanf(s.c_str() + s.find("quatd", at), "quatd xformOp:orient = (%lf, %lf, %lf, %lf)", &q[0], &q[1], &q[2], &q[3]), 4);
        EXPECT_NEAR(angle, 2.0 * f.info.angularRadii[i] * 180.0 / kPi, 1e-12);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k] * intensity, f.lights[i].rgb[k] * 683.0, 1e-9 * intensity);
        const std::array<double, 4> r = rotationFromMinusZ(-f.lights[i].direction);
        EXPECT_NEAR(q[0], r[3], 1e-15);
        EXPECT_NEAR(q[1], r[0], 1e-15);
    }
    EXPECT_EQ(s.find("def DistantLight", at + 1), std::string::npos);
    f.info.angularRadii.pop_back();
    EXPECT_THROW(exportUsda(f.info, f.lights), std::logic_error);
}

TEST(Export, gltfFollowsKhrLightsPunctual) {
    const Fixture& f = skyLights();
    GltfOptions opt;
    opt.luxPerUnit = 683.0;
    const json j = json::parse(exportGltf(f.info, f.lights, opt));
    EXPECT_EQ(j["asset"]["version"], "2.0");
    ASSERT_EQ(j["extensionsUsed"], json::array({"KHR_lights_punctual"}));
    const json& defs = j["extensions"]["KHR_lights_punctual"]["lights"];
    const json& nodes = j["nodes"];
    ASSERT_EQ(defs.size(), f.lights.size());
    ASSERT_EQ(nodes.size(), f.lights.size());
    ASSERT_EQ(j["scenes"][j["scene"].get<size_t>()]["nodes"].size(), f.lights.size());
    for (size_t i = 0; i < f.lights.size(); ++i) {
        const Light& l = f.lights[i];
        const json& n = nodes[i];
        const size_t li = n["extensions"]["KHR_lights_punctual"]["light"].get<size_t>();
        const json& d = defs[li];
        EXPECT_EQ(d["type"], "directional");
        const double intensity = d["intensity"].get<double>();
        EXPECT_GE(intensity, 0.0);
        double cmax = 0;
        for (int c = 0; c < 3; ++c) {
            const double col = d["color"][size_t(c)].get<double>();
            EXPECT_GE(col, 0.0);
            EXPECT_LE(col, 1.0);
            cmax = std::max(cmax, col);
            // color * intensity reproduces rgb * luxPerUnit.
            EXPECT_NEAR(col * intensity, l.rgb[c] * opt.luxPerUnit, 1e-12 * std::max(1.0, l.rgb[c] * opt.luxPerUnit));
        }
        EXPECT_EQ(cmax, 1.0);
        const std::array<double, 4> q{n["rotation"][0].get<double>(), n["rotation"][1].get<double>(),
                                      n["rotation"][2].get<double>(), n["rotation"][3].get<double>()};
        EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
        // The light shines along the node's -Z, which must be the travel direction.
        const glm::dvec3 shine = rotate(q, {0, 0, -1});
        EXPECT_LT(glm::length(shine + l.direction), 1e-12) << "light " << i;
    }
}

TEST(Export, nodeRotationIsAccurateInEveryDirection) {
    std::vector<glm::dvec3> dirs = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                                    {1e-9, 0, 1}, {1e-9, 0, -1}, {0, 1e-12, 1}, {0.3, -0.4, 0.866}};
    for (const auto& s : sphericalFibonacci(500)) dirs.push_back(s);
    for (const glm::dvec3& d : dirs) {
        const glm::dvec3 t = d / glm::length(d);
        const std::array<double, 4> q = rotationFromMinusZ(t);
        EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-14);
        EXPECT_LT(glm::length(rotate(q, {0, 0, -1}) - t), 1e-14) << t.x << " " << t.y << " " << t.z;
    }
    EXPECT_THROW(rotationFromMinusZ({0, 0, 0}), std::logic_error);
}

// Minimal parsing helpers (no std::regex: GCC 12 under -O2 + sanitizers reports false
// maybe-uninitialized warnings inside <regex>, which CI's -Werror would turn into errors).
std::vector<double> numbersIn(std::string_view text) {
    std::vector<double> out;
    std::string buf(text);
    const char* p = buf.c_str();
    while (*p) {
        char* end = nullptr;
        const double v = std::strtod(p, &end);
        if (end != p) {
            out.push_back(v);
            p = end;
        } else {
            ++p;
        }
    }
    return out;
}

// The text between `open` (after position `from`) and the next `close`; npos-safe.
std::string_view between(std::string_view s, std::string_view open, std::string_view close, size_t from = 0) {
    const size_t a = s.find(open, from);
    if (a == std::string_view::npos) return {};
    const size_t b = s.find(close, a + open.size());
    if (b == std::string_view::npos) return {};
    return s.substr(a + open.size(), b - a - open.size());
}

// `LightSource "distant" "point3 from" [ x y z ] "point3 to" [ 0 0 0 ] "rgb L" [ r g b ]`.
TEST(Export, pbrtDistantLightsRoundTrip) {
    const Fixture& f = skyLights();
    const std::string text = exportPbrt(f.info, f.lights);
    size_t i = 0, start = 0;
    while (start < text.size()) {
        const size_t end = text.find('\n', start);
        const std::string_view l = std::string_view(text).substr(start, end - start);
        start = end + 1;
        if (l.rfind("#", 0) == 0) continue;  // comment lines
        ASSERT_EQ(l.rfind("LightSource \"distant\" ", 0), 0u) << l;
        ASSERT_LT(i, f.lights.size());
        const std::vector<double> from = numbersIn(between(l, "\"point3 from\" [", "]"));
        const std::vector<double> to = numbersIn(between(l, "\"point3 to\" [", "]"));
        const std::vector<double> L = numbersIn(between(l, "\"rgb L\" [", "]"));
        ASSERT_EQ(from.size(), 3u);
        ASSERT_EQ(to, (std::vector<double>{0, 0, 0}));
        ASSERT_EQ(L.size(), 3u);
        // pbrt: the light arrives from `from`, i.e. normalize(from - to) points toward it.
        EXPECT_LT(glm::length(glm::dvec3{from[0], from[1], from[2]} - f.lights[i].direction), 1e-15);
        for (int c = 0; c < 3; ++c) EXPECT_LE(relDiff(L[size_t(c)], f.lights[i].rgb[c]), 1e-15);
        ++i;
    }
    EXPECT_EQ(i, f.lights.size());
}

TEST(Export, mitsubaDirectionalEmittersRoundTrip) {
    const Fixture& f = skyLights();
    const std::string text = exportMitsuba(f.info, f.lights);
    EXPECT_EQ(text.rfind("<?xml", 0), 0u);
    EXPECT_NE(text.find("<scene version=\"3.0.0\">"), std::string::npos);
    EXPECT_NE(text.find("</scene>"), std::string::npos);
    // XML comments may not contain "--" (the source string above does).
    size_t c = 0;
    while ((c = text.find("<!--", c)) != std::string::npos) {
        const size_t e = text.find("-->", c + 4);
        ASSERT_NE(e, std::string::npos);
        EXPECT_EQ(text.substr(c + 4, e - c - 4).find("--"), std::string::npos);
        c = e + 3;
    }
    size_t i = 0, pos = 0;
    std::vector<double> weights;
    const std::string_view t(text);
    while ((pos = t.find("<emitter type=\"directional\"", pos)) != std::string_view::npos) {
        ASSERT_LT(i, f.lights.size());
        const size_t close = t.find("</emitter>", pos);
        ASSERT_NE(close, std::string_view::npos);
        const std::string_view e = t.substr(pos, close - pos);
        pos = close;
        EXPECT_EQ(between(e, "id=\"", "\""), "envlight_" + std::to_string(i));
        const std::string_view vec = between(e, "<vector name=\"direction\"", "/>");
        auto attr = [&](const char* name) {
            const std::vector<double> v = numbersIn(between(vec, std::string(name) + "=\"", "\""));
            return v.size() == 1 ? v[0] : std::nan("");
        };
        const glm::dvec3 travel{attr("x"), attr("y"), attr("z")};
        EXPECT_LT(glm::length(travel + f.lights[i].direction), 1e-15);
        const std::vector<double> irr = numbersIn(between(between(e, "<rgb name=\"irradiance\"", "/>"), "value=\"", "\""));
        ASSERT_EQ(irr.size(), 3u);
        for (int ch = 0; ch < 3; ++ch) EXPECT_LE(relDiff(irr[size_t(ch)], f.lights[i].rgb[ch]), 1e-15);
        // sampling_weight by power: the light's share of the total luminance x N.
        const std::vector<double> w = numbersIn(between(between(e, "<float name=\"sampling_weight\"", "/>"), "value=\"", "\""));
        ASSERT_EQ(w.size(), 1u);
        weights.push_back(w[0]);
        ++i;
    }
    EXPECT_EQ(i, f.lights.size());
    double total = 0, sum = 0;
    for (const Light& l : f.lights) total += l.luminance;
    for (size_t k = 0; k < weights.size(); ++k) {
        EXPECT_NEAR(weights[k], f.lights[k].luminance / total * double(f.lights.size()), 1e-12 * double(f.lights.size()));
        sum += weights[k];
    }
    EXPECT_NEAR(sum, double(f.lights.size()), 1e-9);
}

}  // namespace
}  // namespace envlight
