// A light set ray-traced: the raster renderer's scene, camera and light-set shading (brdf.h),
// lit by N distant lights with exact ray-cast visibility instead of shadow maps. It is the
// report's own method (pbrt's distant lights), so that the raster's error against the Monte
// Carlo reference (reference.h) splits into the light set's own error (this image against the
// reference) and the shadow maps' error (the raster against this image).
//
// A camera ray that hits at x, with both normals flipped toward the viewer v (ray_scene.h's
// ViewedPoint, as ReferenceRenderer), returns
//     L(x, v) = sum_i brdfCos(mat, n_s, v, l_i, terms) E_i V_i,     E_i = Light::rgb,
// the raster's light-set shading term for term; lights below the geometric surface
// (n_g.l_i <= 0) and lights whose brdfCos is 0 add nothing and cast no shadow ray. A miss
// returns the map's bilinear radiance (the background, as ReferenceRenderer and the raster). Only visibility V_i
// depends on LightShape; the shading direction is always l_i (as the raster's soft path):
//   Point:  V_i = 1 if the one shadow ray toward l_i is unoccluded, else 0 (hard shadow).
//   Region: V_i = the luminance x dOmega weighted visible fraction of the light's lat-long
//           region of the map, estimated by shadowSamples rays drawn in proportion to that
//           weight (pixel by the region's piecewise-constant table, then uniform in solid angle
//           within the pixel); a region without luminance is weighted by dOmega alone.
//   Disc:   V_i = the visible fraction of the spherical cap of angular radius a_i around l_i,
//           shadowSamples rays uniform in solid angle on it (cos uniform in [cos a_i, 1]).
// Soft sample directions below the geometric surface count as occluded (the rule above). The
// S soft rays of a light form the 2D stratified set of reference.h with a Cranley-Patterson
// shift of their own per (camera ray, light), so V_i is unbiased and its error below that of
// S independent rays.
//
// Pixels: PixelFilter::Centre is one camera ray through the pixel centre (noise-free for Point:
// the image is exact up to float rounding); Box averages pixelSamples camera rays through the
// stratified sub-pixel points of reference.h (the pixel's area average, within the set's
// stratification error). Alpha = the fraction of the camera rays that hit geometry.
//
// Determinism: all of pixel k's random numbers (shifts) come from Pcg32(seed, k), so an image
// is bit-identical for given inputs whatever the thread count. Shadow rays go to Embree in
// packets (RayScene::occluded over the rays of one hit point).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/envmap.h"
#include "core/lights/lights.h"
#include "core/reference/reference.h"  // PixelFilter, ReferenceImage, ShadingTerms
#include "core/scene/scene.h"

namespace envlight {

// How large each light is for its shadow: Point = a delta (hard shadow), Region = the light's own lat-long region of the
// map, visibility sampled in proportion to its pixels' luminance x dOmega, Disc = a uniform disc of the light's angular radius.
enum class LightShape { Point, Region, Disc };
const char* lightShapeName(LightShape s);  // "point", "region", "disc"

struct LightRenderOptions {
    PixelFilter filter = PixelFilter::Centre;
    int pixelSamples = 16;  // Box: camera rays per pixel (stratified); ignored for Centre
    LightShape shape = LightShape::Point;
    int shadowSamples = 16;             // Region/Disc: shadow rays per light per camera ray
    std::vector<double> angularRadii;  // Disc: per light, radians; empty: regionAngularRadius (core/lights/light_size.h)
    uint64_t seed = 0;
    int threads = 0;  // 0: hardware concurrency
    ShadingTerms terms;
    std::function<void(double)> progress;  // as ReferenceOptions::progress
};

class LightSetRenderer {
public:
    // map: the background for camera rays that miss (as ReferenceRenderer) and, for LightShape::Region, the map the
    // lights were cut from. Scene and map must outlive the renderer. Throws std::runtime_error if Embree fails.
    LightSetRenderer(const Scene& scene, const EnvMap& map);
    // Throws std::invalid_argument for bad options (pixelSamples/shadowSamples < 1, angularRadii size mismatch,
    // Region with a light whose region is not inside the map), std::logic_error for a camera with a non-positive size.
    ReferenceImage render(const Camera& camera, const std::vector<Light>& lights, const LightRenderOptions& o) const;

    const RayScene& rays() const { return rays_; }

private:
    const EnvMap& map_;
    RayScene rays_;
    std::vector<ShadingParams> params_;
};

}  // namespace envlight
