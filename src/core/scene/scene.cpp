// Scene basics: bounds, normals, the embedded default scene, default camera, camera checks.
// The file loaders are in scene_io.cpp.
#include "core/scene/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <limits>
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "core/io/envmap_io.h"
#include "core/frame.h"

namespace envlight {

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const Mesh& m : meshes) n += m.triangleCount();
    return n;
}

void Scene::computeBounds() {
    const float inf = std::numeric_limits<float>::infinity();
    boundsMin = glm::vec3(inf);
    boundsMax = glm::vec3(-inf);
    for (const Mesh& m : meshes)
        for (const glm::vec3& p : m.positions) {
            boundsMin = glm::min(boundsMin, p);
            boundsMax = glm::max(boundsMax, p);
        }
    if (boundsMin.x > boundsMax.x) boundsMin = boundsMax = glm::vec3(0.0f);  // no positions
}

void computeVertexNormals(Mesh& mesh) {
    std::vector<glm::dvec3> acc(mesh.positions.size(), glm::dvec3(0.0));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        const glm::dvec3 p0(mesh.positions[i0]), p1(mesh.positions[i1]), p2(mesh.positions[i2]);
        const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);  // length = 2 x area: area weighting
        acc[i0] += n, acc[i1] += n, acc[i2] += n;
    }
    mesh.normals.resize(mesh.positions.size());
    for (size_t i = 0; i < acc.size(); ++i) {
        const double len = glm::length(acc[i]);
        mesh.normals[i] = len > 0 && std::isfinite(len) ? glm::vec3(acc[i] / len) : glm::vec3(0, 1, 0);
    }
}

// ---------------------------------------------------------------------------------------------
// Default scene construction.
namespace {

// Appends a triangle, wound counter-clockwise as seen from the side its vertex normals face,
// so every generated mesh has consistent outward winding (the renderers do not need it, but
// culling-based tools and the closedness check below like it).
void addTriangle(Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
    const glm::vec3 g = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
    const glm::vec3 n = m.normals[a] + m.normals[b] + m.normals[c];
    if (glm::dot(g, n) < 0) std::swap(b, c);
    m.indices.insert(m.indices.end(), {a, b, c});
}

uint32_t addVertex(Mesh& m, glm::vec3 p, glm::vec3 n) {
    m.positions.push_back(p);
    m.normals.push_back(glm::normalize(n));
    return uint32_t(m.positions.size() - 1);
}

// One profile point of a surface of revolution about +Y: radius r, height y, and the profile's
// 2D normal (nr, ny). A point with r == 0 is a pole (one vertex, fan triangles).
struct ProfilePoint {
    double r, y, nr, ny;
};

// Revolves a polyline profile around the Y axis (segments steps, index wrap at the seam so the
// seam vertices are shared exactly) and appends it to m, offset by `centre`. loop: the last
// profile point connects back to the first (a torus). Several polylines whose end points
// coincide (a bowl's outer wall, rim and inner wall) produce bit-identical shared positions,
// because the same (r, y, angle) gives the same floats.
void revolve(Mesh& m, const std::vector<ProfilePoint>& profile, int segments, glm::vec3 centre, bool loop) {
    std::vector<std::vector<uint32_t>> rows;
    for (const ProfilePoint& p : profile) {
        std::vector<uint32_t> row;
        const int count = p.r == 0 ? 1 : segments;
        for (int j = 0; j < count; ++j) {
            const double a = kTwoPi * j / segments;
            const glm::dvec3 pos(p.r * std::cos(a), p.y, p.r * std::sin(a));
            const glm::dvec3 nrm(p.nr * std::cos(a), p.ny, p.nr * std::sin(a));
            row.push_back(addVertex(m, centre + glm::vec3(pos), glm::vec3(nrm)));
        }
        rows.push_back(std::move(row));
    }
    const size_t strips = loop ? rows.size() : rows.size() - 1;
    for (size_t i = 0; i < strips; ++i) {
        const auto& r0 = rows[i];
        const auto& r1 = rows[(i + 1) % rows.size()];
        for (int j = 0; j < segments; ++j) {
            const int k = (j + 1) % segments;
            if (r0.size() == 1) {
                addTriangle(m, r0[0], r1[size_t(j)], r1[size_t(k)]);
            } else if (r1.size() == 1) {
                addTriangle(m, r0[size_t(j)], r0[size_t(k)], r1[0]);
            } else {
                addTriangle(m, r0[size_t(j)], r0[size_t(k)], r1[size_t(k)]);
                addTriangle(m, r0[size_t(j)], r1[size_t(k)], r1[size_t(j)]);
            }
        }
    }
}

Mesh makeSphere(glm::vec3 centre, double radius, int rings, int segments) {
    std::vector<ProfilePoint> profile;
    for (int i = 0; i <= rings; ++i) {
        const double t = kPi * i / rings;  // from the top pole down
        const double s = i == 0 || i == rings ? 0.0 : std::sin(t);
        profile.push_back({radius * s, radius * std::cos(t), s, std::cos(t)});
    }
    Mesh m;
    revolve(m, profile, segments, centre, false);
    return m;
}

// A torus standing on its rim: revolved about Y, then rotated 90 degrees about X.
Mesh makeStandingTorus(glm::vec3 centre, double major, double minor, int tube, int segments, double yaw) {
    std::vector<ProfilePoint> profile;
    for (int i = 0; i < tube; ++i) {
        const double t = kTwoPi * i / tube;
        profile.push_back({major + minor * std::cos(t), minor * std::sin(t), std::cos(t), std::sin(t)});
    }
    Mesh m;
    revolve(m, profile, segments, glm::vec3(0.0f), true);
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    for (size_t i = 0; i < m.positions.size(); ++i) {
        auto rot = [&](glm::vec3 v) {
            const glm::dvec3 x(v.x, -v.z, v.y);  // 90 degrees about X: the hole faces +-Z
            return glm::dvec3(cy * x.x + sy * x.z, x.y, -sy * x.x + cy * x.z);
        };
        m.positions[i] = centre + glm::vec3(rot(m.positions[i]));
        m.normals[i] = glm::vec3(rot(m.normals[i]));
    }
    return m;
}

// A hemispherical shell of outer radius R and wall thickness t, open at the top, resting on
// the ground with its rim at height R.
Mesh makeBowl(glm::vec3 centre, double R, double t, int rings, int segments) {
    const double Ri = R - t;
    std::vector<ProfilePoint> outer, rim, inner;
    for (int i = 0; i <= rings; ++i) {  // outer wall: bottom pole up to the rim
        const double a = (kPi / 2) * i / rings;  // 0 at the bottom
        const double s = i == 0 ? 0.0 : std::sin(a);
        outer.push_back({R * s, -R * std::cos(a), s, -std::cos(a)});
    }
    rim.push_back({R, 0, 0, 1});
    rim.push_back({Ri, 0, 0, 1});
    for (int i = rings; i >= 0; --i) {  // inner wall: rim down to the inner bottom, facing in
        const double a = (kPi / 2) * i / rings;
        const double s = i == 0 ? 0.0 : std::sin(a);
        inner.push_back({Ri * s, -Ri * std::cos(a), -s, std::cos(a)});
    }
    Mesh m;
    const glm::vec3 c = centre + glm::vec3(0, float(R), 0);
    revolve(m, outer, segments, c, false);
    revolve(m, rim, segments, c, false);
    revolve(m, inner, segments, c, false);
    return m;
}

// Appends an axis-aligned box (half extents h, flat normals: 4 vertices per face), rotated by
// yaw about Y around `centre`.
void addBox(Mesh& m, glm::vec3 centre, glm::vec3 h, double yaw) {
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    auto rot = [&](glm::vec3 v) { return glm::vec3(float(cy * v.x + sy * v.z), v.y, float(-sy * v.x + cy * v.z)); };
    for (int axis = 0; axis < 3; ++axis)
        for (int sign = -1; sign <= 1; sign += 2) {
            glm::vec3 n(0.0f);
            n[axis] = float(sign);
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            uint32_t idx[4];
            for (int k = 0; k < 4; ++k) {
                glm::vec3 p(0.0f);
                p[axis] = sign * h[axis];
                p[u] = (k == 1 || k == 2 ? 1.0f : -1.0f) * h[u];
                p[w] = (k >= 2 ? 1.0f : -1.0f) * h[w];
                idx[k] = addVertex(m, centre + rot(p), rot(n));
            }
            addTriangle(m, idx[0], idx[1], idx[2]);
            addTriangle(m, idx[0], idx[2], idx[3]);
        }
}

}  // namespace

Scene makeDefaultScene() {
    Scene s;
    s.source = "builtin:default";
    s.materials = {
        Material{},                                      // 0: ground, diffuse 0.8
        Material{{0.8f, 0.8f, 0.8f}, 1.0f, 0.0f},        // 1: diffuse 0.8
        Material{{0.75f, 0.12f, 0.08f}, 0.2f, 0.0f},     // 2: glossy red dielectric
        Material{{1.0f, 0.78f, 0.34f}, 0.35f, 1.0f},     // 3: rough gold metal
        Material{{0.35f, 0.55f, 0.8f}, 1.0f, 0.0f},      // 4: diffuse light blue
    };
    // The ground reaches far enough (400 x 400) that its edge lies near the horizon in views of
    // the objects; the shadow maps are fitted to the objects, not to it (shadow_setup.h).
    Mesh ground;
    const float g = 200.0f;
    const glm::vec3 up(0, 1, 0);
    const uint32_t a = addVertex(ground, {-g, 0, -g}, up), b = addVertex(ground, {g, 0, -g}, up),
                   c = addVertex(ground, {g, 0, g}, up), d = addVertex(ground, {-g, 0, g}, up);
    addTriangle(ground, a, b, c);
    addTriangle(ground, a, c, d);
    ground.material = 0;
    s.meshes.push_back(std::move(ground));

    Mesh sphere = makeSphere({-1.7f, 0.8f, 0.6f}, 0.8, 32, 64);
    sphere.material = 2;
    s.meshes.push_back(std::move(sphere));

    Mesh torus = makeStandingTorus({0.3f, 0.82f, 1.3f}, 0.6, 0.22, 24, 64, 0.5);
    torus.material = 3;
    s.meshes.push_back(std::move(torus));

    Mesh box;
    addBox(box, {1.9f, 0.55f, 0.0f}, {0.55f, 0.55f, 0.55f}, 0.5);
    box.material = 1;
    s.meshes.push_back(std::move(box));

    Mesh bowl = makeBowl({-0.2f, 0.0f, -1.1f}, 0.75, 0.06, 16, 48);
    bowl.material = 1;
    s.meshes.push_back(std::move(bowl));

    // The arch: two pillars and a lintel resting on them (touching, not overlapping, so each
    // box stays a closed surface of its own).
    Mesh arch;
    const glm::vec3 ac(1.6f, 0.0f, -2.0f);
    addBox(arch, ac + glm::vec3(-0.75f, 0.6f, 0), {0.18f, 0.6f, 0.25f}, 0);
    addBox(arch, ac + glm::vec3(0.75f, 0.6f, 0), {0.18f, 0.6f, 0.25f}, 0);
    addBox(arch, ac + glm::vec3(0, 1.35f, 0), {1.0f, 0.15f, 0.3f}, 0);
    arch.material = 4;
    s.meshes.push_back(std::move(arch));

    s.computeBounds();
    return s;
}

Camera defaultCamera(const Scene& scene, int width, int height) {
    Camera cam;
    cam.width = width;
    cam.height = height;
    cam.fovYDegrees = 40;
    if (scene.source == "builtin:default") {
        // Front right and a little above: the builtin sky's sun is at front left (theta 0.9,
        // phi 3.8), so shadows run right and back, across the view; the top of the frame shows
        // the sky above the horizon.
        cam.eye = {3.4, 2.3, 5.6};
        cam.target = {-0.1, 0.55, -0.4};
        cam.fovYDegrees = 45;
        return cam;
    }
    const glm::dvec3 lo(scene.boundsMin), hi(scene.boundsMax);
    const glm::dvec3 centre = 0.5 * (lo + hi);
    const double radius = std::max(0.5 * glm::length(hi - lo), 1e-3);
    const double fovY = cam.fovYDegrees * kPi / 180.0;
    const double aspect = double(width) / double(std::max(height, 1));
    // The sphere must fit the narrower of the two fields of view.
    const double halfFov = std::min(fovY / 2, std::atan(std::tan(fovY / 2) * aspect));
    const double dist = radius / std::sin(halfFov);
    cam.target = centre;
    cam.eye = centre + dist * glm::normalize(glm::dvec3(0.6, 0.5, 1.0));
    return cam;
}

// ---------------------------------------------------------------------------------------------
// Camera checks.
namespace {

[[noreturn]] void cameraError(const std::string& what) { throw InputError("bad camera: " + what); }

// Closed = every undirected edge, after welding bit-identical positions, is used by exactly
// two triangles.
bool isClosed(const Mesh& m) {
    if (m.indices.empty()) return false;
    std::map<std::tuple<float, float, float>, uint32_t> weld;
    std::vector<uint32_t> id(m.positions.size());
    for (size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3& p = m.positions[i];
        id[i] = weld.emplace(std::make_tuple(p.x, p.y, p.z), uint32_t(weld.size())).first->second;
    }
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = id[m.indices[t + size_t(e)]], b = id[m.indices[t + size_t((e + 1) % 3)]];
            if (a == b) return false;  // degenerate edge: not a clean closed surface
            if (a > b) std::swap(a, b);
            ++edges[{a, b}];
        }
    return std::all_of(edges.begin(), edges.end(), [](const auto& e) { return e.second == 2; });
}

// Moeller-Trumbore: does the ray o + t d, t > 0, cross triangle (a, b, c)?
bool rayHits(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-300) return false;
    const double inv = 1.0 / det;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0 || u > 1) return false;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) * inv;
    if (v < 0 || u + v > 1) return false;
    return glm::dot(e2, q) * inv > 0;
}

bool insideClosedMesh(const Mesh& m, const glm::dvec3& eye) {
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const glm::vec3& p : m.positions) {
        lo = glm::min(lo, glm::dvec3(p));
        hi = glm::max(hi, glm::dvec3(p));
    }
    if (glm::any(glm::lessThan(eye, lo)) || glm::any(glm::greaterThan(eye, hi))) return false;
    // Three fixed, unrelated directions: a ray grazing an edge or vertex can miscount once, a
    // majority of three cannot be fooled by one such graze.
    static const std::array<glm::dvec3, 3> dirs = {glm::dvec3(0.5773, 0.5859, 0.5687),
                                                   glm::dvec3(-0.7071, 0.1732, 0.6856),
                                                   glm::dvec3(0.1234, -0.9123, -0.3904)};
    int oddVotes = 0;
    for (const glm::dvec3& d : dirs) {
        int hits = 0;
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
            hits += rayHits(eye, d, m.positions[m.indices[t]], m.positions[m.indices[t + 1]],
                            m.positions[m.indices[t + 2]]);
        oddVotes += hits & 1;
    }
    return oddVotes >= 2;
}

}  // namespace

void validateCamera(const Camera& camera, const Scene& scene) {
    auto finite = [](const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    if (!finite(camera.eye) || !finite(camera.target) || !finite(camera.up) || !std::isfinite(camera.fovYDegrees))
        cameraError("non-finite eye, target, up or fov");
    if (!(camera.fovYDegrees > 0 && camera.fovYDegrees < 180))
        cameraError("fov " + std::to_string(camera.fovYDegrees) + " degrees is not in (0, 180)");
    if (camera.width <= 0 || camera.height <= 0)
        cameraError("image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) + " is not positive");
    const glm::dvec3 view = camera.target - camera.eye;
    const double viewLen = glm::length(view), upLen = glm::length(camera.up);
    if (!(viewLen > 0)) cameraError("eye and target are the same point");
    if (!(upLen > 0) || glm::length(glm::cross(view, camera.up)) <= 1e-6 * viewLen * upLen)
        cameraError("up vector is zero or parallel to the view direction");
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& m = scene.meshes[i];
        if (isClosed(m) && insideClosedMesh(m, camera.eye)) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "eye (%g, %g, %g) is inside closed mesh %zu of %s", camera.eye.x,
                          camera.eye.y, camera.eye.z, i, scene.source.c_str());
            cameraError(buf);
        }
    }
}

glm::dvec3 cameraRayDirection(const Camera& c, double px, double py) {
    const glm::dvec3 f = glm::normalize(c.target - c.eye);
    const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
    const glm::dvec3 u = glm::cross(r, f);
    const double t = std::tan(0.5 * c.fovYDegrees * kPi / 180.0);
    const double aspect = double(c.width) / double(c.height);
    const double sx = (2.0 * px / c.width - 1.0) * t * aspect;
    const double sy = (1.0 - 2.0 * py / c.height) * t;
    return glm::normalize(f + sx * r + sy * u);
}

}  // namespace envlight
