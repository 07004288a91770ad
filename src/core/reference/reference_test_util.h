// Small analytic scenes for the reference renderer's tests (and the bench's sanity checks).
#pragma once

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "core/envmap.h"
#include "core/frame.h"
#include "core/scene/scene.h"

namespace envlight::testutil {

// A UV sphere with flat (per-face) normals: shading normal = geometric normal exactly, so a
// light sample above the shading horizon is never blocked by the facet itself (no
// shading-normal terminator artefact to bias a furnace test).
inline Mesh flatSphere(glm::dvec3 centre, double radius, int rings, int segments) {
    Mesh m;
    auto at = [&](int i, int j) {
        const double th = kPi * i / rings, ph = kTwoPi * j / segments;
        return glm::vec3(centre + radius * glm::dvec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
    };
    auto tri = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        const glm::vec3 n = glm::cross(b - a, c - a);
        if (glm::length(n) <= 0) return;
        const glm::vec3 nn = glm::normalize(n);
        const uint32_t k = uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), {a, b, c});
        m.normals.insert(m.normals.end(), {nn, nn, nn});
        m.indices.insert(m.indices.end(), {k, k + 1, k + 2});
    };
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
            tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
    return m;
}

// Axis-aligned horizontal rectangle [x0, x1] x [z0, z1] at height y, normals +Y.
inline Mesh horizontalQuad(double x0, double x1, double z0, double z1, double y) {
    Mesh m;
    m.positions = {glm::vec3(x0, y, z0), glm::vec3(x1, y, z0), glm::vec3(x1, y, z1), glm::vec3(x0, y, z1)};
    m.normals.assign(4, glm::vec3(0, 1, 0));
    m.indices = {0, 2, 1, 0, 3, 2};
    return m;
}

inline Scene sceneOf(std::vector<Mesh> meshes, std::vector<Material> materials) {
    Scene s;
    s.meshes = std::move(meshes);
    s.materials = std::move(materials);
    s.source = "test";
    s.computeBounds();
    return s;
}

// A pure Lambert material: no specular lobe (Material::specular = 0).
inline Material lambert(float albedo) {
    Material m;
    m.baseColor = glm::vec3(albedo);
    m.roughness = 1.0f;
    m.metallic = 0.0f;
    m.specular = 0.0f;
    return m;
}

}  // namespace envlight::testutil
