// Summed-area tables built by compute shaders (shaders/sat_*.comp), in double precision.
//
// Precision design: the tables are double end to end (weights computed in double from the
// float map with the same operations as the CPU reference, sums in double). A float32 SAT of
// a 4096x2048 map with a bright sun loses 4-pixel boxes near the far corner entirely, and the
// variance's sum(L phi^2) - sum(L phi)^2/sum(L) cancels by (pi/box size)^2; double tables keep
// both within SummedAreaTable::boxSumErrorBound. So the GPU build needs shaderFloat64 (and
// buffer device addresses and subgroups of >= 8 lanes with arithmetic and shuffles); without them, callers fall back to
// buildSatFast on the CPU and say so.
//
// Scan structure (no shared memory, no barrier() anywhere; see shaders/sat_layout.h):
//   1 sums          per row, sums of SAT_CHUNK (32) columns; per column, sums over bands of
//                   SAT_BAND_ROWS rows, and per chunk the sum of those            [reads the map]
//   2 chunk scan    exclusive prefix of both kinds of chunk sums along each row and band [light]
//   3 band offsets  band totals of the row prefix (chunk offset + in-chunk prefix of the
//                   band column sums), then their exclusive prefix down each column [light]
//   4 write         S = band offset + running sum within the band of the row
//                   prefix (chunk offset + in-chunk scan)                        [reads the map]
// Only the channels of satScanBasis() are scanned along rows (7 of 11: L, L theta', L theta'^2
// and L y are derived from R, G, B and from theta, constant along a row); every built channel
// still gets its band sums and its plane. A chunk is SAT_CHUNK_LANES = 8 lanes, each taking
// SAT_LANE_COLUMNS = 4 consecutive columns, so the in-chunk prefix is a prefix within the lane
// plus one exclusive scan of the lanes' sums per row. Passes 1 and 4 walk rows in blocks of 8:
// lane k of a chunk loads row k's factors and chunk offsets (and stores its chunk sums) and the
// chunk shares them by shuffles. Why, on lavapipe: every load or store at a per-lane address
// is a loop over the lanes there, and shuffles at a constant lane are register moves (its
// subgroupAdd/InclusiveAdd and shuffles by a computed lane are loops over the lanes); so each
// access to a chunk table or a row factor serves 32 pixels, and a scan over the lanes 4, where
// one column per lane with every lane loading its row's factors and offsets and a
// subgroupInclusiveAdd would pay those loops per pixel.
// Bytes moved: the map is read twice (24 B/pixel, as 64-bit words: sat_common.glsl lanePixels) and each channel written once (8 B/pixel),
// plus tables of 1/SAT_CHUNK and 1/SAT_BAND_ROWS of the output. Every invocation walks at most
// SAT_BAND_ROWS rows, W/SAT_CHUNK chunks or H/SAT_BAND_ROWS bands, far below lavapipe's 65535-iteration cap, and all
// workgroups of a pass do about the same work, so lavapipe's contiguous split of a dispatch's
// workgroups between its threads is balanced (pass 2 puts channels and rows in one range).
#pragma once

#include <map>
#include <memory>
#include <string>

#include "core/lights/sat.h"
#include "gpu/vk/resources.h"
#include "gpu/vk/shaders.h"

namespace envlight::gpu {

inline constexpr int kSatPasses = 4;
inline constexpr const char* kSatPassNames[kSatPasses] = {"chunk sums", "chunk scan", "band offsets", "write"};
// "chunk sums 1.00, chunk scan 0.10, band offsets 0.05, write 2.00 ms"
std::string formatSatPasses(const double (&passMs)[kSatPasses]);

struct GpuSatTiming {
    double kernelMs = 0;    // timestamps around the four passes, summed over channel groups
    double uploadMs = 0;    // host -> device of the map and weight tables
    double readbackMs = 0;  // device -> host of the tables
    double wallMs = 0;      // everything above plus allocation and submission
    int groups = 0;         // channel groups the build was split into to fit the heap
    double passMs[kSatPasses] = {};  // per pass (kSatPassNames)
};

// Kernel milliseconds of the scan passes and of the copy-shader floor, from timestamps, summed
// over channel groups.
struct GpuSatVsCopy {
    double satKernelMs = 0;
    double copyMs = 0;
    double passMs[kSatPasses] = {};  // each pass's minimum over the repeats, summed over groups
    int groups = 0;
};

// Device buffers holding a built SAT (the tables stay resident for GPU cut evaluation).
struct GpuSatTables {
    int width = 0, height = 0;
    ChannelMask channels = 0;
    Weighting weighting = Weighting::Exact;
    OwnedBuffer sat[SAT_CHANNEL_COUNT];
};

class GpuSatBuilder {
public:
    // Auto: where a subgroup is exactly one chunk of 8 lanes (lavapipe), the chunk scans and sums
    // add up shuffles at constant lanes; elsewhere, and with Shuffles, log-step shuffles within
    // each aligned group of 8 lanes (any subgroup size that is a multiple of 8).
    enum class ScanPath { Auto, Shuffles };
    explicit GpuSatBuilder(Context& ctx, ScanPath path = ScanPath::Auto);
    ~GpuSatBuilder();
    GpuSatBuilder(const GpuSatBuilder&) = delete;
    GpuSatBuilder& operator=(const GpuSatBuilder&) = delete;

    // "" if this device can build SATs, else why not (one line).
    static std::string unsupportedReason(const Context& ctx);

    // Builds `channels` and reads them back into a host table. Splits the channels into groups
    // that fit the device heap budget when they do not fit at once. Throws VulkanError when not
    // even one channel fits.
    // With `resident`, the kCutChannels planes are built first and kept on the device there (for
    // GPU cut evaluation), provided they fit beside at least one more channel; otherwise
    // resident->channels stays 0 and everything is read back as usual.
    SummedAreaTable build(const EnvMap& map, ChannelMask channels, Weighting weighting,
                          GpuSatTiming* timing = nullptr, GpuSatTables* resident = nullptr);

    // Builds `channels` and keeps them on the device (must fit at once).
    GpuSatTables buildResident(const EnvMap& map, ChannelMask channels, Weighting weighting,
                               GpuSatTiming* timing = nullptr);

    // The floor against which the kernels are measured: the copy shader moves the same bytes as
    // pass 4 (reads the map once, writes each channel once) with no scan, on the same grid. Per
    // channel group, one upload and one allocation; the two alternate `repeat` times on the
    // same buffers after one untimed copy (first-touch page faults), and the minima are summed.
    GpuSatVsCopy compareWithCopyFloor(const EnvMap& map, ChannelMask channels, int repeat);

private:
    struct Pipelines;
    struct Inputs;
    struct Group;
    Group allocateGroup(const Inputs& in, ChannelMask mask, OwnedBuffer (&sat)[SAT_CHANNEL_COUNT]);
    void record(VkCommandBuffer cmd, Pipelines& p, const Group& g, GpuTimer& timer, bool copyOnly);
    Pipelines& pipelinesFor(ChannelMask mask);
    Inputs uploadInputs(const EnvMap& map, Weighting weighting, GpuSatTiming* timing);
    void runGroup(Inputs& in, ChannelMask mask, OwnedBuffer (&sat)[SAT_CHANNEL_COUNT], GpuSatTiming* timing);

    Context& ctx_;
    bool chunkIsSubgroup_ = false;
    std::map<ChannelMask, std::unique_ptr<Pipelines>> pipelines_;
};

}  // namespace envlight::gpu
