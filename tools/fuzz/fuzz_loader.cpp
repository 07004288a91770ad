// libFuzzer target for the map loaders (OpenEXR and Radiance, dispatched by content).
//
// Contract under test: any input either loads into a consistent, repaired map or throws
// InputError with a one-line message naming the input. Anything else is a finding: another
// exception escaping, a crash or sanitizer report, a hang (-timeout), or a large allocation
// (-rss_limit_mb / -malloc_limit_mb; maxPixels is small here, so nothing big is legitimate).
//
//   CC=clang CXX=clang++ cmake -S . -B /tmp/build-fuzz -G Ninja -DENVLIGHT_VULKAN=OFF -DENVLIGHT_FUZZ=ON
//   cmake --build /tmp/build-fuzz --target fuzz_loader
//   mkdir -p /tmp/fuzz-work
//   /tmp/build-fuzz/fuzz_loader /tmp/fuzz-work tools/fuzz/corpus -dict=tools/fuzz/loader.dict
//       -max_total_time=300 -rss_limit_mb=2048 -timeout=10
// (New inputs go to /tmp/fuzz-work; the committed seeds in tools/fuzz/corpus stay as they are.)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/io/envmap_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    envlight::LoadOptions options;
    options.maxPixels = int64_t(1) << 20;
    options.clampInfinite = (size & 1) != 0;  // both paths, deterministically per input
    try {
        const envlight::LoadedMap m = envlight::loadEnvMapFromMemory(data, size, "fuzz-input", options);
        if (m.map.width <= 0 || m.map.height <= 0 || m.map.rgb.size() != m.map.pixelCount() * 3) __builtin_trap();
        if (int64_t(m.map.pixelCount()) > options.maxPixels) __builtin_trap();
        for (float v : m.map.rgb)  // repaired: finite and non-negative
            if (!(v >= 0.0f) || std::isinf(v)) __builtin_trap();
    } catch (const envlight::InputError& e) {
        if (std::strncmp(e.what(), "fuzz-input: ", 12) != 0 || std::strchr(e.what(), '\n')) __builtin_trap();
    }
    return 0;
}
