#include "core/render/shadow_setup.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <glm/geometric.hpp>

#include "core/frame.h"
#include "shared/raster_layout.h"

namespace envlight {

ShadowFit fitShadow(const glm::dvec3& towardLight, const Aabb& area, const Aabb& depth, double areaPad) {
    ShadowFit f;
    const glm::dvec3 l = glm::normalize(towardLight);
    // Any basis perpendicular to l: the map's rotation about l does not matter.
    const glm::dvec3 helper = std::abs(l.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    f.axisU = glm::normalize(glm::cross(helper, l));
    f.axisV = glm::cross(l, f.axisU);

    double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY, h0 = INFINITY, h1 = -INFINITY, areaH = -INFINITY;
    auto corners = [](const Aabb& b, auto&& visit) {
        const double pad = std::max(1e-4 * glm::length(b.hi - b.lo), 1e-6);
        const glm::dvec3 lo = b.lo - pad, hi = b.hi + pad;
        for (int c = 0; c < 8; ++c) visit(glm::dvec3((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z));
    };
    corners(area, [&](const glm::dvec3& p) {
        const double u = glm::dot(p, f.axisU), v = glm::dot(p, f.axisV);
        u0 = std::min(u0, u), u1 = std::max(u1, u);
        v0 = std::min(v0, v), v1 = std::max(v1, v);
        areaH = std::max(areaH, glm::dot(p, l));
    });
    corners(depth, [&](const glm::dvec3& p) {
        const double h = glm::dot(p, l);
        h0 = std::min(h0, h), h1 = std::max(h1, h);
    });
    u0 -= areaPad, u1 += areaPad, v0 -= areaPad, v1 += areaPad;
    f.extentU = u1 - u0;
    f.extentV = v1 - v0;
    f.depthRange = h1 - h0;
    const double hu = 0.5 * f.extentU, hv = 0.5 * f.extentV, cu = 0.5 * (u0 + u1), cv = 0.5 * (v0 + v1);
    // Rows: x = (u - cu) / hu, y = (v - cv) / hv, z = (h1 - l.p) / range (glm is column-major).
    glm::dmat4 m(0.0);
    for (int k = 0; k < 3; ++k) {
        m[k][0] = f.axisU[k] / hu;
        m[k][1] = f.axisV[k] / hv;
        m[k][2] = -l[k] / f.depthRange;
    }
    m[3][0] = -cu / hu;
    m[3][1] = -cv / hv;
    m[3][2] = h1 / f.depthRange;
    m[3][3] = 1.0;
    f.clip = m;
    f.areaNearDepth = std::clamp((h1 - areaH) / f.depthRange, 0.0, 1.0);
    return f;
}

double penumbraPad(const Aabb& area, double angularRadius) {
    return glm::length(area.hi - area.lo) * std::tan(std::clamp(angularRadius, 0.0, kMaxPenumbraAngle));
}

bool isFlatMesh(const Mesh& m, glm::dvec3* normal, glm::dvec3* point) {
    if (m.positions.size() < 3) return true;
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : m.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
    const double extent = glm::length(hi - lo);
    // The plane of the triangle with the largest area (the most reliable normal).
    glm::dvec3 n(0.0), origin(0.0);
    double best = 0;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
        const glm::dvec3 g = glm::cross(b - a, c - a);
        const double len = glm::length(g);
        if (len > best) best = len, n = g / len, origin = a;
    }
    if (!(best > 0)) return true;
    for (const glm::vec3& p : m.positions)
        if (std::abs(glm::dot(glm::dvec3(p) - origin, n)) > 1e-6 * extent) return false;
    if (normal) *normal = n;
    if (point) *point = origin;
    return true;
}

ShadowBounds shadowBounds(const Scene& scene) {
    auto boundsOf = [](const Mesh& m, Aabb& b) {
        for (const glm::vec3& p : m.positions) b.lo = glm::min(b.lo, glm::dvec3(p)), b.hi = glm::max(b.hi, glm::dvec3(p));
    };
    const Aabb empty{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
    ShadowBounds sb{empty, empty};
    // The largest flat mesh by bounding-box diagonal.
    int excluded = -1;
    double largest = -1;
    size_t nonEmpty = 0;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& m = scene.meshes[i];
        if (m.indices.empty()) continue;
        ++nonEmpty;
        if (!isFlatMesh(m)) continue;
        Aabb b = empty;
        boundsOf(m, b);
        const double d = glm::length(b.hi - b.lo);
        if (d > largest) largest = d, excluded = int(i);
    }
    if (nonEmpty < 2) excluded = -1;
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& m = scene.meshes[i];
        if (m.indices.empty()) continue;
        boundsOf(m, sb.depth);
        if (int(i) != excluded) boundsOf(m, sb.area);
    }
    if (sb.depth.lo.x > sb.depth.hi.x) sb.depth = Aabb{};
    if (sb.area.lo.x > sb.area.hi.x) sb.area = sb.depth;
    sb.ground = excluded;
    glm::dvec3 n, o;
    if (excluded >= 0 && isFlatMesh(scene.meshes[size_t(excluded)], &n, &o) && glm::dot(n, n) > 0) {
        // Which side the rest of the scene is on, if one: signed distances of every other vertex.
        const double tol = 1e-6 * glm::length(sb.depth.hi - sb.depth.lo);
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < scene.meshes.size(); ++i) {
            if (int(i) == excluded || scene.meshes[i].indices.empty()) continue;
            for (const glm::vec3& p : scene.meshes[i].positions) {
                const double s = glm::dot(glm::dvec3(p) - o, n);
                lo = std::min(lo, s), hi = std::max(hi, s);
            }
        }
        if (lo >= -tol) sb.groundSide = glm::dvec4(n, -glm::dot(n, o));
        else if (hi <= tol) sb.groundSide = glm::dvec4(-n, glm::dot(n, o));
    }
    return sb;
}

bool groundCannotOcclude(const ShadowBounds& b, const glm::dvec3& l) {
    return b.ground >= 0 && glm::dot(glm::dvec3(b.groundSide), l) > 0;
}

int autoShadowResolution(int lights) {
    const double perMap = std::sqrt(64.0 * 1024 * 1024 / std::max(lights, 1));
    return std::clamp(int(perMap / 128) * 128, 256, 1024);
}

TapCounts tapsFor(int lights, int tapBudget) {
    const int n = std::max(lights, 1);
    const int taps = std::min({RASTER_MAX_TAPS, tapBudget / n, 60000 / n - 1});
    TapCounts t;
    if (taps >= 8) {
        t.soft = true;
        t.blocker = std::max(2, taps / 4);
        t.filter = taps - t.blocker;
    }
    return t;
}

}  // namespace envlight
