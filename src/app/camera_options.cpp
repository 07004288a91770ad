#include "app/camera_options.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <stdexcept>

#include "core/io/envmap_io.h"

namespace envlight::app {

void addSceneOptions(CLI::App* cmd, std::string& scene, SceneLoadOptions& options) {
    cmd->add_option("--scene", scene, "Scene file (.obj, .gltf, .glb); default: the built-in scene");
    cmd->add_flag("--scene-refs-anywhere", options.allowReferencesOutsideFolder,
                  "Let the scene refer to files (mtllib, buffer and image uris) outside its own folder");
}

void addSceneCameraOptions(CLI::App* cmd, CameraArgs& a) {
    addSceneOptions(cmd, a.scene, a.sceneOptions);
    cmd->add_option("--eye", a.eye, "Camera position X,Y,Z")->delimiter(',')->expected(3);
    cmd->add_option("--target", a.target, "Point looked at X,Y,Z")->delimiter(',')->expected(3);
    cmd->add_option("--up", a.up, "Up vector X,Y,Z (default 0,1,0)")->delimiter(',')->expected(3);
    cmd->add_option("--fov", a.fov, "Vertical field of view, degrees")->check(CLI::Range(0.001, 179.999));
    cmd->add_option("--size", a.size, "Image size WxH")->capture_default_str();
}

void parseSize(const std::string& s, int& w, int& h) {
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 1 || h < 1 || w > 16384 ||
        h > 16384)
        throw std::invalid_argument("--size: '" + s + "' is not WxH with 1 <= W, H <= 16384");
}

Scene loadSceneArg(const std::string& scene, const SceneLoadOptions& options) {
    if (scene.empty() || scene == "builtin:default") return makeDefaultScene();
    return loadScene(scene, options);
}

Camera resolveCamera(const CameraArgs& a, const Scene& scene) {
    int w = 0, h = 0;
    parseSize(a.size, w, h);
    Camera c = defaultCamera(scene, w, h);
    auto vec = [](const std::vector<double>& v) { return glm::dvec3(v[0], v[1], v[2]); };
    if (a.eye.size() == 3) c.eye = vec(a.eye);
    if (a.target.size() == 3) c.target = vec(a.target);
    if (a.up.size() == 3) c.up = vec(a.up);
    if (a.fov > 0) c.fovYDegrees = a.fov;
    validateCamera(c, scene);
    return c;
}

}  // namespace envlight::app
