// The viewer's window-free parts: count snapping, the orbit camera, screenshot names and the worker's ordering.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include <glm/geometric.hpp>

#include "app/view/orbit_camera.h"
#include "app/view/panel.h"
#include "app/view/thumbnail.h"
#include "app/view/view_options.h"
#include "app/view/worker.h"
#include "core/lights/cuts.h"
#include "core/lights/light_test_util.h"

namespace envlight::view {
namespace {

// The thumbnail's map part is made once and each light set is drawn onto a copy: every set's
// thumbnail is the one renderPreview makes for it alone, whichever sets came before.
TEST(ThumbnailCache, eachLightSetGetsItsOwnPreviewOnTheSharedBase) {
    const testutil::NestedSkySets sets(16);
    const EnvMap& map = sets.map;
    ThumbnailCache cache;
    PreviewOptions opt;
    opt.maxWidth = 100;  // reduced by 3: the regions' lines and markers land on reduced pixels
    opt.markerRadius = 2;
    for (int n : {16, 4, 9, 16}) {
        const std::vector<Light> lights = sets.at(n);
        const Rgb8Image want = renderPreview(map, lights, opt);
        const Rgb8Image got = cache.draw(map, lights, opt);
        ASSERT_EQ(got.width, want.width);
        EXPECT_EQ(got.pixels, want.pixels) << n << " lights";
    }
    const Rgb8Image none = cache.draw(map, {}, opt);
    EXPECT_EQ(none.pixels, previewBase(map, opt).pixels);  // no set left its lines behind
}

// The base follows the options it is made from: another exposure (the panel's, once a user
// sets one) or reduction gives the thumbnail renderPreview makes with them, not the old base.
TEST(ThumbnailCache, anotherExposureOrReductionMakesItsOwnBase) {
    const testutil::NestedSkySets sets(9);
    const std::vector<Light> lights = sets.at(9);
    ThumbnailCache cache;
    PreviewOptions opt;
    opt.maxWidth = 100;
    (void)cache.draw(sets.map, lights, opt);
    for (const auto& [exposure, maxWidth] : {std::pair{4.0, 100}, std::pair{4.0, 60}, std::pair{0.0, 100}}) {
        opt.exposure = exposure;
        opt.maxWidth = maxWidth;
        const Rgb8Image want = renderPreview(sets.map, lights, opt);
        const Rgb8Image got = cache.draw(sets.map, lights, opt);
        ASSERT_EQ(got.width, want.width) << exposure << " " << maxWidth;
        EXPECT_EQ(got.pixels, want.pixels) << exposure << " " << maxWidth;
    }
}

// Greedy takes any count within 1..max; dfs the power of two nearest in log terms, within the max.
TEST(Panel, snapCountClampsToTheRangeAndRoundsDfsToTheNearestPowerOfTwo) {
    EXPECT_EQ(snapCount(5, Split::Greedy, 1024), 5);
    EXPECT_EQ(snapCount(0, Split::Greedy, 1024), 1);
    EXPECT_EQ(snapCount(5000, Split::Greedy, 1024), 1024);
    EXPECT_EQ(snapCount(5, Split::Dfs, 1024), 4);
    EXPECT_EQ(snapCount(6, Split::Dfs, 1024), 8);  // log2(6) = 2.58
    EXPECT_EQ(snapCount(1000, Split::Dfs, 1024), 1024);
    EXPECT_EQ(snapCount(1000, Split::Dfs, 600), 512);
    EXPECT_EQ(snapCount(1, Split::Dfs, 1024), 1);
}

TEST(OrbitCamera, roundTripsTurnsAtAFixedDistanceStopsAtItsLimitsAndPansInTheViewPlane) {
    const Scene scene = makeDefaultScene();
    const Camera c = defaultCamera(scene, 640, 360);
    OrbitCamera o = OrbitCamera::from(c, scene);
    const Camera back = o.toCamera(640, 360);
    EXPECT_NEAR(glm::length(back.eye - c.eye), 0.0, 1e-9);
    EXPECT_NEAR(glm::length(back.target - c.target), 0.0, 1e-12);
    EXPECT_NO_THROW(validateCamera(back, scene));
    // Turning keeps the distance; dragging far up stops short of the pole.
    const double d = o.distance;
    o.rotate(300, -5000, 360);
    EXPECT_NEAR(glm::length(o.eye() - o.target), d, 1e-9);
    EXPECT_LE(std::abs(o.pitch), OrbitCamera::kMaxPitch);
    EXPECT_NO_THROW(validateCamera(o.toCamera(640, 360), scene));
    // A wheel step is 10% closer; dolly stops at the limits.
    o.dolly(1);
    EXPECT_NEAR(o.distance, 0.9 * d, 1e-9);
    o.dolly(-1e4);
    EXPECT_NEAR(o.distance, o.maxDistance, 1e-9);
    // Panning moves the target in the view plane: the viewing direction is unchanged.
    OrbitCamera p = OrbitCamera::from(c, scene);
    const glm::dvec3 f0 = glm::normalize(p.target - p.eye());
    p.pan(100, 50, 360);
    EXPECT_GT(glm::length(p.target - c.target), 0.01);
    EXPECT_NEAR(glm::length(glm::normalize(p.target - p.eye()) - f0), 0.0, 1e-9);
}

TEST(ViewOptions, screenshotPathAddsTheCountBeforeTheExtensionOnlyForSeveralCounts) {
    EXPECT_EQ(screenshotPath("out.png", 16, 1), "out.png");
    EXPECT_EQ(screenshotPath("out.png", 16, 3), "out_16.png");
    EXPECT_EQ(screenshotPath("/tmp/a/shot.png", 1, 2), "/tmp/a/shot_1.png");
}

TEST(Worker, RunsJobsInOrderAndHandsResultsToDrain) {
    std::atomic<int> wakes{0};
    Worker w([&] { ++wakes; });
    std::vector<int> got;
    for (int i = 0; i < 5; ++i)
        w.post([&w, &got, i] { w.toMain([&got, i] { got.push_back(i); }); });
    for (int k = 0; k < 200 && got.size() < 5; ++k) {
        w.drain();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 3, 4}));
    EXPECT_GE(wakes.load(), 5);
    for (int k = 0; k < 200 && w.busy(); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_FALSE(w.busy());
}

}  // namespace
}  // namespace envlight::view
