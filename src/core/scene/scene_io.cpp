// Scene loaders: Wavefront OBJ + MTL (tinyobjloader) and glTF 2.0 (tinygltf). Debian ships
// both as shared libraries (libtinyobjloader.so, libtinygltf.so) with the implementation
// compiled in, so this file only includes the headers and links the libraries (no
// *_IMPLEMENTATION macro here).
//
// Files are untrusted: indices and accessor ranges are checked before use, and every failure
// becomes an InputError naming the file.
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <cstring>
#include <limits>
#include <optional>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/io/envmap_io.h"
#include "core/io/file_read.h"
#include "core/scene/scene.h"
#include "core/scene/scene_files.h"

namespace envlight {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) { detail::sceneFail(path, what); }

// A library message can span lines; ours are one line.
std::string oneLine(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s.size() > 300 ? s.substr(0, 300) + "..." : s;
}

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}


// ---------------------------------------------------------------------------------------------
// OBJ

// tinyobjloader fills roughness/metallic with 0 when an MTL has no Pr/Pm line, which would
// turn every plain OBJ material into a mirror; it also fills illum and Ks with 0 when absent,
// which would make every one of them Lambert. This reader loads the .mtl like the library's
// own file reader, and also notes which materials actually state Pr / Pm / illum / Ks.
class MtlReader : public tinyobj::MaterialReader {
public:
    explicit MtlReader(detail::SceneFiles& files) : files_(files) {}
    std::set<std::string> hasPr, hasPm, hasIllum, hasKs;
    std::vector<std::string> missing;

    bool operator()(const std::string& matId, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
        const std::optional<std::string> read = files_.readReference(matId, "material library", true);
        if (!read) {
            missing.push_back(matId);
            return false;  // the library carries on with default materials
        }
        const std::string& text = *read;
        std::istringstream lines(text);
        std::string line, current;
        while (std::getline(lines, line)) {
            std::istringstream ls(line);
            std::string key;
            ls >> key;
            if (key == "newmtl") {
                std::getline(ls >> std::ws, current);
                while (!current.empty() && (current.back() == '\r' || current.back() == ' ')) current.pop_back();
            } else if (key == "Pr") {
                hasPr.insert(current);
            } else if (key == "Pm") {
                hasPm.insert(current);
            } else if (key == "illum") {
                hasIllum.insert(current);
            } else if (key == "Ks") {
                hasKs.insert(current);
            }
        }
        std::istringstream stream(text);
        tinyobj::LoadMtl(matMap, materials, &stream, warn, err);
        return true;
    }

private:
    detail::SceneFiles& files_;
};

Scene loadObj(const std::string& path, detail::SceneFiles& files) {
    const std::string text = files.readScene();
    std::istringstream stream(text);
    MtlReader mtl(files);
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> objMaterials;
    std::string warn, err;
    const bool ok = tinyobj::LoadObj(&attrib, &shapes, &objMaterials, &warn, &err, &stream, &mtl, true, false);
    if (!ok) fail(path, "OBJ parse error: " + oneLine(err.empty() ? "unknown" : err));

    Scene scene;
    scene.source = path;
    for (const std::string& m : mtl.missing) scene.warnings.push_back(printable(path) + ": material library '" + printable(m) + "' not found; default materials used");
    scene.materials.push_back(Material{});  // 0: faces without a material
    for (const tinyobj::material_t& om : objMaterials) {
        Material m;
        m.baseColor = glm::clamp(glm::vec3(om.diffuse[0], om.diffuse[1], om.diffuse[2]), 0.0f, 1.0f);
        if (mtl.hasPr.count(om.name)) m.roughness = std::clamp(float(om.roughness), 0.0f, 1.0f);
        if (mtl.hasPm.count(om.name)) m.metallic = std::clamp(float(om.metallic), 0.0f, 1.0f);
        // The MTL spec's illum 0 (colour) and 1 (colour + ambient) have no highlight, and Ks 0 0 0
        // is a zero highlight: no specular lobe (Material::specular).
        const bool noHighlightModel = mtl.hasIllum.count(om.name) && (om.illum == 0 || om.illum == 1);
        const bool blackKs = mtl.hasKs.count(om.name) && om.specular[0] == 0 && om.specular[1] == 0 && om.specular[2] == 0;
        if (noHighlightModel || blackKs) m.specular = 0.0f;
        scene.materials.push_back(m);
    }

    const size_t nPos = attrib.vertices.size() / 3, nNrm = attrib.normals.size() / 3;
    for (const tinyobj::shape_t& shape : shapes) {
        const auto& idx = shape.mesh.indices;
        const size_t faces = shape.mesh.num_face_vertices.size();
        if (idx.size() != faces * 3) fail(path, "shape '" + shape.name + "' was not triangulated");
        // One Mesh per material used by this shape; vertices are unique (position, normal) pairs.
        std::map<int, Mesh> byMaterial;
        std::map<int, std::map<std::pair<int, int>, uint32_t>> vertexIds;
        std::map<int, bool> missingNormals;
        for (size_t f = 0; f < faces; ++f) {
            int mat = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
            if (mat < 0 || size_t(mat) >= objMaterials.size()) mat = -1;
            Mesh& mesh = byMaterial[mat];
            mesh.material = uint32_t(mat + 1);
            auto& ids = vertexIds[mat];
            for (int k = 0; k < 3; ++k) {
                const tinyobj::index_t& ix = idx[f * 3 + size_t(k)];
                if (ix.vertex_index < 0 || size_t(ix.vertex_index) >= nPos) fail(path, "vertex index out of range");
                int n = ix.normal_index;
                if (n >= 0 && size_t(n) >= nNrm) fail(path, "normal index out of range");
                if (n < 0) missingNormals[mat] = true;
                auto [it, inserted] = ids.emplace(std::make_pair(ix.vertex_index, n), uint32_t(mesh.positions.size()));
                if (inserted) {
                    const float* p = &attrib.vertices[size_t(ix.vertex_index) * 3];
                    mesh.positions.emplace_back(p[0], p[1], p[2]);
                    if (n >= 0) {
                        const float* q = &attrib.normals[size_t(n) * 3];
                        const glm::vec3 nv(q[0], q[1], q[2]);
                        const float len = glm::length(nv);
                        mesh.normals.push_back(len > 0 && std::isfinite(len) ? nv / len : glm::vec3(0, 1, 0));
                    } else {
                        mesh.normals.emplace_back(0, 1, 0);
                    }
                }
                mesh.indices.push_back(it->second);
            }
        }
        for (auto& [mat, mesh] : byMaterial) {
            if (missingNormals[mat]) {
                // Re-index by position alone so smoothing spans faces that share a vertex.
                Mesh smooth;
                smooth.material = mesh.material;
                std::map<int, uint32_t> byPos;
                for (size_t f = 0; f < faces; ++f) {
                    int m2 = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
                    if (m2 < 0 || size_t(m2) >= objMaterials.size()) m2 = -1;
                    if (m2 != mat) continue;
                    for (int k = 0; k < 3; ++k) {
                        const int v = idx[f * 3 + size_t(k)].vertex_index;
                        auto [it, inserted] = byPos.emplace(v, uint32_t(smooth.positions.size()));
                        if (inserted) {
                            const float* p = &attrib.vertices[size_t(v) * 3];
                            smooth.positions.emplace_back(p[0], p[1], p[2]);
                        }
                        smooth.indices.push_back(it->second);
                    }
                }
                computeVertexNormals(smooth);
                mesh = std::move(smooth);
            }
            if (!mesh.indices.empty()) scene.meshes.push_back(std::move(mesh));
        }
    }
    return scene;
}

// ---------------------------------------------------------------------------------------------
// glTF

// Textures are ignored, so skip decoding images (and do not fail on a missing image file).
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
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

// Reads accessor `index` as `comps` floats per element (VEC3 float), range-checked.
std::vector<glm::vec3> readVec3(const std::string& path, const tinygltf::Model& model, int index, const char* what) {
    if (index < 0 || size_t(index) >= model.accessors.size()) fail(path, std::string(what) + " accessor out of range");
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    if (acc.sparse.isSparse) fail(path, std::string("sparse ") + what + " accessors are not supported");
    if (acc.type != TINYGLTF_TYPE_VEC3 || acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(path, std::string(what) + " must be VEC3 float");
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size()) fail(path, "bufferView out of range");
    const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) fail(path, "buffer out of range");
    const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
    const size_t stride = view.byteStride ? view.byteStride : 12;
    const size_t start = view.byteOffset + acc.byteOffset;
    if (acc.count > 0 && (view.byteOffset + view.byteLength > data.size() || start + (acc.count - 1) * stride + 12 > view.byteOffset + view.byteLength))
        fail(path, std::string(what) + " accessor exceeds its buffer");
    std::vector<glm::vec3> out(acc.count);
    for (size_t i = 0; i < acc.count; ++i) std::memcpy(&out[i], data.data() + start + i * stride, 12);
    return out;
}

std::vector<uint32_t> readIndices(const std::string& path, const tinygltf::Model& model, int index) {
    if (index < 0 || size_t(index) >= model.accessors.size()) fail(path, "index accessor out of range");
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    if (acc.sparse.isSparse) fail(path, "sparse index accessors are not supported");
    size_t size = 0;
    switch (acc.componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
        default: fail(path, "indices must be unsigned byte, short or int");
    }
    if (acc.type != TINYGLTF_TYPE_SCALAR) fail(path, "indices must be SCALAR");
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size()) fail(path, "bufferView out of range");
    const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) fail(path, "buffer out of range");
    const std::vector<unsigned char>& data = model.buffers[size_t(view.buffer)].data;
    const size_t stride = view.byteStride ? view.byteStride : size;
    const size_t start = view.byteOffset + acc.byteOffset;
    if (acc.count > 0 && (view.byteOffset + view.byteLength > data.size() || start + (acc.count - 1) * stride + size > view.byteOffset + view.byteLength))
        fail(path, "index accessor exceeds its buffer");
    std::vector<uint32_t> out(acc.count);
    for (size_t i = 0; i < acc.count; ++i) {
        const unsigned char* p = data.data() + start + i * stride;
        uint32_t v = 0;
        if (size == 1) v = p[0];
        else if (size == 2) { uint16_t s; std::memcpy(&s, p, 2); v = s; }
        else std::memcpy(&v, p, 4);
        out[i] = v;
    }
    return out;
}

// Triangle list of a primitive's index stream (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN).
std::vector<uint32_t> triangulate(const std::vector<uint32_t>& in, int mode) {
    if (mode == TINYGLTF_MODE_TRIANGLES) return std::vector<uint32_t>(in.begin(), in.end() - std::ptrdiff_t(in.size() % 3));
    std::vector<uint32_t> out;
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
    size_t materialBase = 1;  // scene material 0 is the default for primitives without one

    void addMesh(int meshIndex, const glm::dmat4& xf) {
        if (meshIndex < 0 || size_t(meshIndex) >= model.meshes.size()) fail(path, "node mesh out of range");
        const glm::dmat3 nxf = glm::transpose(glm::inverse(glm::dmat3(xf)));
        for (const tinygltf::Primitive& prim : model.meshes[size_t(meshIndex)].primitives) {
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
                continue;  // points and lines have no surface
            const auto pos = prim.attributes.find("POSITION");
            if (pos == prim.attributes.end()) continue;
            Mesh mesh;
            for (const glm::vec3& p : readVec3(path, model, pos->second, "POSITION"))
                mesh.positions.push_back(glm::vec3(xf * glm::dvec4(glm::dvec3(p), 1.0)));
            std::vector<uint32_t> stream;
            if (prim.indices >= 0) {
                stream = readIndices(path, model, prim.indices);
            } else {
                stream.resize(mesh.positions.size());
                for (size_t i = 0; i < stream.size(); ++i) stream[i] = uint32_t(i);
            }
            mesh.indices = triangulate(stream, prim.mode);
            for (uint32_t i : mesh.indices)
                if (i >= mesh.positions.size()) fail(path, "index " + std::to_string(i) + " out of range");
            if (mesh.indices.empty()) continue;
            const auto nrm = prim.attributes.find("NORMAL");
            if (nrm != prim.attributes.end()) {
                const auto normals = readVec3(path, model, nrm->second, "NORMAL");
                if (normals.size() != mesh.positions.size()) fail(path, "NORMAL and POSITION counts differ");
                for (const glm::vec3& n : normals) {
                    const glm::dvec3 t = nxf * glm::dvec3(n);
                    const double len = glm::length(t);
                    mesh.normals.push_back(len > 0 && std::isfinite(len) ? glm::vec3(t / len) : glm::vec3(0, 1, 0));
                }
            } else {
                computeVertexNormals(mesh);
            }
            if (prim.material >= 0 && size_t(prim.material) >= model.materials.size()) fail(path, "material out of range");
            mesh.material = prim.material < 0 ? 0 : uint32_t(materialBase + size_t(prim.material));
            scene.meshes.push_back(std::move(mesh));
        }
    }

    void visit(int nodeIndex, const glm::dmat4& parent, std::vector<char>& onPath) {
        if (nodeIndex < 0 || size_t(nodeIndex) >= model.nodes.size()) fail(path, "node index out of range");
        if (onPath[size_t(nodeIndex)]) fail(path, "node hierarchy has a cycle");
        onPath[size_t(nodeIndex)] = 1;
        const tinygltf::Node& node = model.nodes[size_t(nodeIndex)];
        const glm::dmat4 xf = parent * nodeMatrix(node);
        if (node.mesh >= 0) addMesh(node.mesh, xf);
        for (int child : node.children) visit(child, xf, onPath);
        onPath[size_t(nodeIndex)] = 0;
    }
};

// KHR_materials_specular's specularFactor (default 1; anything but a finite number keeps it).
float specularFactor(const tinygltf::Material& gm) {
    const auto ext = gm.extensions.find("KHR_materials_specular");
    if (ext == gm.extensions.end() || !ext->second.IsObject() || !ext->second.Has("specularFactor")) return 1.0f;
    const tinygltf::Value& f = ext->second.Get("specularFactor");
    if (!f.IsNumber() || !std::isfinite(f.GetNumberAsDouble())) return 1.0f;
    return std::clamp(float(f.GetNumberAsDouble()), 0.0f, 1.0f);
}

// tinygltf reads buffers and images through these. The base folder given to tinygltf is empty,
// so `reference` arrives as written in the file (URL-decoded); SceneFiles resolves it.
struct GltfFs {
    detail::SceneFiles* files;
    std::string missing;  // a reference that does not exist (tinygltf reports it as an error or warning)
};
bool gltfFileExists(const std::string&, void*) { return true; }  // ReadWholeFile decides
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

Scene loadGltf(const std::string& path, bool binary, detail::SceneFiles& files) {
    const std::string bytes = files.readScene();
    if (bytes.size() > std::numeric_limits<unsigned>::max()) fail(path, "file too large");
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skipImage, nullptr);
    GltfFs gfs{&files, {}};
    loader.SetFsCallbacks(tinygltf::FsCallbacks{gltfFileExists, gltfExpandPath, gltfReadFile, gltfWriteFile, &gfs});
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                         unsigned(bytes.size()), "")
                           : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), "");
    if (!ok && !gfs.missing.empty()) fail(path, "uri '" + gfs.missing + "': no such file");
    if (!ok) fail(path, "glTF parse error: " + oneLine(err.empty() ? "unknown" : err));

    Scene scene;
    scene.source = path;
    if (!gfs.missing.empty()) scene.warnings.push_back(printable(path) + ": image uri '" + printable(gfs.missing) + "' not found (textures are not used)");
    scene.materials.push_back(Material{});
    for (const tinygltf::Material& gm : model.materials) {
        const auto& pbr = gm.pbrMetallicRoughness;
        Material m;
        if (pbr.baseColorFactor.size() >= 3)
            m.baseColor = glm::clamp(glm::vec3(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                               float(pbr.baseColorFactor[2])), 0.0f, 1.0f);
        m.roughness = std::clamp(float(pbr.roughnessFactor), 0.0f, 1.0f);
        m.metallic = std::clamp(float(pbr.metallicFactor), 0.0f, 1.0f);
        m.specular = specularFactor(gm);
        scene.materials.push_back(m);
    }
    GltfBuilder builder{path, model, scene};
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
    for (int r : roots) builder.visit(r, glm::dmat4(1.0), onPath);
    return scene;
}

}  // namespace

Scene loadScene(const std::string& path, const SceneLoadOptions& options) {
    const std::string ext = lowerExtension(path);
    Scene scene;
    detail::SceneFiles files(path, options);
    try {
        if (ext == ".obj") scene = loadObj(path, files);
        else if (ext == ".gltf") scene = loadGltf(path, false, files);
        else if (ext == ".glb") scene = loadGltf(path, true, files);
        else fail(path, "unsupported scene format '" + ext + "' (expected .obj, .gltf or .glb)");
    } catch (const InputError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {  // library exceptions (nlohmann::json, filesystem) never escape
        fail(path, oneLine(e.what()));
    }
    if (scene.triangleCount() == 0) fail(path, "no triangles");
    for (const Mesh& m : scene.meshes)
        for (const glm::vec3& p : m.positions)
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) fail(path, "non-finite vertex position");
    scene.computeBounds();
    scene.inputFiles = files.takeOpened();
    return scene;
}

}  // namespace envlight
