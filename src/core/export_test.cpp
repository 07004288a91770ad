// Every export parsed back: directions and magnitudes survive, and each format's own rules
// (glTF KHR_lights_punctual colour range, node -Z, unit quaternions) hold.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/cuts.h"
#include "core/export.h"
#include "core/irradiance.h"
#include "core/light_test_util.h"
#include "core/lights.h"
#include "core/sat.h"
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
    EXPECT_THROW(parseLightsJson("{\"format\": \"other\"}"), std::invalid_argument);
    EXPECT_THROW(parseLightsJson("not json"), std::invalid_argument);
}

TEST(Export, jsonSurvivesANonUtf8Source) {
    ExportInfo info = skyLights().info;
    info.source = "map\xff\xfe.exr";
    EXPECT_NO_THROW(json::parse(exportJson(info, skyLights().lights)));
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
    EXPECT_THROW(rotationFromMinusZ({0, 0, 0}), std::invalid_argument);
}

// Parses `LightSource "distant" "point3 from" [ ... ] "point3 to" [ ... ] "rgb L" [ ... ]`.
TEST(Export, pbrtDistantLightsRoundTrip) {
    const Fixture& f = skyLights();
    const std::string text = exportPbrt(f.info, f.lights);
    const std::string numRe = "([-+0-9.eE]+)";
    const std::regex line("LightSource \"distant\" \"point3 from\" \\[ " + numRe + " " + numRe + " " + numRe +
                          " \\] \"point3 to\" \\[ 0 0 0 \\] \"rgb L\" \\[ " + numRe + " " + numRe + " " + numRe + " \\]");
    size_t i = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), line); it != std::sregex_iterator(); ++it, ++i) {
        ASSERT_LT(i, f.lights.size());
        const std::smatch& m = *it;
        const glm::dvec3 from{std::stod(m[1]), std::stod(m[2]), std::stod(m[3])};
        // pbrt: the light arrives from `from`, i.e. normalize(from - to) points toward it.
        EXPECT_LT(glm::length(from - f.lights[i].direction), 1e-15);
        for (int c = 0; c < 3; ++c) EXPECT_LE(relDiff(std::stod(m[size_t(4 + c)]), f.lights[i].rgb[c]), 1e-15);
    }
    EXPECT_EQ(i, f.lights.size());
    // Comments are single lines starting with '#'; nothing else but LightSource lines.
    size_t start = 0;
    while (start < text.size()) {
        const size_t end = text.find('\n', start);
        const std::string l = text.substr(start, end - start);
        EXPECT_TRUE(l.rfind("#", 0) == 0 || l.rfind("LightSource \"distant\"", 0) == 0) << l;
        start = end + 1;
    }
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
    const std::string numRe = "([-+0-9.eE]+)";
    const std::regex em("<emitter type=\"directional\" id=\"envlight_([0-9]+)\">\\s*<vector name=\"direction\" x=\"" + numRe +
                        "\" y=\"" + numRe + "\" z=\"" + numRe + "\"/>\\s*<rgb name=\"irradiance\" value=\"" + numRe + ", " +
                        numRe + ", " + numRe + "\"/>\\s*</emitter>");
    size_t i = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), em); it != std::sregex_iterator(); ++it, ++i) {
        ASSERT_LT(i, f.lights.size());
        const std::smatch& m = *it;
        EXPECT_EQ(std::stoul(m[1]), i);
        const glm::dvec3 travel{std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
        EXPECT_LT(glm::length(travel + f.lights[i].direction), 1e-15);
        for (int ch = 0; ch < 3; ++ch) EXPECT_LE(relDiff(std::stod(m[size_t(5 + ch)]), f.lights[i].rgb[ch]), 1e-15);
    }
    EXPECT_EQ(i, f.lights.size());
}

}  // namespace
}  // namespace envlight
