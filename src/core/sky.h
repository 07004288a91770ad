// The embedded default map: a procedural HDR sky, so the main job, tests and benchmarks need
// no file and can run at any resolution (1x1 up to 8192x4096 and beyond).
#pragma once

#include "core/envmap.h"

namespace envlight {

struct SkyParams {
    double sunTheta = 0.9;           // radians from +Y (zenith): ~38 degrees above the horizon
    double sunPhi = 3.8;             // radians; the image centre (+Z) is pi
    double sunRadius = 0.02;         // angular radius (radians); ~4x the real sun, so it spans pixels at 1k
    float sunRadiance = 5.0e4f;      // per channel, before the warm tint
    float zenith[3] = {0.25f, 0.45f, 1.0f};
    float horizon[3] = {0.9f, 0.95f, 1.0f};
    float ground[3] = {0.12f, 0.10f, 0.08f};
};

// Deterministic (no random numbers): the same size gives the same pixels on every machine.
// Pixels that the sun disc partly covers are supersampled 8x8, so the sun's energy is nearly
// independent of resolution.
EnvMap makeDefaultSky(int width, int height, const SkyParams& params = {});

}  // namespace envlight
