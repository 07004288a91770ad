// The GPU cut evaluator chooses the CPU double path's cuts, or, where it does not, cuts whose
// costs agree with the CPU's choice within the tables' precision.
#include "gpu/lights/cuts_gpu.h"

#include <gtest/gtest.h>

#include <random>

#include "core/io/envmap_io.h"
#include "core/sky.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

class GpuCuts : public GpuTest {
protected:
    // Runs both evaluators on the same regions: each difference must be a tie within the bound.
    void compare(const EnvMap& m, Method method, const std::vector<Box>& regions) {
        GpuSatBuilder builder(ctx());
        const GpuSatTables tables = builder.buildResident(m, kCutChannels, Weighting::Exact);
        const SummedAreaTable sat = buildSatReference(m, kCutChannels);
        GpuCutEvaluator gpu(ctx(), tables);
        CpuCutEvaluator cpu(sat);
        std::vector<CutChoice> g, c;
        gpu.bestCuts(method, regions, g);
        cpu.bestCuts(method, regions, c);
        EXPECT_EQ(g.size(), regions.size());
        for (size_t i = 0; i < regions.size(); ++i) {
            if (g[i] == c[i]) continue;
            if (g[i].axis == c[i].axis && g[i].position == c[i].position) {
                // Same cut, costs from different tables.
                EXPECT_NEAR(g[i].cost, c[i].cost, cutCostErrorBound(sat, method, regions[i], c[i].axis, c[i].position));
                continue;
            }
            EXPECT_GE(g[i].axis, 0);
            if (g[i].axis < 0) continue;
            const double costOfGpuChoice = cutCost(sat, method, regions[i], g[i].axis, g[i].position);
            const double bound = cutCostErrorBound(sat, method, regions[i], g[i].axis, g[i].position) +
                                 cutCostErrorBound(sat, method, regions[i], c[i].axis, c[i].position);
            EXPECT_NEAR(costOfGpuChoice, c[i].cost, bound) << "region " << i;
        }
    }

    static std::vector<Box> randomRegions(int W, int H, int n, uint32_t seed) {
        std::mt19937 rng(seed);
        std::vector<Box> out{Box{0, 0, W, H}, Box{0, 0, 1, 1}, Box{W - 1, 0, W, H}, Box{0, H - 1, W, H}};
        while (int(out.size()) < n) {
            int x0 = int(rng() % W), x1 = int(rng() % W), y0 = int(rng() % H), y1 = int(rng() % H);
            if (x0 > x1) std::swap(x0, x1);
            if (y0 > y1) std::swap(y0, y1);
            out.push_back(Box{x0, y0, x1 + 1, y1 + 1});
        }
        return out;
    }
};

TEST_F(GpuCuts, chooseCpuCutsOnProceduralSkyBothMethods) {
    const EnvMap m = makeDefaultSky(512, 256);
    const auto regions = randomRegions(512, 256, 400, 3);
    // Differences are allowed only as ties within the bound (checked inside compare).
    compare(m, Method::MedianCut, regions);
    compare(m, Method::Variance, regions);
}

TEST_F(GpuCuts, chooseCpuCutsOnRealMaps) {
    for (const char* name : {"city", "forest", "interior", "studio"}) {
        const LoadedMap lm = loadEnvMap(std::string(ENVLIGHT_TEST_DATA) + "/" + name + ".exr");
        const auto regions = randomRegions(lm.map.width, lm.map.height, 150, 11);
        SCOPED_TRACE(name);
        compare(lm.map, Method::MedianCut, regions);
        compare(lm.map, Method::Variance, regions);
    }
}

// A whole partition on the GPU path: at every split the GPU's cut is the CPU's cut for the
// same box, or a tie within the bound; and the result still tiles the map.
TEST_F(GpuCuts, everyGpuPartitionSplitIsTheCpuChoiceOrATie) {
    const EnvMap m = makeDefaultSky(1024, 512);
    GpuSatBuilder builder(ctx());
    const GpuSatTables tables = builder.buildResident(m, kCutChannels, Weighting::Exact);
    const SummedAreaTable sat = buildSatReference(m, kCutChannels);
    CpuCutEvaluator cpu(sat);
    for (Method method : {Method::MedianCut, Method::Variance})
        for (Split split : {Split::Dfs, Split::Greedy}) {
            PartitionOptions o;
            o.method = method;
            o.split = split;
            o.count = 64;
            SCOPED_TRACE(std::string(methodName(method)) + " " + splitName(split));
            GpuCutEvaluator gpu(ctx(), tables);
            const Partition pg = partitionMap(sat, o, gpu);
            // Median dfs isolates the sun into 1x1 regions and stops short of 64 on both paths.
            ASSERT_EQ(pg.produced(), partitionMap(sat, o).produced());
            for (int idx : pg.splits) {
                const PartitionNode& n = pg.nodes[size_t(idx)];
                const CutChoice c = cpu.bestCut(method, n.box);
                if (c.axis == n.cut.axis && c.position == n.cut.position) continue;
                const double bound = cutCostErrorBound(sat, method, n.box, n.cut.axis, n.cut.position) +
                                     cutCostErrorBound(sat, method, n.box, c.axis, c.position);
                EXPECT_NEAR(cutCost(sat, method, n.box, n.cut.axis, n.cut.position), c.cost, bound);
            }
            int64_t area = 0;
            for (const Box& b : pg.leaves) area += b.area();
            EXPECT_EQ(area, int64_t(1024) * 512);
        }
}

}  // namespace
}  // namespace envlight::gpu
