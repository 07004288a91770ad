// RasterOptions::incrementalShadows (the viewer's slider path): only changed lights redraw
// their maps, and the image is exactly what a renderer drawing every map gives.
#include <gtest/gtest.h>

#include "core/lights/light_slots.h"
#include "core/lights/cuts.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/sky.h"
#include "gpu/raster.h"
#include "gpu/test_context.h"

namespace envlight::gpu {
namespace {

class RasterIncremental : public GpuTest {};

TEST_F(RasterIncremental, RedrawsOnlyChangedMapsAndMatchesAFullRedraw) {
    const EnvMap map = makeDefaultSky(256, 128);
    const SummedAreaTable sat = buildSatFast(map, kAllChannels, Weighting::Exact);
    PartitionOptions po;
    po.method = Method::Variance;
    po.split = Split::Greedy;
    po.count = 32;
    const Partition p = partitionMap(sat, po);
    const Scene scene = makeDefaultScene();
    auto lightsAt = [&](int n) { return computeLights(sat, slotRegions(p, n)); };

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

}  // namespace
}  // namespace envlight::gpu
