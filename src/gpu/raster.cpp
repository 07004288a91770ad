#include "gpu/raster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>
#include <stdexcept>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>

#include "core/io/envmap_io.h"
#include "core/frame.h"
#include "core/scene/shadow_groups.h"
#include "core/scene/shadow_setup.h"
#include "gpu/images.h"
#include "gpu/raster_pipelines.h"
#include "gpu/resources.h"
#include "gpu/shaders.h"
#include "gpu/vk_check.h"
#include "shared/raster_layout.h"

namespace envlight::gpu {

namespace {

std::string mib(double bytes) { return std::to_string(int64_t(std::ceil(bytes / (1 << 20)))) + " MiB"; }

// Timestamp slots: shadow pass begin/end, shading pass begin/end.
enum : uint32_t { kTsShadow0 = 0, kTsShadow1 = 1, kTsShade0 = 2, kTsShade1 = 3, kTsCount = 4 };

struct Draw {
    uint32_t firstIndex = 0, indexCount = 0;
    int32_t vertexOffset = 0;
    RasterMaterial material{};
};

}  // namespace

struct RasterRenderer::Impl {
    Context& ctx;
    RasterOptions opt;
    RasterPipelines pipes;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkDescriptorSet set = VK_NULL_HANDLE;
    GpuTimer timer;

    // Geometry
    OwnedBuffer positions, normals, indices;
    std::vector<Draw> draws;
    glm::dvec3 boundsMin{0.0}, boundsMax{0.0};
    ShadowBounds shadowBox;
    bool haveScene = false;

    // Environment: the texture, and the full-resolution map for the penumbra sizes.
    OwnedImage env;
    EnvMap envMap;

    // Lights and shadows
    std::vector<Light> lights;
    std::vector<ShadowGroup> groups;     // per shadow map: its lights (core/scene/shadow_groups.h)
    std::vector<glm::mat4> shadowClips;  // per shadow map, for the shadow pass
    OwnedBuffer lightBuffer, shadowBuffer;
    OwnedImage shadow;
    std::vector<VkImageView> layerViews;
    std::vector<VkFramebuffer> shadowFramebuffers;
    int shadowRes = 0;
    bool shadowDirty = true;  // the maps must be redrawn
    // incrementalShadows: the clip matrix each layer was last drawn with (empty: none valid).
    std::vector<glm::mat4> layerClip;
    int mapsDrawn = 0;
    bool layersUndefined = false;  // a new array: layers never drawn still need a layout
    // incrementalShadows: energyAngularRadii per light region (a pass over the region's pixels,
    // so over the whole map per set: most of a slider step's time without it). Per map.
    std::map<std::tuple<int, int, int, int, double, double, double>, double> radiusCache;
    bool lightsDirty = true;  // the light buffer must be rebuilt (fits, penumbrae)

    // Camera and targets
    Camera camera;
    bool haveCamera = false;
    OwnedImage color, depth, resolve;
    VkFramebuffer framebuffer = VK_NULL_HANDLE;
    OwnedBuffer readback;
    int width = 0, height = 0;
    OwnedBuffer frameUbo;
    bool descriptorsDirty = true;
    std::vector<std::string> notes;

    Impl(Context& c, const RasterOptions& o) : ctx(c), opt(o), timer(c, kTsCount) {}

    ~Impl() {
        vkDeviceWaitIdle(ctx.device);
        destroyShadowTargets();
        if (framebuffer) vkDestroyFramebuffer(ctx.device, framebuffer, nullptr);
        if (pool) vkDestroyDescriptorPool(ctx.device, pool, nullptr);
        destroyRasterPipelines(ctx, pipes);
    }

    void destroyShadowTargets() {
        for (VkFramebuffer f : shadowFramebuffers) vkDestroyFramebuffer(ctx.device, f, nullptr);
        for (VkImageView v : layerViews) vkDestroyImageView(ctx.device, v, nullptr);
        shadowFramebuffers.clear();
        layerViews.clear();
        shadow.reset();
    }

    void init() {
        // The shared context picks the first queue family with compute; every known GPU's has
        // graphics too, but say so clearly if not.
        uint32_t nq = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical, &nq, nullptr);
        std::vector<VkQueueFamilyProperties> fams(nq);
        vkGetPhysicalDeviceQueueFamilyProperties(ctx.physical, &nq, fams.data());
        if (ctx.queueFamily >= nq || !(fams[ctx.queueFamily].queueFlags & VK_QUEUE_GRAPHICS_BIT))
            throw VulkanUnavailable("device " + ctx.info.name + ": the queue in use has no graphics support");
        const VkSampleCountFlagBits samples = VkSampleCountFlagBits(opt.samples);
        if (opt.samples != 1 && opt.samples != 2 && opt.samples != 4 && opt.samples != 8)
            throw std::invalid_argument("multisample count must be 1, 2, 4 or 8");
        pipes = createRasterPipelines(ctx, samples);
        const VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
                                              {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2},
                                              {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 3}};
        VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        pi.maxSets = 1;
        pi.poolSizeCount = 3;
        pi.pPoolSizes = sizes;
        VK_CHECK(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &pool));
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pool;
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &pipes.setLayout;
        VK_CHECK(vkAllocateDescriptorSets(ctx.device, &ai, &set));
        frameUbo = OwnedBuffer(ctx, createBuffer(ctx, sizeof(RasterFrame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::Upload));
        // A black 1x1 background until setEnvironment().
        EnvMap black;
        black.width = black.height = 1;
        black.rgb = {0, 0, 0};
        uploadEnvironment(black);
    }

    // ------------------------------------------------------------------------------------------
    void uploadEnvironment(const EnvMap& map) {
        // RGBA32F texels; halve (2x2 box average) until within maxImageDimension2D and a quarter
        // of what the heap has left.
        EnvMap m = map;
        const uint32_t maxDim = ctx.props.limits.maxImageDimension2D;
        const VkDeviceSize budget = deviceBudgetLeft(ctx) + (env ? env->allocSize : 0);
        int halvings = 0;
        while ((uint32_t(m.width) > maxDim || uint32_t(m.height) > maxDim ||
                double(m.width) * m.height * 16 > double(budget) / 4) &&
               m.width > 1 && m.height > 1) {
            EnvMap h;
            h.width = m.width / 2;
            h.height = m.height / 2;
            h.rgb.assign(size_t(h.width) * size_t(h.height) * 3, 0.0f);
            for (int y = 0; y < h.height; ++y)
                for (int x = 0; x < h.width; ++x)
                    for (int c = 0; c < 3; ++c)
                        h.pixel(x, y)[c] = 0.25f * (m.pixel(2 * x, 2 * y)[c] + m.pixel(2 * x + 1, 2 * y)[c] +
                                                    m.pixel(2 * x, 2 * y + 1)[c] + m.pixel(2 * x + 1, 2 * y + 1)[c]);
            m = std::move(h);
            ++halvings;
        }
        if (halvings)
            notes.push_back("background map downsampled from " + std::to_string(map.width) + "x" +
                            std::to_string(map.height) + " to " + std::to_string(m.width) + "x" +
                            std::to_string(m.height) + " to fit the device");
        const size_t texels = m.pixelCount();
        std::vector<float> rgba(texels * 4);
        for (size_t k = 0; k < texels; ++k) {
            std::memcpy(&rgba[4 * k], &m.rgb[3 * k], 3 * sizeof(float));
            rgba[4 * k + 3] = 1.0f;
        }
        env.reset();
        ImageDesc d;
        d.format = VK_FORMAT_R32G32B32A32_SFLOAT;
        d.width = uint32_t(m.width);
        d.height = uint32_t(m.height);
        d.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        env = OwnedImage(ctx, createImage(ctx, d));
        OwnedBuffer staging(ctx, createBuffer(ctx, rgba.size() * sizeof(float), VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                              MemoryUse::Upload));
        uploadToBuffer(ctx, staging.get(), rgba.data(), rgba.size() * sizeof(float));
        VkCommandBuffer cmd = beginOneShot(ctx);
        imageBarrier(cmd, env.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                     VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {d.width, d.height, 1};
        vkCmdCopyBufferToImage(cmd, staging->buffer, env->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        imageBarrier(cmd, env.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                     VK_ACCESS_SHADER_READ_BIT);
        submitAndWait(ctx, cmd);
        descriptorsDirty = true;
    }

    // ------------------------------------------------------------------------------------------
    void uploadScene(const Scene& scene) {
        std::vector<glm::vec3> pos, nrm;
        std::vector<uint32_t> idx;
        draws.clear();
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        for (const Mesh& m : scene.meshes) {
            if (m.indices.empty()) continue;
            if (m.normals.size() != m.positions.size()) throw InputError(scene.source + ": a mesh lacks normals");
            if (pos.size() + m.positions.size() > size_t(INT32_MAX) || idx.size() + m.indices.size() > size_t(UINT32_MAX))
                throw InputError(scene.source + ": too much geometry for one draw stream");
            Draw d;
            d.firstIndex = uint32_t(idx.size());
            d.indexCount = uint32_t(m.indices.size() / 3 * 3);
            d.vertexOffset = int32_t(pos.size());
            const Material mat = m.material < scene.materials.size() ? scene.materials[m.material] : Material{};
            d.material.baseColorRoughness = glm::vec4(mat.baseColor, mat.roughness);
            d.material.metallic = glm::vec4(mat.metallic, mat.specular, 0, 0);
            for (uint32_t i : m.indices)
                if (i >= m.positions.size()) throw InputError(scene.source + ": vertex index out of range");
            idx.insert(idx.end(), m.indices.begin(), m.indices.begin() + d.indexCount);
            pos.insert(pos.end(), m.positions.begin(), m.positions.end());
            nrm.insert(nrm.end(), m.normals.begin(), m.normals.end());
            for (const glm::vec3& p : m.positions) {
                lo = glm::min(lo, glm::dvec3(p));
                hi = glm::max(hi, glm::dvec3(p));
            }
            if (d.indexCount) draws.push_back(d);
        }
        if (draws.empty()) throw InputError(scene.source + ": no triangles");
        auto upload = [&](OwnedBuffer& b, const void* data, size_t bytes, VkBufferUsageFlags usage) {
            b.reset();
            b = OwnedBuffer(ctx, createBuffer(ctx, bytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Device));
            uploadToBuffer(ctx, b.get(), data, bytes);
        };
        upload(positions, pos.data(), pos.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
        upload(normals, nrm.data(), nrm.size() * sizeof(glm::vec3), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
        upload(indices, idx.data(), idx.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
        boundsMin = lo;
        boundsMax = hi;
        shadowBox = shadowBounds(scene);
        haveScene = true;
        shadowDirty = lightsDirty = true;
        layerClip.clear();  // new geometry: every map is stale
    }

    // ------------------------------------------------------------------------------------------
    // Resolution wanted, then lowered (by halving) until the array fits half of the memory left.
    int chooseShadowResolution(int n) {
        const int wanted = opt.shadowResolution > 0 ? opt.shadowResolution : autoShadowResolution(n);
        int r = std::min<int>(wanted, int(ctx.props.limits.maxImageDimension2D));
        const double avail = 0.5 * double(deviceBudgetLeft(ctx) + (shadow ? shadow->allocSize : 0));
        const double maxAlloc = ctx.maxAllocation ? double(ctx.maxAllocation) : INFINITY;
        auto bytes = [&](int res) { return double(res) * res * 4.0 * n * 1.02; };  // + driver padding
        while (r > 16 && (bytes(r) > avail || bytes(r) > maxAlloc)) r /= 2;
        if (bytes(r) > avail || bytes(r) > maxAlloc)
            throw VulkanError("out of device memory: " + std::to_string(n) + " shadow maps do not fit even at " +
                                  std::to_string(r) + "x" + std::to_string(r),
                              VK_ERROR_OUT_OF_DEVICE_MEMORY);
        if (r != wanted)
            notes.push_back("shadow maps lowered from " + std::to_string(wanted) + " to " + std::to_string(r) +
                            " texels to fit device memory (" + std::to_string(n) + " maps, " + mib(bytes(r)) + ")");
        return r;
    }

    void prepareShadows() {
        int n = int(groups.size());
        // Incremental: room for the next power of two, so a growing count keeps its maps.
        int layers = n;
        if (opt.incrementalShadows) {
            layers = 1;
            while (layers < n) layers *= 2;
            if (shadow && shadow->desc.layers >= uint32_t(n)) layers = int(shadow->desc.layers);
        }
        const int r = chooseShadowResolution(layers);
        if (!shadow || r != shadowRes || (opt.incrementalShadows ? shadow->desc.layers < uint32_t(n)
                                                                  : shadow->desc.layers != uint32_t(n))) {
            n = layers;  // every layer gets a view and a framebuffer
            layerClip.clear();
            layersUndefined = opt.incrementalShadows;
            vkDeviceWaitIdle(ctx.device);
            destroyShadowTargets();
            ImageDesc d;
            d.format = kDepthFormat;
            d.width = d.height = uint32_t(r);
            d.layers = uint32_t(n);
            d.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
            d.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
            d.arrayView = true;  // sampler2DArray even for one light
            shadow = OwnedImage(ctx, createImage(ctx, d));
            shadowRes = r;
            for (int i = 0; i < n; ++i) {
                layerViews.push_back(createLayerView(ctx, shadow.get(), uint32_t(i)));
                VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
                fi.renderPass = pipes.shadowPass;
                fi.attachmentCount = 1;
                fi.pAttachments = &layerViews.back();
                fi.width = fi.height = uint32_t(r);
                fi.layers = 1;
                VkFramebuffer fb;
                VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &fb));
                shadowFramebuffers.push_back(fb);
            }
            descriptorsDirty = true;
        }
    }

    std::vector<double> penumbraRadii() {
        if (envMap.width <= 0) return {};
        if (!opt.incrementalShadows) return energyAngularRadii(envMap, lights);
        auto key = [](const Light& L) {
            return std::tuple(L.region.x0, L.region.y0, L.region.x1, L.region.y1, L.direction.x, L.direction.y, L.direction.z);
        };
        std::vector<Light> missing;
        for (const Light& L : lights)
            if (!radiusCache.count(key(L))) missing.push_back(L);
        const std::vector<double> fresh = energyAngularRadii(envMap, missing);
        for (size_t i = 0; i < missing.size(); ++i) radiusCache[key(missing[i])] = fresh[i];
        std::vector<double> out;
        for (const Light& L : lights) out.push_back(radiusCache[key(L)]);
        return out;
    }

    // Which lights share which shadow map. Incremental mode keeps one map per light, so that a
    // slider step redraws the maps of the lights that changed, not a regrouped set.
    void groupLights() {
        std::vector<double> radii = penumbraRadii();
        if (radii.empty())
            for (const Light& L : lights) radii.push_back(regionAngularRadius(L));
        const int maxGroups = opt.incrementalShadows ? int(lights.size())
                              : opt.shadowGroups > 0 ? opt.shadowGroups
                                                     : kDefaultShadowGroups;
        groups = groupLightsForShadows(lights, radii, std::max(1, maxGroups));
    }

    void uploadLights() {
        std::vector<RasterLight> gpuLights;
        std::vector<RasterShadow> gpu(groups.size());
        shadowClips.resize(groups.size());
        for (size_t i = 0; i < groups.size(); ++i) {
            const ShadowGroup& G = groups[i];
            gpu[i].range = glm::uvec4(uint32_t(gpuLights.size()), uint32_t(G.members.size()), 0, 0);
            for (int k : G.members) {
                const Light& L = lights[size_t(k)];
                gpuLights.push_back({glm::vec4(glm::vec3(glm::normalize(L.direction)), 0.0f),
                                     glm::vec4(float(L.rgb[0]), float(L.rgb[1]), float(L.rgb[2]), 0.0f)});
            }
            const double a = std::min(G.angularRadius, kMaxPenumbraAngle);
            // Padded for the penumbra even with hard shadows, so --soft/--hard toggles the
            // shading alone.
            const ShadowFit fit = fitShadow(G.direction, shadowBox.area, shadowBox.depth, penumbraPad(shadowBox.area, a));
            RasterShadow& g = gpu[i];
            shadowClips[i] = glm::mat4(fit.clip);
            auto row = [&](int r) { return glm::vec4(fit.clip[0][r], fit.clip[1][r], fit.clip[2][r], fit.clip[3][r]); };
            g.clipRow0 = row(0);
            g.clipRow1 = row(1);
            g.clipRow2 = row(2);
            const double tu = fit.extentU / shadowRes, tv = fit.extentV / shadowRes, range = fit.depthRange;
            // Constant bias: half a texel of depth, in depth units.
            g.direction = glm::vec4(glm::vec3(glm::normalize(G.direction)), float(0.5 * std::max(tu, tv) / range));
            g.penumbra = glm::vec4(float(range * std::tan(a)), 0, 0, 0);
            // Receiver slope per texel: dot(n, axisU) tu / (n.l range), and axisU = row0 * (extentU / 2).
            g.texel = glm::vec4(float(tu), float(tv), float(0.5 * fit.extentU * tu / range), float(0.5 * fit.extentV * tv / range));
        }
        auto upload = [&](OwnedBuffer& b, const void* data, size_t bytes) {
            if (!b->buffer || b->size < bytes) {
                vkDeviceWaitIdle(ctx.device);
                b.reset();
                b = OwnedBuffer(ctx, createBuffer(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                  MemoryUse::Device));
                descriptorsDirty = true;
            }
            uploadToBuffer(ctx, b.get(), data, bytes);
        };
        upload(lightBuffer, gpuLights.data(), gpuLights.size() * sizeof(RasterLight));
        upload(shadowBuffer, gpu.data(), gpu.size() * sizeof(RasterShadow));
        lightsDirty = false;
    }

    // ------------------------------------------------------------------------------------------
    void prepareTargets() {
        if (framebuffer && width == camera.width && height == camera.height) return;
        vkDeviceWaitIdle(ctx.device);
        if (framebuffer) vkDestroyFramebuffer(ctx.device, framebuffer, nullptr);
        framebuffer = VK_NULL_HANDLE;
        color.reset();
        depth.reset();
        resolve.reset();
        readback.reset();
        width = camera.width;
        height = camera.height;
        const bool msaa = opt.samples > 1;
        ImageDesc c;
        c.format = kColorFormat;
        c.width = uint32_t(width);
        c.height = uint32_t(height);
        c.samples = VkSampleCountFlagBits(opt.samples);
        c.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (msaa ? 0 : VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
        color = OwnedImage(ctx, createImage(ctx, c));
        ImageDesc d = c;
        d.format = kDepthFormat;
        d.aspect = VK_IMAGE_ASPECT_DEPTH_BIT;
        d.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
        depth = OwnedImage(ctx, createImage(ctx, d));
        std::vector<VkImageView> views = {color->view, depth->view};
        if (msaa) {
            ImageDesc r = c;
            r.samples = VK_SAMPLE_COUNT_1_BIT;
            r.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
            resolve = OwnedImage(ctx, createImage(ctx, r));
            views.push_back(resolve->view);
        }
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = pipes.mainPass;
        fi.attachmentCount = uint32_t(views.size());
        fi.pAttachments = views.data();
        fi.width = uint32_t(width);
        fi.height = uint32_t(height);
        fi.layers = 1;
        VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &framebuffer));
        readback = OwnedBuffer(ctx, createBuffer(ctx, VkDeviceSize(width) * VkDeviceSize(height) * 16,
                                                 VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback));
    }

    void updateDescriptors() {
        if (!descriptorsDirty) return;
        VkDescriptorBufferInfo frame{frameUbo->buffer, 0, sizeof(RasterFrame)};
        VkDescriptorBufferInfo light{lightBuffer->buffer, 0, VK_WHOLE_SIZE};
        VkDescriptorBufferInfo shadowInfo{shadowBuffer->buffer, 0, VK_WHOLE_SIZE};
        VkDescriptorImageInfo raw{pipes.depthRaw, shadow->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkDescriptorImageInfo cmp{pipes.depthCompare, shadow->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkDescriptorImageInfo tex{pipes.env, env->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet w[6];
        for (uint32_t i = 0; i < 6; ++i) {
            w[i] = VkWriteDescriptorSet{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[i].dstSet = set;
            w[i].dstBinding = i;
            w[i].descriptorCount = 1;
        }
        w[kBindFrame].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
        w[kBindFrame].pBufferInfo = &frame;
        w[kBindLights].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w[kBindLights].pBufferInfo = &light;
        w[kBindShadowDepth].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[kBindShadowDepth].pImageInfo = &raw;
        w[kBindShadowCompare].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[kBindShadowCompare].pImageInfo = &cmp;
        w[kBindEnv].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[kBindEnv].pImageInfo = &tex;
        w[kBindShadows].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w[kBindShadows].pBufferInfo = &shadowInfo;
        vkUpdateDescriptorSets(ctx.device, 6, w, 0, nullptr);
        descriptorsDirty = false;
    }

    RasterFrame frameConstants(const TapCounts& taps) const {
        const Camera& c = camera;
        const glm::dvec3 f = glm::normalize(c.target - c.eye);
        const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
        const glm::dvec3 u = glm::cross(r, f);
        const double t = std::tan(0.5 * c.fovYDegrees * kPi / 180.0);
        const double aspect = double(c.width) / double(c.height);
        // Depth range from the scene bounds; reversed Z (near -> 1) keeps float depth precise
        // over a near/far ratio of 1e-5.
        double farDist = 0;
        for (int k = 0; k < 8; ++k) {
            const glm::dvec3 p((k & 1) ? boundsMax.x : boundsMin.x, (k & 2) ? boundsMax.y : boundsMin.y,
                               (k & 4) ? boundsMax.z : boundsMin.z);
            farDist = std::max(farDist, glm::length(p - c.eye));
        }
        farDist = farDist * 1.01 + 1e-6;
        const double nearDist = farDist * 1e-5;
        const glm::dmat4 view = glm::lookAtRH(c.eye, c.target, c.up);
        glm::dmat4 proj = glm::perspectiveRH_ZO(c.fovYDegrees * kPi / 180.0, aspect, farDist, nearDist);
        proj[1][1] *= -1.0;  // Vulkan's framebuffer is y-down: row 0 is the top of the image

        RasterFrame fr{};
        fr.viewProj = glm::mat4(proj * view);
        fr.eye = glm::vec4(glm::vec3(c.eye), 1);
        fr.camRight = glm::vec4(glm::vec3(r * (t * aspect)), 0);
        fr.camUp = glm::vec4(glm::vec3(u * t), 0);
        fr.camForward = glm::vec4(glm::vec3(f), 0);
        fr.viewport = glm::vec4(float(c.width), float(c.height), 1.0f / float(c.width), 1.0f / float(c.height));
        uint32_t flags = 0;
        if (taps.soft) flags |= RASTER_FLAG_SOFT;
        if (!opt.shadows) flags |= RASTER_FLAG_NO_SHADOW;
        if (!opt.specular) flags |= RASTER_FLAG_NO_SPECULAR;
        fr.counts = glm::uvec4(uint32_t(groups.size()), uint32_t(taps.blocker), uint32_t(taps.filter), flags);
        // Blocker search / penumbra radius capped at 1/8 of the map (beyond, the taps are too
        // sparse to find thin blockers); slope bias 1 x the receiver slope (the 2x2 footprint).
        fr.shadow = glm::vec4(float(shadowRes), std::max(4.0f, float(shadowRes) / 8.0f), 1.0f, 1.0f / float(shadowRes));
        // Vogel (sunflower) disks: point k of n at radius sqrt((k + 1/2) / n), angle k x golden angle.
        auto vogel = [](int k, int n) {
            const double radius = std::sqrt((k + 0.5) / n), angle = k * 2.39996322972865332;
            return glm::vec2(float(radius * std::cos(angle)), float(radius * std::sin(angle)));
        };
        for (int k = 0; k < RASTER_MAX_TAPS; ++k) {
            const glm::vec2 blocker = k < taps.blocker ? vogel(k, taps.blocker) : glm::vec2(0.0f);
            const glm::vec2 filter = k < taps.filter ? vogel(k, taps.filter) : glm::vec2(0.0f);
            fr.taps[k] = glm::vec4(blocker, filter);
        }
        return fr;
    }

    void recordShadowPass(VkCommandBuffer cmd) {
        VkClearValue clear{};
        clear.depthStencil = {1.0f, 0};
        const VkViewport vp{0, 0, float(shadowRes), float(shadowRes), 0, 1};
        const VkRect2D scissor{{0, 0}, {uint32_t(shadowRes), uint32_t(shadowRes)}};
        const VkDeviceSize zero = 0;
        if (layersUndefined) {
            // Layers beyond the light count are sampled through the array view too: give them
            // a layout before any is drawn (their contents are never read).
            imageBarrier(cmd, shadow.get(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                         VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT, 0);
            layersUndefined = false;
        }
        mapsDrawn = 0;
        if (layerClip.size() < shadowClips.size()) layerClip.resize(shadowClips.size(), glm::mat4(0.0f));
        for (size_t i = 0; i < shadowClips.size(); ++i) {
            if (opt.incrementalShadows && layerClip[i] == shadowClips[i]) continue;  // still valid
            layerClip[i] = shadowClips[i];
            ++mapsDrawn;
            VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
            bi.renderPass = pipes.shadowPass;
            bi.framebuffer = shadowFramebuffers[i];
            bi.renderArea = scissor;
            bi.clearValueCount = 1;
            bi.pClearValues = &clear;
            vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.shadow);
            vkCmdSetViewport(cmd, 0, 1, &vp);
            vkCmdSetScissor(cmd, 0, 1, &scissor);
            vkCmdBindVertexBuffers(cmd, 0, 1, &positions->buffer, &zero);
            vkCmdBindIndexBuffer(cmd, indices->buffer, 0, VK_INDEX_TYPE_UINT32);
            vkCmdPushConstants(cmd, pipes.shadowLayout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(glm::mat4), &shadowClips[i]);
            for (const Draw& d : draws) vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, d.vertexOffset, 0);
            vkCmdEndRenderPass(cmd);
        }
    }

    void recordShadingPass(VkCommandBuffer cmd, bool soft) {
        VkClearValue clears[3]{};
        clears[0].color = {{0, 0, 0, 0}};
        clears[1].depthStencil = {0.0f, 0};  // reversed Z: 0 is the far plane
        const VkRect2D area{{0, 0}, {uint32_t(width), uint32_t(height)}};
        VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        bi.renderPass = pipes.mainPass;
        bi.framebuffer = framebuffer;
        bi.renderArea = area;
        bi.clearValueCount = opt.samples > 1 ? 3 : 2;
        bi.pClearValues = clears;
        vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
        const VkViewport vp{0, 0, float(width), float(height), 0, 1};
        vkCmdSetViewport(cmd, 0, 1, &vp);
        vkCmdSetScissor(cmd, 0, 1, &area);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.shadeLayout, 0, 1, &set, 0, nullptr);
        const VkBuffer streams[2] = {positions->buffer, normals->buffer};
        const VkDeviceSize offsets[2] = {0, 0};
        vkCmdBindVertexBuffers(cmd, 0, 2, streams, offsets);
        vkCmdBindIndexBuffer(cmd, indices->buffer, 0, VK_INDEX_TYPE_UINT32);
        // Depth pre-pass: the nearest surface's depth, so the shading draws below run the light
        // loop once per pixel (EQUAL test) instead of once per covering triangle.
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.prepass);
        for (const Draw& d : draws) vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, d.vertexOffset, 0);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, soft ? pipes.shadeSoft : pipes.shade);
        for (const Draw& d : draws) {
            vkCmdPushConstants(cmd, pipes.shadeLayout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(RasterMaterial), &d.material);
            vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, d.vertexOffset, 0);
        }
        // Background last: the depth test drops it wherever geometry was drawn.
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipes.background);
        vkCmdDraw(cmd, 3, 1, 0, 0);
        vkCmdEndRenderPass(cmd);
    }
};

// ----------------------------------------------------------------------------------------------

RasterRenderer::RasterRenderer(Context& ctx, const RasterOptions& options) : impl_(std::make_unique<Impl>(ctx, options)) {
    impl_->init();
}

RasterRenderer::~RasterRenderer() = default;

void RasterRenderer::setScene(const Scene& scene) { impl_->uploadScene(scene); }

void RasterRenderer::setEnvironment(const EnvMap& map) {
    if (map.width <= 0 || map.height <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw std::invalid_argument("environment map has no pixels");
    impl_->envMap = map;
    impl_->radiusCache.clear();
    impl_->uploadEnvironment(map);
    // The penumbra sizes come from the map's energy, and the shadow rectangles are padded by
    // them (penumbraPad), so the maps are redrawn too (incremental mode: those whose pad moved).
    impl_->lightsDirty = impl_->shadowDirty = true;
}

void RasterRenderer::setLights(const std::vector<Light>& lights) {
    if (lights.empty()) throw std::invalid_argument("no lights to render with");
    const uint32_t maxLayers = impl_->ctx.props.limits.maxImageArrayLayers;
    if (lights.size() > maxLayers)
        throw std::invalid_argument(std::to_string(lights.size()) + " lights exceed the device's " +
                                    std::to_string(maxLayers) + " shadow map layers (maxImageArrayLayers)");
    impl_->lights = lights;
    impl_->shadowDirty = impl_->lightsDirty = true;
}

void RasterRenderer::setCamera(const Camera& camera) {
    const uint32_t maxDim = impl_->ctx.props.limits.maxImageDimension2D;
    if (camera.width <= 0 || camera.height <= 0 || uint32_t(camera.width) > maxDim || uint32_t(camera.height) > maxDim)
        throw std::invalid_argument("image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                                    " is outside 1.." + std::to_string(maxDim));
    impl_->camera = camera;
    impl_->haveCamera = true;
}

void RasterRenderer::setSoftShadows(bool soft) { impl_->opt.softShadows = soft; }

const std::vector<std::string>& RasterRenderer::notes() const { return impl_->notes; }

RasterImage RasterRenderer::render() {
    Impl& m = *impl_;
    if (!m.haveScene || m.lights.empty() || !m.haveCamera)
        throw std::logic_error("RasterRenderer::render needs a scene, lights and a camera");
    // Shadow maps depend on the lights and the geometry only, never on the camera.
    const bool rebuildNow = m.shadowDirty || !m.shadow;
    if (m.lightsDirty || rebuildNow) m.groupLights();  // the shadow maps to draw
    if (rebuildNow) m.prepareShadows();
    if (m.lightsDirty || rebuildNow) m.uploadLights();
    m.prepareTargets();
    m.updateDescriptors();

    const int n = int(m.groups.size());  // soft-shadow taps are spent per shadow map
    const TapCounts taps = m.opt.softShadows ? tapsFor(n, m.opt.tapBudget > 0 ? m.opt.tapBudget : kDefaultTapBudget)
                                             : TapCounts{};
    const RasterFrame frame = m.frameConstants(taps);
    uploadToBuffer(m.ctx, m.frameUbo.get(), &frame, sizeof frame);

    VkCommandBuffer cmd = beginOneShot(m.ctx);
    m.timer.reset(cmd);
    if (rebuildNow) {
        m.timer.stamp(cmd, kTsShadow0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
        m.recordShadowPass(cmd);
        m.timer.stamp(cmd, kTsShadow1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    }
    m.timer.stamp(cmd, kTsShade0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    m.recordShadingPass(cmd, taps.soft && m.opt.shadows);
    m.timer.stamp(cmd, kTsShade1, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    const Image& result = m.opt.samples > 1 ? m.resolve.get() : m.color.get();
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {uint32_t(m.width), uint32_t(m.height), 1};
    vkCmdCopyImageToBuffer(cmd, result.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m.readback->buffer, 1, &region);
    VkBufferMemoryBarrier hb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    hb.buffer = m.readback->buffer;
    hb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &hb, 0, nullptr);
    submitAndWait(m.ctx, cmd);

    stats_.shadowRebuilt = rebuildNow;
    stats_.shadowMapsDrawn = rebuildNow ? m.mapsDrawn : 0;
    stats_.shadowMs = rebuildNow ? m.timer.elapsedNs(kTsShadow0, kTsShadow1) * 1e-6 : 0.0;
    stats_.shadingMs = m.timer.elapsedNs(kTsShade0, kTsShade1) * 1e-6;
    stats_.shadowResolution = m.shadowRes;
    stats_.shadowMaps = int(m.groups.size());
    stats_.blockerTaps = taps.blocker;
    stats_.filterTaps = taps.filter;
    stats_.soft = taps.soft;
    stats_.shadowBytes = size_t(m.shadow->allocSize);
    if (rebuildNow) ++shadowPasses_;
    m.shadowDirty = false;

    RasterImage out;
    out.rgb.width = m.width;
    out.rgb.height = m.height;
    out.rgb.source = "raster";
    const size_t px = size_t(m.width) * size_t(m.height);
    std::vector<float> rgba(px * 4);
    readbackFromBuffer(m.ctx, m.readback.get(), rgba.data(), rgba.size() * sizeof(float));
    out.rgb.rgb.resize(px * 3);
    out.alpha.resize(px);
    for (size_t k = 0; k < px; ++k) {
        std::memcpy(&out.rgb.rgb[3 * k], &rgba[4 * k], 3 * sizeof(float));
        out.alpha[k] = rgba[4 * k + 3];
    }
    return out;
}

}  // namespace envlight::gpu
