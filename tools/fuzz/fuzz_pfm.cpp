// libFuzzer target for PFM files and the layouts: the PFM parser on any bytes, and every map it
// accepts read through the probe front door (detection, then each layout its size allows, and
// the resampling to lat-long), since a PFM header is nothing but a size that the layouts trust.
//
// Contract under test: any input either loads into a consistent, repaired map or throws
// InputError with a one-line message naming the input; a loaded map either becomes a finite,
// non-negative lat-long map or is refused the same way.
//
//   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DENVLIGHT_VULKAN=OFF -DENVLIGHT_FUZZ=ON
//   cmake --build build-fuzz --target fuzz_pfm
//   mkdir -p fuzz-work && build-fuzz/fuzz_pfm fuzz-work tools/fuzz/pfm_corpus -dict=tools/fuzz/pfm.dict
//       -max_total_time=300 -rss_limit_mb=2048 -timeout=10
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/io/envmap_io.h"
#include "core/layout/probe_io.h"

namespace {

void checkLatLong(const envlight::LoadedProbe& p) {
    const envlight::EnvMap& m = p.map;
    if (m.width < 1 || m.height < 1 || m.rgb.size() != m.pixelCount() * 3) __builtin_trap();
    for (float v : m.rgb)
        if (!(v >= 0.0f) || std::isinf(v)) __builtin_trap();
}

void checkError(const envlight::InputError& e) {
    if (std::strncmp(e.what(), "fuzz-input: ", 12) != 0 || std::strchr(e.what(), '\n')) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    envlight::LoadOptions options;
    options.maxPixels = int64_t(1) << 14;  // the resampling of every layout stays quick
    options.clampInfinite = (size & 1) != 0;
    envlight::LoadedMap loaded;
    try {
        loaded = envlight::loadEnvMapFromMemory(data, size, "fuzz-input", options);
    } catch (const envlight::InputError& e) {
        checkError(e);
        return 0;
    }
    if (loaded.map.width <= 0 || loaded.map.height <= 0 || loaded.map.rgb.size() != loaded.map.pixelCount() * 3)
        __builtin_trap();
    envlight::ProbeOptions po;
    po.load = options;
    po.rotateDegrees = size % 3 == 0 ? 0.0 : double(data[size - 1]) * 1.5;
    // Detection, then each projection (most are refused by shape; those that fit resample).
    for (int k = -1; k < 8; ++k) {
        if (k >= 0) po.projection = envlight::Projection(k);
        if (po.projection == envlight::Projection::Faces) continue;  // six files, not one
        try {
            checkLatLong(envlight::probeFromMap(loaded, "fuzz-input", po));
        } catch (const envlight::InputError& e) {
            checkError(e);
        }
    }
    return 0;
}
