// Exact ray casting against a Scene (scene.h), for the Monte Carlo reference renderer: Embree 3
// BVH (robust mode, so rays through shared edges and vertices never slip between triangles).
// Embree works in float; positions and normals of hits are rebuilt here in double from the
// triangle's vertices and the barycentrics.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>

#include <glm/vec3.hpp>

#include "core/scene/scene.h"

namespace envlight {

struct RayHit {
    bool hit = false;
    uint32_t mesh = 0, triangle = 0;
    double t = 0;
    double b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2: p = (1 - b1 - b2) p0 + b1 p1 + b2 p2
};

struct SurfacePoint {
    glm::dvec3 position{0.0};
    glm::dvec3 geometricNormal{0, 1, 0};  // unit, (p1 - p0) x (p2 - p0)
    glm::dvec3 shadingNormal{0, 1, 0};    // unit, interpolated vertex normals (geometric if they cancel)
    uint32_t material = 0;
};

// A hit as the renderers shade it (reference.h): both normals flipped toward the viewer
// (two-sided, brdf.h) and the origin of its shadow rays, rayEpsilon() along the flipped n_g.
// A light direction l reaches the visible side only if n_g.l > 0 (lit()): below the geometric
// surface it would come through the surface itself.
struct ViewedPoint {
    SurfacePoint surface;
    glm::dvec3 ns{0, 1, 0}, ng{0, 1, 0};
    glm::dvec3 shadowOrigin{0.0};
    bool lit(const glm::dvec3& l) const;
};

class RayScene {
public:
    // Keeps a reference to `scene`, which must outlive this object. Throws std::runtime_error if
    // Embree fails (out of memory, unsupported CPU).
    explicit RayScene(const Scene& scene);
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    // Nearest hit with t in (tnear, tfar). Thread-safe.
    RayHit intersect(const glm::dvec3& origin, const glm::dvec3& direction, double tnear = 0.0,
                     double tfar = std::numeric_limits<double>::infinity()) const;
    // Any hit with t in (tnear, tfar). Thread-safe.
    bool occluded(const glm::dvec3& origin, const glm::dvec3& direction, double tnear = 0.0,
                  double tfar = std::numeric_limits<double>::infinity()) const;
    // Shadow rays from one origin, in packets of 8 (rtcOccluded8, AVX2's native width; Embree
    // splits or widens them on other ISAs): out[i] = 1 where directions[i] is occluded in
    // (tnear, inf), else 0. Thread-safe.
    void occluded(const glm::dvec3& origin, const glm::dvec3* directions, size_t n, uint8_t* out,
                  double tnear = 0.0) const;
    SurfacePoint surface(const RayHit& hit) const;
    // surface(hit) seen along the camera ray `direction` (ViewedPoint above).
    ViewedPoint view(const RayHit& hit, const glm::dvec3& direction) const;

    // Offset for secondary-ray origins: float32 hit points are off by a few ulps of the largest
    // coordinate, so rays start this far along the geometric normal: 1e-5 * max(1, max |coord|),
    // i.e. about 100 float ulps at that magnitude, yet far below any feature of a sane scene.
    double rayEpsilon() const { return epsilon_; }
    const Scene& scene() const { return scene_; }

private:
    struct Impl;
    const Scene& scene_;
    std::unique_ptr<Impl> impl_;
    double epsilon_ = 1e-5;
};

}  // namespace envlight
