// Light-set exports, each to a std::string (the CLI writes the files atomically).
//
// Common semantics: Light::direction points TOWARD the light in envlight's frame (frame.h:
// +Y up, the map centre looks along +Z, u = W/4 along +X); light travels along -direction.
// Light::rgb is the irradiance the light delivers to a surface facing it, in map units.
// No format gets a change of frame: a renderer whose scene is Z-up needs its own transform.
//
// JSON ("envlight-lights" version 1) schema:
//   {
//     "format": "envlight-lights", "version": 1,
//     "source": string,                 // map path or "builtin:sky WxH"
//     "width": int, "height": int,      // map size in pixels
//     "method": "median" | "variance", "split": "dfs" | "greedy",
//     "centroid": "sphere" | "thetaphi", "weighting": "exact" | "report",
//     "count_requested": int, "count_produced": int,
//     "refit": "none" | "irradiance",   // intensities as the papers', or re-solved (refit.h)
//     "frame": string,                  // the frame and unit conventions in words
//     "totals": { "rgb": [r, g, b], "luminance": number, "solid_angle": number },
//     "lights": [ {
//         "direction": [x, y, z],       // unit, toward the light
//         "rgb": [r, g, b],             // sum of radiance * dOmega over the region
//         "luminance": number,          // Y(rgb)
//         "solid_angle": number,        // steradians covered by the region
//         "region": { "x0": int, "y0": int, "x1": int, "y1": int },  // half-open pixels
//         "theta_phi": [theta, phi],    // radians, of direction (theta from +Y, phi in [0, 2pi))
//         "bounds": { "theta_min": n, "theta_max": n, "phi_min": n, "phi_max": n }  // region edges
//     }, ... ]
//   }
//   Numbers are written with round-trip precision.
//
// glTF 2.0 + KHR_lights_punctual: one node per light, type "directional". Such a light shines
//   along its node's local -Z; the node's rotation (unit quaternion [x, y, z, w]) maps -Z onto
//   the travel direction -direction (glTF is +Y up, right-handed, like our frame; the twist about
//   the axis is irrelevant for a directional light). glTF directional intensity is illuminance in
//   lux (lm/m^2); colour is linear RGB in [0, 1]. We write color = rgb / max(rgb) and
//   intensity = max(rgb) * luxPerUnit, so color * intensity = rgb * luxPerUnit. Default
//   luxPerUnit = 1: a map in cd/m^2 ("nits", photometric) integrates to lux directly. For a
//   radiometric map in W/(m^2 sr) use 683 (lm/W at 555 nm; approximate for other spectra).
//   A zero light gets color [1, 1, 1], intensity 0.
//
// pbrt-v4: `LightSource "distant" "point3 from" [d] "point3 to" [0 0 0] "rgb L" [r g b]`.
//   pbrt's distant light arrives from `from` (w = normalize(from - to)), so from = direction.
//   pbrt-v4 (DistantLight::Create) divides the spectrum by SpectrumToPhotometric(L), which for
//   an "rgb L" uses only the colour space's illuminant, not the rgb, so "rgb L" [r g b] with
//   scale 1 and no "illuminance" renders as irradiance (r, g, b) at normal incidence in the
//   film's RGB, i.e. exactly our rgb. We write no "scale" and no "illuminance": pbrt-v4 (since
//   2021) multiplies the photometrically normalised spectrum by "illuminance", which would set
//   each light's illuminance at normal incidence to that many lux and replace our magnitude.
//   pbrt-v4's "imagemap" infinite light uses an equal-area octahedral map (imgtool
//   makeequiarea) whose frame is a mirror of ours: the file carries, commented out, the
//   `Transform [0 1 0 0  0 0 1 0  -1 0 0 0  0 0 0 1]` that lines the distant lights up with that
//   infinite light of the same map; pbrt scenes are often Z-up (compose your own transform).
//
// USD (usda text, OpenUSD's UsdLux): under a root Xform "envlight_lights" (the defaultPrim; the
//   stage is upAxis Y, metersPerUnit 1: our frame as it is), one DistantLight per light. A
//   DistantLight shines along its local -Z: xformOp:orient (quatd, w first) maps -Z onto the travel
//   direction -direction. inputs:normalize = true makes inputs:intensity the illuminance (lux) at
//   a surface facing the light whatever its angle (UsdLux: a normalized distant light's intensity
//   is illuminance; unnormalized it would be the disk's luminance in nits); inputs:color =
//   rgb / max(rgb) and inputs:intensity = max(rgb) * luxPerUnit as for glTF, so color x intensity
//   = rgb x luxPerUnit. inputs:angle = the light's angular DIAMETER in degrees: 2 x the radius its
//   soft shadow uses (ExportInfo::angularRadii), so a USD renderer draws the region's penumbra.
//
// Mitsuba 3: `<emitter type="directional">` with `<vector name="direction">` = the travel
//   direction (-ours) and `<rgb name="irradiance">` = our rgb (Mitsuba's irradiance is the
//   power per unit area on a surface perpendicular to the direction), in `<scene version="3.0.0">`.
//   Each emitter's `sampling_weight` = its share of the total luminance x N (mean 1; all 1 when
//   the set is black): Mitsuba picks emitters in proportion, so bright lights get the samples
//   (same expectation, less noise). Mitsuba 3's `direct` integrator multiplies delta emitters by
//   its emitter_samples (an open upstream bug): render with emitter_samples = 1 (docs/integration.md).
//   Mitsuba's envmap emitter uses the same lat-long frame as ours with an identity to_world.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/lights/cuts.h"
#include "core/lights/lights.h"
#include "core/lights/refit.h"
#include "core/lights/sat.h"

namespace envlight {

struct ExportInfo {
    std::string source;
    int width = 0, height = 0;  // the lat-long map the cuts ran on
    // The source's layout (core/layout/probe_io.h ProbeInfo): exportJson records it, and that
    // width, height, region and bounds are in the lat-long map, resampled where the layout was
    // another (direction and rgb mean the same in every layout).
    struct SourceLayout {
        std::string projection = "latlong";
        std::string reason;
        int width = 0, height = 0;
        double rotateDegrees = 0;
        bool resampled = false;
    };
    SourceLayout layout;
    Method method = Method::MedianCut;
    Split split = Split::Dfs;
    Centroid centroid = Centroid::Sphere;
    Weighting weighting = Weighting::Exact;
    int64_t countRequested = 0;
    Refit refit = Refit::None;
    // Per light, the angular radius (radians) its soft shadow uses (core/lights/light_size.h
    // energyAngularRadii); USD's inputs:angle. Empty: the region's disk (Omega = 2 pi (1 - cos a)).
    std::vector<double> angularRadii;
};

std::string exportJson(const ExportInfo& info, const std::vector<Light>& lights);
// Lights back from exportJson's text (direction, rgb, luminance, solid angle, region, angles,
// bounds). Throws std::logic_error with a one-line message on malformed input.
std::vector<Light> parseLightsJson(const std::string& text);

struct GltfOptions {
    double luxPerUnit = 1.0;
};
std::string exportGltf(const ExportInfo& info, const std::vector<Light>& lights, const GltfOptions& options = {});
// Unit quaternion [x, y, z, w] rotating local -Z onto `travel` (any non-zero vector).
std::array<double, 4> rotationFromMinusZ(const glm::dvec3& travel);

std::string exportPbrt(const ExportInfo& info, const std::vector<Light>& lights);
std::string exportMitsuba(const ExportInfo& info, const std::vector<Light>& lights);
// luxPerUnit as glTF's (GltfOptions).
std::string exportUsda(const ExportInfo& info, const std::vector<Light>& lights, double luxPerUnit = 1.0);

// Every export by name, for the front ends (CLI --format, Python LightSet.save): one table, so
// a new format appears in both. Names in kExportFormats order: "json", "gltf", "pbrt", "mitsuba".
struct ExportFormat {
    const char* name;
    const char* extension;  // of the file the CLI's batch mode writes, e.g. ".xml" for mitsuba
};
inline constexpr ExportFormat kExportFormats[] = {
    {"json", ".json"}, {"gltf", ".gltf"}, {"pbrt", ".pbrt"}, {"mitsuba", ".xml"}, {"usda", ".usda"}};
// nullptr for an unknown name.
const ExportFormat* findExportFormat(std::string_view name);
// The text of `lights` in format `name`; throws std::logic_error for an unknown name.
std::string exportLights(std::string_view name, const ExportInfo& info, const std::vector<Light>& lights,
                         const GltfOptions& gltf = {});

}  // namespace envlight
