#include "core/reference/light_render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include "core/image/map_filter.h"

#include "core/frame.h"
#include "core/lights/light_size.h"
#include "core/rng.h"

namespace envlight {

const char* lightShapeName(LightShape s) {
    switch (s) {
        case LightShape::Region: return "region";
        case LightShape::Disc: return "disc";
        default: return "point";
    }
}

namespace {

// A light's region as env_sampler.h reads the whole map: pixel by a piecewise-constant table of
// Y dOmega (marginal over rows, conditional over columns), then uniform in solid angle inside
// the pixel from the inversions' remainders (so a stratified set stays stratified).
struct RegionTable {
    Box box;
    std::vector<double> rowCdf;  // h + 1, normalised
    std::vector<double> colCdf;  // h * (w + 1), normalised per row
};

RegionTable regionTable(const EnvMap& map, const Box& b) {
    RegionTable t;
    t.box = b;
    const int w = b.x1 - b.x0, h = b.y1 - b.y0;
    t.rowCdf.assign(size_t(h) + 1, 0.0);
    t.colCdf.assign(size_t(h) * size_t(w + 1), 0.0);
    for (bool byLuminance : {true, false}) {  // no luminance at all: dOmega alone (header)
        for (int r = 0; r < h; ++r) {
            const double dOmega = pixelSolidAngleExact(b.y0 + r, map.width, map.height);
            double* c = &t.colCdf[size_t(r) * size_t(w + 1)];
            c[0] = 0;
            for (int x = 0; x < w; ++x) {
                const float* p = map.pixel(b.x0 + x, b.y0 + r);
                c[x + 1] = c[x] + (byLuminance ? std::max(luminance(p[0], p[1], p[2]), 0.0) : 1.0);
            }
            t.rowCdf[size_t(r) + 1] = t.rowCdf[size_t(r)] + c[w] * dOmega;
            for (int x = 1; x <= w; ++x) c[x] = c[w] > 0 ? c[x] / c[w] : double(x) / w;
        }
        if (t.rowCdf[size_t(h)] > 0) break;
    }
    for (double& v : t.rowCdf) v /= t.rowCdf.back();
    return t;
}

// The bin i of a normalised CDF c[0..n] with c[i] <= u < c[i+1] (empty bins never chosen), and
// the remainder of u inside it.
int invert(const double* c, int n, double u, double& rem) {
    int i = int(std::upper_bound(c, c + n + 1, u) - c) - 1;
    i = std::clamp(i, 0, n - 1);
    const double width = c[i + 1] - c[i];
    rem = width > 0 ? std::clamp((u - c[i]) / width, 0.0, 1.0) : 0.5;
    return i;
}

glm::dvec3 sampleRegion(const RegionTable& t, const EnvMap& map, double u1, double u2) {
    const int w = t.box.x1 - t.box.x0, h = t.box.y1 - t.box.y0;
    double ry, rx;
    const int r = invert(t.rowCdf.data(), h, u1, ry);
    const int x = invert(&t.colCdf[size_t(r) * size_t(w + 1)], w, u2, rx);
    const double cosTop = std::cos(kPi * (t.box.y0 + r) / map.height);
    const double cosBottom = std::cos(kPi * (t.box.y0 + r + 1) / map.height);
    const double cosTheta = std::clamp(cosTop + ry * (cosBottom - cosTop), -1.0, 1.0);
    return directionFromThetaPhi(std::acos(cosTheta), kTwoPi * (t.box.x0 + x + rx) / map.width);
}

// Uniform in solid angle on the cap of angular radius a around unit l.
glm::dvec3 sampleCap(const glm::dvec3& l, const glm::dvec3& t, const glm::dvec3& b, double cosA, double u1, double u2) {
    const double c = 1.0 - u1 * (1.0 - cosA);
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double phi = kTwoPi * u2;
    return s * std::cos(phi) * t + s * std::sin(phi) * b + c * l;
}

struct PreparedLight {
    glm::dvec3 direction{0, 1, 0};
    glm::dvec3 rgb{0.0};
    glm::dvec3 tangent{1, 0, 0}, bitangent{0, 0, 1};  // Disc
    double cosRadius = 1;                              // Disc
    int region = -1;                                   // Region: index into the tables
};

// Per worker thread, reused across pixels.
struct Scratch {
    std::vector<int> active;
    std::vector<glm::dvec3> contribution, dirs;
    std::vector<uint8_t> blocked, below;
};

}  // namespace

LightSetRenderer::LightSetRenderer(const Scene& scene, const EnvMap& map)
    : map_(map), rays_(scene), params_(sceneShadingParams(scene)) {}

ReferenceImage LightSetRenderer::render(const Camera& camera, const std::vector<Light>& lights,
                                        const LightRenderOptions& o) const {
    if (o.pixelSamples < 1) throw std::invalid_argument("--pixel-samples must be at least 1");
    if (o.shadowSamples < 1) throw std::invalid_argument("--shadow-samples must be at least 1");
    if (o.shape == LightShape::Disc && !o.angularRadii.empty() && o.angularRadii.size() != lights.size())
        throw std::invalid_argument("angular radii: " + std::to_string(o.angularRadii.size()) + " for " +
                                    std::to_string(lights.size()) + " lights");
    std::vector<PreparedLight> prepared(lights.size());
    std::vector<RegionTable> tables;
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& L = lights[i];
        PreparedLight& p = prepared[i];
        p.direction = glm::normalize(L.direction);
        p.rgb = {L.rgb[0], L.rgb[1], L.rgb[2]};
        if (o.shape == LightShape::Disc) {
            const double a = o.angularRadii.empty() ? regionAngularRadius(L) : o.angularRadii[i];
            if (!(a >= 0 && a <= kPi))
                throw std::invalid_argument("light " + std::to_string(i) + ": angular radius " + std::to_string(a) +
                                            " is not in [0, pi]");
            p.cosRadius = std::cos(a);
            orthonormalBasis(p.direction, p.tangent, p.bitangent);
        }
        if (o.shape == LightShape::Region) {
            const Box& b = L.region;
            if (b.empty() || b.x0 < 0 || b.y0 < 0 || b.x1 > map_.width || b.y1 > map_.height)
                throw std::invalid_argument("light " + std::to_string(i) + ": its region is not inside the " +
                                            std::to_string(map_.width) + "x" + std::to_string(map_.height) + " map");
            p.region = int(tables.size());
            tables.push_back(regionTable(map_, b));
        }
    }
    const bool soft = o.shape != LightShape::Point;
    const int S = soft ? o.shadowSamples : 1;

    // Radiance along one camera ray; the shifts of its soft sets come from the pixel's rng.
    auto trace = [&](const glm::dvec3& d, Pcg32& rng, Scratch& s, int64_t& rays, bool& hit) -> glm::dvec3 {
        const RayHit h = rays_.intersect(camera.eye, d);
        hit = h.hit;
        if (!h.hit) return bilinearRadiance(map_, d);  // the raster's background
        const ViewedPoint vp = rays_.view(h, d);
        const ShadingParams& mat = materialOf(params_, vp.surface.material);
        const glm::dvec3 v = -d;
        s.active.clear(), s.contribution.clear(), s.dirs.clear(), s.below.clear();
        for (size_t i = 0; i < prepared.size(); ++i) {
            const PreparedLight& L = prepared[i];
            if (!vp.lit(L.direction)) continue;
            const glm::dvec3 c = brdfCos(mat, vp.ns, v, L.direction, o.terms) * L.rgb;
            if (!(c.x > 0 || c.y > 0 || c.z > 0)) continue;  // no shadow ray for a zero term
            s.active.push_back(int(i));
            s.contribution.push_back(c);
            if (!soft) {
                s.dirs.push_back(L.direction);
                continue;
            }
            const double sa = rng.uniform(), sb = rng.uniform();
            for (int j = 0; j < S; ++j) {
                double u1, u2;
                stratifiedPoint(j, S, sa, sb, u1, u2);
                const glm::dvec3 l = L.region >= 0 ? sampleRegion(tables[size_t(L.region)], map_, u1, u2)
                                                   : sampleCap(L.direction, L.tangent, L.bitangent, L.cosRadius, u1, u2);
                s.dirs.push_back(l);
                s.below.push_back(vp.lit(l) ? 0 : 1);
            }
        }
        s.blocked.resize(s.dirs.size());
        if (!soft) {
            rays_.occluded(vp.shadowOrigin, s.dirs.data(), s.dirs.size(), s.blocked.data());
            rays += int64_t(s.dirs.size());
        } else {
            // Only the samples above the geometric surface are traced; the others count as
            // occluded (header). Compact them, trace, scatter back.
            size_t n = 0;
            for (size_t j = 0; j < s.dirs.size(); ++j)
                if (!s.below[j]) s.dirs[n++] = s.dirs[j];
            rays_.occluded(vp.shadowOrigin, s.dirs.data(), n, s.blocked.data());
            rays += int64_t(n);
            for (size_t j = s.below.size(), m = n; j-- > 0;) s.blocked[j] = s.below[j] ? 1 : s.blocked[--m];
        }
        glm::dvec3 L(0.0);
        for (size_t a = 0; a < s.active.size(); ++a) {
            int visible = 0;
            for (int j = 0; j < S; ++j) visible += s.blocked[a * size_t(S) + size_t(j)] ? 0 : 1;
            if (visible) L += s.contribution[a] * (double(visible) / S);
        }
        return L;
    };

    return renderPixels(camera, o.threads, o.progress, [&](int x, int y, size_t k, int64_t& rays) {
        thread_local Scratch scratch;
        Pcg32 rng(o.seed, uint64_t(k));
        bool hit = false;
        if (o.filter == PixelFilter::Centre) {
            const glm::dvec3 L = trace(cameraRayDirection(camera, x + 0.5, y + 0.5), rng, scratch, rays, hit);
            return PixelValue{L, hit ? 1.0f : 0.0f};
        }
        const int P = o.pixelSamples;
        const double sx = rng.uniform(), sy = rng.uniform();
        glm::dvec3 sum(0.0);
        int hits = 0;
        for (int i = 0; i < P; ++i) {
            double px, py;
            stratifiedPoint(i, P, sx, sy, px, py);
            sum += trace(cameraRayDirection(camera, x + px, y + py), rng, scratch, rays, hit);
            hits += hit ? 1 : 0;
        }
        return PixelValue{sum / double(P), float(double(hits) / P)};
    });
}

}  // namespace envlight
