// Scene and camera options shared by the commands that render (reference, bench render; the
// raster's render command may use them too): --scene FILE, --eye X,Y,Z, --target X,Y,Z,
// --up X,Y,Z, --fov DEGREES, --size WxH, --scene-refs-anywhere. Unset values come from defaultCamera(scene) (scene.h).
#pragma once

#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace CLI {
class App;
}

namespace envlight::app {

struct CameraArgs {
    std::string scene;  // empty or "builtin:default": makeDefaultScene(); "builtin:bench": the embedded bench scene
    SceneLoadOptions sceneOptions;
    std::vector<double> eye, target, up;
    double fov = 0;  // 0: the default camera's
    std::string size = "960x540";
};

void addSceneCameraOptions(CLI::App* cmd, CameraArgs& a);
// --scene FILE and --scene-refs-anywhere alone (the viewer's, which has its own camera).
void addSceneOptions(CLI::App* cmd, std::string& scene, SceneLoadOptions& options);

// Throws InputError for an unreadable scene; std::invalid_argument for a malformed --size.
Scene loadSceneArg(const std::string& scene, const SceneLoadOptions& options = {});
// The default camera of the scene at --size, with the given overrides; validateCamera()d
// (InputError on a bad camera).
Camera resolveCamera(const CameraArgs& a, const Scene& scene);
// "WxH" -> (W, H), each in [1, 16384]. Throws std::invalid_argument.
void parseSize(const std::string& s, int& w, int& h);

}  // namespace envlight::app
