// Scene, light and camera builders shared by the raster renderer's tests (raster_test.cpp,
// raster_shadow_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <glm/geometric.hpp>

#include "core/lights/cuts.h"
#include "core/lights/light_test_util.h"
#include "core/lights/lights.h"
#include "core/lights/sat.h"
#include "core/reference/reference.h"
#include "core/scene/scene.h"
#include "gpu/raster/raster.h"
#include "gpu/vk/test_context.h"

namespace envlight::gpu::rastertest {

using testutil::constantMap;

// The suite of the renderer's own tests (raster_test.cpp, raster_shadow_test.cpp).
using Render = GpuTest;

inline std::vector<Light> lightsOf(const EnvMap& map, int count, Method method = Method::Variance) {
    const SummedAreaTable sat = buildSatFast(map);
    PartitionOptions o;
    o.method = method;
    o.split = Split::Greedy;
    o.count = count;
    return computeLights(sat, partitionMap(sat, o).leaves);
}

// A square of side 2 * half through `centre`, facing `normal` (vertex normals = normal).
inline Mesh square(glm::vec3 centre, glm::vec3 normal, float half, uint32_t material = 0) {
    const glm::vec3 n = glm::normalize(normal);
    const glm::vec3 helper = std::abs(n.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 a = glm::normalize(glm::cross(helper, n)), b = glm::cross(n, a);
    Mesh m;
    m.positions = {centre - half * a - half * b, centre + half * a - half * b, centre + half * a + half * b,
                   centre - half * a + half * b};
    m.normals.assign(4, n);
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    return m;
}

// Axis-aligned box, flat normals, any winding (the renderer is two-sided).
inline Mesh box(glm::vec3 lo, glm::vec3 hi, uint32_t material = 0) {
    Mesh m;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            glm::vec3 n(0.0f);
            n[axis] = side ? 1.0f : -1.0f;
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            const uint32_t base = uint32_t(m.positions.size());
            for (int k = 0; k < 4; ++k) {
                glm::vec3 p;
                p[axis] = side ? hi[axis] : lo[axis];
                p[u] = (k == 1 || k == 2) ? hi[u] : lo[u];
                p[w] = k >= 2 ? hi[w] : lo[w];
                m.positions.push_back(p);
                m.normals.push_back(n);
            }
            m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    m.material = material;
    return m;
}

inline Scene sceneOf(std::vector<Mesh> meshes, Material mat = Material{glm::vec3(1.0f), 1.0f, 0.0f}) {
    Scene s;
    s.meshes = std::move(meshes);
    s.materials = {mat};
    s.source = "test";
    s.computeBounds();
    return s;
}

inline Camera lookAt(glm::dvec3 eye, glm::dvec3 target, int w, int h, double fov, glm::dvec3 up = {0, 1, 0}) {
    return Camera{.eye = eye, .target = target, .up = up, .fovYDegrees = fov, .width = w, .height = h};
}

inline Light pointLight(glm::dvec3 towardLight, double irradiance, double solidAngle = 0) {
    Light l;
    l.direction = glm::normalize(towardLight);
    l.rgb[0] = l.rgb[1] = l.rgb[2] = irradiance;
    l.luminance = irradiance;
    l.solidAngle = solidAngle;
    return l;
}

// Slab test: the smallest t > 1e-6 at which o + t d enters (or is inside) [lo, hi], or -1.
inline double hitBox(glm::dvec3 o, glm::dvec3 d, glm::dvec3 lo, glm::dvec3 hi) {
    double t0 = 1e-6, t1 = INFINITY;
    for (int k = 0; k < 3; ++k) {
        if (std::abs(d[k]) < 1e-300) {
            if (o[k] < lo[k] || o[k] > hi[k]) return -1;
            continue;
        }
        double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
    }
    return t0 <= t1 ? t0 : -1;
}

// The ground point (y = 0, |x| and |z| <= 3.9) that pixel (x, y) of cam sees, or nothing where
// the ray misses the ground, is off that square, or hits the box [lo, hi] first (up to slack
// beyond the ground: a box resting on it).
inline std::optional<glm::dvec3> groundPointSeen(const Camera& cam, int x, int y, glm::dvec3 lo, glm::dvec3 hi,
                                                 double slack) {
    const glm::dvec3 d = cameraRayDirection(cam, x + 0.5, y + 0.5);
    if (d.y >= 0) return std::nullopt;
    const double tPlane = -cam.eye.y / d.y;
    const double tBox = hitBox(cam.eye, d, lo, hi);
    if (tBox > 0 && tBox < tPlane + slack) return std::nullopt;
    const glm::dvec3 p = cam.eye + tPlane * d;
    if (std::abs(p.x) > 3.9 || std::abs(p.z) > 3.9) return std::nullopt;
    return p;
}

// One render by a renderer made with ro; its stats in *stats when given.
inline RasterImage renderWith(Context& context, const RasterOptions& ro, const Scene& scene, const EnvMap& map,
                              const std::vector<Light>& lights, const Camera& cam, RasterStats* stats = nullptr) {
    RasterRenderer r(context, ro);
    r.setScene(scene);
    r.setEnvironment(map);
    r.setLights(lights);
    r.setCamera(cam);
    RasterImage img = r.render();
    if (stats) *stats = r.stats();
    return img;
}

}  // namespace envlight::gpu::rastertest
