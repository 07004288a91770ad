// The layouts (layout.h): their names and sizes, their cube faces, and directions <-> positions.
// Each pixel's region, coverage, subsamples and solid angle are in layout_pixels.cpp.
#include "core/layout/layout.h"

#include <ImfEnvmap.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/frame.h"
#include "core/io/envmap_io.h"
#include "core/layout/layout_detail.h"

namespace envlight {

using layout_detail::faceAt;
using layout_detail::faceCoord;
using layout_detail::facePosition;
using layout_detail::squareCoords;

namespace {

struct ProjectionInfo {
    Projection projection;
    const char* name;
    const char* title;
};

constexpr ProjectionInfo kProjections[] = {
    {Projection::LatLong, "latlong", "lat-long"},
    {Projection::Angular, "angular", "angular map"},
    {Projection::MirrorBall, "mirrorball", "mirror ball"},
    {Projection::EqualArea, "equal-area", "equal-area square"},
    {Projection::HCross, "hcross", "horizontal cross"},
    {Projection::VCross, "vcross", "vertical cross"},
    {Projection::Cube, "cube", "OpenEXR cube map"},
    {Projection::Faces, "faces", "six face images"},
};

const ProjectionInfo& infoOf(Projection p) {
    for (const ProjectionInfo& i : kProjections)
        if (i.projection == p) return i;
    return kProjections[0];
}

[[noreturn]] void badSize(const std::string& name, const std::string& why) { throw InputError(name + ": " + why); }

std::string sizeText(int64_t w, int64_t h) { return std::to_string(w) + " x " + std::to_string(h); }

// ---------------------------------------------------------------------------------------------
// Cube faces. Index order +X -X +Y -Y +Z -Z throughout.
constexpr glm::dvec3 kPX{1, 0, 0}, kNX{-1, 0, 0}, kPY{0, 1, 0}, kNY{0, -1, 0}, kPZ{0, 0, 1}, kNZ{0, 0, -1};

CubeFace tile(int col, int row, int f, glm::dvec3 c, glm::dvec3 r, glm::dvec3 d) {
    return CubeFace{col * f, row * f, c, r, d};
}

// The crosses, unfolded continuously as seen from inside: the middle row +X +Z -X -Z looks
// around the horizon with +Y up on each face, so image right on +Z is -X (frame.h: right of the
// lat-long centre is -X). Above +Z, +Y continues upward (image up = -Z); below it, -Y (image up
// = +Z); the vertical cross's -Z hangs below -Y, so it is upside down (image up = -Y).
std::vector<CubeFace> crossFaces(bool vertical, int f) {
    std::vector<CubeFace> faces(6);
    faces[0] = tile(0, 1, f, kPX, kPZ, kNY);
    faces[1] = tile(2, 1, f, kNX, kNZ, kNY);
    faces[2] = tile(1, 0, f, kPY, kNX, kPZ);
    faces[3] = tile(1, 2, f, kNY, kNX, kNZ);
    faces[4] = tile(1, 1, f, kPZ, kNX, kNY);
    faces[5] = vertical ? tile(1, 3, f, kNZ, kNX, kPY) : tile(3, 1, f, kNZ, kPX, kNY);
    return faces;
}

// Six face images stacked in file order px nx py ny pz nz (probe_io.cpp assembles them), read
// as glTF viewers read a KTX2 cube map (three.js, Babylon.js): the cube table of KTX2 / OpenGL is
// left-handed, and a +Y-up right-handed world (glTF's, which is envlight's frame) mirrors X to
// sample it, so that each face looks unmirrored from inside. So the px image shows world -X and
// nx shows +X; pz shows +Z with image right -X. The six tile the horizontal cross without a turn.
std::vector<CubeFace> glTFFaces(int f) {
    std::vector<CubeFace> faces(6);
    faces[0] = tile(0, 1, f, kPX, kPZ, kNY);  // nx
    faces[1] = tile(0, 0, f, kNX, kNZ, kNY);  // px
    faces[2] = tile(0, 2, f, kPY, kNX, kPZ);  // py
    faces[3] = tile(0, 3, f, kNY, kNX, kNZ);  // ny
    faces[4] = tile(0, 4, f, kPZ, kNX, kNY);  // pz
    faces[5] = tile(0, 5, f, kNZ, kPX, kNY);  // nz
    return faces;
}

glm::dvec3 toD(const Imath::V3f& v) { return {v.x, v.y, v.z}; }

// OpenEXR's cube map, from the library's own functions (ImfEnvmap.h): where each face's tile
// lies, and its centre and axes. The library puts its pixel centres at integer positions, face
// edges on the edge pixels' centres ("centre to centre"): position p in [0, s-1] along a face is
// 2 p / (s - 1) - 1. Image pixel (i, j) of a tile is library position (i, j) of the image; the
// face's own position for it comes from inverting CubeMap::pixelPosition (a signed permutation
// plus an offset). The axes are read off a 2-pixel face (for which the library has them all) so
// that 1-pixel faces, where CubeMap::direction returns only the centre, get them too.
std::vector<CubeFace> openExrFaces(int f) {
    std::vector<CubeFace> faces(6);
    const Imath::Box2i dw2({0, 0}, {1, 11});  // a 2 x 12 map: faces of 2 pixels
    const Imath::Box2i dw({0, 0}, {f - 1, 6 * f - 1});
    for (int k = 0; k < 6; ++k) {
        const auto face = Imf::CubeMapFace(k);
        // Directions at image pixels (0,0), (1,0), (0,1) of the 2-pixel face's tile: with
        // positions -1 and +1 there, they give c - R - D, c + R - D and c - R + D.
        const Imath::Box2i tile2 = Imf::CubeMap::dataWindowForFace(face, dw2);
        glm::dvec3 at[3];
        const int offs[3][2] = {{0, 0}, {1, 0}, {0, 1}};
        for (int n = 0; n < 3; ++n) {
            const Imath::V2f img(float(tile2.min.x + offs[n][0]), float(tile2.min.y + offs[n][1]));
            // pixelPosition is affine: find the face position that lands on `img`.
            Imath::V2f pif(0, 0);
            for (int a = 0; a <= 1; ++a)
                for (int b = 0; b <= 1; ++b) {
                    const Imath::V2f p = Imf::CubeMap::pixelPosition(face, dw2, Imath::V2f(float(a), float(b)));
                    if (p == img) pif = Imath::V2f(float(a), float(b));
                }
            at[n] = toD(Imf::CubeMap::direction(face, dw2, pif));
        }
        const glm::dvec3 r = 0.5 * (at[1] - at[0]), d = 0.5 * (at[2] - at[0]);
        const Imath::Box2i t = Imf::CubeMap::dataWindowForFace(face, dw);
        faces[size_t(k)] = CubeFace{t.min.x, t.min.y, at[0] + r + d, r, d};
    }
    return faces;
}

// atan2 without libm's correctly rounded (and slow) one, for the resampler's inner loop. On
// [0, 1] atan t is reduced to |t| <= tan(pi/8) by atan t = pi/4 + atan((t - 1) / (t + 1)), where
// its Taylor series to t^19 errs by less than tan(pi/8)^21 / 21 < 4e-10 (an alternating series).
double atanUnit(double t) {
    double base = 0;
    if (t > 0.41421356237309503) {
        t = (t - 1) / (t + 1);
        base = kPi / 4;
    }
    const double t2 = t * t;
    double p = -1.0 / 19;
    for (int k = 8; k >= 0; --k) p = (k % 2 ? -1.0 : 1.0) / (2 * k + 1) + t2 * p;
    return base + t * p;
}

double fastAtan2(double y, double x) {
    const double ax = std::fabs(x), ay = std::fabs(y);
    if (ax == 0 && ay == 0) return 0;
    double a = ay > ax ? kPi / 2 - atanUnit(ax / ay) : atanUnit(ay / ax);
    if (x < 0) a = kPi - a;
    return y < 0 ? -a : a;
}

// ---------------------------------------------------------------------------------------------
// pbrt-v4's EqualAreaSquareToSphere and EqualAreaSphereToSquare (Clarberg's octahedral map),
// in pbrt's frame; std::atan in place of pbrt's polynomial.
glm::dvec3 equalAreaSquareToSphere(double px, double py) {
    const double u = 2 * px - 1, v = 2 * py - 1;
    const double up = std::fabs(u), vp = std::fabs(v);
    const double signedDistance = 1 - (up + vp);
    const double d = std::fabs(signedDistance);
    const double r = 1 - d;
    const double phi = (r == 0 ? 1 : (vp - up) / r + 1) * kPi / 4;
    const double z = std::copysign(1 - r * r, signedDistance);
    const double cosPhi = std::copysign(std::cos(phi), u), sinPhi = std::copysign(std::sin(phi), v);
    const double s = r * std::sqrt(std::max(0.0, 2 - r * r));
    return {cosPhi * s, sinPhi * s, z};
}

void equalAreaSphereToSquare(const glm::dvec3& d, double& px, double& py) {
    const double x = std::fabs(d.x), y = std::fabs(d.y), z = std::fabs(d.z);
    const double r = std::sqrt(std::max(0.0, 1 - z));
    const double a = std::max(x, y);
    double b = std::min(x, y);
    b = a == 0 ? 0 : b / a;
    double phi = std::atan(b) * 2 / kPi;
    if (x < y) phi = 1 - phi;
    double v = phi * r, u = r - v;
    if (d.z < 0) {
        std::swap(u, v);
        u = 1 - u;
        v = 1 - v;
    }
    u = std::copysign(u, d.x);
    v = std::copysign(v, d.y);
    px = 0.5 * (u + 1);
    py = 0.5 * (v + 1);
}

// pbrt's frame to envlight's: d_envlight = (d_pbrt.y, d_pbrt.z, -d_pbrt.x). imgtool makeequiarea
// reads a lat-long pixel with pbrt's spherical angles (theta from +z, phi = atan2(y, x)), which
// frame.h reads as this same pixel's direction in envlight's frame; so a makeequiarea map and
// its lat-long source show every direction in the same place.
glm::dvec3 fromPbrt(const glm::dvec3& p) { return {p.y, p.z, -p.x}; }
glm::dvec3 toPbrt(const glm::dvec3& e) { return {-e.z, e.x, e.y}; }

}  // namespace

const char* projectionName(Projection p) { return infoOf(p).name; }
const char* projectionTitle(Projection p) { return infoOf(p).title; }

std::optional<Projection> parseProjection(const std::string& name) {
    for (const ProjectionInfo& i : kProjections)
        if (name == i.name) return i.projection;
    return std::nullopt;
}

const std::vector<std::string>& projectionNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const ProjectionInfo& i : kProjections) n.push_back(i.name);
        return n;
    }();
    return names;
}

std::string projectionList() {
    std::string s;
    for (const std::string& n : projectionNames()) s += (s.empty() ? "" : "|") + n;
    return s;
}

Layout makeLayout(Projection projection, int64_t width, int64_t height, const std::string& name) {
    if (width <= 0 || height <= 0) badSize(name, "image has zero width or height (" + sizeText(width, height) + ")");
    Layout l;
    l.projection = projection;
    l.width = int(width);
    l.height = int(height);
    const std::string title = projectionTitle(projection);
    switch (projection) {
        case Projection::LatLong:
            break;
        case Projection::Angular:
        case Projection::MirrorBall:
        case Projection::EqualArea:
            if (width != height)
                badSize(name, std::string(projection == Projection::Angular ? "an angular map"
                                          : projection == Projection::EqualArea ? "an equal-area map"
                                                                                 : "a mirror ball") +
                                  " is square; this image is " + sizeText(width, height));
            l.face = int(width);
            break;
        case Projection::HCross:
        case Projection::VCross: {
            const bool vertical = projection == Projection::VCross;
            const int64_t cols = vertical ? 3 : 4, rows = vertical ? 4 : 3;
            if (width % cols || height % rows || width / cols != height / rows)
                badSize(name, "a " + title + " is " + std::to_string(cols) + " x " + std::to_string(rows) +
                                  " square faces (" + std::to_string(cols) + "N x " + std::to_string(rows) +
                                  "N pixels); this image is " + sizeText(width, height) +
                                  (width * rows == height * cols ? "" : ", so its faces would not be square"));
            l.face = int(width / cols);
            l.faces = crossFaces(vertical, l.face);
            break;
        }
        case Projection::Cube:
        case Projection::Faces:
            if (height != 6 * width)
                badSize(name, std::string(projection == Projection::Cube ? "an OpenEXR cube map is"
                                                                          : "a set of six faces is read as") +
                                  " six square faces stacked (N x 6N pixels); this image is " + sizeText(width, height));
            l.face = int(width);
            if (projection == Projection::Cube) {
                l.faces = openExrFaces(l.face);
                l.centreToCentre = l.face >= 2;
            } else {
                l.faces = glTFFaces(l.face);
            }
            break;
    }
    return l;
}

bool directionAt(const Layout& l, double x, double y, glm::dvec3& d) {
    switch (l.projection) {
        case Projection::LatLong:
            d = directionFromThetaPhi(kPi * y / l.height, kTwoPi * x / l.width);
            return true;
        case Projection::Angular: {
            double a, b;
            squareCoords(l, x, y, a, b);
            const double r2 = a * a + b * b;
            if (r2 > 1.0) return false;
            const double r = std::sqrt(r2);
            if (r < 1e-12) {
                d = {0, 0, 1};
                return true;
            }
            const double s = std::sin(kPi * r) / r;
            // Image right is -X, image up +Y, the angle from +Z is pi r.
            d = {-a * s, b * s, std::cos(kPi * r)};
            return true;
        }
        case Projection::MirrorBall: {
            double a, b;
            squareCoords(l, x, y, a, b);
            const double r2 = a * a + b * b;
            if (r2 > 1.0) return false;
            // The camera looks along +Z with image right -X and up +Y, so the ball's normal at
            // (a, b) is n = (-a, b, -c), c = sqrt(1 - r^2); the view ray v = +Z reflects to
            // v - 2 (v.n) n = v + 2 c n.
            const double c = std::sqrt(1.0 - r2);
            d = {-2 * a * c, 2 * b * c, 2 * r2 - 1};
            return true;
        }
        case Projection::EqualArea:
            d = fromPbrt(equalAreaSquareToSphere(x / l.face, y / l.face));
            return true;
        default: {
            const int k = faceAt(l, x, y);
            if (k < 0) return false;
            const CubeFace& f = l.faces[size_t(k)];
            const double s = faceCoord(l, x - f.x0), t = faceCoord(l, y - f.y0);
            if (std::fabs(s) > 1.0 || std::fabs(t) > 1.0) return false;
            d = f.centre + s * f.right + t * f.down;
            return true;
        }
    }
}

void positionOf(const Layout& l, const glm::dvec3& dir, double& x, double& y, int& region) {
    region = 0;
    if (l.projection == Projection::LatLong) {
        // frame.h's thetaPhiFromDirection, with theta as atan2 (no acos) and fastAtan2.
        const double theta = fastAtan2(std::sqrt(dir.x * dir.x + dir.z * dir.z), dir.y);
        double phi = fastAtan2(dir.x, -dir.z);
        if (phi < 0) phi += kTwoPi;
        x = std::min(phi / kTwoPi * l.width, l.width * (1 - 1e-15));
        y = std::min(theta / kPi * l.height, double(l.height));
        return;
    }
    const glm::dvec3 d = glm::normalize(dir);
    switch (l.projection) {
        case Projection::Angular: {
            const double r = std::acos(std::clamp(d.z, -1.0, 1.0)) / kPi;
            const double rho = std::sqrt(d.x * d.x + d.y * d.y);
            const double a = rho > 0 ? -d.x / rho * r : r, b = rho > 0 ? d.y / rho * r : 0;
            x = (a + 1) * 0.5 * l.face;
            y = (1 - b) * 0.5 * l.face;
            break;
        }
        case Projection::MirrorBall: {
            // The normal is the half vector of d and -v: n ~ d - v, whose z is d.z - 1, written
            // as -(x^2 + y^2) / (1 + z) where d.z > 0 to keep it exact near +Z.
            const double rho2 = d.x * d.x + d.y * d.y;
            const double hz = d.z > 0 ? -rho2 / (1 + d.z) : d.z - 1;
            const double len = std::sqrt(rho2 + hz * hz);
            const double a = len > 0 ? -d.x / len : 1, b = len > 0 ? d.y / len : 0;
            x = (a + 1) * 0.5 * l.face;
            y = (1 - b) * 0.5 * l.face;
            break;
        }
        case Projection::EqualArea: {
            double px, py;
            equalAreaSphereToSquare(toPbrt(d), px, py);
            x = px * l.face;
            y = py * l.face;
            break;
        }
        default: {
            // The face whose centre is nearest: the largest component.
            int best = 0;
            double bestDot = -2;
            for (size_t k = 0; k < l.faces.size(); ++k) {
                const double c = glm::dot(d, l.faces[k].centre);
                if (c > bestDot) bestDot = c, best = int(k);
            }
            const CubeFace& f = l.faces[size_t(best)];
            const double s = std::clamp(glm::dot(d, f.right) / bestDot / glm::dot(f.right, f.right), -1.0, 1.0);
            const double t = std::clamp(glm::dot(d, f.down) / bestDot / glm::dot(f.down, f.down), -1.0, 1.0);
            const double hi = l.face * (1 - 1e-12);
            x = f.x0 + std::clamp(facePosition(l, s), 0.0, hi);
            y = f.y0 + std::clamp(facePosition(l, t), 0.0, hi);
            region = best;
            return;
        }
    }
    // Squares: stay inside the image.
    const double hi = l.face * (1 - 1e-12);
    x = std::clamp(x, 0.0, hi);
    y = std::clamp(y, 0.0, hi);
}

std::vector<glm::dvec3> singularDirections(const Layout& l) {
    switch (l.projection) {
        case Projection::LatLong:
            return {kPY, kNY};
        case Projection::Angular:
            return {kNZ};
        case Projection::MirrorBall:
            return {kPZ};
        case Projection::EqualArea:
            return {kNY};
        default:
            return {};
    }
}

}  // namespace envlight
