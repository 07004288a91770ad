// Synthetic maps and checks shared by the cuts / lights / irradiance / export / preview tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/envmap.h"
#include "core/lights/cuts.h"
#include "core/lights/light_slots.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight::testutil {

inline EnvMap constantMap(int w, int h, float value) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.assign(size_t(w) * size_t(h) * 3, value);
    m.source = "test:constant";
    return m;
}

inline EnvMap blackMap(int w, int h) { return constantMap(w, h, 0.0f); }

inline EnvMap hotPixelMap(int w, int h, int u, int v, float r = 1000, float g = 500, float b = 250) {
    EnvMap m = blackMap(w, h);
    float* p = m.pixel(u, v);
    p[0] = r;
    p[1] = g;
    p[2] = b;
    m.source = "test:hot-pixel";
    return m;
}

inline EnvMap randomMap(int w, int h, uint32_t seed, float scale = 1.0f) {
    EnvMap m;
    m.width = w;
    m.height = h;
    m.rgb.resize(size_t(w) * size_t(h) * 3);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0.0f, scale);
    for (float& x : m.rgb) x = d(rng);
    m.source = "test:random";
    return m;
}

// Random map with a few bright spots: exercises unequal splits.
inline EnvMap spottyMap(int w, int h, uint32_t seed) {
    EnvMap m = randomMap(w, h, seed, 0.1f);
    std::mt19937 rng(seed * 7 + 1);
    for (int i = 0; i < 3; ++i) {
        float* p = m.pixel(int(rng() % uint32_t(w)), int(rng() % uint32_t(h)));
        for (int c = 0; c < 3; ++c) p[c] = 50.0f + float(rng() % 100);
    }
    return m;
}

// Every pixel covered exactly once by `boxes`, and every box inside the map.
inline ::testing::AssertionResult tilesExactly(const std::vector<Box>& boxes, int w, int h) {
    std::vector<int> cover(size_t(w) * size_t(h), 0);
    for (const Box& b : boxes) {
        if (b.empty() || b.x0 < 0 || b.y0 < 0 || b.x1 > w || b.y1 > h)
            return ::testing::AssertionFailure() << "box " << b.x0 << "," << b.y0 << "-" << b.x1 << "," << b.y1
                                                 << " empty or outside " << w << "x" << h;
        for (int y = b.y0; y < b.y1; ++y)
            for (int x = b.x0; x < b.x1; ++x) ++cover[size_t(y) * size_t(w) + size_t(x)];
    }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int c = cover[size_t(y) * size_t(w) + size_t(x)];
            if (c != 1) return ::testing::AssertionFailure() << "pixel " << x << "," << y << " covered " << c << " times";
        }
    return ::testing::AssertionSuccess();
}

inline PartitionOptions partitionOptions(Method method, Split split, int count) {
    PartitionOptions o;
    o.method = method;
    o.split = split;
    o.count = count;
    return o;
}

// The viewer slider's nested sets (core/lights/light_slots.h) on the default sky: one greedy
// variance partition of maxCount lights, and the first n regions in their slots.
struct NestedSkySets {
    EnvMap map;
    SummedAreaTable sat;
    Partition partition;
    explicit NestedSkySets(int maxCount, int w = 256, int h = 128)
        : map(makeDefaultSky(w, h)),
          sat(buildSatFast(map, kAllChannels, Weighting::Exact)),
          partition(partitionMap(sat, partitionOptions(Method::Variance, Split::Greedy, maxCount))) {}
    std::vector<Light> at(int n) const { return computeLights(sat, slotRegions(partition, n)); }
};

inline std::string boxString(const Box& b) {
    return std::to_string(b.x0) + "," + std::to_string(b.y0) + "-" + std::to_string(b.x1) + "," + std::to_string(b.y1);
}

}  // namespace envlight::testutil
