// `envlight bench irradiance` as a user runs it: the table's shape, its numbers against the
// library computed here, and the same numbers on every run.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_test_util.h"
#include "core/lights/cuts.h"
#include "core/lights/irradiance.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/sky.h"

namespace envlight {
namespace {

using testing::CliRun;
using testing::runCli;

// The table without its heading's timing: everything after the first "(".
std::string withoutTiming(const std::string& out) {
    const size_t open = out.find('(');
    const size_t close = out.find(',', open);
    return open == std::string::npos || close == std::string::npos ? out : out.substr(0, open) + out.substr(close);
}

TEST(BenchIrradianceCli, printsEachMethodSplitAndCountWithTheLibrarysErrorsReproducibly) {
    const std::string args = "--cpu bench irradiance builtin:sky:128x64 --counts 4,6 --normals 256";
    const CliRun a = runCli(args, "ENVLIGHT_VULKAN_LOADER=/nonexistent/libvulkan.so.1");  // no Vulkan needed
    ASSERT_EQ(a.code, 0) << a.out;
    const CliRun b = runCli(args);
    ASSERT_EQ(b.code, 0) << b.out;
    EXPECT_EQ(withoutTiming(a.out), withoutTiming(b.out));

    std::istringstream lines(a.out);
    std::string heading;
    std::getline(lines, heading);
    EXPECT_EQ(heading.rfind("builtin:sky:128x64 128x64 (SAT and reference ", 0), 0u) << heading;
    EXPECT_NE(heading.find("256 normals): irradiance relative RMS error (max)"), std::string::npos) << heading;

    const EnvMap map = makeDefaultSky(128, 64);
    const SummedAreaTable sat = buildSatFast(map);
    IrradianceOptions io;
    io.normals = 256;
    const IrradianceReference ref(map, io);
    int rows = 0;
    for (Split s : {Split::Dfs, Split::Greedy})
        for (Method m : {Method::MedianCut, Method::Variance}) {
            std::string row;
            ASSERT_TRUE(std::getline(lines, row)) << a.out;
            ++rows;
            SCOPED_TRACE(row);
            char method[16] = {}, split[16] = {};
            ASSERT_EQ(std::sscanf(row.c_str(), " %15s %15s", method, split), 2);
            EXPECT_STREQ(method, methodName(m));
            EXPECT_STREQ(split, splitName(s));
            PartitionOptions po;
            po.method = m;
            po.split = s;
            po.count = 4;
            const IrradianceError e = ref.evaluate(computeLights(sat, partitionMap(sat, po).leaves));
            char cell[64];
            std::snprintf(cell, sizeof cell, "N=4    %.4f (%.4f)", e.relRms, e.maxRel);
            EXPECT_NE(row.find(cell), std::string::npos) << "expected " << cell;
            EXPECT_GT(e.relRms, 0.0);  // four lights do not reproduce a sky exactly
            if (s == Split::Dfs) {
                EXPECT_NE(row.find("N=6    (dfs: not 2^k)"), std::string::npos);
            } else {
                po.count = 6;
                const IrradianceError e6 = ref.evaluate(computeLights(sat, partitionMap(sat, po).leaves));
                std::snprintf(cell, sizeof cell, "N=6    %.4f (%.4f)", e6.relRms, e6.maxRel);
                EXPECT_NE(row.find(cell), std::string::npos) << "expected " << cell;
            }
        }
    EXPECT_EQ(rows, 4);
    std::string extra;
    EXPECT_FALSE(std::getline(lines, extra)) << extra;
}

TEST(BenchIrradianceCli, rejectsABadCountOrMapWithTheDocumentedCodes) {
    EXPECT_EQ(runCli("--cpu bench irradiance builtin:sky:32x16 --counts 0").code, 2);
    EXPECT_EQ(runCli("--cpu bench irradiance /nonexistent/map.exr").code, 1);
}

}  // namespace
}  // namespace envlight
