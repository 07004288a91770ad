#include "gpu/raster/raster_impl.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <cstring>

#include "core/image/map_filter.h"
#include "core/io/envmap_io.h"  // InputError
#include "core/render/split_sum.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

void RasterRenderer::Impl::uploadEnvironment(const EnvMap& map) {
    // RGBA32F texels; halve (2x2 box average) until within maxImageDimension2D and a quarter
    // of what the heap has left.
    EnvMap m = map;
    const uint32_t maxDim = ctx.props.limits.maxImageDimension2D;
    const VkDeviceSize budget = deviceBudgetLeft(ctx) + (environment.texture ? environment.texture->allocSize : 0);
    int halvings = 0;
    while ((uint32_t(m.width) > maxDim || uint32_t(m.height) > maxDim ||
            double(m.width) * m.height * 16 > double(budget) / 4) &&
           m.width > 1 && m.height > 1) {
        m = halveMap(m);
        ++halvings;
    }
    if (halvings)
        notes.push_back("background map downsampled from " + std::to_string(map.width) + "x" +
                        std::to_string(map.height) + " to " + std::to_string(m.width) + "x" +
                        std::to_string(m.height) + " to fit the device");
    environment.texture.reset();
    environment.texture = uploadTexture(ctx, {&m});
    // Split-sum: computed now if on, else when setSplitSum(true) asks (the chain is a pass over the
    // map and the prefiltering, worth skipping while split-sum is off).
    splitSum.stale = true;
    splitSum.levels = 0;
    if (opt.splitSum)
        prepareSplitSum(map);  // sets prefiltered
    else if (!splitSum.prefiltered)
        splitSum.prefiltered = uploadTexture(ctx, {&black1x1()});  // the descriptor needs an image
    frame.descriptorsDirty = true;
}

// Split-sum specular (core/render/split_sum.h): the threshold T, L_hi's pixels, and the
// GGX-prefiltered chain of the map's smooth part L_lo (from the full-resolution map, resampled to
// at most 1024 wide), one mip per roughness, down to 32 texels wide. Needs a 2:1 map at least 64
// wide (every lat-long map envlight loads in practice); otherwise the lights give the whole
// specular, with a note.
void RasterRenderer::Impl::prepareSplitSum(const EnvMap& map) {
    splitSum.stale = false;
    shadows.lightsDirty = frame.descriptorsDirty = true;  // the lights' shares, the chain's image
    splitSum.prefiltered.reset();
    splitSum.levels = 0;
    splitSum.threshold = map.width > 0 ? concentratedThreshold(map) : 0.0;
    splitSum.hiPixels = ConcentratedPixels(map, splitSum.threshold);
    int levels = 0;
    for (int w = std::min(map.width, kPrefilterWidth); w >= 32 && levels < kPrefilterLevels; w /= 2) ++levels;
    if (map.width == 2 * map.height && map.width >= 64 && levels >= 2) {
        const PrefilteredMap pm = prefilterEnvironment(smoothPart(map, splitSum.threshold, kPrefilterWidth), kPrefilterWidth,
                                                       levels, kPrefilterSamples);
        std::vector<const EnvMap*> mips;
        for (const EnvMap& lv : pm.levels) mips.push_back(&lv);
        splitSum.prefiltered = uploadTexture(ctx, mips);
        splitSum.levels = levels;
        if (splitSum.brdfLut->desc.width <= 1) uploadBrdfLut();  // once per renderer, on first use
    } else {
        splitSum.prefiltered = uploadTexture(ctx, {&black1x1()});
        if (map.width > 1)
            notes.push_back("split-sum specular needs a 2:1 map at least 64 wide; the lights give the specular");
    }
}

const EnvMap& black1x1() {
    static const EnvMap black = [] {
        EnvMap m;
        m.width = m.height = 1;
        m.rgb = {0, 0, 0};
        return m;
    }();
    return black;
}

std::vector<float> RasterRenderer::Impl::concentratedShares() {
    concentrated.lightsConsistent = true;
    concentrated.hiRadius.assign(lights.size(), 0.0f);
    concentrated.hiLobes.assign(lights.size(), HiLobe{});
    if (!opt.splitSum || splitSum.levels == 0 || environment.map.width <= 0) return std::vector<float>(lights.size(), 1.0f);
    std::vector<float> h = splitSum.hiPixels.fractions(environment.map, lights, concentrated.lightsConsistent,
                                                       &concentrated.hiRadius, &concentrated.hiLobes);
    if (!concentrated.lightsConsistent) {
        notes.push_back("split-sum specular: the lights' regions do not lie in the map; the lights give the specular");
        std::fill(h.begin(), h.end(), 1.0f);
    }
    return h;
}

void RasterRenderer::Impl::chooseConcentratedMaps(const std::vector<float>& hi) {
    concentrated.maps.clear();
    if (!splitSumOn()) return;
    std::vector<std::pair<double, uint32_t>> byEnergy;
    for (size_t g = 0; g < shadows.groups.size(); ++g) {
        double e = 0;
        bool any = false;
        for (int k : shadows.groups[g].members) {
            const Light& L = lights[size_t(k)];
            e += hi[size_t(k)] * luminance(L.rgb[0], L.rgb[1], L.rgb[2]);
            any = any || hi[size_t(k)] >= 0.5f;
        }
        if (any) byEnergy.push_back({e, uint32_t(g)});
    }
    std::sort(byEnergy.begin(), byEnergy.end(), std::greater<>());
    for (size_t i = 0; i < byEnergy.size() && i < size_t(kMaxConcentratedMaps); ++i) concentrated.maps.push_back(byEnergy[i].second);
}

OwnedImage uploadTexture(Context& ctx, const std::vector<const EnvMap*>& mips, bool layers) {
    size_t texels = 0;
    for (const EnvMap* m : mips) texels += m->pixelCount();
    std::vector<float> rgba;
    rgba.reserve(4 * texels);  // one allocation: an 8192x4096 level alone is 512 MiB
    std::vector<VkBufferImageCopy> regions;
    for (uint32_t k = 0; k < mips.size(); ++k) {
        const EnvMap& m = *mips[k];
        VkBufferImageCopy region{};
        region.bufferOffset = rgba.size() * sizeof(float);
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, layers ? 0 : k, layers ? k : 0, 1};
        region.imageExtent = {uint32_t(m.width), uint32_t(m.height), 1};
        regions.push_back(region);
        for (size_t p = 0; p < m.pixelCount(); ++p) rgba.insert(rgba.end(), {m.rgb[3 * p], m.rgb[3 * p + 1], m.rgb[3 * p + 2], 1.0f});
    }
    ImageDesc d;
    d.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    d.width = uint32_t(mips[0]->width);
    d.height = uint32_t(mips[0]->height);
    d.mipLevels = layers ? 1 : uint32_t(mips.size());
    d.layers = layers ? uint32_t(mips.size()) : 1;
    d.arrayView = layers;
    d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    OwnedImage img(ctx, createImage(ctx, d));
    OwnedBuffer staging(ctx, createBuffer(ctx, rgba.size() * sizeof(float), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                          MemoryUse::Upload));
    uploadToBuffer(ctx, staging.get(), rgba.data(), rgba.size() * sizeof(float));
    VkCommandBuffer cmd = beginOneShot(ctx);
    imageBarrier(cmd, img.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    vkCmdCopyBufferToImage(cmd, staging->buffer, img->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, uint32_t(regions.size()),
                           regions.data());
    imageBarrier(cmd, img.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                 VK_ACCESS_SHADER_READ_BIT);
    submitAndWait(ctx, cmd);
    return img;
}

// The split-sum BRDF table (A, B in red, green), once per renderer that uses split-sum.
void RasterRenderer::Impl::uploadBrdfLut() {
    const BrdfLut lut = computeBrdfLut(32, 512);
    EnvMap m;
    m.width = m.height = lut.size;
    m.rgb.assign(m.pixelCount() * 3, 0.0f);
    for (size_t k = 0; k < m.pixelCount(); ++k) m.rgb[3 * k] = lut.ab[2 * k], m.rgb[3 * k + 1] = lut.ab[2 * k + 1];
    splitSum.brdfLut = uploadTexture(ctx, {&m});
}

void RasterRenderer::Impl::uploadScene(const Scene& scene) {
    std::vector<glm::vec3> pos, nrm;
    std::vector<uint32_t> idx;
    geometry.draws.clear();
    geometry.shadowBox = shadowBounds(scene);
    geometry.groundFirst = geometry.groundCount = 0;
    ground.draw = -1;
    ground.input = GroundTilesInput{};
    ground.litValid = false;
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const Mesh& m = scene.meshes[mi];
        if (m.indices.empty()) continue;
        if (m.normals.size() != m.positions.size()) throw InputError(scene.source + ": a mesh lacks normals");
        if (pos.size() + m.positions.size() > size_t(INT32_MAX) || idx.size() + m.indices.size() > size_t(UINT32_MAX))
            throw InputError(scene.source + ": too much geometry for one draw stream");
        Draw d;
        d.firstIndex = uint32_t(idx.size());
        d.indexCount = uint32_t(m.indices.size() / 3 * 3);
        const Material mat = m.material < scene.materials.size() ? scene.materials[m.material] : Material{};
        d.material.baseColorRoughness = glm::vec4(mat.baseColor, mat.roughness);
        d.material.metallic = glm::vec4(mat.metallic, mat.specular, 0, 0);
        for (uint32_t i : m.indices)
            if (i >= m.positions.size()) throw InputError(scene.source + ": vertex index out of range");
        // Absolute indices: the shadow pass draws every mesh in one call per map (on llvmpipe
        // each draw call has a fixed set-up cost).
        const uint32_t base = uint32_t(pos.size());
        for (uint32_t k = 0; k < d.indexCount; ++k) idx.push_back(m.indices[k] + base);
        pos.insert(pos.end(), m.positions.begin(), m.positions.end());
        nrm.insert(nrm.end(), m.normals.begin(), m.normals.end());
        Aabb box{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
        for (const glm::vec3& p : m.positions) {
            box.lo = glm::min(box.lo, glm::dvec3(p));
            box.hi = glm::max(box.hi, glm::dvec3(p));
        }
        lo = glm::min(lo, box.lo);
        hi = glm::max(hi, box.hi);
        if (!d.indexCount) continue;
        if (int(mi) == geometry.shadowBox.ground) {
            geometry.groundFirst = d.firstIndex, geometry.groundCount = d.indexCount;
            glm::dvec3 n, o;
            if (isFlatMesh(m, &n, &o) && glm::dot(n, n) > 0) {
                ground.draw = int(geometry.draws.size());
                ground.input.normal = glm::normalize(n);
                ground.input.offset = glm::dot(ground.input.normal, o);
                for (const glm::vec3& p : m.positions)
                    ground.input.planeDeviation = std::max(ground.input.planeDeviation,
                                                          std::abs(glm::dot(glm::dvec3(p), ground.input.normal) - ground.input.offset));
                // The shader drops a light where n_s . l <= 0 with the interpolated normal: the
                // plane's horizon decides when every vertex normal lies on one side of it, and
                // a light counts as below only by more than the normals' largest tilt.
                double minUp = 1, minDown = 1;
                for (const glm::vec3& vn : m.normals) {
                    const glm::dvec3 u = glm::dvec3(vn);
                    const double c = glm::dot(u, u) > 0 ? glm::dot(glm::normalize(u), ground.input.normal) : 0.0;
                    minUp = std::min(minUp, c);
                    minDown = std::min(minDown, -c);
                }
                const double best = std::max(minUp, minDown);  // the cosine of the largest tilt
                ground.input.exactNormals = best > 0.5;
                ground.input.normalTilt = std::acos(std::clamp(best, -1.0, 1.0));
            }
        } else {
            ground.input.casters.push_back(box);
        }
        geometry.draws.push_back(d);
    }
    if (geometry.draws.empty()) throw InputError(scene.source + ": no triangles");
    auto upload = [&](OwnedBuffer& b, const void* data, size_t bytes, VkBufferUsageFlags usage) {
        b.reset();
        b = OwnedBuffer(ctx, createBuffer(ctx, bytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Device));
        uploadToBuffer(ctx, b.get(), data, bytes);
    };
    upload(geometry.positions, pos.data(), pos.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    upload(geometry.normals, nrm.data(), nrm.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    upload(geometry.indices, idx.data(), idx.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    geometry.indexCount = uint32_t(idx.size());
    geometry.boundsMin = lo;
    geometry.boundsMax = hi;
    geometry.loaded = true;
    shadows.dirty = shadows.lightsDirty = true;
    shadows.layerClip.clear();  // new geometry: every map is stale
    sun.layerClip.clear();
}

}  // namespace envlight::gpu
