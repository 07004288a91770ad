// What layout.cpp (directions <-> positions) and layout_pixels.cpp (each pixel's region,
// coverage, subsamples and solid angle) share. Private to src/core/layout: layout.h is the
// public header.
#pragma once

#include "core/layout/layout.h"

namespace envlight::layout_detail {

// Face coordinate s in [-1, 1] of a position u in [0, f) along a face, and its derivative.
inline double faceCoord(const Layout& l, double u) {
    if (l.centreToCentre) return (u - 0.5) / (l.face - 1) * 2.0 - 1.0;
    return 2.0 * u / l.face - 1.0;
}
inline double faceScale(const Layout& l) { return l.centreToCentre ? 2.0 / (l.face - 1) : 2.0 / l.face; }
inline double facePosition(const Layout& l, double s) {
    if (l.centreToCentre) return (s + 1.0) * 0.5 * (l.face - 1) + 0.5;
    return (s + 1.0) * 0.5 * l.face;
}

inline int faceAtTile(const Layout& l, int col, int row) {
    for (size_t k = 0; k < l.faces.size(); ++k)
        if (l.faces[k].x0 == col * l.face && l.faces[k].y0 == row * l.face) return int(k);
    return -1;
}

inline int faceAt(const Layout& l, double x, double y) {
    if (!(x >= 0 && y >= 0 && x < l.width && y < l.height)) return -1;
    return faceAtTile(l, int(x / l.face), int(y / l.face));
}

// Squares: a = 2x/n - 1 to the right, b = 1 - 2y/n up.
inline void squareCoords(const Layout& l, double x, double y, double& a, double& b) {
    a = 2.0 * x / l.face - 1.0;
    b = 1.0 - 2.0 * y / l.face;
}

}  // namespace envlight::layout_detail
