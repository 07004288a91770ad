// A Vulkan-free scene description shared by the raster renderer (src/gpu/raster/raster.h) and the
// Monte Carlo reference renderer: triangle meshes with per-vertex normals, metallic-roughness
// materials, and a pinhole camera. World frame = the lat-long frame of frame.h (+Y up), so a
// light's direction and a camera ray index the environment map the same way.
//
// Loaders (Wavefront OBJ + MTL, glTF 2.0 .gltf/.glb) treat files as untrusted: every failure is an
// InputError (core/io/envmap_io.h) with a one-line message that names the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace envlight {

// glTF-style metallic-roughness. roughness is perceptual (alpha = roughness^2 in GGX).
// specular weighs the dielectric part's GGX lobe, as glTF KHR_materials_specular's
// specularFactor (core/render/brdf.h): 1 is the usual F0 = 0.04 coat, 0 with metallic 0 is a pure
// Lambert surface (no specular lobe at all: MTL illum 0 / 1 or Ks 0 0 0, specularFactor 0).
struct Material {
    glm::vec3 baseColor{0.8f};
    float roughness = 1.0f;
    float metallic = 0.0f;
    float specular = 1.0f;
};

// Triangles: indices.size() is a multiple of 3, every index < positions.size(); normals has one
// unit normal per position. Winding is not relied on (renderers light both sides).
struct Mesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<uint32_t> indices;
    uint32_t material = 0;  // index into Scene::materials
    size_t triangleCount() const { return indices.size() / 3; }
};

struct Scene {
    std::vector<Mesh> meshes;
    std::vector<Material> materials;  // never empty after loadScene / makeDefaultScene
    glm::vec3 boundsMin{0.0f}, boundsMax{0.0f};  // axis-aligned, over every position
    std::string source;                          // a file path, or "builtin:default"
    std::vector<std::string> warnings;           // non-fatal loader notes (e.g. a missing .mtl)
    // Every file the load read, as canonical paths (absolute, symlinks resolved): the scene file
    // first, then the MTL libraries, glTF buffers and images it refers to. Empty for the
    // built-in scene. Writers refuse an output that is one of these.
    std::vector<std::string> inputFiles;

    size_t triangleCount() const;
    void computeBounds();
};

struct Camera {
    glm::dvec3 eye{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};
    double fovYDegrees = 40;  // full vertical field of view
    int width = 960, height = 540;
};

// Camera ray through image point (px, py) in pixels (pixel (x, y)'s centre is (x + 0.5, y + 0.5),
// row 0 at the top): glm::lookAt(eye, target, up) + a vertical fov of fovYDegrees, aspect
// width / height (the raster's view and projection, Vulkan's y-down framebuffer).
glm::dvec3 cameraRayDirection(const Camera& camera, double px, double py);

// The embedded scene: a 400 x 400 ground plane (y = 0) and five objects standing on it, close
// enough that they shadow the ground and each other:
//   sphere (glossy red dielectric, roughness 0.2), torus standing on its rim (rough gold metal,
//   roughness 0.35), a rotated box (diffuse 0.8), a bowl (a thick hemispherical shell, open at
//   the top: a concavity that shadows itself; diffuse 0.8) and an arch (two pillars and a
//   lintel; diffuse light blue). Every object is a closed (watertight) mesh; the ground is not.
// source = "builtin:default". About 12k triangles.
Scene makeDefaultScene();

// A camera framing the scene. For the builtin scene, a fixed view from the front right, a little
// above (45 degree fov), chosen so the shadows of the default sky's sun (builtin:sky) fall across
// the view and the sky shows above the horizon; for any
// other scene, the bounding sphere seen from direction (0.6, 0.5, 1) with a 40 degree fov.
Camera defaultCamera(const Scene& scene, int width, int height);

// Scene limits. Scene files and the files they refer to are untrusted: the loaders refuse
// (InputError, naming the limit) whatever would pass these or SceneLoadOptions' counts, so that
// a load's memory and time stay bounded (about 2 GB and a few seconds at the default counts)
// whatever the numbers in a file say.
constexpr uint64_t kMaxSceneFileBytes = uint64_t(512) << 20;       // the .obj / .gltf / .glb file
constexpr uint64_t kMaxReferencedFileBytes = uint64_t(512) << 20;  // each mtllib, buffer, image
constexpr uint64_t kMaxReferencedTotalBytes = uint64_t(1) << 30;   // all of those together
constexpr uint64_t kMaxGltfJsonBytes = uint64_t(64) << 20;         // the JSON of a .gltf or .glb
constexpr int kMaxJsonDepth = 64;                                  // nesting of [ and { in it
constexpr uint64_t kMaxObjMaterials = 65536;                       // newmtl in all MTL files
constexpr uint64_t kMaxObjGroups = 1'000'000;                      // o, g and usemtl lines

struct SceneLoadOptions {
    // Files a scene refers to (OBJ mtllib, glTF buffer and image uris) must resolve, symlinks
    // followed, inside the scene file's folder; set this to allow any folder (the command line's
    // --scene-refs-anywhere). Absolute and ../ references are refused otherwise.
    bool allowReferencesOutsideFolder = false;
    // Totals over the whole scene, glTF instances counted (a mesh used by three nodes counts
    // three times). OBJ files are counted before they are parsed (v / vn / vt lines, triangles
    // after triangulation), glTF accessors before they are read. 4 M keeps a render's memory
    // near 1 GB and, on lavapipe on 2 cores, its time under about a minute.
    uint64_t maxTriangles = 4'000'000;
    uint64_t maxVertices = 4'000'000;
    uint64_t maxMeshes = 100'000;
    // glTF node visits while walking the hierarchy: a node reached along two paths counts twice,
    // so a DAG of 40 nodes that each list the next twice (2^40 paths) stops here.
    uint64_t maxNodeVisits = 1'000'000;
};

// Loads by extension (case-insensitive): .obj (Wavefront, with its mtllib .mtl files: Kd ->
// baseColor, Pr -> roughness, Pm -> metallic where present, else the Material defaults;
// specular 0 (pure Lambert) for illum 0 or 1 (the MTL spec's no-highlight models) or Ks 0 0 0),
// .gltf / .glb (glTF 2.0: the default scene's node hierarchy with transforms applied;
// triangle primitives only; pbrMetallicRoughness baseColorFactor / roughnessFactor /
// metallicFactor, KHR_materials_specular specularFactor -> specular; textures are ignored;
// primitives without a material get Material{}).
// OBJ polygons: quads split along their shorter diagonal, larger polygons fanned from their
// first corner (exact for convex polygons; linear time whatever the size).
// Missing normals are computed (area-weighted smooth normals over shared vertices; meshes that
// share no vertices therefore get flat normals). Throws InputError: missing or unreadable file,
// a referenced file that breaks the rules above, parse error, unsupported extension,
// out-of-range indices or byte ranges, a limit passed, no triangles at all.
Scene loadScene(const std::string& path, const SceneLoadOptions& options = {});

// Fills mesh.normals with area-weighted vertex normals (each triangle adds its unnormalised
// cross product to its three vertices); vertices of degenerate triangles only get +Y.
void computeVertexNormals(Mesh& mesh);

// Throws InputError unless the camera can render the scene:
//   fov in (0, 180) degrees; width, height > 0; |target - eye| > 0; up not parallel to the view
//   direction (|cross| > 1e-6 |up| |view|); finite values; and the eye not inside any closed
//   mesh. "Closed": after welding bit-identical positions, every edge is shared by exactly two
//   triangles. "Inside": the eye lies in the mesh's bounding box and a majority of three rays
//   (fixed, non-axis-aligned directions) cross the surface an odd number of times. Open meshes
//   (a ground plane, a single-sided wall) have no inside and are not checked.
void validateCamera(const Camera& camera, const Scene& scene);

}  // namespace envlight
