// Region splitting: tiling, counts, the cut rules against brute force, greedy nesting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "core/lights/cuts.h"
#include "core/lights/light_test_util.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight {
namespace {

using testutil::boxString;
using testutil::tilesExactly;

const EnvMap& sky256() {
    static const EnvMap m = makeDefaultSky(256, 128);
    return m;
}
const SummedAreaTable& sky256Sat() {
    static const SummedAreaTable s = buildSatReference(sky256());
    return s;
}

Partition run(const SummedAreaTable& sat, Method m, Split s, int n, int batch = 64) {
    PartitionOptions o;
    o.method = m;
    o.split = s;
    o.count = n;
    o.batch = batch;
    return partitionMap(sat, o);
}

std::string preconditionMessage(const SummedAreaTable& sat, Method m, Split s, int n) {
    try {
        run(sat, m, s, n);
    } catch (const std::logic_error& e) {
        return e.what();
    }
    return "(no exception)";
}

TEST(Cuts, countBelowOneIsAnError) {
    for (int n : {0, -1, -1000})
        for (Split s : {Split::Dfs, Split::Greedy}) EXPECT_EQ(preconditionMessage(sky256Sat(), Method::MedianCut, s, n), lightCountProblem(n, s));
    EXPECT_NE(lightCountProblem(0, Split::Greedy).find("must be >= 1"), std::string::npos);
}

TEST(Cuts, dfsNeedsAPowerOfTwoCount) {
    const std::string msg = preconditionMessage(sky256Sat(), Method::Variance, Split::Dfs, 5);
    EXPECT_NE(msg.find("power of two"), std::string::npos) << msg;
    EXPECT_NE(msg.find("use 4 or 8"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    EXPECT_NO_THROW(run(sky256Sat(), Method::Variance, Split::Greedy, 5));
}

// DFS to depth k gives 2^k leaves unless some region became 1x1 before depth k; then every
// leaf shallower than k is a single pixel and the partition says so.
void expectDfsCount(const Partition& p, int n) {
    int depth = 0;
    while ((1 << depth) < n) ++depth;
    int shallow = 0;
    for (const PartitionNode& nd : p.nodes)
        if (nd.child < 0 && nd.depth < depth) {
            ++shallow;
            EXPECT_EQ(nd.box.area(), 1) << "leaf " << boxString(nd.box) << " at depth " << nd.depth << " < " << depth;
        }
    EXPECT_EQ(p.produced() == n, shallow == 0);
    EXPECT_LE(p.produced(), n);
    EXPECT_EQ(p.clamped, p.produced() < n);
    EXPECT_EQ(p.warning.empty(), !p.clamped);
}

TEST(Cuts, dfsGivesTwoToTheKLights) {
    const SummedAreaTable smooth = buildSatReference(testutil::randomMap(256, 128, 1));
    for (Method m : {Method::MedianCut, Method::Variance})
        for (int k = 0; k <= 10; ++k) {
            const Partition p = run(smooth, m, Split::Dfs, 1 << k);
            EXPECT_EQ(p.produced(), 1 << k) << methodName(m) << " k=" << k;
            EXPECT_FALSE(p.clamped);
            EXPECT_TRUE(p.warning.empty());
            EXPECT_EQ(p.stats.evaluatorCalls, k);  // one call per level
        }
}

TEST(Cuts, dfsReportsRegionsThatBecameSinglePixels) {
    // Median cut on the sky isolates the sun's 1-2 pixels within a few levels (each level
    // halves the energy and the sun holds most of it); those leaves stop splitting.
    for (Method m : {Method::MedianCut, Method::Variance})
        for (int k = 0; k <= 8; ++k) {
            const Partition p = run(sky256Sat(), m, Split::Dfs, 1 << k);
            expectDfsCount(p, 1 << k);
        }
    const Partition p = run(sky256Sat(), Method::MedianCut, Split::Dfs, 256);
    EXPECT_TRUE(p.clamped);
    EXPECT_EQ(p.warning, "requested 256 lights, the dfs split yields " + std::to_string(p.produced()) +
                             " (regions of 1 pixel cannot be split)");
}

TEST(Cuts, oneLightIsTheWholeMap) {
    for (Split s : {Split::Dfs, Split::Greedy}) {
        const Partition p = run(sky256Sat(), Method::Variance, s, 1);
        ASSERT_EQ(p.produced(), 1);
        EXPECT_EQ(p.leaves[0], (Box{0, 0, 256, 128}));
        EXPECT_EQ(p.stats.evaluatorCalls, 0);
    }
}

TEST(Cuts, regionsTileTheMapExactly) {
    std::vector<EnvMap> maps = {sky256(), testutil::spottyMap(37, 19, 3), testutil::randomMap(1, 40, 4),
                                testutil::randomMap(40, 1, 5), testutil::blackMap(16, 8)};
    for (const EnvMap& map : maps) {
        for (Weighting w : {Weighting::Exact, Weighting::Report}) {
            const SummedAreaTable sat = buildSatReference(map, kAllChannels, w);
            for (Method m : {Method::MedianCut, Method::Variance}) {
                for (int n : {1, 2, 8, 64}) {
                    for (Split s : {Split::Dfs, Split::Greedy}) {
                        const Partition p = run(sat, m, s, n);
                        EXPECT_TRUE(tilesExactly(p.leaves, map.width, map.height))
                            << map.width << "x" << map.height << " " << methodName(m) << " " << splitName(s) << " n=" << n;
                        if (s == Split::Greedy)
                            EXPECT_EQ(p.produced(), std::min<int64_t>(n, map.pixelCount()));
                        else
                            expectDfsCount(p, n);
                    }
                }
                const Partition g = run(sat, m, Split::Greedy, 57);
                EXPECT_TRUE(tilesExactly(g.leaves, map.width, map.height));
            }
        }
    }
}

// The energy difference changes by twice a strip's energy per step of the cut, so at the
// optimum |E(low) - E(high)| is at most the energy of the row/column strip on either side.
TEST(Cuts, medianCutHalvesAreBalancedWithinOneStrip) {
    std::vector<EnvMap> maps = {sky256(), testutil::spottyMap(64, 32, 9), testutil::randomMap(33, 17, 10)};
    for (const EnvMap& map : maps) {
        const SummedAreaTable sat = buildSatReference(map);
        const Partition p = run(sat, Method::MedianCut, Split::Dfs, 256);
        int checked = 0;
        for (int i : p.splits) {
            const PartitionNode& nd = p.nodes[size_t(i)];
            const PartitionNode& lo = p.nodes[size_t(nd.child)];
            const PartitionNode& hi = p.nodes[size_t(nd.child + 1)];
            const double d = std::fabs(sat.boxSum(SAT_L, lo.box) - sat.boxSum(SAT_L, hi.box));
            Box before = nd.box, after = nd.box;  // the strips adjacent to the cut
            if (nd.cut.axis == 0) {
                before.x0 = nd.cut.position - 1, before.x1 = nd.cut.position;
                after.x0 = nd.cut.position, after.x1 = nd.cut.position + 1;
            } else {
                before.y0 = nd.cut.position - 1, before.y1 = nd.cut.position;
                after.y0 = nd.cut.position, after.y1 = nd.cut.position + 1;
            }
            const double strip = std::max(sat.boxSum(SAT_L, before), sat.boxSum(SAT_L, after));
            EXPECT_LE(d, strip + 1e-12 * sat.total(SAT_L)) << "split of " << boxString(nd.box);
            ++checked;
        }
        EXPECT_EQ(checked, int(p.splits.size()));
        EXPECT_GT(checked, 100);
    }
}

TEST(Cuts, medianCutAxisFollowsTheAngularLengths) {
    const int W = 256, H = 128;
    // The whole map: 2*pi wide at the equator vs pi tall.
    EXPECT_EQ(medianCutAxis(W, H, {0, 0, W, H}), 0);
    // A square-pixel box on the equator: width angle = height angle * sin(~pi/2) < height
    // angle, strictly (sin < 1 off the exact equator) -> rows.
    EXPECT_EQ(medianCutAxis(W, H, {0, 60, 10, 70}), 1);
    // Centred on the equator (y0 + y1 = H): sin(theta_mid) = 1 and a column spans the same
    // angle as a row (W = 2H), so 10 x 10 pixels is an exact tie: it cuts rows.
    EXPECT_EQ(medianCutAxis(W, H, {0, 59, 10, 69}), 1);
    EXPECT_EQ(medianCutAxis(W, H, {0, 59, 11, 69}), 0);
    // Near the pole a wide box is short in angle: 50 columns at theta ~ 0.04 rad.
    EXPECT_EQ(medianCutAxis(W, H, {0, 0, 50, 3}), 1);
    // One pixel along the longer side: the other axis; 1x1: none.
    EXPECT_EQ(medianCutAxis(W, H, {0, 64, 50, 65}), 0);
    EXPECT_EQ(medianCutAxis(W, H, {0, 0, 1, 1}), -1);
    EXPECT_EQ(medianCutAxis(W, H, {7, 0, 8, 30}), 1);
}

// The tie key of cuts.h, by brute force over every candidate.
CutChoice bruteForceBest(const SummedAreaTable& sat, Method m, const Box& b) {
    const int pref = medianCutAxis(sat.width(), sat.height(), b);
    if (pref < 0) return {};
    std::tuple<double, int, int64_t, int> best{0, 0, 0, 0};
    CutChoice bestChoice;
    bool found = false;
    for (int axis : {0, 1}) {
        if (m == Method::MedianCut && axis != pref) continue;
        const int lo = axis == 0 ? b.x0 : b.y0, hi = axis == 0 ? b.x1 : b.y1;
        for (int k = lo + 1; k < hi; ++k) {
            const double c = cutCost(sat, m, b, axis, k);
            const std::tuple<double, int, int64_t, int> key{c, axis == pref ? 0 : 1, std::abs(2 * int64_t(k) - lo - hi), k};
            if (!found || key < best) {
                best = key;
                bestChoice = {axis, k, c};
                found = true;
            }
        }
    }
    return bestChoice;
}

TEST(Cuts, chosenCutsEqualBruteForceOverAllCandidates) {
    std::mt19937 rng(21);
    for (int trial = 0; trial < 6; ++trial) {
        const int w = 2 + int(rng() % 20), h = 1 + int(rng() % 12);
        const EnvMap map = trial % 2 ? testutil::spottyMap(w, h, rng()) : testutil::randomMap(w, h, rng());
        const SummedAreaTable sat = buildSatReference(map);
        const CpuCutEvaluator eval(sat);
        for (Method m : {Method::MedianCut, Method::Variance}) {
            // Every box of the map (small maps only).
            for (int y0 = 0; y0 < h; ++y0)
                for (int y1 = y0 + 1; y1 <= h; ++y1)
                    for (int x0 = 0; x0 < w; ++x0)
                        for (int x1 = x0 + 1; x1 <= w; ++x1) {
                            const Box b{x0, y0, x1, y1};
                            const CutChoice got = eval.bestCut(m, b), want = bruteForceBest(sat, m, b);
                            ASSERT_EQ(got, want) << methodName(m) << " box " << boxString(b);
                        }
        }
    }
}

TEST(Cuts, varianceCutIsOptimalOnTheSkyRegions) {
    const Partition p = run(sky256Sat(), Method::Variance, Split::Dfs, 64);
    for (int i : p.splits) {
        const PartitionNode& nd = p.nodes[size_t(i)];
        EXPECT_EQ(nd.cut, bruteForceBest(sky256Sat(), Method::Variance, nd.box)) << boxString(nd.box);
    }
}

TEST(Cuts, zeroEnergyBoxesAreBisectedNotShaved) {
    const EnvMap map = testutil::blackMap(64, 32);
    const SummedAreaTable sat = buildSatReference(map);
    for (Method m : {Method::MedianCut, Method::Variance}) {
        const CutChoice c = CpuCutEvaluator(sat).bestCut(m, {0, 0, 64, 32});
        EXPECT_EQ(c.axis, 0);
        EXPECT_EQ(c.position, 32);
        EXPECT_EQ(c.cost, 0.0);
    }
    // All-black: defined, tiling, equal-sized regions from geometric bisection.
    for (Split s : {Split::Dfs, Split::Greedy}) {
        const Partition p = run(sat, Method::Variance, s, 16);
        EXPECT_EQ(p.produced(), 16);
        EXPECT_EQ(p.totalEnergy, 0.0);
        EXPECT_TRUE(tilesExactly(p.leaves, 64, 32));
        for (const Box& b : p.leaves) EXPECT_EQ(b.area(), 64 * 32 / 16) << boxString(b);
    }
}

TEST(Cuts, greedySetsAreNested) {
    const int nmax = 200;
    for (Method m : {Method::MedianCut, Method::Variance}) {
        const Partition full = run(sky256Sat(), m, Split::Greedy, nmax);
        ASSERT_EQ(full.produced(), nmax);
        ASSERT_EQ(full.splits.size(), size_t(nmax - 1));
        auto asMap = [](const std::vector<Box>& v) {
            std::map<std::tuple<int, int, int, int>, int> s;
            for (const Box& b : v) ++s[{b.x0, b.y0, b.x1, b.y1}];
            return s;
        };
        std::vector<Box> prev = full.leavesAtCount(1);
        for (int n = 1; n <= nmax; ++n) {
            const std::vector<Box> cur = full.leavesAtCount(n);
            ASSERT_EQ(cur.size(), size_t(n));
            // An independent run for count n gives the same set, in the same order.
            const Partition alone = run(sky256Sat(), m, Split::Greedy, n);
            ASSERT_EQ(alone.leaves, cur) << methodName(m) << " n=" << n;
            if (n == 1) continue;
            // n-1 -> n: exactly one leaf replaced by its two children.
            auto a = asMap(prev), b = asMap(cur);
            std::vector<Box> removed, added;
            for (auto& [k, c] : a)
                if (!b.count(k)) removed.push_back({std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k)});
            for (auto& [k, c] : b)
                if (!a.count(k)) added.push_back({std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k)});
            ASSERT_EQ(removed.size(), 1u) << "n=" << n;
            ASSERT_EQ(added.size(), 2u) << "n=" << n;
            const PartitionNode& split = full.nodes[size_t(full.splits[size_t(n - 2)])];
            EXPECT_EQ(split.box, removed[0]);
            EXPECT_EQ(added[0].area() + added[1].area(), removed[0].area());
            std::vector<Box> halves = {full.nodes[size_t(split.child)].box, full.nodes[size_t(split.child + 1)].box};
            EXPECT_TRUE((halves[0] == added[0] && halves[1] == added[1]) || (halves[0] == added[1] && halves[1] == added[0]));
            prev = cur;
        }
    }
}

TEST(Cuts, greedySplitsTheLeafOfLargestCost) {
    for (Method m : {Method::MedianCut, Method::Variance}) {
        const Partition p = run(sky256Sat(), m, Split::Greedy, 64);
        for (size_t s = 0; s < p.splits.size(); ++s) {
            const PartitionNode& chosen = p.nodes[size_t(p.splits[s])];
            for (const Box& b : p.leavesAtCount(int(s) + 1)) {
                if (b.area() < 2) continue;
                const double c = m == Method::MedianCut ? sky256Sat().boxSum(SAT_L, b) : boxMoments(sky256Sat(), b).variance;
                EXPECT_LE(c, chosen.priority) << "step " << s;
            }
        }
    }
}

TEST(Cuts, greedyBatchSizeDoesNotChangeTheResult) {
    for (Method m : {Method::MedianCut, Method::Variance}) {
        const Partition a = run(sky256Sat(), m, Split::Greedy, 300, 1);
        const Partition b = run(sky256Sat(), m, Split::Greedy, 300, 64);
        const Partition c = run(sky256Sat(), m, Split::Greedy, 300, 100000);
        EXPECT_EQ(a.leaves, b.leaves);
        EXPECT_EQ(a.leaves, c.leaves);
        EXPECT_EQ(a.splits, b.splits);
        EXPECT_EQ(a.stats.regionsEvaluated, 299);  // batch 1 evaluates exactly the split leaves
        EXPECT_EQ(a.stats.evaluatorCalls, 299);
        EXPECT_LT(b.stats.evaluatorCalls, a.stats.evaluatorCalls / 4);
        EXPECT_GE(b.stats.regionsEvaluated, 299);
    }
}

TEST(Cuts, zeroEnergyLeafIsNeverSplitBeforeAPositiveOne) {
    // Energy only in a 4x4 patch: greedy must shatter the patch to single pixels before it
    // touches any of the black area.
    EnvMap map = testutil::blackMap(32, 16);
    for (int v = 6; v < 10; ++v)
        for (int u = 10; u < 14; ++u) map.pixel(u, v)[1] = 1.0f + float(u + v);
    const SummedAreaTable sat = buildSatReference(map);
    for (Method m : {Method::MedianCut, Method::Variance}) {
        const Partition p = run(sat, m, Split::Greedy, 100);
        EXPECT_TRUE(tilesExactly(p.leaves, 32, 16));
        for (size_t s = 0; s < p.splits.size(); ++s) {
            const PartitionNode& chosen = p.nodes[size_t(p.splits[s])];
            if (chosen.energy > 0) continue;
            for (const Box& b : p.leavesAtCount(int(s) + 1)) {
                if (sat.boxSum(SAT_L, b) > 0) {
                    EXPECT_EQ(b.area(), 1) << methodName(m) << " step " << s << " " << boxString(b);
                }
            }
        }
        int lit = 0;
        for (const Box& b : p.leaves) lit += sat.boxSum(SAT_L, b) > 0;
        EXPECT_EQ(lit, 16) << methodName(m);
    }
}

TEST(Cuts, countAboveWhatTheMapYieldsIsClampedWithAWarning) {
    const EnvMap map = testutil::randomMap(16, 8, 2);
    const SummedAreaTable sat = buildSatReference(map);
    const Partition g = run(sat, Method::MedianCut, Split::Greedy, 5000);
    EXPECT_EQ(g.produced(), 128);
    EXPECT_TRUE(g.clamped);
    EXPECT_EQ(g.warning, "requested 5000 lights, the map yields at most 128 (one per pixel)");
    EXPECT_TRUE(tilesExactly(g.leaves, 16, 8));
    for (const Box& b : g.leaves) EXPECT_EQ(b.area(), 1);

    const Partition d = run(sat, Method::Variance, Split::Dfs, 1024);
    EXPECT_TRUE(d.clamped);
    EXPECT_LE(d.produced(), 128);
    EXPECT_NE(d.warning.find("requested 1024 lights"), std::string::npos) << d.warning;
    EXPECT_TRUE(tilesExactly(d.leaves, 16, 8));

    const SummedAreaTable one = buildSatReference(testutil::constantMap(1, 1, 2.0f));
    const Partition p = run(one, Method::Variance, Split::Dfs, 4);
    EXPECT_EQ(p.produced(), 1);
    EXPECT_TRUE(p.clamped);
}

TEST(Cuts, leavesAtCountRejectsOutOfRange) {
    const Partition p = run(sky256Sat(), Method::MedianCut, Split::Greedy, 10);
    EXPECT_THROW(p.leavesAtCount(0), std::logic_error);
    EXPECT_THROW(p.leavesAtCount(11), std::logic_error);
    EXPECT_EQ(p.leavesAtCount(10), p.leaves);
}

TEST(Cuts, dfsPrefixesAreTheShallowerLevels) {
    const Partition deep = run(sky256Sat(), Method::Variance, Split::Dfs, 64);
    for (int k = 0; k <= 5; ++k) EXPECT_EQ(deep.leavesAtCount(1 << k), run(sky256Sat(), Method::Variance, Split::Dfs, 1 << k).leaves);
}

// A pluggable evaluator sees level-sized batches in dfs and bounded batches in greedy.
class RecordingEvaluator : public CutEvaluator {
public:
    explicit RecordingEvaluator(const SummedAreaTable& sat) : cpu_(sat) {}
    void bestCuts(Method m, const std::vector<Box>& regions, std::vector<CutChoice>& out) override {
        batchSizes.push_back(regions.size());
        cpu_.bestCuts(m, regions, out);
    }
    std::vector<size_t> batchSizes;

private:
    CpuCutEvaluator cpu_;
};

TEST(Cuts, customEvaluatorIsCalledInBatches) {
    RecordingEvaluator rec(sky256Sat());
    PartitionOptions o;
    o.method = Method::Variance;
    o.count = 32;
    const Partition d = partitionMap(sky256Sat(), o, rec);
    EXPECT_EQ(rec.batchSizes, (std::vector<size_t>{1, 2, 4, 8, 16}));
    EXPECT_EQ(d.leaves, run(sky256Sat(), Method::Variance, Split::Dfs, 32).leaves);
    EXPECT_EQ(d.stats.regionsEvaluated, 31);
    int64_t candidates = 0;
    for (int i : d.splits) candidates += candidateCount(Method::Variance, 256, 128, d.nodes[size_t(i)].box);
    EXPECT_EQ(d.stats.candidatesEvaluated, candidates);

    rec.batchSizes.clear();
    o.split = Split::Greedy;
    o.count = 500;
    o.batch = 16;
    const Partition g = partitionMap(sky256Sat(), o, rec);
    EXPECT_EQ(g.leaves, run(sky256Sat(), Method::Variance, Split::Greedy, 500).leaves);
    for (size_t s : rec.batchSizes) EXPECT_LE(s, 16u);
    EXPECT_EQ(int(rec.batchSizes.size()), g.stats.evaluatorCalls);
}

TEST(Cuts, cutCostRejectsPositionsOutsideTheBox) {
    const Box b{10, 10, 20, 15};
    EXPECT_THROW(cutCost(sky256Sat(), Method::Variance, b, 0, 10), std::logic_error);
    EXPECT_THROW(cutCost(sky256Sat(), Method::Variance, b, 1, 15), std::logic_error);
    EXPECT_THROW(cutCost(sky256Sat(), Method::Variance, b, 2, 12), std::logic_error);
    EXPECT_GE(cutCost(sky256Sat(), Method::MedianCut, b, 0, 15), 0.0);
}

TEST(Cuts, namesParseBack) {
    for (Method m : {Method::MedianCut, Method::Variance}) EXPECT_EQ(parseMethod(methodName(m)), m);
    for (Split s : {Split::Dfs, Split::Greedy}) EXPECT_EQ(parseSplit(splitName(s)), s);
    for (Centroid c : {Centroid::Sphere, Centroid::ThetaPhi}) EXPECT_EQ(parseCentroid(centroidName(c)), c);
    EXPECT_FALSE(parseMethod("Median"));
}

TEST(Cuts, satWithoutCutChannelsIsRejected) {
    const SummedAreaTable sat = buildSatReference(testutil::randomMap(8, 4, 1), kLightChannels);
    PartitionOptions o;
    EXPECT_THROW(partitionMap(sat, o), std::logic_error);
}

}  // namespace
}  // namespace envlight
