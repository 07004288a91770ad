// classifyGroundTiles: the conservative classes hold for every pixel of a tile, checked against
// an independent geometric distance (line to box, in the plane across the map's direction), and
// the classes are not empty (a classifier that looks everything up would pass the first test).
#include "core/render/ground_tiles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace envlight {
namespace {

// Distance from the line {p + t d} to the box: the box projected onto the plane across d (the
// hull of its corners) against p's projection, in 2D.
double lineBoxDistance(const glm::dvec3& p, const glm::dvec3& d, const Aabb& box) {
    const glm::dvec3 a = glm::normalize(std::abs(d.x) < 0.9 ? glm::cross(d, glm::dvec3(1, 0, 0)) : glm::cross(d, glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(d, a);
    std::vector<glm::dvec2> q;
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3 c((k & 1) ? box.hi.x : box.lo.x, (k & 2) ? box.hi.y : box.lo.y, (k & 4) ? box.hi.z : box.lo.z);
        q.push_back({glm::dot(c - p, a), glm::dot(c - p, b)});  // p at the origin
    }
    // Distance from the origin to the convex hull of q: 0 inside, else to the nearest hull edge.
    // Brute force over all point pairs (the hull's edges are among them): inside when the origin
    // is on the same side of every pair line that has all points on one side.
    double best = INFINITY;
    bool inside = true;
    for (size_t i = 0; i < q.size(); ++i)
        for (size_t j = 0; j < q.size(); ++j) {
            if (i == j) continue;
            const glm::dvec2 e = q[j] - q[i];
            const double len = std::sqrt(glm::dot(e, e));
            if (len < 1e-15) continue;
            const double t = std::clamp(-glm::dot(q[i], e) / (len * len), 0.0, 1.0);
            const glm::dvec2 c = q[i] + t * e;
            best = std::min(best, std::sqrt(glm::dot(c, c)));
            bool edge = true;  // every point on the left of i -> j
            for (const glm::dvec2& r : q) edge = edge && (e.x * (r.y - q[i].y) - e.y * (r.x - q[i].x)) >= -1e-12;
            if (edge && e.x * (0 - q[i].y) - e.y * (0 - q[i].x) < 0) inside = false;
        }
    return inside ? 0.0 : best;
}

glm::dvec3 randomUnit(std::mt19937& rng, double minY) {
    std::normal_distribution<double> g;
    for (;;) {
        const glm::dvec3 v(g(rng), g(rng), g(rng));
        if (glm::dot(v, v) < 1e-6) continue;
        const glm::dvec3 u = glm::normalize(v);
        if (u.y >= minY) return u;
    }
}

struct Case {
    GroundTilesInput in;
};

Case randomCase(std::mt19937& rng, int casters) {
    std::uniform_real_distribution<double> u(0, 1);
    Case c;
    c.in.camera.width = 96;
    c.in.camera.height = 64;
    c.in.camera.fovYDegrees = 30 + 40 * u(rng);
    c.in.camera.eye = glm::dvec3(6 * u(rng) - 3, 1 + 4 * u(rng), 5 + 3 * u(rng));
    c.in.camera.target = glm::dvec3(u(rng) - 0.5, 0, u(rng) - 0.5);
    c.in.normal = glm::dvec3(0, 1, 0);
    c.in.offset = 0;
    c.in.exactNormals = true;
    for (int k = 0; k < casters; ++k) {
        const glm::dvec3 lo(4 * u(rng) - 2, 0.5 * u(rng) - 0.1, 4 * u(rng) - 2);
        c.in.casters.push_back({lo, lo + glm::dvec3(0.05 + 0.6 * u(rng), 0.05 + 1.0 * u(rng), 0.05 + 0.6 * u(rng))});
    }
    for (int g = 0; g < 24; ++g) {
        GroundTileMap m;
        m.direction = randomUnit(rng, g < 18 ? 0.05 : -1.0);
        m.lights = {m.direction};
        if (g % 5 == 0) m.lights.push_back(randomUnit(rng, -1.0));  // a group
        m.texel = 0.002 + 0.02 * u(rng);
        m.groundDrawn = m.direction.y < 0;  // lights below: the ground can occlude (shadow_setup.h)
        c.in.maps.push_back(m);
    }
    return c;
}

TEST(GroundTiles, litTilesHaveNoOccluderWithinTheLookupReachOfAnyPixel) {
    std::mt19937 rng(5);
    int64_t lit = 0, lookups = 0, checked = 0;
    for (int trial = 0; trial < 12; ++trial) {
        Case c = randomCase(rng, trial % 3 == 2 ? 60 : 1 + trial % 6);  // 60: merged boxes
        // One PCF tap, or PCSS; in some trials a mix of both, map by map.
        for (size_t g = 0; g < c.in.maps.size(); ++g)
            c.in.maps[g].reachTexels = trial % 2 || (trial % 4 == 2 && g % 2) ? 0.0 : 2.0 * trial;
        const GroundTiles t = classifyGroundTiles(c.in);
        lit += t.lit;
        lookups += t.lookups;
        const Camera& cam = c.in.camera;
        for (int ty = 0; ty < t.tilesY; ++ty)
            for (int tx = 0; tx < t.tilesX; ++tx) {
                const uint32_t* list = &t.lists[(size_t(ty) * t.tilesX + tx) * t.stride];
                for (uint32_t k = 0; k < list[1]; ++k) {
                    const GroundTileMap& m = c.in.maps[list[2 + list[0] + k]];
                    const double reach = (1.0 + std::sqrt(2.0) + m.reachTexels) * m.texel;  // ground_tiles.h
                    for (int y = ty * kGroundTile; y < std::min((ty + 1) * kGroundTile, cam.height); y += 3)
                        for (int x = tx * kGroundTile; x < std::min((tx + 1) * kGroundTile, cam.width); x += 3) {
                            const glm::dvec3 dir = cameraRayDirection(cam, x + 0.5, y + 0.5);
                            if (!(dir.y < 0)) continue;
                            const glm::dvec3 p = cam.eye + dir * (-cam.eye.y / dir.y);
                            for (const Aabb& box : c.in.casters) {
                                ASSERT_GT(lineBoxDistance(p, glm::normalize(m.direction), box), reach)
                                    << "trial " << trial << " tile " << tx << "," << ty << " pixel " << x << "," << y;
                                ++checked;
                            }
                        }
                }
            }
    }
    EXPECT_GT(lit, lookups / 4);  // the classification finds lit tiles at all
    EXPECT_GT(checked, 10000);
}

TEST(GroundTiles, everyMapIsListedOnceAscendingOrSkippedBelowTheHorizon) {
    std::mt19937 rng(9);
    const Case c = randomCase(rng, 4);
    const GroundTiles t = classifyGroundTiles(c.in);
    ASSERT_EQ(t.stride, c.in.maps.size() + 2);
    ASSERT_EQ(t.lists.size(), size_t(t.tilesX) * t.tilesY * t.stride);
    int64_t skipped = 0;
    for (size_t tile = 0; tile < size_t(t.tilesX) * t.tilesY; ++tile) {
        const uint32_t* list = &t.lists[tile * t.stride];
        std::vector<int> seen(c.in.maps.size(), 0);
        for (uint32_t part = 0; part < 2; ++part) {
            const uint32_t* ids = list + 2 + (part ? list[0] : 0);
            for (uint32_t k = 0; k < list[part]; ++k) {
                ASSERT_LT(ids[k], c.in.maps.size());
                ++seen[ids[k]];
                if (k) {
                    EXPECT_LT(ids[k - 1], ids[k]);
                }
            }
        }
        ASSERT_EQ(t.skippedMaps.size(), c.in.maps.size());
        for (size_t g = 0; g < c.in.maps.size(); ++g) {
            EXPECT_LE(seen[g], 1);
            // The same maps in every tile: what the ground's table sums over (raster.cpp).
            EXPECT_EQ(!seen[g], bool(t.skippedMaps[g])) << "map " << g;
            if (!seen[g]) {
                ++skipped;
                // Skipped: every light of the map below the horizon of the camera's side (above).
                for (const glm::dvec3& l : c.in.maps[g].lights) EXPECT_LT(l.y, 0.0) << "map " << g;
            } else if (c.in.maps[g].groundDrawn) {
                // A map that holds the ground itself is never known to be unshadowed.
                EXPECT_TRUE(std::find(list + 2, list + 2 + list[0], uint32_t(g)) != list + 2 + list[0]);
            }
        }
    }
    EXPECT_EQ(skipped, t.skipped);
    EXPECT_GT(t.skipped, 0);
}

TEST(GroundTiles, nothingIsSkippedWithoutExactNormalsAndAWiderReachLightsFewerTiles) {
    std::mt19937 rng(13);
    Case c = randomCase(rng, 2);
    c.in.exactNormals = false;
    EXPECT_EQ(classifyGroundTiles(c.in).skipped, 0);
    c.in.exactNormals = true;
    const GroundTiles hard = classifyGroundTiles(c.in);
    for (GroundTileMap& m : c.in.maps) m.reachTexels = 40;
    const GroundTiles pcss = classifyGroundTiles(c.in);
    EXPECT_LT(pcss.lit, hard.lit);
    EXPECT_GT(pcss.lit, 0);
    EXPECT_EQ(pcss.skipped, hard.skipped);
}

// Vertex normals up to a tilt t off the plane: a light counts as below the horizon only when it
// is more than t below (the interpolated normal may lean toward it by t).
TEST(GroundTiles, aLightIsSkippedOnlyWhenFurtherBelowTheHorizonThanTheNormalsTilt) {
    std::mt19937 rng(21);
    Case c = randomCase(rng, 1);
    c.in.maps.resize(2);
    for (size_t g = 0; g < 2; ++g) {
        const double below = g == 0 ? 0.05 : 0.2;  // radians under the horizon
        c.in.maps[g].direction = glm::dvec3(std::cos(below), -std::sin(below), 0.0);
        c.in.maps[g].lights = {c.in.maps[g].direction};
    }
    c.in.normalTilt = 0.1;
    const GroundTiles t = classifyGroundTiles(c.in);
    const int64_t tiles = int64_t(t.tilesX) * t.tilesY;
    EXPECT_EQ(t.skipped, tiles);  // the 0.2-rad map, on every tile
    for (int64_t tile = 0; tile < tiles; ++tile) {
        const uint32_t* list = &t.lists[size_t(tile) * t.stride];
        ASSERT_EQ(list[0] + list[1], 1u);
        EXPECT_EQ(list[2], 0u);
    }
    c.in.normalTilt = 0.0;
    EXPECT_EQ(classifyGroundTiles(c.in).skipped, 2 * tiles);
}

TEST(GroundTiles, aCameraBelowTheGroundSkipsTheLightsAbove) {
    std::mt19937 rng(17);
    Case c = randomCase(rng, 2);
    c.in.camera.eye.y = -3;
    const GroundTiles t = classifyGroundTiles(c.in);
    for (size_t tile = 0; tile < size_t(t.tilesX) * t.tilesY; ++tile) {
        const uint32_t* list = &t.lists[tile * t.stride];
        std::vector<int> listed(c.in.maps.size(), 0);
        for (uint32_t k = 0; k < list[0] + list[1]; ++k) listed[list[2 + k]] = 1;
        for (size_t g = 0; g < c.in.maps.size(); ++g) {
            bool allAbove = true;
            for (const glm::dvec3& l : c.in.maps[g].lights) allAbove = allAbove && l.y > 1e-4;
            EXPECT_EQ(listed[g], allAbove ? 0 : 1) << "map " << g;
        }
    }
    EXPECT_GT(t.skipped, 0);
}

}  // namespace
}  // namespace envlight
