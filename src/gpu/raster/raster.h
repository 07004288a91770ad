// The Vulkan raster renderer: a scene lit by N directional lights with one shadow map each,
// rendered headless into a linear HDR image (read back to the host).
//
// Passes (one command buffer per render(), submitted and waited for):
//   shadow   only when the lights, the geometry or the shadow resolution changed: per shadow
//            map (one per light; past RasterOptions::shadowGroups lights, one per group of
//            lights with nearby directions, core/render/shadow_groups.h), one render pass into its
//            layer of a D16 2D-array image, an orthographic view fitted to the scene bounds along
//            the map's direction (core/render/shadow_setup.h), slope-scaled rasterisation bias;
//   shading  a depth pre-pass, then the geometry once per pixel (EQUAL depth test): Lambert + GGX
//            of core/render/brdf.h summed over all lights, each map's visibility (PCSS or one
//            2x2 PCF tap: two pipeline variants) applied to the sum of its lights, two-sided;
//            then the environment map (bilinear) as background where nothing was drawn.
//            With the box pixel filter at twice the size, averaged 2x2 (RasterOptions::pixelFilter).
// Camera-only changes re-run the shading pass alone (shadowPasses() counts the rebuilds).
//
// Soft shadows: each light stands for a patch of sky; its angular radius a (energyAngularRadii
// when the map is known, else regionAngularRadius) sets the penumbra: a blocker search over the
// widest penumbra an occluder could cast, then a PCF disk of radius (receiver - blocker) tan a.
// Tap counts follow tapsFor() (lavapipe's loop-iteration limit and the per-pixel cost).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/envmap.h"
#include "core/lights/lights.h"
#include "core/scene/scene.h"
#include "core/render/pixel_filter.h"
#include "core/render/shadow_setup.h"
#include "gpu/vk/device.h"

namespace envlight::gpu {

struct RasterOptions {
    int shadowResolution = 0;  // 0: autoShadowResolution(N); lowered (with a note) to fit memory
    bool softShadows = true;   // false: one bilinear PCF tap per light (--hard)
    // With hard shadows, the shadow maps of the lights that carry the map's concentrated part
    // (the sun; split-sum on) still get PCSS: the sun's penumbra is most of a hard render's
    // error against the reference. false (--no-soft-sun): one tap for every map, the fastest.
    bool softConcentrated = true;
    // The concentrated part's maps drawn again at twice the resolution for that loop (with soft
    // shadows too); false: it reads the ordinary maps (raster_impl.h SunShadowState).
    bool sunMaps = true;
    bool shadows = true;       // false: no occlusion at all (furnace tests)
    bool specular = true;      // false: Lambert only (furnace tests)
    // Split-sum specular (core/render/split_sum.h) for GGX lobes narrower than the lights'
    // spacing: a GGX-prefiltered mip chain of the map and a BRDF table, scaled by the lights'
    // shadowed / unshadowed specular; the lights keep the diffuse term and the shadows. false:
    // the pure light-set specular of the report.
    bool splitSum = true;
    int samples = 1;           // MSAA: 1 (pixel centres, like the reference renderer) or 4
    // Centre: one shading per pixel, at its centre (with samples > 1, MSAA: silhouettes are
    // averaged, but shadow edges and shading inside a surface are not). Box: the average over
    // the pixel's square, as path tracers' ground truths give: 2x2 pixel centres per pixel
    // (the image rendered at twice the size and averaged on read-back), so an edge's covered
    // fraction is within 1/4, shadows and shading included; with samples 4 as well, silhouettes
    // get 16. Per-sample shading of 4x MSAA would be cheaper, but on lavapipe its PCSS shadows
    // came out several per cent darker than the pixel-centre path every test checks.
    PixelFilter pixelFilter = PixelFilter::Centre;
    // The background (the map where no geometry is) bilinear between texel centres, repeating in
    // phi and clamped in theta; false: the nearest texel (the goldens were made so).
    bool bilinearBackground = true;
    int tapBudget = 0;         // soft-shadow taps per pixel over all lights; 0: kDefaultTapBudget
    // Soft shadows: a shadow map whose lights carry less than this share of the set's light
    // (luminance, Light::luminance) gets one PCF tap instead of PCSS, and reaches no further than
    // a hard tap (the ground tiles). Its shadow is at most that share of the unshadowed light deep,
    // so its penumbra's shape hardly shows, while PCSS's reach made most of the soft frame's
    // lookups. 0: PCSS for every map.
    double pcssMinShare = kDefaultPcssMinShare;
    // Keep shadow maps across setLights(): a layer is redrawn only when its light's shadow
    // frustum changed (or the geometry or resolution did), and the layer array grows in powers
    // of two instead of following the count exactly. For the viewer's slider, whose nested light
    // sets keep each light at its index (core/lights/light_slots.h): N -> N+1 redraws two maps.
    bool incrementalShadows = false;
    // With incrementalShadows: the most lights a later set will have (the viewer's slider
    // maximum), so that no room for more maps is made past it; 0: not known.
    int maxIncrementalLights = 0;
    // Shadow maps at most (core/render/shadow_groups.h): past this many lights, lights with nearby
    // directions share one map (and one visibility lookup per pixel); 0: kDefaultShadowGroups
    // (64). Not with incrementalShadows, which keeps one map per light.
    int shadowGroups = 0;
    // Per 16x16 screen tile of the ground, skip the maps whose lights are below its horizon and
    // the lookups of maps that cannot shadow it (core/render/ground_tiles.h). The image is the
    // same either way up to the order of the sums; false for the tests that compare.
    bool groundTiles = true;
    // With groundTiles, on a flat ground with exact normals and a rough lobe (alpha >=
    // kGroundLitMinAlpha, gpu/raster/raster_impl.h): the lit maps' terms from one table of the view
    // direction (core/render/ground_lit.h) instead of a loop over them; the image moves by the
    // table's interpolation error (bounded by raster_ground_tiles_test).
    // false for the tests that compare the tiles' images exactly.
    bool groundTable = true;
};

struct RasterImage {
    EnvMap rgb;                // linear radiance, row 0 at the top
    std::vector<float> alpha;  // geometry's coverage: 1 or 0 at the pixel centre, the resolved fraction with MSAA
};

struct RasterStats {
    double shadowMs = 0;    // GPU time of the last shadow pass (0 if this render had none)
    double shadingMs = 0;   // GPU time of the last shading pass (geometry + background)
    bool shadowRebuilt = false;  // the last render() ran the shadow pass
    int shadowMapsDrawn = 0;     // layers that pass redrew (all lights, unless incrementalShadows)
    int shadowResolution = 0;
    int shadowMaps = 0;          // one per light, or per group of lights past RasterOptions::shadowGroups
    int shadowLayers = 0;        // of the ordinary maps' array: shadowMaps, or more (incrementalShadows' room)
    int blockerTaps = 0, filterTaps = 0;
    int samples = 1;             // MSAA samples per rendered pixel (RasterOptions::samples)
    int supersample = 1;         // rendered pixels per output pixel, per axis: 2 with the box filter
    bool soft = false;      // PCSS in use (soft requested and the tap budget allows it)
    int concentratedSoftMaps = 0;  // hard shadows: maps that still got PCSS (softConcentrated)
    int oneTapMaps = 0;            // soft shadows: maps with one tap instead (RasterOptions::pcssMinShare)
    int sunMapsDrawn = 0;          // the concentrated part's finer maps drawn by the last render
    int sunResolution = 0;         // their resolution, where the last render read them (0: it did not)
    size_t shadowBytes = 0;
    // Ground tiles (RasterOptions::groundTiles): tile-map pairs looked up, lit without a lookup,
    // skipped as below the horizon; all 0 when the scene has no ground or the option is off.
    int64_t groundLookups = 0, groundLit = 0, groundSkipped = 0;
    bool groundTable = false;  // the ground's lit maps came from its table (RasterOptions::groundTable)
};

class RasterRenderer {
public:
    RasterRenderer(Context& ctx, const RasterOptions& options = {});
    ~RasterRenderer();
    RasterRenderer(const RasterRenderer&) = delete;
    RasterRenderer& operator=(const RasterRenderer&) = delete;

    // Uploads the geometry (shadow maps go stale). Throws InputError for a scene without
    // triangles.
    void setScene(const Scene& scene);
    // The background, uploaded as an RGBA32F texture (halved until it fits the device's
    // maxImageDimension2D and a quarter of the memory budget, with a note). Also refines the
    // lights' penumbra sizes (energyAngularRadii), which pad the shadow rectangles: the shadow
    // maps are redrawn on the next render().
    void setEnvironment(const EnvMap& map);
    // Shadow maps go stale. Throws std::invalid_argument for no lights or more lights than the
    // device's maxImageArrayLayers.
    void setLights(const std::vector<Light>& lights);
    // Only the shading pass re-runs. validateCamera() it first (core/scene/scene.h).
    void setCamera(const Camera& camera);
    void setSoftShadows(bool soft);  // shading only
    void setSplitSum(bool on);       // RasterOptions::splitSum; the shadow maps stay

    // Throws std::logic_error unless a scene, lights and a camera were set.
    RasterImage render();

    const RasterStats& stats() const { return stats_; }
    int shadowPasses() const { return shadowPasses_; }
    // Things the user should know (resolution lowered, map downsampled), newest last.
    const std::vector<std::string>& notes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    RasterStats stats_;
    int shadowPasses_ = 0;
};

}  // namespace envlight::gpu
