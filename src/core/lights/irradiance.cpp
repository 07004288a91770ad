#include "core/lights/irradiance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "core/frame.h"

namespace envlight {

std::string IrradianceError::summary() const {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s %.4g, %s %.4g, %s %+.3g (%d normals%s)", kIrradianceRelRmsName, relRms,
                  kIrradianceMaxName, maxRel, kIrradianceBiasName, bias, normals,
                  blockSize > 1 ? (", map reduced " + std::to_string(blockSize) + "x").c_str() : "");
    return buf;
}

std::vector<glm::dvec3> sphericalFibonacci(int count) {
    if (count < 1) throw std::logic_error("normal count must be >= 1");
    // Equal-area bands in y (Archimedes: area is linear in y), azimuth advancing by the golden
    // angle so successive points never line up.
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    std::vector<glm::dvec3> n(static_cast<size_t>(count));
    for (int k = 0; k < count; ++k) {
        const double y = 1.0 - (2.0 * k + 1.0) / count;
        const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
        const double a = golden * k;
        n[size_t(k)] = {r * std::cos(a), y, r * std::sin(a)};
    }
    return n;
}

namespace {

// Sources in structure-of-arrays form: the inner loop streams six arrays.
struct Sources {
    std::vector<double> x, y, z, r, g, b;
    void push(const glm::dvec3& d, double rr, double gg, double bb) {
        x.push_back(d.x);
        y.push_back(d.y);
        z.push_back(d.z);
        r.push_back(rr);
        g.push_back(gg);
        b.push_back(bb);
    }
    size_t size() const { return x.size(); }
};

Sources fullResolution(const EnvMap& map, const WeightTables& t) {
    Sources s;
    for (int v = 0; v < map.height; ++v)
        for (int u = 0; u < map.width; ++u) {
            const float* p = map.pixel(u, v);
            if (p[0] == 0 && p[1] == 0 && p[2] == 0) continue;  // contributes nothing
            const double dw = t.solidAngle[size_t(v)];
            const glm::dvec3 d{t.sinPhi[size_t(u)] * t.sinTheta[size_t(v)], t.cosTheta[size_t(v)],
                               -t.cosPhi[size_t(u)] * t.sinTheta[size_t(v)]};
            s.push(d, p[0] * dw, p[1] * dw, p[2] * dw);
        }
    return s;
}

// f x f blocks (edge blocks smaller); see the header for why m is left unnormalised.
Sources blockReduced(const EnvMap& map, const WeightTables& t, int f) {
    Sources s;
    for (int by = 0; by < map.height; by += f)
        for (int bx = 0; bx < map.width; bx += f) {
            double rgb[3] = {0, 0, 0}, L = 0, anyRgb = 0;
            glm::dvec3 m{0, 0, 0}, geo{0, 0, 0};
            for (int v = by; v < std::min(map.height, by + f); ++v)
                for (int u = bx; u < std::min(map.width, bx + f); ++u) {
                    const float* p = map.pixel(u, v);
                    const double dw = t.solidAngle[size_t(v)];
                    const glm::dvec3 d{t.sinPhi[size_t(u)] * t.sinTheta[size_t(v)], t.cosTheta[size_t(v)],
                                       -t.cosPhi[size_t(u)] * t.sinTheta[size_t(v)]};
                    const double l = luminance(p[0], p[1], p[2]) * dw;
                    for (int c = 0; c < 3; ++c) rgb[c] += p[c] * dw;
                    anyRgb += std::fabs(p[0]) + std::fabs(p[1]) + std::fabs(p[2]);
                    L += l;
                    m += l * d;
                    geo += dw * d;
                }
            if (anyRgb == 0) continue;
            // Colour without luminance (not possible for non-negative rgb): the solid-angle
            // weighted mean direction instead.
            const glm::dvec3 dir = L > 0 ? m / L : geo / std::sqrt(glm::dot(geo, geo));
            s.push(dir, rgb[0], rgb[1], rgb[2]);
        }
    return s;
}

// E(n_k) for k in [k0, k1), pixels in chunks that stay in L2 while every normal of the range
// passes over them. Each normal's sum runs in source order whatever the thread count, so
// results do not depend on it.
void accumulate(const Sources& s, const std::vector<glm::dvec3>& normals, int k0, int k1,
                std::vector<std::array<double, 3>>& out) {
    constexpr size_t kChunk = 2048;
    const double *X = s.x.data(), *Y = s.y.data(), *Z = s.z.data();
    const double *R = s.r.data(), *G = s.g.data(), *B = s.b.data();
    for (size_t c0 = 0; c0 < s.size(); c0 += kChunk) {
        const size_t c1 = std::min(s.size(), c0 + kChunk);
        for (int k = k0; k < k1; ++k) {
            const double nx = normals[size_t(k)].x, ny = normals[size_t(k)].y, nz = normals[size_t(k)].z;
            double ar = 0, ag = 0, ab = 0;
            for (size_t i = c0; i < c1; ++i) {
                double c = nx * X[i] + ny * Y[i] + nz * Z[i];
                c = c > 0 ? c : 0;
                ar += R[i] * c;
                ag += G[i] * c;
                ab += B[i] * c;
            }
            out[size_t(k)][0] += ar;
            out[size_t(k)][1] += ag;
            out[size_t(k)][2] += ab;
        }
    }
}

}  // namespace

IrradianceReference::IrradianceReference(const EnvMap& map, const IrradianceOptions& opt)
    : IrradianceReference(map, sphericalFibonacci(opt.normals), opt) {}

IrradianceReference::IrradianceReference(const EnvMap& map, std::vector<glm::dvec3> normals,
                                         const IrradianceOptions& opt)
    : normals_(std::move(normals)) {
    if (map.width <= 0 || map.height <= 0 || map.rgb.size() != map.pixelCount() * 3)
        throw std::logic_error("irradiance of an empty or inconsistent map");
    if (normals_.empty()) throw std::logic_error("irradiance at no normals");
    const WeightTables t = pixelWeightTables(map.width, map.height, opt.weighting);
    int f = 1;
    if (!opt.exact && opt.maxExactPixels > 0)
        while (int64_t((map.width + f - 1) / f) * int64_t((map.height + f - 1) / f) > opt.maxExactPixels) ++f;
    blockSize_ = f;
    const Sources s = f > 1 ? blockReduced(map, t, f) : fullResolution(map, t);

    irradiance_.assign(normals_.size(), {0.0, 0.0, 0.0});
    int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    const int K = int(normals_.size());
    threads = std::max(1, std::min(threads, K));
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
        pool.emplace_back(accumulate, std::cref(s), std::cref(normals_), int(int64_t(K) * i / threads),
                          int(int64_t(K) * (i + 1) / threads), std::ref(irradiance_));
    for (auto& th : pool) th.join();
}

std::vector<std::array<double, 3>> lightsIrradiance(const std::vector<Light>& lights,
                                                    const std::vector<glm::dvec3>& normals) {
    std::vector<std::array<double, 3>> e(normals.size(), {0.0, 0.0, 0.0});
    for (size_t k = 0; k < normals.size(); ++k)
        for (const Light& l : lights) {
            const double c = std::max(0.0, glm::dot(normals[k], l.direction));
            for (int ch = 0; ch < 3; ++ch) e[k][size_t(ch)] += l.rgb[ch] * c;
        }
    return e;
}

IrradianceError IrradianceReference::evaluate(const std::vector<Light>& lights) const {
    const auto el = lightsIrradiance(lights, normals_);
    const size_t K = normals_.size();
    IrradianceError r;
    r.normals = int(K);
    r.blockSize = blockSize_;
    auto Y = [](const std::array<double, 3>& e) { return luminance(e[0], e[1], e[2]); };
    double sq = 0, ref2 = 0, maxDiff = 0, maxRef = 0, sumDiff = 0, sumRef = 0;
    double sqc[3] = {0, 0, 0}, refc[3] = {0, 0, 0};
    for (size_t k = 0; k < K; ++k) {
        const double m = Y(irradiance_[k]), d = Y(el[k]) - m;
        sq += d * d;
        ref2 += m * m;
        sumDiff += d;
        sumRef += m;
        maxDiff = std::max(maxDiff, std::fabs(d));
        maxRef = std::max(maxRef, m);
        for (int c = 0; c < 3; ++c) {
            const double dc = el[k][size_t(c)] - irradiance_[k][size_t(c)];
            sqc[c] += dc * dc;
            refc[c] += irradiance_[k][size_t(c)] * irradiance_[k][size_t(c)];
        }
    }
    // An all-black map has no reference scale: report the absolute error (0 for black lights).
    auto ratio = [](double num, double den) { return den > 0 ? num / den : num; };
    r.relRms = ratio(std::sqrt(sq), std::sqrt(ref2));
    r.maxRel = ratio(maxDiff, maxRef);
    r.bias = ratio(sumDiff, sumRef);
    for (int c = 0; c < 3; ++c) r.relRmsRgb[c] = ratio(std::sqrt(sqc[c]), std::sqrt(refc[c]));
    return r;
}

IrradianceError irradianceError(const EnvMap& map, const std::vector<Light>& lights, const IrradianceOptions& options) {
    return IrradianceReference(map, options).evaluate(lights);
}

}  // namespace envlight
