#include "core/layout/resample.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/frame.h"

namespace envlight {
namespace {

// Accumulated per target pixel: energy r, g, b and the solid angle splatted (the weight). In
// float: the buffers are walked in the source's order, so their size is what the cache sees;
// the totals that make the energy exact are kept in double apart (Splatter::energy).
constexpr size_t kChannels = 4;
using Acc = float;

// The target's pixels: for layouts other than lat-long, each pixel's region (face, or -1 where it
// shows nothing) and the fraction of its area that shows directions.
struct Target {
    const Layout& layout;
    bool latLong;
    std::vector<int8_t> region;
    std::vector<float> cover;

    // Lat-long: a box blur along each row after the splat, span = 1 / sin(theta) columns wide.
    // A row at polar angle theta has columns sin(theta) times as narrow as the equator's, so
    // the box spans the equator pixel's angle everywhere. Toward the poles it blurs along the
    // row no more than the detail the sphere has there, and it keeps the subsamples needed to
    // fill a row (half a span apart) from growing as 1 / sin(theta). Symmetric, circular and
    // normalised, it moves neither energy nor centroids.
    std::vector<double> span;

    explicit Target(const Layout& l) : layout(l), latLong(l.projection == Projection::LatLong) {
        if (latLong) {
            span.resize(size_t(l.height));
            for (int j = 0; j < l.height; ++j)
                span[size_t(j)] = std::min(1.0 / std::sin(pixelTheta(j, l.height)), double(l.width));
            return;
        }
        const size_t n = size_t(l.pixelCount());
        region.assign(n, -1);
        cover.assign(n, 0.0f);
        for (int j = 0; j < l.height; ++j)
            for (int i = 0; i < l.width; ++i) {
                const size_t k = size_t(j) * size_t(l.width) + size_t(i);
                region[k] = int8_t(pixelRegion(l, i, j));
                if (region[k] < 0) continue;
                if (!pixelPartlyCovered(l, i, j)) {
                    cover[k] = 1.0f;
                    continue;
                }
                int inside = 0;
                const int m = kRimSubsamples;
                glm::dvec3 d;
                for (int b = 0; b < m; ++b)
                    for (int a = 0; a < m; ++a) inside += directionAt(l, i + (a + 0.5) / m, j + (b + 0.5) / m, d);
                cover[k] = float(inside) / float(m * m);
            }
    }
};

// Adds e (energy r, g, b and solid angle) around target position (x, y) of `region` with tent
// weights.
void splat(const Target& t, Acc* acc, double x, double y, int region, const double e[kChannels]) {
    const Layout& l = t.layout;
    const double fx = x - 0.5, fy = y - 0.5;
    const double ix = std::floor(fx), iy = std::floor(fy);
    const double ax = fx - ix, ay = fy - iy;
    int i0 = int(ix), j0 = int(iy);
    int i1 = i0 + 1, j1 = j0 + 1;
    double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
    if (t.latLong) {
        // Columns wrap around; rows fold at the poles.
        if (i0 < 0) i0 += l.width;
        if (i1 >= l.width) i1 -= l.width;
        j0 = std::clamp(j0, 0, l.height - 1);
        j1 = std::clamp(j1, 0, l.height - 1);
        Acc* r0 = acc + size_t(j0) * size_t(l.width) * kChannels;
        Acc* r1 = acc + size_t(j1) * size_t(l.width) * kChannels;
        Acc* cells[4] = {r0 + size_t(i0) * kChannels, r0 + size_t(i1) * kChannels, r1 + size_t(i0) * kChannels,
                            r1 + size_t(i1) * kChannels};
        for (int k = 0; k < 4; ++k)
            for (size_t c = 0; c < kChannels; ++c) cells[k][c] += Acc(e[c] * w[k]);
        return;
    }
    const int is[4] = {i0, i1, i0, i1}, js[4] = {j0, j0, j1, j1};
    size_t idx[4] = {0, 0, 0, 0};
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
        if (is[k] < 0 || js[k] < 0 || is[k] >= l.width || js[k] >= l.height) {
            w[k] = 0;
            continue;
        }
        idx[k] = size_t(js[k]) * size_t(l.width) + size_t(is[k]);
        w[k] = t.region[idx[k]] == region ? w[k] * t.cover[idx[k]] : 0.0;
        sum += w[k];
    }
    if (!(sum > 0)) {
        // No neighbour of the subsample's own face or disc: its own pixel takes it all.
        const int i = std::clamp(int(x), 0, l.width - 1), j = std::clamp(int(y), 0, l.height - 1);
        const size_t k = (size_t(j) * size_t(l.width) + size_t(i)) * kChannels;
        for (size_t c = 0; c < kChannels; ++c) acc[k + c] += Acc(e[c]);
        return;
    }
    for (int k = 0; k < 4; ++k) {
        if (w[k] == 0) continue;
        const double s = w[k] / sum;
        for (size_t c = 0; c < kChannels; ++c) acc[idx[k] * kChannels + c] += Acc(e[c] * s);
    }
}

class Splatter {
public:
    // `unit`: the radiance splatted is the source's times this (1 / its largest value, so that
    // the float accumulators hold numbers of the order of a solid angle whatever the map's
    // scale; energy() is in those units too).
    Splatter(const EnvMap& src, const Layout& from, const Target& to, const glm::dmat3& rotation,
             const std::vector<double>& omega, const std::vector<uint8_t>& forced, int forcedSplit, double unit)
        : src_(src), from_(from), to_(to), rotation_(rotation), omega_(omega), forced_(forced),
          forcedSplit_(forcedSplit), unit_(unit), identity_(rotation == glm::dmat3(1.0)) {}

    // Splats source rows [j0, j1) into acc. The pixel centres' target positions are computed
    // once, a row ahead: they give each pixel's footprint (the distance to its neighbours'
    // centres), and most pixels are splatted as their centre alone.
    void rows(int j0, int j1, Acc* acc, ResampleStats& stats) {
        std::vector<Centre> prev(size_t(from_.width)), cur(size_t(from_.width)), next(size_t(from_.width));
        centres(j0, cur);
        if (j0 > 0) centres(j0 - 1, prev);
        for (int j = j0; j < j1; ++j) {
            if (j + 1 < from_.height) centres(j + 1, next);
            // The row below tells the footprint; the last row has only the one above.
            const std::vector<Centre>* other = j + 1 < from_.height ? &next : j > 0 ? &prev : nullptr;
            for (int i = 0; i < from_.width; ++i) pixel(i, j, cur, other, acc, stats);
            std::swap(prev, cur);
            std::swap(cur, next);
        }
    }

private:
    struct Centre {
        double x = 0, y = 0;
        int region = -1;  // -1: the centre shows no direction
        double density = 0;
    };

    glm::dvec3 turn(const glm::dvec3& d) const { return identity_ ? d : rotation_ * d; }

    void centres(int j, std::vector<Centre>& row) {
        for (int i = 0; i < from_.width; ++i) {
            Centre& c = row[size_t(i)];
            c.region = -1;
            pixelSubsamples(from_, i, j, 1, samples_);
            if (samples_.size() != 1) continue;
            c.density = samples_[0].density;
            positionOf(to_.layout, turn(samples_[0].d), c.x, c.y, c.region);
        }
    }

    // How far apart two target positions are in target pixels, along the axis where that is
    // larger; lat-long columns wrap, and count in units of their row's blur.
    double distance(double x0, double y0, double x1, double y1) const {
        double dx = std::fabs(x1 - x0);
        if (to_.latLong) {
            dx = std::min(dx, to_.layout.width - dx);
            const int row = std::clamp(int(0.5 * (y0 + y1)), 0, to_.layout.height - 1);
            dx /= to_.span[size_t(row)];
        }
        return std::max(dx, std::fabs(y1 - y0));
    }

    // The footprint of a pixel whose neighbours' centres lie on other target faces: twice the
    // spread of its own 2 x 2 subsamples (half a pixel apart) where they share a face.
    double probe(int i, int j) {
        pixelSubsamples(from_, i, j, 2, samples_);
        if (samples_.size() != 4) return 2;
        double pos[4][2];
        int reg[4];
        for (int k = 0; k < 4; ++k) positionOf(to_.layout, turn(samples_[size_t(k)].d), pos[k][0], pos[k][1], reg[k]);
        double ext = 0;
        const int pairs[4][2] = {{0, 1}, {2, 3}, {0, 2}, {1, 3}};
        for (const auto& p : pairs)
            if (reg[p[0]] == reg[p[1]]) ext = std::max(ext, 2.0 * distance(pos[p[0]][0], pos[p[0]][1], pos[p[1]][0], pos[p[1]][1]));
        return ext;
    }

    // The split a pixel needs, from its neighbours' centres: its footprint in target pixels (the
    // distance to them, on the same target face) over kSpacing; and at least 2 or 4 where the
    // solid-angle density changes fast across it (next to a lat-long pole), where the centre
    // alone would misplace the pixel's centroid. 2 where no neighbour tells (a face's edge).
    int split(int i, int j, const std::vector<Centre>& cur, const std::vector<Centre>* next) {
        const Centre& c = cur[size_t(i)];
        double ext = -1, change = 0;
        auto consider = [&](const Centre& n) {
            if (n.region != c.region) return;
            ext = std::max(ext, distance(c.x, c.y, n.x, n.y));
            change = std::max(change, std::fabs(n.density / c.density - 1.0));
        };
        if (i + 1 < from_.width) consider(cur[size_t(i + 1)]);
        else if (i > 0) consider(cur[size_t(i - 1)]);
        if (next) consider((*next)[size_t(i)]);
        if (!(c.density > 0)) return 2;
        if (ext < 0) ext = probe(i, j);
        const int m = std::clamp(int(std::ceil(ext / (to_.latLong ? kSpacing : kRestrictedSpacing))), 1, kMaxSplit);
        return std::max(m, change > 0.3 ? 4 : change > 0.05 ? 2 : 1);
    }

    void pixel(int i, int j, const std::vector<Centre>& cur, const std::vector<Centre>* next, Acc* acc,
               ResampleStats& stats) {
        // Black pixels too: their solid angle is splatted, for the normalisation.
        const size_t at = size_t(j) * size_t(from_.width) + size_t(i);
        const double omega = omega_[at];
        if (!(omega > 0)) return;
        const float* raw = src_.pixel(i, j);
        const double px[3] = {raw[0] * unit_, raw[1] * unit_, raw[2] * unit_};
        int m = 0;
        if (!forced_.empty() && forced_[at]) {
            m = forcedSplit_;
        } else if (cur[size_t(i)].region < 0) {
            m = kRimSubsamples;  // a rim pixel whose centre is outside: what it shows is a corner
        } else {
            m = split(i, j, cur, next);
            // Rim pixels are cut off by the rim: 8 x 8 at least, so the cut shapes their splat.
            if (pixelPartlyCovered(from_, i, j)) m = std::max(m, kRimSubsamples / 2);
        }
        stats.largestSplit = std::max(stats.largestSplit, m);
        if (m == 1) {
            const Centre& c = cur[size_t(i)];
            const double e[kChannels] = {px[0] * omega, px[1] * omega, px[2] * omega, omega};
            splat(to_, acc, c.x, c.y, c.region, e);
            for (int ch = 0; ch < 3; ++ch) energy_[ch] += e[ch];
            ++stats.subsamples;
            return;
        }
        pixelSubsamples(from_, i, j, m, samples_);
        // A pixel that shows a sliver only (a rim's corner) may have no subsample in it: finer.
        if (samples_.empty() && m < kMaxSplit) pixelSubsamples(from_, i, j, kMaxSplit, samples_);
        stats.subsamples += int64_t(samples_.size());
        double sum = 0;
        for (const DirectionSample& sm : samples_) sum += sm.density;
        if (!(sum > 0)) return;
        const double k = omega / sum;
        for (const DirectionSample& sm : samples_) {
            const double share = sm.density * k;
            const double e[kChannels] = {px[0] * share, px[1] * share, px[2] * share, share};
            double x, y;
            int reg;
            positionOf(to_.layout, turn(sm.d), x, y, reg);
            splat(to_, acc, x, y, reg, e);
            for (int ch = 0; ch < 3; ++ch) energy_[ch] += e[ch];
        }
    }

public:
    // The energy splatted, per channel, in double.
    const double* energy() const { return energy_; }

    static constexpr int kMaxSplit = 64;
    // Subsamples at most this many target pixels apart: the tents (radius 1) still overlap, so
    // no target pixel between them goes without weight, and the normalisation does the rest.
    static constexpr double kSpacing = 1.5;
    // Where tents stop at a face's edge or a disc's rim (the other layouts), half a pixel: a
    // pixel at the edge is then always within reach of a subsample of its own face.
    static constexpr double kRestrictedSpacing = 0.5;

private:
    const EnvMap& src_;
    const Layout& from_;
    const Target& to_;
    glm::dmat3 rotation_;
    const std::vector<double>& omega_;
    const std::vector<uint8_t>& forced_;
    int forcedSplit_;
    double unit_;
    bool identity_;
    std::vector<DirectionSample> samples_;
    double energy_[3] = {0, 0, 0};
};

}  // namespace

glm::dmat3 rotationAboutY(double degrees) {
    const double a = std::fmod(degrees, 360.0) * kPi / 180.0;  // exact reduction first
    const double c = std::cos(a), s = std::sin(a);
    // Columns: the images of +X, +Y, +Z.
    return glm::dmat3(glm::dvec3(c, 0, -s), glm::dvec3(0, 1, 0), glm::dvec3(s, 0, c));
}

EnvMap resample(const EnvMap& src, const Layout& from, const Layout& to, const glm::dmat3& rotation,
                ResampleStats* stats) {
    if (src.width != from.width || src.height != from.height || src.rgb.size() != src.pixelCount() * 3 ||
        to.width <= 0 || to.height <= 0)
        throw std::logic_error("resample: the map's size is not its layout's");
    const Target target(to);

    // Source pixels that hold a direction where the target is singular (a lat-long pole) spread
    // over a whole line of target pixels: they get the finest split, with their neighbours.
    const int forcedSplit = std::clamp(to.width / 8, Splatter::kMaxSplit, 512);
    std::vector<uint8_t> forced;
    const glm::dmat3 back = glm::transpose(rotation);
    // (Not for lat-long targets, whose tents widen toward the poles instead.)
    for (const glm::dvec3& s : singularDirections(to)) {
        if (to.projection == Projection::LatLong) break;
        double x, y;
        int reg;
        positionOf(from, back * s, x, y, reg);
        if (forced.empty()) forced.assign(size_t(from.pixelCount()), 0);
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                int i = int(std::floor(x)) + di, j = int(std::floor(y)) + dj;
                if (from.projection == Projection::LatLong) i = (i % from.width + from.width) % from.width;
                if (i < 0 || j < 0 || i >= from.width || j >= from.height) continue;
                forced[size_t(j) * size_t(from.width) + size_t(i)] = 1;
            }
    }

    const std::vector<double> sourceOmega = pixelSolidAngles(from);
    // The radiance is splatted in units of the map's largest value (see Splatter): a radiance
    // near float's limit times a solid angle of several steradians (a tiny map) would overflow
    // a float accumulator. Each result is a weighted mean of source values, so scaling back
    // stays within float's range (up to the per-channel energy scale, clamped).
    double peak = 0;
    for (float v : src.rgb)
        if (std::isfinite(v)) peak = std::max(peak, double(v));
    const double unit = peak > 0 ? 1.0 / peak : 1.0;

    // Each thread splats a band of source rows into a buffer of its own; the buffers are summed in
    // a fixed order, so the result does not depend on timing. Beyond a memory budget for the
    // buffers, fewer threads (down to one).
    const size_t values = size_t(to.pixelCount()) * kChannels;
    const size_t budget = size_t(512) << 20;
    int threads = std::clamp(int(std::thread::hardware_concurrency()), 1, std::max(1, from.height));
    threads = std::max(1, std::min<int>(threads, int(budget / std::max<size_t>(1, values * sizeof(Acc)))));
    std::vector<std::vector<Acc>> acc(static_cast<size_t>(threads));
    std::vector<ResampleStats> partial(static_cast<size_t>(threads));
    std::vector<glm::dvec3> energies(static_cast<size_t>(threads));
    auto work = [&](int t) {
        acc[size_t(t)].assign(values, 0.0);
        Splatter s(src, from, target, rotation, sourceOmega, forced, forcedSplit, unit);
        const int j0 = int(int64_t(from.height) * t / threads), j1 = int(int64_t(from.height) * (t + 1) / threads);
        s.rows(j0, j1, acc[size_t(t)].data(), partial[size_t(t)]);
        energies[size_t(t)] = glm::dvec3(s.energy()[0], s.energy()[1], s.energy()[2]);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (std::thread& th : pool) th.join();

    // Sum the buffers into the first, then the lat-long rows' blur (prefix sums round the row).
    std::vector<Acc>& energyAt = acc[0];
    for (size_t t = 1; t < acc.size(); ++t)
        for (size_t k = 0; k < values; ++k) energyAt[k] += acc[t][k];
    if (target.latLong) {
        std::vector<double> prefix, blurred;
        for (int j = 0; j < to.height; ++j) {
            const double b = target.span[size_t(j)];
            if (b <= 1.0 + 1e-9) continue;
            Acc* row = energyAt.data() + size_t(j) * size_t(to.width) * kChannels;
            const int w = to.width;
            prefix.assign(size_t(w + 1) * kChannels, 0.0);
            for (int i = 0; i < w; ++i)
                for (size_t c = 0; c < kChannels; ++c)
                    prefix[size_t(i + 1) * kChannels + c] = prefix[size_t(i) * kChannels + c] + row[size_t(i) * kChannels + c];
            // The energy of the row in [0, p) for any p (a column is the interval [k, k + 1)),
            // counting whole turns.
            auto cumulative = [&](double p, size_t c) {
                const double turns = std::floor(p / w);
                const double q = p - turns * w;
                const int k = std::min(int(q), w - 1);
                return turns * prefix[size_t(w) * kChannels + c] + prefix[size_t(k) * kChannels + c] +
                       (q - k) * row[size_t(k) * kChannels + c];
            };
            blurred.resize(size_t(w) * kChannels);
            for (int i = 0; i < w; ++i)
                for (size_t c = 0; c < kChannels; ++c)
                    blurred[size_t(i) * kChannels + c] = (cumulative(i + 0.5 + 0.5 * b, c) - cumulative(i + 0.5 - 0.5 * b, c)) / b;
            std::copy(blurred.begin(), blurred.end(), row);
        }
    }

    // Radiance: each pixel's energy over the solid angle splatted into it (normalised
    // splatting), so that a flat map stays flat whatever the subsample spacing (the tents of
    // subsamples an arbitrary distance apart do not sum to 1 exactly: their ripple would show).
    // Then each channel is scaled so that sum L Omega over the target is the energy splatted,
    // sum L Omega over the source: the energy is conserved exactly again.
    EnvMap out;
    out.width = to.width;
    out.height = to.height;
    out.source = src.source;
    out.rgb.assign(size_t(to.pixelCount()) * 3, 0.0f);
    std::vector<double> radiance(size_t(to.pixelCount()) * 3, 0.0);
    double splatted[3] = {0, 0, 0}, shown[3] = {0, 0, 0};
    for (const glm::dvec3& e : energies)
        for (int c = 0; c < 3; ++c) splatted[c] += e[c];
    const std::vector<double> targetOmega = pixelSolidAngles(to);
    for (int j = 0; j < to.height; ++j)
        for (int i = 0; i < to.width; ++i) {
            const size_t k = size_t(j) * size_t(to.width) + size_t(i);
            const double omega = targetOmega[k];
            const Acc* a = energyAt.data() + k * kChannels;
            if (!(omega > 0)) continue;
            // A pixel that got (almost) no weight keeps the plain energy / solid angle.
            const double weight = a[3] > 1e-3 * omega ? a[3] : omega;
            for (int c = 0; c < 3; ++c) {
                radiance[k * 3 + size_t(c)] = std::max(0.0, double(a[c])) / weight;
                shown[c] += radiance[k * 3 + size_t(c)] * omega;
            }
        }
    for (int c = 0; c < 3; ++c) {
        const double scale = shown[c] > 0 ? splatted[c] / shown[c] : 1.0;
        for (size_t k = size_t(c); k < radiance.size(); k += 3)
            out.rgb[k] = float(std::min(radiance[k] * scale / unit, double(std::numeric_limits<float>::max())));
    }
    if (stats) {
        *stats = ResampleStats{};
        stats->threads = threads;
        for (const ResampleStats& p : partial) {
            stats->subsamples += p.subsamples;
            stats->largestSplit = std::max(stats->largestSplit, p.largestSplit);
        }
    }
    return out;
}

}  // namespace envlight
