// RasterOptions::incrementalShadows (the viewer's slider path): only changed lights redraw
// their maps, and the image is exactly what a renderer drawing every map gives.
#include <gtest/gtest.h>

#include <memory>

#include "core/lights/light_test_util.h"
#include "gpu/raster/raster.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu {
namespace {

class RasterIncremental : public GpuTest {};

TEST_F(RasterIncremental, RedrawsOnlyChangedMapsAndMatchesAFullRedraw) {
    const testutil::NestedSkySets sets(32);
    const EnvMap& map = sets.map;
    const Scene scene = makeDefaultScene();
    auto lightsAt = [&](int n) { return sets.at(n); };

    RasterOptions ro;
    ro.shadowResolution = 128;
    ro.softShadows = true;
    ro.incrementalShadows = true;
    // Both renderers see the same scene, map and camera: only the shadow-map reuse differs.
    auto prepare = [&](RasterRenderer& r) {
        r.setScene(scene);
        r.setEnvironment(map);
        r.setCamera(defaultCamera(scene, 96, 64));
    };
    RasterRenderer inc(ctx(), ro);
    prepare(inc);

    inc.setLights(lightsAt(5));
    inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 5);
    inc.setLights(lightsAt(6));  // within the 8-layer array: one slot changed, one new
    inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 2);
    inc.setLights(lightsAt(6));  // the same set again
    inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 0);
    EXPECT_GT(inc.stats().sunResolution, 0);  // the sun's maps in the concentrated loop ...
    EXPECT_EQ(inc.stats().sunMapsDrawn, 0);    // ... kept too
    inc.setLights(lightsAt(5));  // back down: slot 5 unused, the split slot reverts
    inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 1);
    inc.setLights(lightsAt(8));  // the 8-layer array full: three new slots, two split ones
    inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 5);
    inc.setLights(lightsAt(9));  // past the array: the drawn layers are copied into a 16-layer one
    const RasterImage grown = inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 2);
    inc.setLights(lightsAt(12));  // every slot of 5..9 was split on the way to 12
    const RasterImage a = inc.render();
    inc.setLights(lightsAt(11));
    inc.render();
    inc.setLights(lightsAt(12));  // 12's map of slot 11 was kept
    const RasterImage b = inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 1);

    ro.incrementalShadows = false;
    RasterRenderer full(ctx(), ro);
    prepare(full);
    full.setLights(lightsAt(12));
    const RasterImage want = full.render();
    EXPECT_EQ(full.stats().shadowMapsDrawn, 12);
    EXPECT_EQ(a.rgb.rgb, want.rgb.rgb);  // bit-identical: no stale or misplaced map
    full.setLights(lightsAt(9));
    EXPECT_EQ(grown.rgb.rgb, full.render().rgb.rgb);  // the copied layers are the drawn ones
    EXPECT_EQ(b.rgb.rgb, want.rgb.rgb);

    inc.setScene(scene);  // new geometry: everything is stale
    inc.render();
    EXPECT_EQ(inc.stats().shadowMapsDrawn, 12);
    EXPECT_GT(inc.stats().sunMapsDrawn, 0);  // the sun maps as well
}

// A new array for a power-of-two count (the viewer starts at 64) has room for the next step up,
// so that step draws its two maps instead of copying every layer into a larger array; but not
// where the larger array would get coarser maps (automatic resolution: 1024^2 up to 64 maps, 640^2
// for 128).
TEST_F(RasterIncremental, aPowerOfTwoCountGetsRoomForTheNextStepUnlessThatCoarsensTheMaps) {
    const testutil::NestedSkySets sets(64);
    const EnvMap& map = sets.map;
    const Scene scene = makeDefaultScene();
    auto lightsAt = [&](int n) { return sets.at(n); };
    auto renderer = [&](int res, int maxLights = 0) {
        RasterOptions ro;
        ro.shadowResolution = res;
        ro.incrementalShadows = true;
        ro.maxIncrementalLights = maxLights;
        ro.softShadows = false;  // and no PCSS for the sun: no concentrated loop, whose maps
        ro.softConcentrated = false;  // are 512^2 whatever the count
        auto r = std::make_unique<RasterRenderer>(ctx(), ro);
        r->setScene(scene);
        r->setEnvironment(map);
        r->setCamera(defaultCamera(scene, 16, 16));
        return r;
    };

    std::unique_ptr<RasterRenderer> fixed = renderer(128);
    fixed->setLights(lightsAt(8));
    fixed->render();
    EXPECT_EQ(fixed->stats().shadowLayers, 16);
    const size_t bytes8 = fixed->stats().shadowBytes;
    fixed->setLights(lightsAt(9));
    fixed->render();
    EXPECT_EQ(fixed->stats().shadowMapsDrawn, 2);
    EXPECT_EQ(fixed->stats().shadowLayers, 16);
    EXPECT_EQ(fixed->stats().shadowBytes, bytes8);  // the same array: nothing copied

    std::unique_ptr<RasterRenderer> capped = renderer(128, 8);  // no room past the caller's most lights
    capped->setLights(lightsAt(8));
    capped->render();
    EXPECT_EQ(capped->stats().shadowLayers, 8);

    std::unique_ptr<RasterRenderer> six = renderer(128);  // not a power of two: 8 layers are room
    six->setLights(lightsAt(6));
    six->render();
    EXPECT_EQ(six->stats().shadowLayers, 8);

    std::unique_ptr<RasterRenderer> automatic = renderer(0);
    automatic->setLights(lightsAt(64));
    automatic->render();
    EXPECT_EQ(automatic->stats().shadowResolution, 1024);
    EXPECT_EQ(automatic->stats().shadowLayers, 64);  // exactly: 128 would be 640^2
}

}  // namespace
}  // namespace envlight::gpu
