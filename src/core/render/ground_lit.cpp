#include "core/render/ground_lit.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "core/parallel.h"

namespace envlight {

void sumGroundLit(const ShadingParams& p, bool specular, const glm::dvec3& normal, const std::vector<GroundLitLight>& lights,
                  const glm::dvec3& v, glm::dvec3* hi, glm::dvec3* lo) {
    *hi = *lo = glm::dvec3(0.0);
    if (!specular || !hasSpecularLobe(p)) return;
    for (const GroundLitLight& L : lights) {
        // brdfCos' GGX part (shade.frag ggxCos): 0 where n.l <= 0.
        const glm::dvec3 s = brdfCos(p, normal, v, L.direction, ShadingTerms{false, true}) * L.rgb;
        *hi += s * L.hiShare;
        *lo += s * (1.0 - L.hiShare);
    }
}

// The GGX parts of t's table for `lights`: each new direction's (brdf.h ggxParts) into the cache,
// then the sum over the set.
static void fillGroundLit(GroundLitTable& t, const ShadingParams& p, const std::vector<GroundLitLight>& lights, GroundLitCache& c) {
    const size_t texels = size_t(t.res) * size_t(t.res);
    auto key = [](const GroundLitLight& L) { return std::array<double, 3>{L.direction.x, L.direction.y, L.direction.z}; };
    std::vector<std::pair<std::vector<float>*, glm::dvec3>> fresh;  // the new directions' parts
    for (const GroundLitLight& L : lights)
        if (auto [it, added] = c.parts.try_emplace(key(L)); added) {
            it->second.assign(2 * texels, 0.0f);
            fresh.push_back({&it->second, L.direction});
        }
    parallelRows(t.res, [&](int j) {
        for (int i = 0; i < t.res; ++i) {
            const size_t at = size_t(j) * size_t(t.res) + size_t(i);
            const glm::dvec3 v = groundLitDirection(t, glm::dvec2((i + 0.5) / t.res, (j + 0.5) / t.res));
            for (auto& [out, l] : fresh) {
                const double nl = glm::dot(t.normal, l);
                if (!(nl > 0.0)) continue;  // brdfCos: 0 below the horizon
                double fw = 0;
                const double a = ggxParts(p, t.normal, v, l, nl, &fw) * nl;
                (*out)[at] = float(a);
                (*out)[texels + at] = float(a * fw);
            }
        }
    });
    std::vector<const std::vector<float>*> parts;
    for (const GroundLitLight& L : lights) parts.push_back(&c.parts[key(L)]);
    // Only this set's directions stay: the next set (a slider step) shares most of them, and the
    // cache stays the size of one set.
    std::vector<const std::vector<float>*> used = parts;
    std::sort(used.begin(), used.end());
    for (auto it = c.parts.begin(); it != c.parts.end();)
        it = std::binary_search(used.begin(), used.end(), &it->second) ? std::next(it) : c.parts.erase(it);
    const glm::dvec3 df = glm::dvec3(p.f90) - p.f0;
    parallelRows(t.res, [&](int j) {
        for (int i = 0; i < t.res; ++i) {
            const size_t at = size_t(j) * size_t(t.res) + size_t(i);
            glm::dvec3 h(0.0), l(0.0);
            for (size_t k = 0; k < lights.size(); ++k) {
                const glm::dvec3 s = (p.f0 * double((*parts[k])[at]) + df * double((*parts[k])[texels + at])) * lights[k].rgb;
                h += s * lights[k].hiShare;
                l += s * (1.0 - lights[k].hiShare);
            }
            for (int ch = 0; ch < 3; ++ch) t.hi.pixel(i, j)[ch] = float(h[ch]), t.lo.pixel(i, j)[ch] = float(l[ch]);
        }
    });
}

GroundLitTable buildGroundLitTable(const ShadingParams& p, bool specular, const glm::dvec3& normal,
                                   const std::vector<GroundLitLight>& lights, int res, GroundLitCache* cache) {
    GroundLitTable t;
    t.res = res;
    t.normal = glm::normalize(normal);
    orthonormalBasis(t.normal, t.tangent, t.bitangent);
    for (const GroundLitLight& L : lights) t.irradiance += std::max(glm::dot(t.normal, L.direction), 0.0) * L.rgb;
    t.hi.width = t.hi.height = res;
    t.hi.rgb.assign(size_t(res) * size_t(res) * 3, 0.0f);
    t.hi.source = "ground table";
    t.lo = t.hi;
    if (!specular || !hasSpecularLobe(p)) return t;

    GroundLitCache local;
    GroundLitCache& c = cache ? *cache : local;
    if (c.alpha != p.alpha || c.normal != t.normal || c.res != res) {
        c.parts.clear();
        c.alpha = p.alpha, c.normal = t.normal, c.res = res;
    }
    try {
        fillGroundLit(t, p, lights, c);
    } catch (...) {
        c.parts.clear();  // no half-made entry stays for a later call
        throw;
    }
    return t;
}

glm::dvec2 groundLitUv(const GroundLitTable& t, const glm::dvec3& v) {
    const double x = glm::dot(v, t.tangent), y = glm::dot(v, t.bitangent), z = std::max(glm::dot(v, t.normal), 0.0);
    const double d = std::abs(x) + std::abs(y) + z;
    double px = d > 0 ? x / d : 0.0, py = d > 0 ? y / d : 0.0;
    // Finer toward the horizon: the square's radius r = |px| + |py| (1 at the horizon) is stored
    // at 1 - sqrt(1 - r).
    const double r = std::abs(px) + std::abs(py);
    if (r > 0) {
        const double f = (1.0 - std::sqrt(std::max(1.0 - r, 0.0))) / r;
        px *= f, py *= f;
    }
    return glm::dvec2(0.5 * (px + py) + 0.5, 0.5 * (px - py) + 0.5);
}

glm::dvec3 groundLitDirection(const GroundLitTable& t, const glm::dvec2& uv) {
    const double s = 2.0 * uv.x - 1.0, q = 2.0 * uv.y - 1.0;
    double px = 0.5 * (s + q), py = 0.5 * (s - q);
    const double rw = std::min(std::abs(px) + std::abs(py), 1.0);  // warped radius (groundLitUv)
    if (rw > 0) {
        const double r = 1.0 - (1.0 - rw) * (1.0 - rw);
        px *= r / rw, py *= r / rw;
    }
    const double z = std::max(1.0 - std::abs(px) - std::abs(py), 0.0);
    return glm::normalize(px * t.tangent + py * t.bitangent + z * t.normal);
}

void lookupGroundLit(const GroundLitTable& t, const glm::dvec3& v, glm::dvec3* hi, glm::dvec3* lo) {
    const glm::dvec2 uv = groundLitUv(t, v);
    // A linear sampler: texel centres at (i + 1/2) / res, clamped to the edge texels.
    const double fx = uv.x * t.res - 0.5, fy = uv.y * t.res - 0.5;
    const double x0 = std::floor(fx), y0 = std::floor(fy);
    const double wx = fx - x0, wy = fy - y0;
    auto texel = [&](const EnvMap& img, double x, double y) {
        const float* c = img.pixel(std::clamp(int(x), 0, t.res - 1), std::clamp(int(y), 0, t.res - 1));
        return glm::dvec3(c[0], c[1], c[2]);
    };
    auto bilinear = [&](const EnvMap& img) {
        return (texel(img, x0, y0) * (1 - wx) + texel(img, x0 + 1, y0) * wx) * (1 - wy) +
               (texel(img, x0, y0 + 1) * (1 - wx) + texel(img, x0 + 1, y0 + 1) * wx) * wy;
    };
    *hi = bilinear(t.hi);
    *lo = bilinear(t.lo);
}

}  // namespace envlight
