// Which shadow maps the shading pass must look up on the ground (ShadowBounds::ground), per
// screen tile. Why: on llvmpipe only a loop's trip count removes per-pixel work, the ground
// covers most of a typical frame, and most of it is lit by most lights: in the viewer's 64-light
// frame only a few of a ground pixel's hard-shadow lookups return less than 1, and the ground's
// lookups are a large part of the shading pass.
//
// Per tile and map, one of:
//   skipped: every light of the map lies below the ground's horizon on the camera's side (the
//            shader would add nothing for it);
//   lit:     no occluder's shadow comes near the tile's patch of ground, so the map's hard tap
//            returns exactly 1 there (the shader adds the lights' terms without a lookup);
//   lookup:  anything else.
// Both classifications are conservative, so the image is the one without them up to the order
// of the sums. Derivation of "lit": a ground point p is shaded from the map's texels within one
// texel (the bilinear 2x2 footprint) of its lookup point, which lies within one texel of p (the
// normal offset); a texel holds an occluder's depth only if the occluder's projection along the
// map's direction covers the texel's centre. So p is lit when no occluder point projects within
// r = (1 + sqrt 2) texels of it. Each occluder lies in its mesh's bounding box; the box grown by
// r on every side contains the r-neighbourhood of the box, and its projection along the map's
// direction onto the ground plane (the hull of its 8 corners' projections) then contains every
// point of the plane whose lookup could read the occluder. The tile's patch of ground (the
// plane seen through the tile's extreme pixel centres) is lit when it misses all those hulls.
// The margin used is 4 texels (above r) plus a PCSS search's reach (GroundTileMap::reachTexels:
// where no texel within it holds an occluder the search finds no blocker and the centre tap, 1,
// decides), and the separation must exceed a gap for what the shader's positions may be off by:
// 32 single-precision steps of the largest coordinate involved, and the ground's own deviation
// from its plane (seen along a camera ray, then projected along the map's direction).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/scene/scene.h"
#include "core/render/shadow_setup.h"

namespace envlight {

constexpr int kGroundTile = 16;  // pixels per tile side (llvmpipe shades 4x4 blocks)

struct GroundTileMap {
    glm::dvec3 direction{0, 1, 0};   // unit, toward the light(s): the map's projection direction
    std::vector<glm::dvec3> lights;  // its lights' unit directions
    double texel = 0;                // world size of one texel (the larger of the two axes)
    bool groundDrawn = true;         // the ground is in this map (it may shadow itself there)
    // How far beyond its bilinear footprint a lookup of this map reads, in texels: 0 for one PCF
    // tap; for PCSS the largest blocker-search radius (its filter runs only where the search
    // found a blocker, and a texel of the cleared depth 1 is never one: shade.frag).
    double reachTexels = 0;
};

struct GroundTilesInput {
    Camera camera;
    glm::dvec3 normal{0, 1, 0};  // the ground's plane: dot(normal, x) = offset, unit normal
    double offset = 0;
    double planeDeviation = 0;   // the farthest of its vertices from that plane
    // Its vertex normals all point to one side of the plane, at most normalTilt (radians) from
    // its normal: then the shader's n_s . l <= 0 drops every light more than normalTilt below
    // the horizon. false: no light is skipped.
    bool exactNormals = false;
    double normalTilt = 0;
    std::vector<Aabb> casters;   // the bounds of every other mesh
    std::vector<GroundTileMap> maps;
};

struct GroundTiles {
    int tilesX = 0, tilesY = 0;
    uint32_t stride = 0;          // maps + 2
    // Per tile (row-major), stride entries: the number of lookup maps, the number of lit maps,
    // then the lookup maps and the lit maps, each ascending; skipped maps are in neither.
    std::vector<uint32_t> lists;
    int64_t lookups = 0, lit = 0, skipped = 0;  // tile-map pairs, over all tiles
    // Per map: skipped in every tile (the skip test does not depend on the tile). Whether the
    // shader's normals flip to the camera's side of the plane at every pixel (false: too close to
    // the plane to tell, and nothing is skipped).
    std::vector<char> skippedMaps;
    bool sideKnown = false;
};

// At most kMaxGroundCasters boxes are tested: more are merged (neighbours along the widest axis).
constexpr int kMaxGroundCasters = 32;
GroundTiles classifyGroundTiles(const GroundTilesInput& in);

}  // namespace envlight
