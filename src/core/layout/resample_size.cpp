// The sizes a map gets in another layout (resample.h: latLongFor, layoutFor): the same angular
// detail as its source's, within a pixel budget.
#include "core/layout/resample.h"

#include <algorithm>
#include <cmath>

#include "core/frame.h"

namespace envlight {
namespace {

int evenAtLeast2(double w) { return std::max(2, 2 * int(std::lround(w / 2))); }

// A 2:1 lat-long of about `width` columns, within maxPixels.
Layout latLongOfWidth(double width, int64_t maxPixels) {
    int w = evenAtLeast2(width);
    if (int64_t(w) * (w / 2) > maxPixels) w = std::max(2, 2 * int(std::floor(std::sqrt(double(maxPixels) / 2.0))));
    return makeLayout(Projection::LatLong, w, w / 2, "lat-long");
}

// Lat-long columns whose pixel spans what a pixel of `from` spans where it is finest over a wide
// area: the face centre of a cube (90 degrees over f pixels: 4f columns), the angular map's
// centre (2 pi / n a pixel: n columns), the mirror ball's centre (4 / n radians: pi n / 2), and
// the equal-area map's pixels: their solid angle is uniform (4 pi / n^2, an equator pixel's at
// sqrt(pi) n columns) but not their shape, squeezed to about half along one axis toward the
// square's edges, so 2n columns, which keep the squeezed axis's detail too.
double equivalentLatLongWidth(const Layout& from) {
    switch (from.projection) {
        case Projection::LatLong:
            return from.width;
        case Projection::Angular:
            return from.face;
        case Projection::MirrorBall:
            return kPi * from.face / 2;
        case Projection::EqualArea:
            return 2.0 * from.face;
        default:
            return 4.0 * from.face;
    }
}

}  // namespace

Layout latLongFor(const Layout& from, int64_t maxPixels) {
    if (from.projection == Projection::LatLong) return from;
    return latLongOfWidth(equivalentLatLongWidth(from), maxPixels);
}

Layout layoutFor(Projection to, const Layout& from, int64_t maxPixels) {
    const double w = equivalentLatLongWidth(from);
    auto square = [&](double n, int64_t pixelsPerSide2) {
        int s = std::max(1, int(std::lround(n)));
        while (s > 1 && int64_t(s) * s * pixelsPerSide2 > maxPixels) s = int(s * 0.99);
        return s;
    };
    switch (to) {
        case Projection::LatLong:
            return latLongOfWidth(w, maxPixels);
        case Projection::Angular: {
            const int n = square(w, 1);
            return makeLayout(to, n, n, "angular");
        }
        case Projection::MirrorBall: {
            const int n = square(2 * w / kPi, 1);
            return makeLayout(to, n, n, "mirror ball");
        }
        case Projection::EqualArea: {
            const int n = square(w / 2, 1);
            return makeLayout(to, n, n, "equal-area");
        }
        case Projection::HCross: {
            const int f = square(w / 4, 12);
            return makeLayout(to, 4 * f, 3 * f, "cross");
        }
        case Projection::VCross: {
            const int f = square(w / 4, 12);
            return makeLayout(to, 3 * f, 4 * f, "cross");
        }
        case Projection::Cube:
        case Projection::Faces: {
            const int f = square(w / 4, 6);
            return makeLayout(to, f, 6 * f, "cube");
        }
    }
    return latLongOfWidth(w, maxPixels);
}

}  // namespace envlight
