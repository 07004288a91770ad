// Each pixel of a layout (layout.h): its region, whether it is covered whole, its subsamples
// with their solid-angle density, and its exact solid angle. Directions and positions are in
// layout.cpp.
#include "core/layout/layout.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "core/frame.h"
#include "core/layout/layout_detail.h"

namespace envlight {

using layout_detail::faceAt;
using layout_detail::faceCoord;
using layout_detail::faceScale;
using layout_detail::squareCoords;

namespace {

// Solid angle of the rectangle [0, s] x [0, t] of the plane at distance 1 (signed).
double rectangleSolidAngle(double s, double t) { return std::atan2(s * t, std::sqrt(1.0 + s * s + t * t)); }

// The angular map's dOmega / (da db): with alpha = pi r the angle from +Z, dOmega =
// sin(alpha) dalpha dpsi = pi sin(pi r) dr dpsi and da db = r dr dpsi.
double angularDensity(double r) { return r < 1e-9 ? kPi * kPi : kPi * std::sin(kPi * r) / r; }

// Nearest and farthest distance from the centre of the square's pixel (i, j), in units of the
// disc's radius.
void pixelRadii(const Layout& l, int i, int j, double& nearest, double& farthest) {
    const double a0 = 2.0 * i / l.face - 1, a1 = 2.0 * (i + 1) / l.face - 1;
    const double b0 = 1 - 2.0 * (j + 1) / l.face, b1 = 1 - 2.0 * j / l.face;
    const double na = (a0 <= 0 && a1 >= 0) ? 0 : std::min(std::fabs(a0), std::fabs(a1));
    const double nb = (b0 <= 0 && b1 >= 0) ? 0 : std::min(std::fabs(b0), std::fabs(b1));
    const double fa = std::max(std::fabs(a0), std::fabs(a1)), fb = std::max(std::fabs(b0), std::fabs(b1));
    nearest = std::sqrt(na * na + nb * nb);
    farthest = std::sqrt(fa * fa + fb * fb);
}

// Area of the part of the rectangle [a0, a1] x [b0, b1] inside the unit disc: the integral over a
// of the chord's part inside [b0, b1], piecewise between the points where the circle crosses
// b0 or b1; on each piece the bounds are b0 or -h and b1 or h, h = sqrt(1 - a^2), whose
// integral is (a h + asin a) / 2.
double discRectangleArea(double a0, double a1, double b0, double b1) {
    a0 = std::max(a0, -1.0);
    a1 = std::min(a1, 1.0);
    if (!(a1 > a0)) return 0;
    auto chordIntegral = [](double a) { return 0.5 * (a * std::sqrt(std::max(0.0, 1 - a * a)) + std::asin(a)); };
    std::vector<double> cuts{a0, a1};
    for (double b : {b0, b1})
        if (std::fabs(b) < 1)
            for (double a : {-std::sqrt(1 - b * b), std::sqrt(1 - b * b)})
                if (a > a0 && a < a1) cuts.push_back(a);
    std::sort(cuts.begin(), cuts.end());
    double area = 0;
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double lo = cuts[k], hi = cuts[k + 1];
        if (!(hi > lo)) continue;
        const double mid = 0.5 * (lo + hi), h = std::sqrt(std::max(0.0, 1 - mid * mid));
        const bool upperIsCircle = h <= b1, lowerIsCircle = -h >= b0;
        const double upper = upperIsCircle ? h : b1, lower = lowerIsCircle ? -h : b0;
        if (upper <= lower) continue;
        const double hInt = chordIntegral(hi) - chordIntegral(lo);
        area += (upperIsCircle ? hInt : b1 * (hi - lo)) - (lowerIsCircle ? -hInt : b0 * (hi - lo));
    }
    return area;
}

bool insideDisc(const Layout& l, double x, double y) {
    double a, b;
    squareCoords(l, x, y, a, b);
    return a * a + b * b <= 1.0;
}

}  // namespace

int pixelRegion(const Layout& l, int i, int j) {
    if (l.isCube()) return faceAt(l, i + 0.5, j + 0.5);
    if (l.isDisc()) {
        double nearest, farthest;
        pixelRadii(l, i, j, nearest, farthest);
        return nearest < 1.0 ? 0 : -1;
    }
    return 0;
}

double solidAngleDensity(const Layout& l, double x, double y) {
    switch (l.projection) {
        case Projection::LatLong:
            return kTwoPi / l.width * kPi / l.height * std::sin(kPi * y / l.height);
        case Projection::Angular: {
            double a, b;
            squareCoords(l, x, y, a, b);
            const double k = 2.0 / l.face;
            return angularDensity(std::sqrt(a * a + b * b)) * k * k;
        }
        case Projection::MirrorBall: {
            // Reflection doubles the angle: with beta = 2 asin r from -Z, dOmega = sin(beta)
            // dbeta dpsi = 4 r dr dpsi = 4 da db. The mirror ball is equal-area.
            const double k = 2.0 / l.face;
            return 4.0 * k * k;
        }
        case Projection::EqualArea:
            return 4.0 * kPi / (double(l.face) * l.face);
        default: {
            const int k = faceAt(l, x, y);
            if (k < 0) return 0;
            const CubeFace& f = l.faces[size_t(k)];
            const double s = faceCoord(l, x - f.x0), t = faceCoord(l, y - f.y0);
            const double q = 1.0 + s * s + t * t;
            const double sc = faceScale(l);
            return sc * sc / (q * std::sqrt(q));
        }
    }
}

void pixelSubsamples(const Layout& l, int i, int j, int m, std::vector<DirectionSample>& out) {
    out.clear();
    const double step = 1.0 / m;
    if (l.projection == Projection::LatLong) {
        const double k = kTwoPi / l.width * kPi / l.height;
        for (int b = 0; b < m; ++b) {
            const double theta = kPi * (j + (b + 0.5) * step) / l.height;
            const double st = std::sin(theta), ct = std::cos(theta);
            for (int a = 0; a < m; ++a) {
                const double phi = kTwoPi * (i + (a + 0.5) * step) / l.width;
                out.push_back({{std::sin(phi) * st, ct, -std::cos(phi) * st}, k * st});
            }
        }
        return;
    }
    if (l.isCube()) {
        const int f = faceAt(l, i + 0.5, j + 0.5);
        if (f < 0) return;
        const CubeFace& face = l.faces[size_t(f)];
        const double sc = faceScale(l), sc2 = sc * sc;
        for (int b = 0; b < m; ++b) {
            const double t = faceCoord(l, j - face.y0 + (b + 0.5) * step);
            if (std::fabs(t) > 1.0) continue;
            for (int a = 0; a < m; ++a) {
                const double s = faceCoord(l, i - face.x0 + (a + 0.5) * step);
                if (std::fabs(s) > 1.0) continue;
                const double q = 1.0 + s * s + t * t;
                out.push_back({face.centre + s * face.right + t * face.down, sc2 / (q * std::sqrt(q))});
            }
        }
        return;
    }
    glm::dvec3 d;
    for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a) {
            const double x = i + (a + 0.5) * step, y = j + (b + 0.5) * step;
            if (directionAt(l, x, y, d)) out.push_back({d, solidAngleDensity(l, x, y)});
        }
}

bool pixelPartlyCovered(const Layout& l, int i, int j) {
    if (l.isDisc()) {
        double nearest, farthest;
        pixelRadii(l, i, j, nearest, farthest);
        return nearest < 1.0 && farthest > 1.0;
    }
    if (l.isCube() && l.centreToCentre) {
        const int k = faceAt(l, i + 0.5, j + 0.5);
        if (k < 0) return false;
        const int u = i - l.faces[size_t(k)].x0, v = j - l.faces[size_t(k)].y0;
        return u == 0 || v == 0 || u == l.face - 1 || v == l.face - 1;
    }
    return false;
}

double pixelSolidAngle(const Layout& l, int i, int j) {
    switch (l.projection) {
        case Projection::LatLong:
            return pixelSolidAngleExact(j, l.width, l.height);
        case Projection::EqualArea:
            return 4.0 * kPi / (double(l.face) * l.face);
        case Projection::Angular:
        case Projection::MirrorBall: {
            double nearest, farthest;
            pixelRadii(l, i, j, nearest, farthest);
            if (nearest >= 1.0) return 0;
            if (farthest > 1.0 && l.projection == Projection::MirrorBall) {
                // Equal-area: 4 dOmega per unit of (a, b) area, so the covered area exactly.
                const double k = 2.0 / l.face;
                return 4.0 * discRectangleArea(k * i - 1, k * (i + 1) - 1, 1 - k * (j + 1), 1 - k * j);
            }
            if (farthest > 1.0) {
                double sum = 0;
                const int n = kRimSubsamples;
                for (int b = 0; b < n; ++b)
                    for (int a = 0; a < n; ++a) {
                        const double x = i + (a + 0.5) / n, y = j + (b + 0.5) / n;
                        if (insideDisc(l, x, y)) sum += solidAngleDensity(l, x, y);
                    }
                return sum / (double(n) * n);
            }
            if (l.projection == Projection::MirrorBall) return solidAngleDensity(l, i + 0.5, j + 0.5);
            // 4 x 4 Gauss-Legendre: the density is smooth inside the disc.
            static const double xs[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                         0.8611363115940526};
            static const double ws[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                         0.3478548451374538};
            double sum = 0;
            for (int b = 0; b < 4; ++b)
                for (int a = 0; a < 4; ++a)
                    sum += ws[a] * ws[b] * solidAngleDensity(l, i + 0.5 + 0.5 * xs[a], j + 0.5 + 0.5 * xs[b]);
            return sum / 4.0;
        }
        default: {
            const int k = faceAt(l, i + 0.5, j + 0.5);
            if (k < 0) return 0;
            const CubeFace& f = l.faces[size_t(k)];
            const int u = i - f.x0, v = j - f.y0;
            const double s0 = std::max(-1.0, faceCoord(l, u)), s1 = std::min(1.0, faceCoord(l, u + 1));
            const double t0 = std::max(-1.0, faceCoord(l, v)), t1 = std::min(1.0, faceCoord(l, v + 1));
            if (!(s1 > s0) || !(t1 > t0)) return 0;
            return rectangleSolidAngle(s1, t1) - rectangleSolidAngle(s0, t1) - rectangleSolidAngle(s1, t0) +
                   rectangleSolidAngle(s0, t0);
        }
    }
}

std::vector<double> pixelSolidAngles(const Layout& l) {
    std::vector<double> out(size_t(l.pixelCount()), 0.0);
    const size_t w = size_t(l.width);
    if (l.projection == Projection::LatLong) {
        for (int j = 0; j < l.height; ++j) std::fill_n(out.begin() + std::ptrdiff_t(size_t(j) * w), w, pixelSolidAngle(l, 0, j));
        return out;
    }
    const int n = l.face;
    if (l.isCube()) {
        // Every face has the same pixels (the solid angle of a rectangle on a face).
        std::vector<double> face(size_t(n) * size_t(n));
        const CubeFace& f0 = l.faces[0];
        for (int v = 0; v < n; ++v)
            for (int u = 0; u < n; ++u) face[size_t(v) * size_t(n) + size_t(u)] = pixelSolidAngle(l, f0.x0 + u, f0.y0 + v);
        for (const CubeFace& f : l.faces)
            for (int v = 0; v < n; ++v)
                std::copy_n(face.begin() + std::ptrdiff_t(size_t(v) * size_t(n)), n,
                            out.begin() + std::ptrdiff_t(size_t(f.y0 + v) * w + size_t(f.x0)));
        return out;
    }
    // Squares: (i, j), its mirrors and its transpose have one solid angle. Two threads take
    // alternate rows of the octant (they write disjoint pixels).
    const int half = (n + 1) / 2;
    auto rows = [&](int first) {
        for (int j = first; j < half; j += 2)
            for (int i = j; i < half; ++i) {
                const double o = pixelSolidAngle(l, i, j);
                const int is[2] = {i, n - 1 - i}, js[2] = {j, n - 1 - j};
                for (int a : is)
                    for (int b : js) {
                        out[size_t(b) * w + size_t(a)] = o;
                        out[size_t(a) * w + size_t(b)] = o;
                    }
            }
    };
    if (n < 256) {
        rows(0);
        rows(1);
    } else {
        std::thread other(rows, 1);
        rows(0);
        other.join();
    }
    return out;
}

}  // namespace envlight
