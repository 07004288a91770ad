#include "app/view/orbit_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "core/frame.h"

namespace envlight::view {

OrbitCamera OrbitCamera::from(const Camera& camera, const Scene& scene) {
    OrbitCamera o;
    o.target = camera.target;
    const glm::dvec3 d = camera.eye - camera.target;
    o.distance = std::max(glm::length(d), 1e-9);
    o.yaw = std::atan2(d.x, d.z);
    o.pitch = std::clamp(std::asin(std::clamp(d.y / o.distance, -1.0, 1.0)), -kMaxPitch, kMaxPitch);
    o.fovYDegrees = camera.fovYDegrees;
    const double radius = std::max(0.5 * glm::length(glm::dvec3(scene.boundsMax) - glm::dvec3(scene.boundsMin)), 1e-3);
    o.minDistance = 1e-3 * radius;
    o.maxDistance = std::max(4.0 * radius, 4.0 * o.distance);
    return o;
}

glm::dvec3 OrbitCamera::eye() const {
    const double c = std::cos(pitch);
    return target + distance * glm::dvec3(c * std::sin(yaw), std::sin(pitch), c * std::cos(yaw));
}

Camera OrbitCamera::toCamera(int width, int height) const {
    Camera c;
    c.eye = eye();
    c.target = target;
    c.up = {0, 1, 0};
    c.fovYDegrees = fovYDegrees;
    c.width = width;
    c.height = height;
    return c;
}

void OrbitCamera::rotate(double dx, double dy, int viewportHeight) {
    const double perPixel = kPi / std::max(viewportHeight, 1);
    yaw = std::remainder(yaw - dx * perPixel, 2 * kPi);  // drag right: the scene turns right
    pitch = std::clamp(pitch + dy * perPixel, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::dolly(double steps) { distance = std::clamp(distance * std::pow(0.9, steps), minDistance, maxDistance); }

void OrbitCamera::pan(double dx, double dy, int viewportHeight) {
    const glm::dvec3 f = glm::normalize(target - eye());
    const glm::dvec3 r = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0)));
    const glm::dvec3 u = glm::cross(r, f);
    // World size of one pixel at the target's depth.
    const double pixel = 2 * distance * std::tan(0.5 * fovYDegrees * kPi / 180) / std::max(viewportHeight, 1);
    target += pixel * (-dx * r + dy * u);
}

}  // namespace envlight::view
