// Docstrings of the envlight Python package (help(envlight.lights) and editors show them; the
// stubs in python/envlight/__init__.pyi repeat the signatures).
#pragma once

namespace envlight::py::doc {

inline constexpr const char* kModule = R"(HDR environment maps to directional lights, NumPy in and out.

envlight splits a lat-long HDR map into regions (Debevec's median cut, or Viriyothai &
Debevec's variance minimisation, over summed-area tables) and turns each region into one
directional light that carries the region's radiance x solid angle.

    >>> import envlight
    >>> image = envlight.load_map("tests/data/city.exr")      # (H, W, 3) float32
    >>> ls = envlight.lights(image, count=64)                  # a LightSet
    >>> ls.directions.shape, ls.rgb.shape
    ((64, 3), (64, 3))
    >>> ls.irradiance_error(image).rel_rms                     # the CLI's --report metric
    >>> ls.save("city.gltf")                                   # json, gltf, pbrt, mitsuba

Frame (OpenEXR / Mitsuba 3 / USD lat-long): +Y up, image centre +Z; pixel (u, v) has
phi = 2 pi (u + 1/2) / W, theta = pi (v + 1/2) / H and direction
(sin phi sin theta, cos theta, -cos phi sin theta). `direction` points toward the light.
The work runs on the CPU with the GIL released; no Vulkan is needed.
)";

inline constexpr const char* kLoadMap = R"(Load an HDR environment map as an (H, W, 3) float32 lat-long array of linear RGB.

OpenEXR (.exr: half/float/uint; RGB, RGBA, Y, YC; scanline or tiled; any compression),
Radiance (.hdr/.pic) and PFM (.pfm), recognised by their bytes, with the CLI's checks, in any
layout the CLI reads (docs/formats.md "Layouts"): lat-long, angular map, mirror ball,
equal-area square, horizontal and vertical crosses, OpenEXR cube, six face files. A layout
other than lat-long (or rotate != 0) is resampled to lat-long as the CLI does, so the array is
always lat-long; a lat-long file's array is the loader's own buffer (no copy). The layout
comes from projection=, else the file as the CLI tells it (face file names, the OpenEXR
envmap attribute, the aspect); a square map without projection= is refused, since angular
maps, mirror balls and equal-area squares are all square. NaN and negative values are set to 0 and reported by an
EnvlightWarning with the CLI's line ("PATH: repaired ..."); +Inf values (a half-float
overflow) raise InputError unless clamp_inf=True clamps them to the channel's largest
finite value.

Args:
    path: str or os.PathLike (any one of six face files names the set).
    projection: None (detect) or 'latlong', 'angular', 'mirrorball', 'equal-area', 'hcross',
        'vcross', 'cube', 'faces' (the CLI's --projection).
    rotate: turn the map about +Y by this many degrees (the CLI's --rotate: at 90, what was at
        +Z, the lat-long centre, is at +X).
    clamp_inf: clamp +Inf instead of failing (the CLI's --clamp-inf).
    return_info: also return a dict with 'format' (e.g. "OpenEXR half RGB ZIP scanline"),
        'negative', 'nan', 'infinite' (repair counts), 'summary' and 'layout' (a dict:
        'projection', 'detected_by', 'source_size' (W, H), 'resampled', 'rotate', 'files').

Raises:
    InputError (an OSError and a ValueError): the file is missing, unreadable, not a map, too
        large (over 2^28 pixels) or damaged, or its size fits no layout (a square without
        projection=, an aspect of no layout); the message is the CLI's one line.
    ValueError: an unknown projection, a rotate that is not finite.
    TypeError: path is not a str or os.PathLike.
)";

inline constexpr const char* kLights = R"(Split an HDR map into `count` regions and make one directional light of each.

Args:
    image: (H, W, 3) float32 or float64 array of linear RGB radiance, any memory layout
        (C or Fortran order, strided views such as big[::2, ::2]); read, never modified.
        float32 C-ordered arrays are copied in one block, others converted pixel by pixel
        into the core's float32 map: every layout gives the same lights.
    method: 'variance' (Viriyothai & Debevec 2009, default) or 'median' (Debevec 2005).
    count: number of lights (default 64), >= 1, any size of int up to 2^63 - 1. More than
        the map can yield gives as many as it yields (one per pixel) with an EnvlightWarning.
        A black map gives zero-power lights with an EnvlightWarning; above 4096 lights the
        refit is skipped (its matrix grows as N^2), with an EnvlightWarning.
        The defaults are the core pipeline's (core/lights/light_set.h), as the CLI's.
    split: 'greedy' (default: always split the leaf of largest cost; any count; the sets are
        nested, see LightSet.at_count) or 'dfs' (the papers' recursion; count a power of two).
    centroid: 'sphere' (default: energy-weighted mean direction, seam- and pole-safe) or
        'thetaphi' (the report's mean of theta and phi).
    refit: 'irradiance' (default, as the CLI's --refit): one scale per light re-solved by
        non-negative least squares so the set's diffuse irradiance fits the map's; 'none':
        the papers' lights exactly (each region's radiance x solid angle; they add up to the
        map's integral). at_count(n) refits each set the same way.
    weighting: 'exact' (default: exact pixel solid angles) or 'report' (sin theta dtheta dphi).
    invalid: 'raise' (default): NaN, negative or infinite pixels raise ValueError;
        'repair': set NaN and negative values to 0 and clamp +Inf to the channel's largest
        finite value (as the map loaders do), with an EnvlightWarning.
    source: recorded as "source" in the exports (default "array").
    projection: the array's layout, as load_map's (default None: from its shape, as for a file:
        2:1 lat-long, 4:3 / 3:4 crosses, 1:6 cube; a square or another shape raises ValueError).
        A layout other than lat-long is resampled to lat-long first; the set's regions, bounds
        and methods (irradiance_error, preview) are then those of that lat-long map, which
        convert(image, projection=...) returns.
    rotate: degrees about +Y, as load_map's.

Returns:
    LightSet: arrays directions (N, 3), rgb (N, 3), luminance (N,), solid_angle (N,),
    regions (N, 4), theta_phi (N, 2), bounds (N, 4); len(), iteration, at_count(n),
    irradiance_error(image), preview(image), to_json(), save(path).

The results are those of `envlight lights` (same SAT, same cut rules, same numbers: its JSON
equals to_json() byte for byte when source is the CLI's path).

Raises:
    TypeError: image is not an array, or not float32/float64; an option has the wrong type.
    ValueError: image shape is not (H, W, 3) or it is empty; NaN/Inf/negative pixels with
        invalid='raise'; an unknown option value; count < 1; a dfs count that is not a power of two.
)";

inline constexpr const char* kConvert = R"(An environment map in another layout: the CLI's `convert`, on arrays.

Resampled by the CLI's resampler (area-weighted splatting, normalised; the energy, the sum of
radiance x solid angle, is kept exactly).

Args:
    image: (H, W, 3) float32 or float64 array in the layout `projection` names (None: from
        its shape, as lights() reads it).
    to: the output's layout: 'latlong' (default), 'angular', 'mirrorball', 'equal-area',
        'hcross', 'vcross', 'cube' (OpenEXR's 1:6), 'faces'.
    projection: the input's layout, as lights()'s.
    rotate: degrees about +Y, as load_map's.
    size: the output's lat-long width, square side or cube face side (0, default: the size
        that keeps the input's detail).
    invalid: as lights()'s.

Returns:
    A float32 array: (H, W, 3), or for to='faces' (6, F, F, 3), the faces px nx py ny pz nz
    oriented as glTF / KTX cube faces.

Raises:
    TypeError, ValueError: as lights(); an unknown layout; a size the layout cannot have.
)";

inline constexpr const char* kIrradianceError = R"(The diffuse irradiance error of any directional lights against a map (the CLI's --report).

For K normals n (spherical Fibonacci) the map's irradiance E_map(n) = sum rgb dOmega max(0, n.w)
is compared with the lights' E_l(n) = sum rgb max(0, n.d), on luminance Y:
rel_rms = RMS(Y_l - Y_m) / RMS(Y_m), max_rel = max|Y_l - Y_m| / max Y_m, bias = mean(Y_l - Y_m) / mean Y_m.
Maps over 2^20 pixels are reduced to energy-preserving pixel blocks first (block_size > 1).

Args:
    image: the map, as for lights().
    directions: (N, 3) array-like of directions toward the lights (normalised here).
    rgb: (N, 3) array-like: each light's irradiance at normal incidence, in map units
        (radiance x steradians, as LightSet.rgb).
    weighting: the map's pixel solid angles: 'exact' or 'report' (match the lights').
    normals: K, in [16, 2^20].
    invalid: as for lights().
)";

inline constexpr const char* kIrradianceReference = R"(The map's half of the irradiance metric, computed once (K normals x pixels, the
expensive part), for comparing many light sets on one map: error(light_set) or
error(directions, rgb) is then O(K x lights). Same numbers as irradiance_error().

    >>> ref = envlight.IrradianceReference(image)
    >>> [ref.error(ls.at_count(n)).rel_rms for n in (4, 16, 64)]
)";

inline constexpr const char* kIrradianceReport = R"(Result of irradiance_error: rel_rms, max_rel, bias, rel_rms_rgb (per channel), normals,
block_size, and str() / summary: the CLI's --report line.)";

inline constexpr const char* kLight = R"(One directional light (an element of a LightSet): direction, rgb, luminance,
solid_angle, region, theta_phi, bounds, as plain Python tuples and floats.)";

inline constexpr const char* kLightSet = R"(Directional lights made by envlight.lights(). Immutable.

The array attributes are read-only NumPy views of the lights (no copy; np.array(a) for a
writable copy): directions (N, 3), rgb (N, 3), luminance (N,), solid_angle (N,) float64,
regions (N, 4) int32, theta_phi (N, 2), bounds (N, 4) float64. len(ls) is N; iterating (or
ls[i]) gives Light objects in tree order (a depth-first walk of the split tree, low half first).
)";

inline constexpr const char* kDirections =
    "(N, 3) float64: unit vectors toward the lights, envlight's frame (+Y up, map centre +Z).";
inline constexpr const char* kRgb =
    "(N, 3) float64: sum of radiance x solid angle over each region (irradiance at normal incidence, map "
    "units); the rows add up to the map's integral.";

inline constexpr const char* kAtCount = R"(The greedy set of n lights (1 <= n <= len(self)), from this set's split tree.

Greedy sets are nested: the set for n + 1 is the set for n with one region split. This is the
viewer's light-count slider: one lights(count=Nmax) call serves every n <= Nmax in O(n), no
new SAT, and at_count(n) equals lights(image, count=n, ...) exactly.
Raises ValueError for n outside [1, len(self)] or a dfs set.
)";

inline constexpr const char* kSetIrradianceError = R"(The diffuse irradiance error of this set against `image` (the map it came from): the
CLI's --report metric, see envlight.irradiance_error. Returns an IrradianceReport.
Raises ValueError if image's size differs from the set's map.
)";

inline constexpr const char* kPreview = R"(The map tone-mapped with the regions' boundaries (green) and the lights (red crosses)
drawn on it, as the CLI's --preview PNG: an (H, W, 3) uint8 array (sRGB).

Args:
    image: the map the set came from (same size).
    exposure: radiance multiplier; None: the 95th luminance percentile maps to 0.8.
    max_width: box-filter wider maps down by an integer factor to at most this width
        (the CLI uses 2048); 0 (default): full size.
    invalid: as for lights().
)";

inline constexpr const char* kToJson = R"(The set as the CLI's JSON ("envlight-lights" version 1), byte for byte.)";

inline constexpr const char* kSave = R"(Write the set as one of the CLI's export formats, through the CLI's atomic writer
(a temporary file renamed into place: never a partial file).

Args:
    path: str or os.PathLike.
    format: 'json', 'gltf' (KHR_lights_punctual), 'pbrt' (pbrt-v4 distant lights),
        'mitsuba' (Mitsuba 3 directional emitters) or 'usda' (USD DistantLights); None: from
        the extension (.json, .gltf, .pbrt, .xml, .usda).
    lux_per_unit: glTF and USD photometric scale (the CLI's --lux-per-unit).
USD's inputs:angle is each light's energy radius, as the CLI writes it, for a set lights()
made; a set from at_count(n) has no map to measure and writes each region's disk instead.
Raises InputError if the file cannot be written, ValueError for an unknown format.
)";

}  // namespace envlight::py::doc
