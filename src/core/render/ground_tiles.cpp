#include "core/render/ground_tiles.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "core/parallel.h"

namespace envlight {

namespace {

using Polygon = std::vector<glm::dvec2>;

struct Hull {
    Polygon points;  // convex, counter-clockwise; fewer than 3: degenerate (never separated)
    glm::dvec2 lo{0.0}, hi{0.0};
};

double cross2(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain.
Hull convexHull(Polygon p) {
    std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    Polygon h(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    h.resize(k > 1 ? k - 1 : k);
    Hull out;
    out.points = h;
    out.lo = out.hi = h.empty() ? glm::dvec2(0.0) : h[0];
    for (const glm::dvec2& q : h) out.lo = glm::min(out.lo, q), out.hi = glm::max(out.hi, q);
    return out;
}

// Separating-axis test of two convex polygons (any orientation) with a strictly positive gap.
bool separated(const Polygon& a, const Polygon& b, double gap) {
    if (a.size() < 3 || b.size() < 3) return false;
    for (const Polygon* p : {&a, &b})
        for (size_t i = 0; i < p->size(); ++i) {
            const glm::dvec2 e = (*p)[(i + 1) % p->size()] - (*p)[i];
            const glm::dvec2 axis(-e.y, e.x);
            if (glm::dot(axis, axis) == 0) continue;
            double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
            for (const glm::dvec2& q : a) amin = std::min(amin, glm::dot(q, axis)), amax = std::max(amax, glm::dot(q, axis));
            for (const glm::dvec2& q : b) bmin = std::min(bmin, glm::dot(q, axis)), bmax = std::max(bmax, glm::dot(q, axis));
            const double g = gap * std::sqrt(glm::dot(axis, axis));
            if (amax + g < bmin || bmax + g < amin) return true;
        }
    return false;
}

// Boxes merged into at most n, neighbours along the widest axis of their union: each result
// contains its members, so a patch that misses it misses them.
std::vector<Aabb> mergedCasters(std::vector<Aabb> boxes, size_t n) {
    if (boxes.size() <= n) return boxes;
    Aabb all{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
    for (const Aabb& b : boxes) all.lo = glm::min(all.lo, b.lo), all.hi = glm::max(all.hi, b.hi);
    const glm::dvec3 ext = all.hi - all.lo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    std::sort(boxes.begin(), boxes.end(), [&](const Aabb& a, const Aabb& b) { return a.lo[axis] + a.hi[axis] < b.lo[axis] + b.hi[axis]; });
    std::vector<Aabb> out(n, Aabb{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)});
    for (size_t i = 0; i < boxes.size(); ++i) {
        Aabb& o = out[i * n / boxes.size()];
        o.lo = glm::min(o.lo, boxes[i].lo), o.hi = glm::max(o.hi, boxes[i].hi);
    }
    return out;
}

}  // namespace

GroundTiles classifyGroundTiles(const GroundTilesInput& in) {
    GroundTiles out;
    const Camera& cam = in.camera;
    const size_t nMaps = in.maps.size();
    out.tilesX = (cam.width + kGroundTile - 1) / kGroundTile;
    out.tilesY = (cam.height + kGroundTile - 1) / kGroundTile;
    out.stride = uint32_t(nMaps + 2);
    out.lists.assign(size_t(out.tilesX) * size_t(out.tilesY) * out.stride, 0u);

    const glm::dvec3 n = glm::normalize(in.normal);
    // The plane's own 2D frame.
    const glm::dvec3 a = glm::normalize(std::abs(n.x) < 0.9 ? glm::cross(n, glm::dvec3(1, 0, 0)) : glm::cross(n, glm::dvec3(0, 1, 0)));
    const glm::dvec3 b = glm::cross(n, a);
    auto inPlane = [&](const glm::dvec3& p) { return glm::dvec2(glm::dot(p, a), glm::dot(p, b)); };

    // Scale for the tolerances: the casters' extent and the camera's distance.
    double scale = glm::length(cam.eye);
    for (const Aabb& c : in.casters) scale = std::max({scale, glm::length(c.lo), glm::length(c.hi)});
    scale = std::max(scale, 1e-30);
    const double gap = 1e-9 * scale;
    const double kFloatStep = 1.0 / 8388608.0;  // 2^-23

    // The side of the plane the camera sees: the shader flips both normals toward the viewer.
    const double side = glm::dot(n, cam.eye) - in.offset;
    // Far enough from the plane that the shader's single-precision view vector cannot fall on
    // the other side (which would flip its normals).
    const bool horizon = in.exactNormals && std::abs(side) > 1e-5 * scale;
    const glm::dvec3 facing = side > 0 ? n : -n;
    const double belowBy = std::sin(std::min(in.normalTilt, 1.5)) + 1e-5;
    std::vector<char> below(nMaps, 0);
    for (size_t g = 0; g < nMaps; ++g) {
        bool all = horizon && in.normalTilt < 1.0 && !in.maps[g].lights.empty();
        for (const glm::dvec3& l : in.maps[g].lights) all = all && glm::dot(facing, l) < -belowBy;
        below[g] = all;
    }
    out.skippedMaps = below;
    out.sideKnown = horizon;

    // Per map, each caster's box grown by the margin, projected along the map's direction onto
    // the plane. A map along the plane (or with the ground in it) is never lit.
    const std::vector<Aabb> casters = mergedCasters(in.casters, kMaxGroundCasters);
    std::vector<std::vector<Hull>> hulls(nMaps);
    std::vector<char> canBeLit(nMaps, 0);
    std::vector<double> stretch(nMaps, 0);  // 1 + 1 / |n.d|: a point off the plane, projected onto it
    for (size_t g = 0; g < nMaps; ++g) {
        const GroundTileMap& m = in.maps[g];
        const glm::dvec3 d = glm::normalize(m.direction);
        const double nd = glm::dot(n, d);
        if (m.groundDrawn || std::abs(nd) < 1e-3 || !(m.texel > 0) || !(m.reachTexels >= 0)) continue;
        canBeLit[g] = 1;
        stretch[g] = 1.0 + 1.0 / std::abs(nd);
        const double r = (4.0 + m.reachTexels) * m.texel;
        for (const Aabb& c : casters) {
            Polygon corners;
            for (int k = 0; k < 8; ++k) {
                const glm::dvec3 p((k & 1) ? c.hi.x + r : c.lo.x - r, (k & 2) ? c.hi.y + r : c.lo.y - r,
                                   (k & 4) ? c.hi.z + r : c.lo.z - r);
                corners.push_back(inPlane(p - d * ((glm::dot(n, p) - in.offset) / nd)));
            }
            hulls[g].push_back(convexHull(corners));
        }
    }

    // Rows of tiles on every thread (the viewer classifies before each frame's draw, while the
    // device waits, and on a CPU device the device is these same cores).
    parallelRows(out.tilesY, [&](int ty) {
        std::vector<uint32_t> lookup, lit;
        for (int tx = 0; tx < out.tilesX; ++tx) {
            // The tile's extreme pixel centres; their rays' hits bound every ground pixel's.
            const double x0 = tx * kGroundTile + 0.5, x1 = std::min((tx + 1) * kGroundTile, cam.width) - 0.5;
            const double y0 = ty * kGroundTile + 0.5, y1 = std::min((ty + 1) * kGroundTile, cam.height) - 0.5;
            Polygon patch;
            glm::dvec2 plo(INFINITY), phi(-INFINITY);
            double reach = glm::length(cam.eye), rayCos = 1;  // the largest |p|, the most grazing ray
            for (const auto& [px, py] : {std::pair{x0, y0}, std::pair{x1, y0}, std::pair{x1, y1}, std::pair{x0, y1}}) {
                const glm::dvec3 dir = cameraRayDirection(cam, px, py);
                const double nd = glm::dot(n, dir);
                const double t = nd != 0 ? (in.offset - glm::dot(n, cam.eye)) / nd : -1;
                if (!(t > 0 && std::isfinite(t))) {
                    patch.clear();
                    break;
                }
                patch.push_back(inPlane(cam.eye + t * dir));
                reach = std::max(reach, glm::length(cam.eye + t * dir));
                rayCos = std::min(rayCos, std::abs(nd));
                plo = glm::min(plo, patch.back());
                phi = glm::max(phi, patch.back());
            }
            // What the shader's positions may be off by, in the plane: float rounding of the
            // largest coordinate, and the ground's deviation from its plane along the ray.
            const double offPlane = in.planeDeviation / std::max(rayCos, 1e-9);
            const double floatGap = 32.0 * kFloatStep * std::max(reach, scale);
            uint32_t* list = &out.lists[(size_t(ty) * size_t(out.tilesX) + size_t(tx)) * out.stride];
            lookup.clear();
            lit.clear();
            for (size_t g = 0; g < nMaps; ++g) {
                if (below[g]) continue;
                bool isLit = canBeLit[g] && patch.size() == 4;
                const double tileGap = gap + floatGap + offPlane * stretch[g];
                for (size_t c = 0; isLit && c < hulls[g].size(); ++c) {
                    const Hull& h = hulls[g][c];
                    const bool boxesApart = phi.x + tileGap < h.lo.x || h.hi.x + tileGap < plo.x ||
                                            phi.y + tileGap < h.lo.y || h.hi.y + tileGap < plo.y;
                    isLit = boxesApart || separated(patch, h.points, tileGap);
                }
                (isLit ? lit : lookup).push_back(uint32_t(g));
            }
            list[0] = uint32_t(lookup.size());
            list[1] = uint32_t(lit.size());
            std::copy(lookup.begin(), lookup.end(), list + 2);
            std::copy(lit.begin(), lit.end(), list + 2 + lookup.size());
        }
    });
    // The totals from the lists; a skipped map is skipped in every tile.
    const int64_t tiles = int64_t(out.tilesX) * int64_t(out.tilesY);
    for (int64_t t = 0; t < tiles; ++t) out.lookups += out.lists[size_t(t) * out.stride], out.lit += out.lists[size_t(t) * out.stride + 1];
    out.skipped = tiles * int64_t(std::count(below.begin(), below.end(), char(1)));
    return out;
}

}  // namespace envlight
