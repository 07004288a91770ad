#include "gpu/raster/raster_impl.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

static_assert(kHiPoints == int(RASTER_HI_POINTS), "shade.frag reads split_sum.h's L_hi points");

namespace {

std::string mib(double bytes) { return std::to_string(int64_t(std::ceil(bytes / (1 << 20)))) + " MiB"; }

ImageDesc shadowArrayDesc(int res, int layers) {
    ImageDesc d;
    d.format = kShadowDepthFormat;
    d.width = d.height = uint32_t(res);
    d.layers = uint32_t(layers);
    d.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    d.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
    d.arrayView = true;  // sampler2DArray even for one light
    return d;
}

}  // namespace

void createLayerTargets(Context& ctx, VkRenderPass pass, ShadowArray& a) {
    const Image& image = a.image.get();
    for (uint32_t i = 0; i < image.desc.layers; ++i) {
        a.views.push_back(createLayerView(ctx, image, i));
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = pass;
        fi.attachmentCount = 1;
        fi.pAttachments = &a.views.back();
        fi.width = image.desc.width;
        fi.height = image.desc.height;
        fi.layers = 1;
        VkFramebuffer fb;
        VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &fb));
        a.framebuffers.push_back(fb);
    }
}

void destroyShadowArray(Context& ctx, ShadowArray& a) {
    for (VkFramebuffer f : a.framebuffers) vkDestroyFramebuffer(ctx.device, f, nullptr);
    for (VkImageView v : a.views) vkDestroyImageView(ctx.device, v, nullptr);
    a.framebuffers.clear();
    a.views.clear();
    a.image.reset();
}

RasterRenderer::Impl::ShadowResolution RasterRenderer::Impl::shadowResolutionFor(int n) const {
    // With the concentrated loop the sun's shadow comes from its own maps (sunResolution), and the
    // ordinary maps hold only the rest of the sky, whose shadows are soft sums of many dim lights:
    // kSunLoopMapResolution does for them (`bench render` gives the same errors as with 1024^2
    // maps, for less shadow pass).
    ShadowResolution s;
    s.wanted = opt.shadowResolution > 0 ? opt.shadowResolution
               : concentrated.loop       ? std::min(kSunLoopMapResolution, autoShadowResolution(n))
                                        : autoShadowResolution(n);
    int r = std::min<int>(s.wanted, int(ctx.props.limits.maxImageDimension2D));
    const double avail = 0.5 * double(deviceBudgetLeft(ctx) + (shadows.maps.image ? shadows.maps.image->allocSize : 0));
    const double maxAlloc = ctx.maxAllocation ? double(ctx.maxAllocation) : INFINITY;
    auto bytes = [&](int res) { return double(res) * res * 2.0 * n * 1.02; };  // D16, + driver padding
    while (r > 16 && (bytes(r) > avail || bytes(r) > maxAlloc)) r /= 2;
    s.fits = !(bytes(r) > avail || bytes(r) > maxAlloc);
    s.res = r;
    s.bytes = bytes(r);
    return s;
}

int RasterRenderer::Impl::chooseShadowResolution(int n) {
    const ShadowResolution s = shadowResolutionFor(n);
    if (!s.fits)
        throw VulkanError("out of device memory: " + std::to_string(n) + " shadow maps do not fit even at " +
                              std::to_string(s.res) + "x" + std::to_string(s.res),
                          VK_ERROR_OUT_OF_DEVICE_MEMORY);
    if (s.res != s.wanted)
        notes.push_back("shadow maps lowered from " + std::to_string(s.wanted) + " to " + std::to_string(s.res) +
                        " texels to fit device memory (" + std::to_string(n) + " maps, " + mib(s.bytes) + ")");
    return s.res;
}

void RasterRenderer::Impl::prepareShadows() {
    int n = int(shadows.groups.size());
    // Incremental: room up to the next power of two p >= n, so a growing count keeps its maps. A
    // new array for n = p (the viewer starts at 64) gets room for 2p, so that the slider's next
    // step up need not move every layer into a larger array (the copy, a device wait and new
    // framebuffers: a large part of a slider step on lavapipe), up to the caller's most
    // lights (RasterOptions::maxIncrementalLights) and only where the larger array's maps are not
    // coarser (automatic resolution, memory). An array kept from before keeps its size on the same
    // terms.
    int layers = n;
    if (opt.incrementalShadows) {
        int p = 1;
        while (p < n) p *= 2;
        auto noCoarser = [&](int more) {
            const ShadowResolution exact = shadowResolutionFor(p), roomy = shadowResolutionFor(more);
            return roomy.fits && roomy.res == exact.res;
        };
        layers = p;
        if (shadows.maps.image && shadows.maps.image->desc.layers >= uint32_t(n)) {
            const int kept = int(shadows.maps.image->desc.layers);
            if (kept == p || noCoarser(kept)) layers = kept;
        } else if (p == n && (opt.maxIncrementalLights <= 0 || 2 * n <= opt.maxIncrementalLights) &&
                   2 * n <= int(ctx.props.limits.maxImageArrayLayers) && noCoarser(2 * n)) {
            layers = 2 * n;
        }
    }
    const int r = chooseShadowResolution(layers);
    if (!shadows.maps.image || r != shadows.res || (opt.incrementalShadows ? shadows.maps.image->desc.layers < uint32_t(n)
                                                              : shadows.maps.image->desc.layers != uint32_t(n))) {
        n = layers;  // every layer gets a view and a framebuffer
        vkDeviceWaitIdle(ctx.device);
        // Incremental growth at the same resolution (the slider past a power of two) keeps the
        // drawn layers: copied into the larger array instead of redrawn (a copy costs a small
        // fraction of drawing them again).
        OwnedImage old;
        if (opt.incrementalShadows && shadows.maps.image && r == shadows.res) old = std::move(shadows.maps.image);
        if (!old) shadows.layerClip.clear();
        shadows.undefined = opt.incrementalShadows;  // a full redraw gives every layer its layout
        destroyShadowArray(ctx, shadows.maps);  // the sun maps' array lives on across this growth
        ImageDesc d = shadowArrayDesc(r, n);
        if (opt.incrementalShadows) d.usage |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        shadows.maps.image = OwnedImage(ctx, createImage(ctx, d));
        shadows.res = r;
        if (old) {
            copyShadowLayers(old.get());
            shadows.undefined = false;
        }
        createLayerTargets(ctx, pipes.shadowPass, shadows.maps);
        frame.descriptorsDirty = true;
    }
}

// 3072, or the maps' own resolution where that is finer (7 layers of 3072^2: 126 MiB), within the
// device's limit and half the memory left; 0 where even the maps' own resolution does not fit
// (the concentrated loop then reads the ordinary maps).
int RasterRenderer::Impl::sunResolution() const {
    if (!opt.sunMaps) return 0;
    int r = std::min<int>(std::max(shadows.res, kSunMapResolution), int(ctx.props.limits.maxImageDimension2D));
    const double avail = 0.5 * double(deviceBudgetLeft(ctx) + (sun.maps.image ? sun.maps.image->allocSize : 0));
    const double maxAlloc = ctx.maxAllocation ? double(ctx.maxAllocation) : INFINITY;
    auto bytes = [&](int res) { return double(res) * res * 2.0 * kMaxConcentratedMaps * 1.02; };
    while (r > shadows.res && (bytes(r) > avail || bytes(r) > maxAlloc)) r /= 2;
    return bytes(r) > avail || bytes(r) > maxAlloc ? 0 : r;
}

void RasterRenderer::Impl::prepareSunShadows(int res) {
    if (res == 0 || (sun.maps.image && int(sun.maps.image->desc.width) == res)) return;
    vkDeviceWaitIdle(ctx.device);
    destroyShadowArray(ctx, sun.maps);
    sun.layerClip.clear();
    sun.drawn = false;
    sun.maps.image = OwnedImage(ctx, createImage(ctx, shadowArrayDesc(res, kMaxConcentratedMaps)));
    createLayerTargets(ctx, pipes.shadowPass, sun.maps);
    sun.undefined = true;
    frame.descriptorsDirty = true;
}

// Copies every layer of from (SHADER_READ_ONLY) into the first layers of the new array and leaves
// the whole new array SHADER_READ_ONLY; shadows.layerClip keeps saying which layers are valid.
void RasterRenderer::Impl::copyShadowLayers(const Image& from) {
    VkCommandBuffer cmd = beginOneShot(ctx);
    imageBarrier(cmd, from, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                 VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_TRANSFER_READ_BIT);
    imageBarrier(cmd, shadows.maps.image.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    VkImageCopy region{};
    region.srcSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, from.desc.layers};
    region.dstSubresource = region.srcSubresource;
    region.extent = {from.desc.width, from.desc.height, 1};
    vkCmdCopyImage(cmd, from.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, shadows.maps.image->image,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    imageBarrier(cmd, shadows.maps.image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                 VK_ACCESS_SHADER_READ_BIT);
    submitAndWait(ctx, cmd);
}

std::vector<double> RasterRenderer::Impl::penumbraRadii() {
    if (environment.map.width <= 0) return {};
    // A bounded cache: a long viewer session or a bench over many sets starts afresh.
    if (shadows.radiusCache.size() > 65536) shadows.radiusCache.clear();
    auto key = [](const Light& L) {
        return std::tuple(L.region.x0, L.region.y0, L.region.x1, L.region.y1, L.direction.x, L.direction.y, L.direction.z);
    };
    std::vector<Light> missing;
    for (const Light& L : lights)
        if (!shadows.radiusCache.count(key(L))) missing.push_back(L);
    const std::vector<double> fresh = energyAngularRadii(environment.map, missing);
    for (size_t i = 0; i < missing.size(); ++i) shadows.radiusCache[key(missing[i])] = fresh[i];
    std::vector<double> out;
    for (const Light& L : lights) out.push_back(shadows.radiusCache[key(L)]);
    return out;
}

    // Which lights share which shadow map. Incremental mode keeps one map per light, so that a
    // slider step redraws the maps of the lights that changed, not a regrouped set.
void RasterRenderer::Impl::groupLights() {
    std::vector<double> radii = penumbraRadii();
    if (radii.empty())
        for (const Light& L : lights) radii.push_back(regionAngularRadius(L));
    const int maxGroups = opt.incrementalShadows ? int(lights.size())
                          : opt.shadowGroups > 0 ? opt.shadowGroups
                                                 : kDefaultShadowGroups;
    // Whether shade.frag's concentrated loop runs with these lights: there will be concentrated
    // maps (chooseConcentratedMaps: a light with h >= 1/2, every light being in a group), and
    // their PCSS is on. Known here, before the maps are sized (chooseShadowResolution).
    concentrated.hiShares = concentratedShares();
    const std::vector<float>& h = concentrated.hiShares;
    const bool anyHi = splitSumOn() && std::any_of(h.begin(), h.end(), [](float share) { return share >= 0.5f; });
    const int tapBudget = opt.tapBudget > 0 ? opt.tapBudget : kDefaultTapBudget;
    const bool loopAhead = opt.shadows && anyHi &&
                           ((opt.softShadows && tapsFor(std::min(int(lights.size()), std::max(1, maxGroups)), tapBudget).soft) ||
                            opt.softConcentrated);
    // Without that loop every map is one hard tap (or PCSS sized by the group's radius), so the
    // bright lights' spread must go into maps of their own (ShadowGroupSeeding); with it, the
    // sun's pieces are best kept in the few maps it softens over their L_hi.
    shadows.groups = groupLightsForShadows(lights, radii, std::max(1, maxGroups),
                                           loopAhead ? ShadowGroupSeeding::Energy : ShadowGroupSeeding::EnergySquared);
    concentrated.loop = opt.shadows && anyHi && (tapCounts().soft || opt.softConcentrated);
}

// Map record (shade.frag) of a fit at res x res texels, in layer `layer` of its array; its lights
// (range.x, .y) are the caller's. nearDepth: the least depth of anything drawn into the map
// (ShadowFit::areaNearDepth where the ground is left out, else 0).
static RasterShadow shadowRecord(const ShadowFit& fit, const glm::dvec3& direction, double angularRadius, int res, uint32_t layer,
                                 double nearDepth) {
    RasterShadow g{};
    auto row = [&](int r) { return glm::vec4(fit.clip[0][r], fit.clip[1][r], fit.clip[2][r], fit.clip[3][r]); };
    g.clipRow0 = row(0);
    g.clipRow1 = row(1);
    g.clipRow2 = row(2);
    const double tu = fit.extentU / res, tv = fit.extentV / res, range = fit.depthRange;
    // Constant bias: half a texel of depth, in depth units, and at least one step of the
    // 16-bit map (its rounding is at most half a step) for maps much deeper than wide.
    g.direction = glm::vec4(glm::vec3(glm::normalize(direction)), float(std::max(0.5 * std::max(tu, tv) / range, 1.0 / 65535.0)));
    // Where PCSS's search starts (shade.frag visibility), less a step of the 16-bit map: no
    // blocker lies nearer, so the search need only cover the penumbra of a blocker there.
    g.penumbra = glm::vec4(float(range * std::tan(angularRadius)), float(std::max(nearDepth - 1.0 / 65535.0, 0.0)), 0.0f, 0.0f);
    // Receiver slope per texel: dot(n, axisU) tu / (n.l range), and axisU = row0 * (extentU / 2).
    g.texel = glm::vec4(float(tu), float(tv), float(0.5 * fit.extentU * tu / range), float(0.5 * fit.extentV * tv / range));
    g.range = glm::uvec4(0, 0, layer, 0);
    return g;
}

// A light's weight in its sun map's source (the source's direction and radius, its kernel): its
// L_hi energy where L_hi is most of its light (h >= 1/2, chooseConcentratedMaps), else 0.
static double sunSourceWeight(float h, const Light& L) {
    return h >= 0.5f ? std::max(double(h) * std::max(L.luminance, 0.0), 1e-30) : 0.0;
}

// The PCSS kernel of sun map record r (RasterFrame.sunKernel), from the L_hi points of group G's
// lights holding L_hi (HiLobe::points, each light's weight its L_hi energy) taken together
// (hiQuadrature). Why not a disc: the sun's pieces are not discs and the sun is not uniform; a
// disc of the right RMS radius has short tails, and its penumbra came out too steep on the lit
// side (bench_scene's trimmed error lay along those edges). Geometry: from the receiver toward
// direction l, the map's depth falls by t (-row2 . l) and uv moves by t (row0 . l, row1 . l) / 2,
// so a blocker dz above the receiver in depth shades it from l at uv offset dz K(l), K(l) =
// (row0 . l, row1 . l) / (2 (-row2 . l)); exact for a blocker at one depth (PCSS's assumption).
void RasterRenderer::Impl::appendSunKernel(const RasterShadow& r, const ShadowGroup& G, const std::vector<float>& hi,
                                           std::vector<glm::vec4>& out) const {
    const glm::dvec3 r0(r.clipRow0), r1(r.clipRow1), r2(r.clipRow2);
    std::vector<WeightedPoint> pts;
    for (int k : G.members) {
        const Light& L = lights[size_t(k)];
        const double w = sunSourceWeight(hi[size_t(k)], L) / kHiPoints;
        if (w == 0) continue;
        const HiLobe& lobe = size_t(k) < concentrated.hiLobes.size() ? concentrated.hiLobes[size_t(k)] : HiLobe{};
        for (const glm::vec3& p : lobe.points) {
            const glm::dvec3 l = glm::length(p) > 0.0f ? glm::dvec3(p) : glm::normalize(L.direction);
            const double down = -glm::dot(r2, l);
            if (down > 0) pts.push_back({0.5 * glm::dot(r0, l) / down, 0.5 * glm::dot(r1, l) / down, w});
        }
    }
    const PlaneQuadrature q = hiQuadrature(std::move(pts));
    auto point = [&](int k) { return size_t(k) < q.points.size() ? glm::vec2(q.points[size_t(k)]) : glm::vec2(0.0f); };
    for (int k = 0; k < RASTER_HI_POINTS; k += 2) out.push_back(glm::vec4(point(k), point(k + 1)));  // two per vec4
}

void RasterRenderer::Impl::uploadLights() {
    std::vector<RasterLight> gpuLights;
    concentrated.hiDiscMax = 0.0f;
    const std::vector<float>& hi = concentrated.hiShares;  // groupLights
    chooseConcentratedMaps(hi);
    std::vector<RasterShadow> gpu(shadows.groups.size());
    // The concentrated maps' L_hi as one source (its direction and radius), for the sun maps.
    std::vector<CombinedSource> hiSource(shadows.groups.size());
    shadows.clips.resize(shadows.groups.size());
    shadows.skipGround.assign(shadows.groups.size(), 1);
    shadows.oneTap.assign(shadows.groups.size(), 0);
    ground.input.maps.assign(shadows.groups.size(), GroundTileMap{});
    double totalLuminance = 0;
    for (const Light& L : lights) totalLuminance += std::max(L.luminance, 0.0);
    for (size_t i = 0; i < shadows.groups.size(); ++i) {
        const ShadowGroup& G = shadows.groups[i];
        for (int k : G.members) {
            const Light& L = lights[size_t(k)];
            if (!groundCannotOcclude(geometry.shadowBox, glm::normalize(L.direction))) shadows.skipGround[i] = 0;
            const glm::vec3 dir(glm::normalize(L.direction));
            // L_hi's points; a light without L_hi keeps all of them at its direction.
            const HiLobe lobe = hi[size_t(k)] > 0.0f && size_t(k) < concentrated.hiLobes.size() ? concentrated.hiLobes[size_t(k)] : HiLobe{};
            concentrated.hiDiscMax = std::max(concentrated.hiDiscMax, lobe.extent);
            RasterLight g{glm::vec4(dir, 0.0f), glm::vec4(float(L.rgb[0]), float(L.rgb[1]), float(L.rgb[2]), hi[size_t(k)]), {}};
            for (int p = 0; p < RASTER_HI_POINTS; ++p)
                g.hiPoints[p] = glm::vec4(glm::length(lobe.points[size_t(p)]) > 0.0f ? lobe.points[size_t(p)] : dir, 0.0f);
            gpuLights.push_back(g);
        }
        const double a = std::min(G.angularRadius, kMaxPenumbraAngle);
        // Padded for the penumbra even with hard shadows, so --soft/--hard toggles the
        // shading alone.
        const ShadowFit fit = fitShadow(G.direction, geometry.shadowBox.area, geometry.shadowBox.depth, penumbraPad(geometry.shadowBox.area, a));
        shadows.clips[i] = glm::mat4(fit.clip);
        gpu[i] = shadowRecord(fit, G.direction, a, shadows.res, uint32_t(i), shadows.skipGround[i] ? fit.areaNearDepth : 0.0);
        gpu[i].range.x = uint32_t(gpuLights.size() - G.members.size());
        gpu[i].range.y = uint32_t(G.members.size());
        // RasterOptions::pcssMinShare (the map lists put such a map with the one-tap lookups:
        // uploadMapLists).
        double share = 0;
        for (int k : G.members) share += std::max(lights[size_t(k)].luminance, 0.0);
        shadows.oneTap[i] = share < opt.pcssMinShare * totalLuminance;
        // The concentrated part's maps: the penumbra of L_hi alone (the sun's, not its region's),
        // its members' L_hi taken together. A group holding several pieces of the sun (beyond 64
        // lights) spreads their L_hi over their offsets as well as their own radii: with the
        // largest piece's radius alone the penumbra was a third too narrow at 256 lights (its
        // pixels held most of bench_scene's trimmed error). The ordinary map, where it stands in
        // for the sun map, sees that source from its own direction: the RMS angle about a point
        // delta off the mean grows to sqrt(rms^2 + delta^2), so the radius to sqrt(r^2 + 2 delta^2).
        if (std::find(concentrated.maps.begin(), concentrated.maps.end(), uint32_t(i)) != concentrated.maps.end()) {
            std::vector<glm::dvec3> d;
            std::vector<double> w, r;
            for (int k : G.members)
                if (const double wk = sunSourceWeight(hi[size_t(k)], lights[size_t(k)]); wk > 0) {
                    d.push_back(glm::normalize(lights[size_t(k)].direction));
                    w.push_back(wk);
                    r.push_back(size_t(k) < concentrated.hiRadius.size() ? double(concentrated.hiRadius[size_t(k)]) : 0.0);
                }
            hiSource[i] = combineSources(d, w, r);
            const double delta = std::atan2(glm::length(glm::cross(hiSource[i].direction, glm::normalize(G.direction))),
                                            glm::dot(hiSource[i].direction, glm::normalize(G.direction)));
            const double ah = std::sqrt(hiSource[i].angularRadius * hiSource[i].angularRadius + 2 * delta * delta);
            hiSource[i].angularRadius = std::min(hiSource[i].angularRadius, kMaxPenumbraAngle);
            gpu[i].penumbra.x = float(fit.depthRange * std::tan(std::min(ah, kMaxPenumbraAngle)));
        }
        GroundTileMap& gm = ground.input.maps[i];
        gm.direction = glm::normalize(G.direction);
        for (int k : G.members) gm.lights.push_back(glm::normalize(lights[size_t(k)].direction));
        gm.texel = std::max(fit.extentU, fit.extentV) / shadows.res;
        gm.groundDrawn = !shadows.skipGround[i];
    }
    // The concentrated part's maps once more, for shade.frag's concentrated loop (records G + s):
    // at the sun array's resolution, layer s, fitted with the pad of their own (L_hi's) penumbra
    // rather than their region's (at 64 lights about 10 times wider); or, where that array does
    // not fit, the ordinary maps.
    sun.res = sunResolution();
    sun.clips.clear();
    sun.kernel.clear();
    for (size_t s = 0; s < concentrated.maps.size(); ++s) {
        const uint32_t g = concentrated.maps[s];
        RasterShadow r = gpu[g];
        if (sun.res) {
            const CombinedSource& src = hiSource[g];
            const ShadowFit fit = fitShadow(src.direction, geometry.shadowBox.area, geometry.shadowBox.depth,
                                            penumbraPad(geometry.shadowBox.area, src.angularRadius));
            sun.clips.push_back(glm::mat4(fit.clip));
            r = shadowRecord(fit, src.direction, src.angularRadius, sun.res, uint32_t(s), shadows.skipGround[g] ? fit.areaNearDepth : 0.0);
            r.range.x = gpu[g].range.x, r.range.y = gpu[g].range.y;
        }
        gpu.push_back(r);
        appendSunKernel(r, shadows.groups[g], hi, sun.kernel);
    }
    sun.drawn = false;
    // Room for the ground's records (prepareGroundRecords), one per ordinary map.
    shadows.hostShadows.assign(gpu.begin(), gpu.begin() + std::ptrdiff_t(shadows.groups.size()));
    ground.recordBase = uint32_t(gpu.size());
    gpu.resize(gpu.size() + shadows.groups.size(), RasterShadow{});
    ground.recordsValid = false;
    auto upload = [&](OwnedBuffer& b, const void* data, size_t bytes) {
        if (!b->buffer || b->size < bytes) {
            vkDeviceWaitIdle(ctx.device);
            b.reset();
            b = OwnedBuffer(ctx, createTexelBuffer(ctx, bytes, VK_FORMAT_R32G32B32A32_UINT, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                   MemoryUse::Device));
            frame.descriptorsDirty = true;
        }
        uploadToBuffer(ctx, b.get(), data, bytes);
    };
    upload(shadows.lightBuffer, gpuLights.data(), gpuLights.size() * sizeof(RasterLight));
    shadows.hostLights = gpuLights;
    ground.litValid = false;
    upload(shadows.shadowBuffer, gpu.data(), gpu.size() * sizeof(RasterShadow));
    shadows.lightsDirty = false;
}

void RasterRenderer::Impl::recordShadowPass(VkCommandBuffer cmd) {
    shadows.mapsDrawn = recordLayers(cmd, shadows.maps.image.get(), shadows.undefined, shadows.layerClip, shadows.clips,
                                     shadows.maps.framebuffers, shadows.skipGround);
}

// The maps of one shadow array: first a layout for every layer of a new array (all of them are
// sampled through the array view, drawn or not), then each map whose layer does not hold it
// (incremental: drawn[i], the clip layer i was last drawn with); returns how many were drawn.
int RasterRenderer::Impl::recordLayers(VkCommandBuffer cmd, const Image& array, bool& undefined, std::vector<glm::mat4>& drawn,
                                       const std::vector<glm::mat4>& clips, const std::vector<VkFramebuffer>& framebuffers,
                                       const std::vector<char>& noGround) {
    if (undefined) {
        imageBarrier(cmd, array, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                     VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT, 0);
        undefined = false;
    }
    int n = 0;
    if (drawn.size() < clips.size()) drawn.resize(clips.size(), glm::mat4(0.0f));
    for (size_t i = 0; i < clips.size(); ++i) {
        if (opt.incrementalShadows && drawn[i] == clips[i]) continue;  // still valid
        drawn[i] = clips[i];
        ++n;
        recordMap(cmd, framebuffers[i], int(array.desc.width), clips[i], noGround[i] != 0);
    }
    return n;
}

// A map drawn into a framebuffer of res x res texels, without the ground where it cannot occlude.
void RasterRenderer::Impl::recordMap(VkCommandBuffer cmd, VkFramebuffer fb, int res, const glm::mat4& clip, bool noGround) {
    VkClearValue clear{};
    clear.depthStencil = {1.0f, 0};
    const VkViewport vp{0, 0, float(res), float(res), 0, 1};
    const VkRect2D scissor{{0, 0}, {uint32_t(res), uint32_t(res)}};
    const VkDeviceSize zero = 0;
    VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    bi.renderPass = pipes.shadowPass;
    bi.framebuffer = fb;
    bi.renderArea = scissor;
    bi.clearValueCount = 1;
    bi.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.shadow);
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
    vkCmdBindVertexBuffers(cmd, 0, 1, &geometry.positions->buffer, &zero);
    vkCmdBindIndexBuffer(cmd, geometry.indices->buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdPushConstants(cmd, pipes.shadowLayout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4), &clip);
    // Every mesh in one call (depth has no materials), but the ground where it cannot
    // occlude this map's lights (shadow_setup.h): two calls around its index range.
    if (geometry.groundCount && noGround) {
        if (geometry.groundFirst) vkCmdDrawIndexed(cmd, geometry.groundFirst, 1, 0, 0, 0);
        const uint32_t after = geometry.groundFirst + geometry.groundCount;
        if (after < geometry.indexCount) vkCmdDrawIndexed(cmd, geometry.indexCount - after, 1, after, 0, 0);
    } else {
        vkCmdDrawIndexed(cmd, geometry.indexCount, 1, 0, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
}

// The concentrated part's maps again, into the sun array (layer s: concentrated.maps[s]). In
// incremental mode (the viewer's slider) a layer drawn with the same clip since the geometry last
// changed holds its map already: a slider step rarely moves the sun's pieces.
void RasterRenderer::Impl::recordSunPass(VkCommandBuffer cmd) {
    std::vector<char> noGround(concentrated.maps.size());
    for (size_t s = 0; s < concentrated.maps.size(); ++s) noGround[s] = shadows.skipGround[concentrated.maps[s]];
    sun.mapsDrawn = recordLayers(cmd, sun.maps.image.get(), sun.undefined, sun.layerClip, sun.clips, sun.maps.framebuffers,
                                 noGround);
    sun.drawn = true;
}

}  // namespace envlight::gpu
