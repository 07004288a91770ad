// Private to the raster renderer: its state, in parts by what owns them, and the steps render()
// runs. Each part is a plain struct whose resources are made and dropped together:
//   SceneGeometry     the scene's buffers and draws (uploadScene; raster_inputs.cpp)
//   EnvironmentState  the background texture and its map (uploadEnvironment; raster_inputs.cpp)
//   SplitSumState     the map's split-sum parts: prefiltered L_lo, the BRDF table, L_hi's pixels
//                     (prepareSplitSum; raster_inputs.cpp)
//   ConcentratedState what L_hi makes of the current lights: shares, lobes, the concentrated maps
//                     (concentratedShares, chooseConcentratedMaps; raster_inputs.cpp)
//   ShadowState       the lights' grouping into maps, their records and the map array
//                     (groupLights, uploadLights, prepareShadows, the shadow pass; raster_shadows.cpp)
//   SunShadowState    the concentrated part's finer maps (raster_shadows.cpp)
//   GroundState       the map lists with the ground's tiles, its records and table (raster_ground.cpp)
//   FrameState        the camera, the targets, the frame constants and descriptors, the shading
//                     pass (raster.cpp)
#pragma once

#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <glm/mat4x4.hpp>

#include "core/render/ground_lit.h"
#include "core/render/ground_tiles.h"
#include "core/render/shadow_groups.h"
#include "core/render/shadow_setup.h"
#include "core/render/split_sum.h"
#include "gpu/vk/images.h"
#include "gpu/raster/raster.h"
#include "gpu/raster/raster_pipelines.h"
#include "gpu/vk/resources.h"
#include "gpu/vk/shaders.h"  // GpuTimer
#include "shared/raster_layout.h"

namespace envlight::gpu {

// Timestamp slots: shadow pass begin/end, shading pass begin/end.
enum : uint32_t { kTsShadow0 = 0, kTsShadow1 = 1, kTsShade0 = 2, kTsShade1 = 3, kTsCount = 4 };

struct Draw {
    uint32_t firstIndex = 0, indexCount = 0;  // into one index buffer of absolute vertex indices
    RasterMaterial material{};
};

// RGB levels (mips, level k half of level k - 1 in each axis), or with layers equal-sized layers of
// one array, as one RGBA32F texture (raster_inputs.cpp).
OwnedImage uploadTexture(Context& ctx, const std::vector<const EnvMap*>& levels, bool layers = false);
const EnvMap& black1x1();

struct SceneGeometry {
    OwnedBuffer positions, normals, indices;
    std::vector<Draw> draws;
    uint32_t indexCount = 0;  // every draw's triangles, contiguous: the shadow pass's one draw
    uint32_t groundFirst = 0, groundCount = 0;  // shadowBox.ground's indices (0 count: none)
    glm::dvec3 boundsMin{0.0}, boundsMax{0.0};
    ShadowBounds shadowBox;
    bool loaded = false;
};

// The texture and the full-resolution map for the penumbra sizes.
struct EnvironmentState {
    OwnedImage texture;
    EnvMap map;
};

// Split-sum specular (core/render/split_sum.h): the prefiltered map (0 levels: none) and the BRDF
// table, per map; the table once per renderer, on first use.
constexpr int kPrefilterWidth = 1024, kPrefilterLevels = 6, kPrefilterSamples = 32;
struct SplitSumState {
    OwnedImage prefiltered, brdfLut;
    int levels = 0;
    bool stale = true;            // a new map, not yet prepared (prepareSplitSum)
    double threshold = 0;         // the threshold T between L_hi and L_lo
    ConcentratedPixels hiPixels;  // L_hi's pixels, for the lights' shares
};

// The hard pipeline's counts for the concentrated loop: blocker search 8 taps; the filter is the
// kernel's RASTER_HI_POINTS points (any filter count >= 2 turns it on).
constexpr int kMaxConcentratedMaps = int(RASTER_MAX_CONCENTRATED), kConcentratedBlockerTaps = 8,
              kConcentratedFilterTaps = RASTER_HI_POINTS;
// Per light set (groupLights, uploadLights).
struct ConcentratedState {
    bool lightsConsistent = true;  // every light's region lies in the map (concentratedShares)
    std::vector<float> hiShares;   // per light, concentratedShares() (groupLights)
    std::vector<float> hiRadius;   // per light, its L_hi's angular radius (concentratedShares)
    std::vector<HiLobe> hiLobes;   // per light, its L_hi's extent and points (concentratedShares)
    float hiDiscMax = 0;           // the largest HiLobe::extent among the lights (uploadLights)
    // The shadow maps whose lights carry most of L_hi (chooseConcentratedMaps).
    std::vector<uint32_t> maps;
    // The concentrated part's maps go through shade.frag's loop of their own (PCSS, L_hi points,
    // sun maps): with soft shadows, or hard ones with RasterOptions::softConcentrated
    // (groupLights).
    bool loop = false;
};

// One array of shadow maps, with a view and a framebuffer per layer (the shadow pass draws one
// layer each): made by createLayerTargets once the image is, dropped by destroyShadowArray.
struct ShadowArray {
    OwnedImage image;
    std::vector<VkImageView> views;
    std::vector<VkFramebuffer> framebuffers;
};
void createLayerTargets(Context& ctx, VkRenderPass pass, ShadowArray& a);
void destroyShadowArray(Context& ctx, ShadowArray& a);

constexpr float kSlopeBias = 1.0f;  // RasterFrame.shadow.slopeBias
struct ShadowState {
    std::vector<ShadowGroup> groups;     // per shadow map: its lights (core/render/shadow_groups.h)
    std::vector<glm::mat4> clips;        // per shadow map, for the shadow pass
    std::vector<char> skipGround;        // per shadow map: groundCannotOcclude for every member
    std::vector<char> oneTap;            // per shadow map: one PCF tap even with PCSS (RasterOptions::pcssMinShare)
    OwnedBuffer lightBuffer, shadowBuffer;
    std::vector<RasterLight> hostLights;    // what lightBuffer holds (uploadLights)
    std::vector<RasterShadow> hostShadows;  // the ordinary maps' records, their lights' ranges too (uploadLights)
    ShadowArray maps;
    int res = 0;
    bool dirty = true;        // the maps must be redrawn
    bool lightsDirty = true;  // the light buffer must be rebuilt (fits, penumbrae)
    // incrementalShadows: the clip matrix each layer was last drawn with (empty: none valid).
    std::vector<glm::mat4> layerClip;
    int mapsDrawn = 0;
    bool undefined = false;  // a new array: layers never drawn still need a layout
    // energyAngularRadii per light region (a pass over the region's pixels, so over the whole
    // map per set: most of a slider step's time without it, and a pass over the map whenever the
    // same set is drawn again). Cleared with the map.
    std::map<std::tuple<int, int, int, int, double, double, double>, double> radiusCache;
};

// The concentrated part's maps again, finer (sunResolution), for shade.frag's concentrated
// loop: layer s holds ConcentratedState::maps[s], whose record is G + s. Why: the sun's shadow edge
// is a penumbra narrower than a texel of the ordinary maps, and on bench_scene most of the
// error left after its PCSS sits on that edge; finer maps for all lights would remove it too,
// but these are at most 7 maps. 3072^2 rather than 2048^2 since their kernels follow the sun's
// shape (appendSunKernel): `bench render`'s trimmed error on bench_scene drops again for a
// little more shadow pass, while 4096^2 gains little more for much more.
constexpr int kSunMapResolution = 3072, kSunLoopMapResolution = 512;
struct SunShadowState {
    ShadowArray maps;
    int res = 0;             // the records' resolution (uploadLights); 0: the ordinary maps
    bool drawn = false;      // maps holds the current concentrated maps
    bool undefined = false;
    std::vector<glm::mat4> clips;   // per sun layer, its fit (uploadLights)
    std::vector<glm::vec4> kernel;  // per sun layer, its PCSS kernel, as RasterFrame.sunKernel
    // incrementalShadows: the clip each sun layer was last drawn with (empty: none valid).
    std::vector<glm::mat4> layerClip;
    int mapsDrawn = 0;
};

// At 64^2 texels the lookup's worst error, relative to the largest sum, is 7e-3 at alpha 1,
// 6e-2 at 0.5 and 0.5 at 0.25, at views within a degree of the horizon (ground_lit_test);
// the images move by relRMSE 3e-4 at most (raster_ground_tiles_test). Narrower lobes loop.
constexpr int kGroundLitRes = 64;
constexpr double kGroundLitMinAlpha = 0.5;
struct GroundState {
    // The ground's draw (-1: none) and what classifyGroundTiles needs of the scene (uploadScene).
    int draw = -1;
    GroundTilesInput input;
    // Per draw, the shadow maps its pixels loop over (RasterMaterial::maps): block 0 every map,
    // then the ground's tiles (core/render/ground_tiles.h). Rebuilt every render (the camera).
    OwnedBuffer mapLists;
    GroundTiles tiles;
    int oneTapListed = 0;  // of the maps, those the lists look up with one tap (uploadMapLists)
    // The ground's table (core/render/ground_lit.h, RasterOptions::groundTable).
    OwnedImage lit;            // 2 layers: L_hi's part, L_lo's part (1x1 black: none)
    GroundLitTable table;      // the frame constants of the current one
    GroundLitCache litCache;   // its lights' terms, kept across light sets
    std::vector<uint32_t> litSet;
    bool litValid = false;     // table matches the lights, the set and the side
    // The ground's hard lookups (shade_ground.glsl groundVisibility): per ordinary map g, record
    // recordBase + g holds its lookup for the ground's normal on the camera's side.
    uint32_t recordBase = 0;
    bool recordsValid = false;
    glm::dvec3 recordsFacing{0.0};
};

// The colour, depth (and resolve) targets and the readback buffer: made together at the
// camera's size (prepareTargets), dropped by destroyFrameTargets.
struct FrameTargets {
    OwnedImage color, depth, resolve;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    OwnedBuffer readback;
    int width = 0, height = 0;
};
void destroyFrameTargets(Context& ctx, FrameTargets& t);

struct FrameState {
    Camera camera;
    bool haveCamera = false;
    FrameTargets targets;
    OwnedBuffer ubo;  // RasterFrame
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
    bool descriptorsDirty = true;
};

struct RasterRenderer::Impl {
    Context& ctx;
    RasterOptions opt;
    RasterPipelines pipes;
    GpuTimer timer;
    std::vector<std::string> notes;
    std::vector<Light> lights;

    SceneGeometry geometry;
    EnvironmentState environment;
    SplitSumState splitSum;
    ConcentratedState concentrated;
    ShadowState shadows;
    SunShadowState sun;
    GroundState ground;
    FrameState frame;

    Impl(Context& c, const RasterOptions& o) : ctx(c), opt(o), timer(c, kTsCount) {}
    ~Impl();
    void init();

    // Inputs (raster_inputs.cpp).
    void uploadScene(const Scene& scene);
    void uploadEnvironment(const EnvMap& map);
    void uploadBrdfLut();
    void prepareSplitSum(const EnvMap& map);
    bool splitSumOn() const { return opt.splitSum && splitSum.levels > 0 && concentrated.lightsConsistent; }
    // Per light, L_hi's share h_i (core/render/split_sum.h) while splitSumOn(), else 1 (the lights
    // give the whole specular); sets lightsConsistent.
    std::vector<float> concentratedShares();
    // The shadow maps whose lights carry most of L_hi (h >= 1/2), by L_hi energy, at most
    // kMaxConcentratedMaps: the hard pipeline gives them PCSS (shade.frag). None unless
    // splitSumOn().
    void chooseConcentratedMaps(const std::vector<float>& hi);

    // Shadows (raster_shadows.cpp).
    // Resolution wanted, then lowered (by halving) until an array of n maps fits half of the
    // memory left (fits false: not even at 16^2). chooseShadowResolution: the same, with a note
    // where it was lowered; throws where it does not fit.
    struct ShadowResolution {
        int wanted = 0, res = 0;
        bool fits = false;
        double bytes = 0;
    };
    ShadowResolution shadowResolutionFor(int n) const;
    int chooseShadowResolution(int n);
    void prepareShadows();
    void copyShadowLayers(const Image& from);
    std::vector<double> penumbraRadii();
    // Which lights share which shadow map. Incremental mode keeps one map per light, so that a
    // slider step redraws the maps of the lights that changed, not a regrouped set.
    void groupLights();
    void uploadLights();
    void appendSunKernel(const RasterShadow& r, const ShadowGroup& G, const std::vector<float>& hi,
                         std::vector<glm::vec4>& out) const;
    int sunResolution() const;
    void prepareSunShadows(int res);
    void recordShadowPass(VkCommandBuffer cmd);
    void recordSunPass(VkCommandBuffer cmd);
    int recordLayers(VkCommandBuffer cmd, const Image& array, bool& undefined, std::vector<glm::mat4>& drawn,
                     const std::vector<glm::mat4>& clips, const std::vector<VkFramebuffer>& framebuffers,
                     const std::vector<char>& noGround);
    void recordMap(VkCommandBuffer cmd, VkFramebuffer fb, int res, const glm::mat4& clip, bool noGround);

    // The ground (raster_ground.cpp).
    void uploadMapLists(bool pcss, const std::vector<uint32_t>& apart);
    void prepareGroundRecords(const glm::dvec3& facing);
    // The ground's table (core/render/ground_lit.h, RasterOptions::groundTable) for the maps in
    // `maps`, the ground seen from `facing`: rebuilt when either or the lights change; false where
    // the ground cannot use one (its lobe narrower than kGroundLitMinAlpha, tilted normals).
    bool prepareGroundLit(const std::vector<uint32_t>& maps, const glm::dvec3& facing);

    // The frame (raster.cpp).
    void prepareTargets();
    void updateDescriptors();
    TapCounts tapCounts() const;
    void setDiscTaps(bool loop);
    RasterFrame frameConstants(const TapCounts& taps) const;
    void recordShadingPass(VkCommandBuffer cmd, uint32_t mode);  // a RasterShadeMode
};

}  // namespace envlight::gpu
