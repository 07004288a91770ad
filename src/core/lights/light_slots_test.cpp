// Stable light slots over nested partitions (light_slots.h): the set for n + 1 is the set for n
// with one slot changed and one appended, and as a set it equals the partition's leaves.
#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "core/lights/cuts.h"
#include "core/lights/light_slots.h"
#include "core/lights/light_test_util.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight {
namespace {

bool sameSet(std::vector<Box> a, std::vector<Box> b) {
    auto key = [](const Box& x, const Box& y) { return std::tie(x.x0, x.y0, x.x1, x.y1) < std::tie(y.x0, y.y0, y.x1, y.y1); };
    std::sort(a.begin(), a.end(), key);
    std::sort(b.begin(), b.end(), key);
    return a == b;
}

class Slots : public ::testing::TestWithParam<std::pair<Method, Split>> {};

TEST_P(Slots, NestedSetsKeepEverySlotButOne) {
    const EnvMap map = makeDefaultSky(128, 64);
    const SummedAreaTable sat = buildSatFast(map, kAllChannels, Weighting::Exact);
    PartitionOptions po;
    po.method = GetParam().first;
    po.split = GetParam().second;
    po.count = 128;
    const Partition p = partitionMap(sat, po);
    ASSERT_GE(maxCount(p), 64);  // dfs median cut stops where regions get to 1 pixel
    std::vector<Box> prev;
    for (int n = 1; n <= maxCount(p); ++n) {
        const std::vector<Box> s = slotRegions(p, n);
        ASSERT_EQ(int(s.size()), n);
        EXPECT_TRUE(sameSet(s, p.leavesAtCount(n))) << n;
        if (n > 1) {
            // n - 1 -> n: slot n - 1 is new and exactly one earlier slot changed (the split one).
            int changed = 0;
            for (int i = 0; i < n - 1; ++i) changed += !(s[size_t(i)] == prev[size_t(i)]);
            EXPECT_EQ(changed, 1) << n;
        }
        prev = s;
    }
    EXPECT_THROW(slotRegions(p, 0), std::logic_error);
    EXPECT_THROW(slotRegions(p, maxCount(p) + 1), std::logic_error);
}

INSTANTIATE_TEST_SUITE_P(Methods, Slots,
                         ::testing::Values(std::pair{Method::Variance, Split::Greedy},
                                           std::pair{Method::MedianCut, Split::Greedy},
                                           std::pair{Method::MedianCut, Split::Dfs}),
                         [](const ::testing::TestParamInfo<std::pair<Method, Split>>& p) {
                             return std::string(methodName(p.param.first)) + "_" + splitName(p.param.second);
                         });

TEST(Slots, DfsPowersOfTwoAreFullLevels) {
    const EnvMap map = makeDefaultSky(128, 64);
    const SummedAreaTable sat = buildSatFast(map, kAllChannels, Weighting::Exact);
    PartitionOptions po = testutil::partitionOptions(Method::Variance, Split::Dfs, 64);
    const Partition big = partitionMap(sat, po);
    for (int n : {1, 2, 4, 8, 16, 32}) {
        po.count = n;
        EXPECT_TRUE(sameSet(slotRegions(big, n), partitionMap(sat, po).leaves)) << n;
    }
}

}  // namespace
}  // namespace envlight
