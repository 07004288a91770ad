// glTF 2.0 (.gltf, .glb) through tinygltf (Debian's libtinygltf.so; the fuzz build compiles it
// in, tools/fuzz/scene_libraries.cpp).
//
// The file is untrusted. Before tinygltf parses the JSON, its size and nesting depth are checked
// (tinygltf recurses once a level: 20k nested '[' overflowed the stack). tinygltf reads buffers
// and images through SceneFiles (the reference rules of scene.h). Every number that meets a size
// (accessor offsets, counts and strides, buffer view ranges, indices) is checked in overflow-free
// arithmetic before use, the node hierarchy is walked without recursion, and every mesh instance
// is paid for from the scene budget before it is read.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "core/io/envmap_io.h"
#include "core/io/file_read.h"
#include "core/scene/scene_io_detail.h"

namespace envlight::detail {
namespace {

float unitValue(double v, float fallback) { return std::isfinite(v) ? std::clamp(float(v), 0.0f, 1.0f) : fallback; }

// Size and nesting depth of a JSON text, counted outside strings. Linear, no allocation.
void checkJson(const std::string& path, std::string_view json) {
    if (json.size() > kMaxGltfJsonBytes)
        sceneFail(path, "glTF JSON of " + std::to_string(json.size()) + " bytes is larger than the limit of " +
                            std::to_string(kMaxGltfJsonBytes) + " bytes");
    int depth = 0;
    bool inString = false, escaped = false;
    for (const char c : json) {
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth)
                sceneFail(path, "glTF JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

uint32_t le32(const std::string& b, size_t at) {
    return uint32_t(uint8_t(b[at])) | uint32_t(uint8_t(b[at + 1])) << 8 | uint32_t(uint8_t(b[at + 2])) << 16 |
           uint32_t(uint8_t(b[at + 3])) << 24;
}

// The JSON chunk of a GLB file (header: magic, version, length; chunk: length, type, data).
void checkGlbJson(const std::string& path, const std::string& glb) {
    if (glb.size() < 20 || glb.compare(0, 4, "glTF") != 0) sceneFail(path, "not a GLB file (no glTF header)");
    const uint64_t length = le32(glb, 12);
    if (le32(glb, 16) != 0x4E4F534Au || length > glb.size() - 20) sceneFail(path, "GLB JSON chunk missing or truncated");
    checkJson(path, std::string_view(glb).substr(20, size_t(length)));
}

// Textures are ignored, so images are never decoded.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
}

// tinygltf reads buffers and images through these. The base folder given to tinygltf is empty,
// so `reference` arrives as written in the file (URL-decoded); SceneFiles resolves it.
struct GltfFs {
    SceneFiles* files;
    std::string missing;  // a reference that does not exist (tinygltf reports it as an error or warning)
};
bool gltfFileExists(const std::string&, void*) { return true; }  // gltfReadFile decides
std::string gltfExpandPath(const std::string& p, void*) { return p; }
bool gltfReadFile(std::vector<unsigned char>* out, std::string* err, const std::string& reference, void* user) {
    auto* fs = static_cast<GltfFs*>(user);
    const std::optional<std::string> bytes = fs->files->readReference(reference, "uri", true);
    if (!bytes) {
        if (fs->missing.empty()) fs->missing = reference;
        if (err) *err = "no such file";
        return false;
    }
    out->assign(bytes->begin(), bytes->end());
    return true;
}
bool gltfWriteFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "the loader writes nothing";
    return false;
}

glm::dmat4 nodeMatrix(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) {
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(c * 4 + r)];  // column-major
        return m;
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (node.translation.size() == 3) {
        t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
    }
    if (node.rotation.size() == 4) {  // glTF order x, y, z, w
        const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        r = glm::dmat4(glm::mat3_cast(glm::normalize(q)));
    }
    if (node.scale.size() == 3) {
        s[0][0] = node.scale[0], s[1][1] = node.scale[1], s[2][2] = node.scale[2];
    }
    return t * r * s;
}

bool addOk(uint64_t a, uint64_t b, uint64_t& sum) { return !__builtin_add_overflow(a, b, &sum); }
bool mulOk(uint64_t a, uint64_t b, uint64_t& product) { return !__builtin_mul_overflow(a, b, &product); }

// An accessor's elements: `count` elements of `elementBytes` bytes, `stride` apart from `first`.
struct ElementRange {
    const unsigned char* first = nullptr;
    size_t count = 0, stride = 0;
};

// Checks accessor `index` (not sparse, in a buffer view) and that all of its elements lie inside
// its buffer view and the view inside its buffer, in overflow-free arithmetic: the last element
// ends at byteOffset(view) + byteOffset(accessor) + (count - 1) * stride + elementBytes.
ElementRange accessorRange(const std::string& path, const tinygltf::Model& model, const tinygltf::Accessor& acc,
                           uint64_t elementBytes, const std::string& what) {
    if (acc.sparse.isSparse) sceneFail(path, "sparse " + what + " accessors are not supported");
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size())
        sceneFail(path, what + " accessor's bufferView out of range");
    const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) sceneFail(path, "bufferView's buffer out of range");
    const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
    uint64_t viewEnd = 0;
    if (!addOk(view.byteOffset, view.byteLength, viewEnd) || viewEnd > data.size())
        sceneFail(path, "bufferView (offset " + std::to_string(view.byteOffset) + ", length " +
                            std::to_string(view.byteLength) + ") exceeds its buffer of " + std::to_string(data.size()) +
                            " bytes");
    const uint64_t stride = view.byteStride ? view.byteStride : elementBytes;
    if (stride < elementBytes) sceneFail(path, what + " bufferView's byteStride is smaller than an element");
    ElementRange r;
    r.count = acc.count;
    r.stride = size_t(stride);
    if (acc.count == 0) return r;
    uint64_t span = 0, end = 0;
    if (!mulOk(acc.count - 1, stride, span) || !addOk(span, elementBytes, end) || !addOk(end, acc.byteOffset, end) ||
        end > view.byteLength)
        sceneFail(path, what + " accessor (offset " + std::to_string(acc.byteOffset) + ", count " +
                            std::to_string(acc.count) + ", stride " + std::to_string(stride) +
                            ") exceeds its bufferView of " + std::to_string(view.byteLength) + " bytes");
    r.first = data.data() + view.byteOffset + acc.byteOffset;
    return r;
}

const tinygltf::Accessor& accessorAt(const std::string& path, const tinygltf::Model& model, int index, const std::string& what) {
    if (index < 0 || size_t(index) >= model.accessors.size()) sceneFail(path, what + " accessor out of range");
    return model.accessors[size_t(index)];
}

std::vector<glm::vec3> readVec3(const std::string& path, const tinygltf::Model& model, const tinygltf::Accessor& acc,
                                const std::string& what) {
    if (acc.type != TINYGLTF_TYPE_VEC3 || acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        sceneFail(path, what + " must be VEC3 float");
    const ElementRange r = accessorRange(path, model, acc, 12, what);
    std::vector<glm::vec3> out(r.count);
    for (size_t i = 0; i < r.count; ++i) std::memcpy(&out[i], r.first + i * r.stride, 12);
    return out;
}

size_t indexBytes(const std::string& path, const tinygltf::Accessor& acc) {
    if (acc.type != TINYGLTF_TYPE_SCALAR) sceneFail(path, "indices must be SCALAR");
    switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return 4;
        default: sceneFail(path, "indices must be unsigned byte, short or int");
    }
}

std::vector<uint32_t> readIndices(const std::string& path, const tinygltf::Model& model, const tinygltf::Accessor& acc) {
    const size_t size = indexBytes(path, acc);
    const ElementRange r = accessorRange(path, model, acc, size, "index");
    std::vector<uint32_t> out(r.count);
    for (size_t i = 0; i < r.count; ++i) {
        const unsigned char* p = r.first + i * r.stride;
        if (size == 1) {
            out[i] = p[0];
        } else if (size == 2) {
            uint16_t s;
            std::memcpy(&s, p, 2);
            out[i] = s;
        } else {
            std::memcpy(&out[i], p, 4);
        }
    }
    return out;
}

// Triangles in a primitive's index stream of n entries (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN).
uint64_t triangleCount(uint64_t n, int mode) { return mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : (n < 3 ? 0 : n - 2); }

std::vector<uint32_t> triangulate(const std::vector<uint32_t>& in, int mode) {
    if (mode == TINYGLTF_MODE_TRIANGLES) return std::vector<uint32_t>(in.begin(), in.end() - std::ptrdiff_t(in.size() % 3));
    std::vector<uint32_t> out;
    out.reserve(size_t(triangleCount(in.size(), mode)) * 3);
    for (size_t i = 2; i < in.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            if (i % 2 == 0) out.insert(out.end(), {in[i - 2], in[i - 1], in[i]});
            else out.insert(out.end(), {in[i - 1], in[i - 2], in[i]});
        } else {  // fan
            out.insert(out.end(), {in[0], in[i - 1], in[i]});
        }
    }
    return out;
}

struct GltfBuilder {
    const std::string& path;
    const tinygltf::Model& model;
    Scene& scene;
    SceneBudget& budget;
    size_t materialBase = 1;  // scene material 0 is the default for primitives without one

    void addMesh(int meshIndex, const glm::dmat4& xf) {
        if (meshIndex < 0 || size_t(meshIndex) >= model.meshes.size()) sceneFail(path, "node mesh out of range");
        const glm::dmat3 nxf = glm::transpose(glm::inverse(glm::dmat3(xf)));
        for (const tinygltf::Primitive& prim : model.meshes[size_t(meshIndex)].primitives) {
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
                continue;  // points and lines have no surface
            const auto pos = prim.attributes.find("POSITION");
            if (pos == prim.attributes.end()) continue;
            const tinygltf::Accessor& posAcc = accessorAt(path, model, pos->second, "POSITION");
            const tinygltf::Accessor* idxAcc = prim.indices >= 0 ? &accessorAt(path, model, prim.indices, "index") : nullptr;
            // Paid for before anything is read: the counts are the file's word, the budget ours.
            budget.takeMesh(posAcc.count, triangleCount(idxAcc ? idxAcc->count : posAcc.count, prim.mode));
            Mesh mesh;
            const std::vector<glm::vec3> local = readVec3(path, model, posAcc, "POSITION");
            mesh.positions.reserve(local.size());
            for (const glm::vec3& p : local) mesh.positions.push_back(glm::vec3(xf * glm::dvec4(glm::dvec3(p), 1.0)));
            std::vector<uint32_t> stream;
            if (idxAcc) {
                stream = readIndices(path, model, *idxAcc);
            } else {
                stream.resize(mesh.positions.size());
                for (size_t i = 0; i < stream.size(); ++i) stream[i] = uint32_t(i);
            }
            mesh.indices = triangulate(stream, prim.mode);
            for (uint32_t i : mesh.indices)
                if (i >= mesh.positions.size())
                    sceneFail(path, "index " + std::to_string(i) + " out of range (" + std::to_string(mesh.positions.size()) +
                                        " vertices)");
            if (mesh.indices.empty()) continue;
            const auto nrm = prim.attributes.find("NORMAL");
            if (nrm != prim.attributes.end()) {
                const tinygltf::Accessor& nrmAcc = accessorAt(path, model, nrm->second, "NORMAL");
                if (nrmAcc.count != posAcc.count) sceneFail(path, "NORMAL and POSITION counts differ");
                for (const glm::vec3& n : readVec3(path, model, nrmAcc, "NORMAL")) {
                    const glm::dvec3 t = nxf * glm::dvec3(n);
                    const double len = glm::length(t);
                    mesh.normals.push_back(len > 0 && std::isfinite(len) ? glm::vec3(t / len) : glm::vec3(0, 1, 0));
                }
            } else {
                computeVertexNormals(mesh);
            }
            if (prim.material >= 0 && size_t(prim.material) >= model.materials.size()) sceneFail(path, "material out of range");
            mesh.material = prim.material < 0 ? 0 : uint32_t(materialBase + size_t(prim.material));
            scene.meshes.push_back(std::move(mesh));
        }
    }

    // Depth first from `root` with an explicit stack (a chain of 40k nodes is fine); every visit
    // is paid for (a DAG reaches a node once a path), and a node on the current path again is a cycle.
    void walk(int root, std::vector<char>& onPath) {
        struct Frame {
            int node;
            glm::dmat4 xf;
            size_t nextChild = 0;
        };
        std::vector<Frame> stack;
        auto enter = [&](int node, const glm::dmat4& parent) {
            if (node < 0 || size_t(node) >= model.nodes.size()) sceneFail(path, "node index out of range");
            if (onPath[size_t(node)]) sceneFail(path, "node hierarchy has a cycle");
            budget.takeNodeVisit();
            onPath[size_t(node)] = 1;
            const tinygltf::Node& n = model.nodes[size_t(node)];
            const glm::dmat4 xf = parent * nodeMatrix(n);
            if (n.mesh >= 0) addMesh(n.mesh, xf);
            stack.push_back({node, xf});
        };
        enter(root, glm::dmat4(1.0));
        while (!stack.empty()) {
            Frame& top = stack.back();
            const std::vector<int>& children = model.nodes[size_t(top.node)].children;
            if (top.nextChild < children.size()) {
                const int child = children[top.nextChild++];
                const glm::dmat4 xf = top.xf;  // `top` dies when the stack grows
                enter(child, xf);
            } else {
                onPath[size_t(top.node)] = 0;
                stack.pop_back();
            }
        }
    }
};

// KHR_materials_specular's specularFactor (default 1; anything but a finite number keeps it).
float specularFactor(const tinygltf::Material& gm) {
    const auto ext = gm.extensions.find("KHR_materials_specular");
    if (ext == gm.extensions.end() || !ext->second.IsObject() || !ext->second.Has("specularFactor")) return 1.0f;
    const tinygltf::Value& f = ext->second.Get("specularFactor");
    return f.IsNumber() ? unitValue(f.GetNumberAsDouble(), 1.0f) : 1.0f;
}

}  // namespace

Scene loadGltf(SceneFiles& files, SceneBudget& budget, bool binary) {
    const std::string& path = files.scenePath();
    const std::string bytes = files.readScene();
    if (binary) checkGlbJson(path, bytes);
    else checkJson(path, bytes);
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skipImage, nullptr);
    GltfFs gfs{&files, {}};
    loader.SetFsCallbacks(tinygltf::FsCallbacks{gltfFileExists, gltfExpandPath, gltfReadFile, gltfWriteFile, &gfs});
    tinygltf::Model model;
    std::string err, warn;
    // kMaxSceneFileBytes keeps the size within tinygltf's unsigned int.
    const unsigned size = unsigned(bytes.size());
    const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()), size, "")
                           : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size, "");
    if (!ok && !gfs.missing.empty()) sceneFail(path, "uri '" + gfs.missing + "': no such file");
    if (!ok) sceneFail(path, "glTF parse error: " + oneLine(err.empty() ? "unknown" : err));

    Scene scene;
    scene.source = path;
    if (!gfs.missing.empty())
        scene.warnings.push_back(printable(path) + ": image uri '" + printable(gfs.missing) + "' not found (textures are not used)");
    scene.materials.push_back(Material{});
    for (const tinygltf::Material& gm : model.materials) {
        const auto& pbr = gm.pbrMetallicRoughness;
        Material m;
        if (pbr.baseColorFactor.size() >= 3)
            m.baseColor = {unitValue(pbr.baseColorFactor[0], m.baseColor.x), unitValue(pbr.baseColorFactor[1], m.baseColor.y),
                           unitValue(pbr.baseColorFactor[2], m.baseColor.z)};
        m.roughness = unitValue(pbr.roughnessFactor, m.roughness);
        m.metallic = unitValue(pbr.metallicFactor, m.metallic);
        m.specular = specularFactor(gm);
        scene.materials.push_back(m);
    }
    GltfBuilder builder{path, model, scene, budget};
    std::vector<char> onPath(model.nodes.size(), 0);
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const size_t s = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? size_t(model.defaultScene) : 0;
        roots = model.scenes[s].nodes;
    } else {
        // No scene: every node that is nobody's child is a root.
        std::vector<char> isChild(model.nodes.size(), 0);
        for (const auto& n : model.nodes)
            for (int c : n.children)
                if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = 1;
        for (size_t i = 0; i < model.nodes.size(); ++i)
            if (!isChild[i]) roots.push_back(int(i));
    }
    for (int r : roots) builder.walk(r, onPath);
    return scene;
}

}  // namespace envlight::detail
