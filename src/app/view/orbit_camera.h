// The viewer's orbit camera: the eye on a sphere around a target (yaw about +Y, pitch above the
// horizon, distance), converted to the renderers' Camera. Mouse deltas are in window pixels so
// that a drag across the window is the same turn at any size.
#pragma once

#include <glm/vec3.hpp>

#include "core/scene/scene.h"

namespace envlight::view {

struct OrbitCamera {
    glm::dvec3 target{0.0};
    double distance = 5;
    double yaw = 0;    // radians; 0 puts the eye on +Z of the target
    double pitch = 0;  // radians above the target's horizontal plane, within +-kMaxPitch
    double fovYDegrees = 40;
    double minDistance = 1e-3, maxDistance = 1e6;

    static constexpr double kMaxPitch = 1.55;  // ~89 degrees: +Y stays a valid up vector

    // The orbit through camera.eye around camera.target; distance limits from the scene size.
    static OrbitCamera from(const Camera& camera, const Scene& scene);
    Camera toCamera(int width, int height) const;
    glm::dvec3 eye() const;

    // Left drag: a drag across the full window height turns the view by 180 degrees.
    void rotate(double dxPixels, double dyPixels, int viewportHeight);
    // Wheel / middle drag: positive steps move closer, by 10% per step.
    void dolly(double steps);
    // Right drag: the target follows the cursor in the view plane at the target's depth.
    void pan(double dxPixels, double dyPixels, int viewportHeight);
};

}  // namespace envlight::view
