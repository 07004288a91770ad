#include "gpu/lights/sat_gpu.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/timing.h"
#include "gpu/vk/vk_check.h"

namespace envlight::gpu {

namespace {

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
                                        VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
uint32_t divUp(uint64_t a, uint64_t b) { return uint32_t((a + b - 1) / b); }

// Whether every compute subgroup is exactly one chunk: the size is 8 and cannot vary between
// pipelines (VK_EXT_subgroup_size_control reports the range it may take).
bool subgroupIsOneChunk(const Context& ctx) {
    if (ctx.subgroupSize != SAT_CHUNK_LANES) return false;
    VkPhysicalDeviceSubgroupSizeControlPropertiesEXT ssc{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_PROPERTIES_EXT};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    const bool ext = ctx.info.apiVersion >= VK_API_VERSION_1_3 || ctx.subgroupSizeControl;
    if (ext) p2.pNext = &ssc;
    vkGetPhysicalDeviceProperties2(ctx.physical, &p2);
    return !ext || (ssc.minSubgroupSize == SAT_CHUNK_LANES && ssc.maxSubgroupSize == SAT_CHUNK_LANES);
}

// Bytes of one group's device buffers: planes and band tables of the built channels, chunk
// tables of the scanned ones.
VkDeviceSize groupBytes(int W, int H, ChannelMask group) {
    const VkDeviceSize bands = divUp(H, SAT_BAND_ROWS);
    const VkDeviceSize plane = VkDeviceSize(W) * H * 8 + bands * W * 8 + 4096 + bands * divUp(W, SAT_CHUNK) * 8 + 4096;
    const VkDeviceSize chunk = VkDeviceSize(divUp(W, SAT_CHUNK)) * H * 8 + 4096;
    return plane * std::popcount(group) + chunk * std::popcount(satScanBasis(group)) + 4096;
}
}  // namespace

std::string formatSatPasses(const double (&passMs)[kSatPasses]) {
    std::string out;
    char buf[64];
    for (int i = 0; i < kSatPasses; ++i) {
        std::snprintf(buf, sizeof buf, "%s%s %.2f", i ? ", " : "", kSatPassNames[i], passMs[i]);
        out += buf;
    }
    return out + " ms";
}

struct GpuSatBuilder::Pipelines {
    ComputePipeline chunks, chunkScan, bands, write, copy;
};

struct GpuSatBuilder::Inputs {
    int width = 0, height = 0;
    Weighting weighting = Weighting::Exact;
    OwnedBuffer rgb, rowTab, colTab;
    uint32_t chunks = 0, bands = 0, rgbStride = 0;
};

GpuSatBuilder::GpuSatBuilder(Context& ctx, ScanPath path) : ctx_(ctx) {
    const std::string why = unsupportedReason(ctx);
    if (!why.empty()) throw VulkanUnavailable(why);
    chunkIsSubgroup_ = path == ScanPath::Auto && subgroupIsOneChunk(ctx);
}

GpuSatBuilder::~GpuSatBuilder() {
    for (auto& [mask, p] : pipelines_) {
        for (ComputePipeline* cp : {&p->chunks, &p->chunkScan, &p->bands, &p->write, &p->copy})
            destroyComputePipeline(ctx_, *cp);
    }
}

std::string GpuSatBuilder::unsupportedReason(const Context& ctx) {
    if (!ctx.float64) return "device " + ctx.info.name + " lacks shaderFloat64/shaderInt64/bufferDeviceAddress";
    if (ctx.subgroupSize < SAT_CHUNK_LANES || ctx.subgroupSize % SAT_CHUNK_LANES || ctx.subgroupSize > SAT_WG)
        return "device " + ctx.info.name + " has compute subgroups of " + std::to_string(ctx.subgroupSize) +
               " lanes; the SAT kernels need a multiple of 8 up to 64";
    const VkSubgroupFeatureFlags need = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT |
                                        VK_SUBGROUP_FEATURE_SHUFFLE_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_RELATIVE_BIT;
    if ((ctx.subgroupOps & need) != need)
        return "device " + ctx.info.name + " lacks subgroup arithmetic or shuffles";
    return "";
}

GpuSatBuilder::Pipelines& GpuSatBuilder::pipelinesFor(ChannelMask mask) {
    auto& slot = pipelines_[mask];
    if (!slot) {
        slot = std::make_unique<Pipelines>();
        auto make = [&](const char* name, bool subgroups) {
            ComputePipelineDesc d;
            d.shader = name;
            d.pushBytes = sizeof(SatPush);
            d.specConstants = {mask, satScanBasis(mask), chunkIsSubgroup_ ? 1u : 0u};
            d.requireFullSubgroups = subgroups;
            return createComputePipeline(ctx_, d);
        };
        slot->chunks = make("sat_chunks.comp", true);
        slot->chunkScan = make("sat_chunk_scan.comp", false);
        slot->bands = make("sat_bands.comp", false);
        slot->write = make("sat_write.comp", true);
        slot->copy = make("sat_copy.comp", true);  // laneColumn: full subgroups, as pass 4
    }
    return *slot;
}

GpuSatBuilder::Inputs GpuSatBuilder::uploadInputs(const EnvMap& map, Weighting weighting, GpuSatTiming* timing) {
    if (map.width <= 0 || map.height <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw VulkanError("GPU SAT of an empty or inconsistent map");
    // 32-bit indices in the kernels: (v * stride + u) * 3 must fit, u up to a workgroup past W.
    const uint64_t stride = uint64_t(map.width) + (map.width & 1), tail = SAT_WG * SAT_LANE_COLUMNS;
    if ((stride * uint64_t(map.height) + tail) * 3 >= (uint64_t(1) << 32))
        throw VulkanError("map of " + std::to_string(map.pixelCount()) + " pixels is too large for the GPU SAT");
    if (divUp(map.width, SAT_WG) > maxGroups(ctx_, 0) || divUp(map.height, SAT_BAND_ROWS) > maxGroups(ctx_, 1) ||
        divUp(SAT_CHANNEL_COUNT * (uint64_t(map.height) + divUp(map.height, SAT_BAND_ROWS)), SAT_WG) > maxGroups(ctx_, 0))
        throw VulkanError("map exceeds maxComputeWorkGroupCount for the GPU SAT");
    const auto t0 = Clock::now();
    Inputs in;
    in.width = map.width;
    in.height = map.height;
    in.weighting = weighting;
    in.chunks = divUp(map.width, SAT_CHUNK);
    in.bands = divUp(map.height, SAT_BAND_ROWS);
    const WeightTables wt = pixelWeightTables(map.width, map.height, weighting);
    std::vector<double> rows(size_t(map.height) * SAT_ROW_STRIDE), cols(size_t(map.width) * SAT_COL_STRIDE);
    for (int v = 0; v < map.height; ++v) {
        double* r = &rows[size_t(v) * SAT_ROW_STRIDE];
        r[0] = wt.solidAngle[v], r[1] = wt.theta[v], r[2] = wt.theta2[v], r[3] = wt.sinTheta[v], r[4] = wt.cosTheta[v];
    }
    for (int u = 0; u < map.width; ++u) {
        double* c = &cols[size_t(u) * SAT_COL_STRIDE];
        c[0] = wt.phi[u], c[1] = wt.phi2[u], c[2] = wt.sinPhi[u], c[3] = wt.cosPhi[u];
    }
    in.rgbStride = uint32_t(stride);
    const uint64_t rgbFloats = (stride * uint64_t(map.height) + tail) * 3;
    in.rgb = OwnedBuffer(ctx_, createBuffer(ctx_, rgbFloats * sizeof(float), kStorage, MemoryUse::Device));
    if (in.rgb->address % 8 != 0) throw std::logic_error("GPU SAT: the map's buffer address is not 8-byte aligned");
    in.rowTab = OwnedBuffer(ctx_, createBuffer(ctx_, rows.size() * sizeof(double), kStorage, MemoryUse::Device));
    in.colTab = OwnedBuffer(ctx_, createBuffer(ctx_, cols.size() * sizeof(double), kStorage, MemoryUse::Device));
    // The kernels' layout (sat_layout.h SatTables::rgb): rows padded to an even width, zeros after.
    if (stride == uint64_t(map.width)) {
        uploadToBuffer(ctx_, in.rgb.get(), map.rgb.data(), map.rgb.size() * sizeof(float));
        const std::vector<float> zeros(tail * 3, 0.0f);
        uploadToBuffer(ctx_, in.rgb.get(), zeros.data(), zeros.size() * sizeof(float), map.rgb.size() * sizeof(float));
    } else {
        std::vector<float> padded(rgbFloats, 0.0f);
        for (int v = 0; v < map.height; ++v)
            std::copy_n(&map.rgb[size_t(v) * map.width * 3], size_t(map.width) * 3, &padded[size_t(v) * stride * 3]);
        uploadToBuffer(ctx_, in.rgb.get(), padded.data(), padded.size() * sizeof(float));
    }
    uploadToBuffer(ctx_, in.rowTab.get(), rows.data(), rows.size() * sizeof(double));
    uploadToBuffer(ctx_, in.colTab.get(), cols.data(), cols.size() * sizeof(double));
    if (timing) timing->uploadMs += msSince(t0);
    return in;
}

// One channel group's device buffers besides its planes (which the caller owns: they may stay
// resident): the chunk, band and band-chunk tables of the scan and the address table.
struct GpuSatBuilder::Group {
    OwnedBuffer chunk[SAT_CHANNEL_COUNT], band[SAT_CHANNEL_COUNT], bandChunk[SAT_CHANNEL_COUNT], table;
    SatPush push{};
    uint64_t chunkScanItems = 0;  // pass 2's invocations: (scanned channel, row) and (built channel, band)
};

GpuSatBuilder::Group GpuSatBuilder::allocateGroup(const Inputs& in, ChannelMask mask,
                                                  OwnedBuffer (&sat)[SAT_CHANNEL_COUNT]) {
    const uint64_t W = uint64_t(in.width), H = uint64_t(in.height);
    Group g;
    SatTables tables{};
    tables.rgb = in.rgb->address;
    tables.rowTab = in.rowTab->address;
    tables.colTab = in.colTab->address;
    const ChannelMask scan = satScanBasis(mask);
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) {
        if ((scan >> c) & 1u) {
            g.chunk[c] = OwnedBuffer(ctx_, createBuffer(ctx_, in.chunks * H * 8, kStorage, MemoryUse::Device));
            tables.chunk[c] = g.chunk[c]->address;
        }
        if (!((mask >> c) & 1u)) continue;
        g.band[c] = OwnedBuffer(ctx_, createBuffer(ctx_, in.bands * W * 8, kStorage, MemoryUse::Device));
        tables.band[c] = g.band[c]->address;
        g.bandChunk[c] = OwnedBuffer(ctx_, createBuffer(ctx_, uint64_t(in.chunks) * in.bands * 8, kStorage, MemoryUse::Device));
        tables.bandChunk[c] = g.bandChunk[c]->address;
        sat[c] = OwnedBuffer(ctx_, createBuffer(ctx_, W * H * 8, kStorage, MemoryUse::Device));
        tables.sat[c] = sat[c]->address;
    }
    g.table = OwnedBuffer(ctx_, createBuffer(ctx_, sizeof(tables), kStorage, MemoryUse::Device));
    uploadToBuffer(ctx_, g.table.get(), &tables, sizeof(tables));
    g.push = SatPush{g.table->address, uint32_t(W), uint32_t(H), in.chunks, in.bands, in.rgbStride, 0};
    g.chunkScanItems = std::popcount(scan) * H + std::popcount(mask) * uint64_t(in.bands);
    return g;
}

// Records the four scan passes (stamps 0..4) or the copy floor alone (stamps 0..1).
void GpuSatBuilder::record(VkCommandBuffer cmd, Pipelines& p, const Group& g, GpuTimer& timer, bool copyOnly) {
    const uint32_t W = g.push.width, chunks = g.push.chunks, bands = g.push.bands;
    timer.reset(cmd);
    timer.stamp(cmd, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    uint32_t stampIndex = 1;
    auto dispatch = [&](const ComputePipeline& cp, uint32_t gx, uint32_t gy, uint32_t gz = 1) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, cp.pipeline);
        vkCmdPushConstants(cmd, cp.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(g.push), &g.push);
        vkCmdDispatch(cmd, gx, gy, gz);
        computeBarrier(cmd);
        timer.stamp(cmd, stampIndex++, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
    };
    const uint32_t laneGroups = divUp(W, SAT_WG * SAT_LANE_COLUMNS);
    if (copyOnly) {
        dispatch(p.copy, laneGroups, bands);
        return;
    }
    dispatch(p.chunks, laneGroups, bands);
    dispatch(p.chunkScan, divUp(g.chunkScanItems, SAT_WG), 1);
    dispatch(p.bands, divUp(chunks, SAT_WG), SAT_CHANNEL_COUNT);
    dispatch(p.write, laneGroups, bands);
}

void GpuSatBuilder::runGroup(Inputs& in, ChannelMask mask, OwnedBuffer (&sat)[SAT_CHANNEL_COUNT], GpuSatTiming* timing) {
    const Group g = allocateGroup(in, mask, sat);
    GpuTimer timer(ctx_, kSatPasses + 1);
    VkCommandBuffer cmd = beginOneShot(ctx_);
    record(cmd, pipelinesFor(mask), g, timer, false);
    submitAndWait(ctx_, cmd);
    if (timing) {
        timing->kernelMs += timer.elapsedNs(0, kSatPasses) * 1e-6;
        for (int i = 0; i < kSatPasses; ++i) timing->passMs[i] += timer.elapsedNs(uint32_t(i), uint32_t(i + 1)) * 1e-6;
        timing->groups += 1;
    }
}

// Channel groups that fit: the shared inputs are already allocated; each group needs its
// planes and band tables plus the chunk tables of its scan basis (groupBytes).
static std::vector<ChannelMask> planGroups(const Context& ctx, int W, int H, ChannelMask channels) {
    const VkDeviceSize budget = deviceBudgetLeft(ctx);
    auto check = [&](ChannelMask one) {
        if (groupBytes(W, H, one) > budget)
            throw VulkanError("out of device memory: one SAT channel of " + std::to_string(W) + "x" +
                                  std::to_string(H) + " needs " + std::to_string(groupBytes(W, H, one) >> 20) +
                                  " MiB, " + std::to_string(budget >> 20) + " MiB left on " + ctx.info.name,
                              VK_ERROR_OUT_OF_DEVICE_MEMORY);
    };
    std::vector<ChannelMask> groups;
    ChannelMask cur = 0;
    for (int c = 0; c < SAT_CHANNEL_COUNT; ++c) {
        if (!((channels >> c) & 1u)) continue;
        if (groupBytes(W, H, cur | (1u << c)) <= budget) {
            cur |= 1u << c;
            continue;
        }
        check(1u << c);
        groups.push_back(cur);
        cur = 1u << c;
    }
    if (cur) groups.push_back(cur);
    return groups;
}

SummedAreaTable GpuSatBuilder::build(const EnvMap& map, ChannelMask channels, Weighting weighting, GpuSatTiming* timing,
                                     GpuSatTables* resident) {
    const auto t0 = Clock::now();
    channels &= kAllChannels;
    SummedAreaTable out(map.width, map.height, channels, weighting);
    Inputs in = uploadInputs(map, weighting, timing);
    auto readback = [&](ChannelMask group, OwnedBuffer (&sat)[SAT_CHANNEL_COUNT]) {
        const auto tr = Clock::now();
        for (int c = 0; c < SAT_CHANNEL_COUNT; ++c)
            if ((group >> c) & 1u) readbackFromBuffer(ctx_, sat[c].get(), out.plane(c), map.pixelCount() * sizeof(double));
        out.recordDerivation(group, satScanBasis(group));
        if (timing) timing->readbackMs += msSince(tr);
    };
    ChannelMask rest = channels;
    if (resident && (channels & kCutChannels) == kCutChannels) {
        *resident = GpuSatTables{};
        bool fits = false;
        try {
            // The resident group first; the rest must still find room for one channel at a time.
            fits = planGroups(ctx_, map.width, map.height, kCutChannels).size() == 1;
        } catch (const VulkanError&) {
            fits = false;
        }
        if (fits) {
            runGroup(in, kCutChannels, resident->sat, timing);
            readback(kCutChannels, resident->sat);
            rest &= ~kCutChannels;
            try {
                if (rest) (void)planGroups(ctx_, map.width, map.height, rest);
                resident->width = map.width;
                resident->height = map.height;
                resident->channels = kCutChannels;
                resident->weighting = weighting;
            } catch (const VulkanError&) {
                for (auto& b : resident->sat) b.reset();  // no room for the rest: give it back
            }
        }
    }
    for (ChannelMask group : rest ? planGroups(ctx_, map.width, map.height, rest) : std::vector<ChannelMask>{}) {
        OwnedBuffer sat[SAT_CHANNEL_COUNT];
        runGroup(in, group, sat, timing);
        readback(group, sat);
    }
    if (timing) timing->wallMs += msSince(t0);
    computeMagnitudes(map, out);
    return out;
}

GpuSatTables GpuSatBuilder::buildResident(const EnvMap& map, ChannelMask channels, Weighting weighting,
                                          GpuSatTiming* timing) {
    const auto t0 = Clock::now();
    channels &= kAllChannels;
    Inputs in = uploadInputs(map, weighting, timing);
    const auto groups = planGroups(ctx_, map.width, map.height, channels);
    if (groups.size() != 1)
        throw VulkanError("out of device memory: the " + std::to_string(std::popcount(channels)) +
                              " SAT channels of a " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                              " map do not fit on " + ctx_.info.name + " at once",
                          VK_ERROR_OUT_OF_DEVICE_MEMORY);
    GpuSatTables t;
    t.width = map.width;
    t.height = map.height;
    t.channels = channels;
    t.weighting = weighting;
    runGroup(in, channels, t.sat, timing);
    if (timing) timing->wallMs += msSince(t0);
    return t;
}

GpuSatVsCopy GpuSatBuilder::compareWithCopyFloor(const EnvMap& map, ChannelMask channels, int repeat) {
    channels &= kAllChannels;
    Inputs in = uploadInputs(map, Weighting::Exact, nullptr);
    GpuSatVsCopy r;
    for (ChannelMask group : planGroups(ctx_, map.width, map.height, channels)) {
        OwnedBuffer sat[SAT_CHANNEL_COUNT];
        const Group g = allocateGroup(in, group, sat);
        Pipelines& p = pipelinesFor(group);
        GpuTimer timer(ctx_, kSatPasses + 1);
        double passMs[kSatPasses];
        std::fill(std::begin(passMs), std::end(passMs), std::numeric_limits<double>::infinity());
        auto run = [&](bool copyOnly) {
            VkCommandBuffer cmd = beginOneShot(ctx_);
            record(cmd, p, g, timer, copyOnly);
            submitAndWait(ctx_, cmd);
            if (!copyOnly)
                for (uint32_t i = 0; i < kSatPasses; ++i) passMs[i] = std::min(passMs[i], timer.elapsedNs(i, i + 1) * 1e-6);
            return timer.elapsedNs(0, copyOnly ? 1 : kSatPasses) * 1e-6;
        };
        run(true);  // touches every page of the tables, so neither side pays first-touch faults
        double satMs = std::numeric_limits<double>::infinity(), copyMs = satMs;
        for (int i = 0; i < std::max(1, repeat); ++i) {
            satMs = std::min(satMs, run(false));
            copyMs = std::min(copyMs, run(true));
        }
        r.satKernelMs += satMs;
        r.copyMs += copyMs;
        for (int i = 0; i < kSatPasses; ++i) r.passMs[i] += passMs[i];
        r.groups += 1;
    }
    return r;
}

}  // namespace envlight::gpu
