// Wavefront OBJ + MTL through tinyobjloader (Debian's libtinyobjloader.so; the fuzz build
// compiles it in, tools/fuzz/scene_libraries.cpp).
//
// The file is untrusted. Before the library parses it, a linear pre-scan counts what the parse
// will allocate (vertices, face corners, groups) against the scene budget, since the library
// itself has no limits. Faces are loaded untriangulated (the library's triangulation takes
// quadratic time in a face's corners, and it keeps a face's size in a byte) and triangulated here
// in linear time; faces of more than 255 corners are fanned in the text before it sees them, and
// its skin-weight extension's lines (vw), which envlight does not use and whose joint ids it
// converts from any real to int (undefined beyond int's range: found by the scene fuzzer), are
// blanked.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "core/io/envmap_io.h"
#include "core/io/file_read.h"
#include "core/scene/scene_io_detail.h"

namespace envlight::detail {
namespace {

// tinyobjloader's lexing: lines end at \n or \r, words are separated by blanks and tabs.
bool isBlank(char c) { return c == ' ' || c == '\t'; }
bool isLineEnd(char c) { return c == '\n' || c == '\r'; }

// Calls f(line) for each line of `text`.
template <class F>
void forEachLine(std::string_view text, F f) {
    size_t at = 0;
    while (at < text.size()) {
        size_t end = at;
        while (end < text.size() && !isLineEnd(text[end])) ++end;
        f(text.substr(at, end - at));
        at = end + 1;
    }
}

// The words of a line (the first is the keyword).
std::vector<std::string_view> words(std::string_view line) {
    std::vector<std::string_view> out;
    for (size_t q = 0; q < line.size();) {
        while (q < line.size() && isBlank(line[q])) ++q;
        const size_t start = q;
        while (q < line.size() && !isBlank(line[q])) ++q;
        if (q > start) out.push_back(line.substr(start, q - start));
    }
    return out;
}

std::string_view firstWord(std::string_view line) {
    size_t p = 0;
    while (p < line.size() && isBlank(line[p])) ++p;
    size_t k = p;
    while (k < line.size() && !isBlank(line[k])) ++k;
    return line.substr(p, k - p);
}

// Lines whose first word is `keyword`.
uint64_t countKeyword(std::string_view text, std::string_view keyword) {
    uint64_t n = 0;
    forEachLine(text, [&](std::string_view line) { n += firstWord(line) == keyword; });
    return n;
}

// tinyobjloader keeps a face's corner count in one byte (mesh_t::num_face_vertices).
constexpr size_t kMaxLibraryFaceCorners = 255;

// What tinyobj will allocate for an OBJ text, counted line by line as it lexes.
struct ObjCounts {
    uint64_t positions = 0, normals = 0, texcoords = 0;  // v, vn, vt (and vp, vw) lines
    uint64_t corners = 0;                                // corners of f, l and p lines
    uint64_t triangles = 0;                              // after triangulation
    uint64_t groups = 0;                                 // o, g, usemtl lines
    bool bigFaces = false;                               // a face of more than 255 corners
    bool skinWeights = false;                            // a vw line
};

ObjCounts countObj(std::string_view text) {
    ObjCounts c;
    forEachLine(text, [&](std::string_view line) {
        const std::string_view key = firstWord(line);
        if (key == "v") ++c.positions;
        else if (key == "vn") ++c.normals;
        else if (key == "vt" || key == "vp" || key == "vw") {
            ++c.texcoords;
            c.skinWeights = c.skinWeights || key == "vw";
        }
        else if (key == "o" || key == "g" || key.substr(0, 6) == "usemtl") ++c.groups;
        else if (key == "f" || key == "l" || key == "p") {
            const uint64_t n = words(line).size() - 1;
            c.corners += n;
            if (key == "f" && n >= 3) c.triangles += n - 2;
            if (key == "f" && n > kMaxLibraryFaceCorners) c.bigFaces = true;
        }
    });
    return c;
}

// `text` as the library may see it: every face of more than 255 corners written as the triangle
// fan from its first corner ("f a b c d ..." -> "f a b c", "f a c d", ...), corners kept word for
// word, so that it never sees a face it cannot count; every vw line left empty (the line's
// number kept for its messages). Linear in the size of the text.
std::string forLibrary(std::string_view text) {
    std::string out;
    out.reserve(text.size() * 2);
    forEachLine(text, [&](std::string_view line) {
        if (firstWord(line) == "vw") {
            out.append("\n");
            return;
        }
        if (firstWord(line) == "f") {
            const std::vector<std::string_view> w = words(line);
            if (w.size() - 1 > kMaxLibraryFaceCorners) {
                for (size_t i = 2; i + 1 < w.size(); ++i)
                    out.append("f ").append(w[1]).append(" ").append(w[i]).append(" ").append(w[i + 1]).append("\n");
                return;
            }
        }
        out.append(line).append("\n");
    });
    return out;
}

void checkCounts(const std::string& path, const ObjCounts& c, const SceneLoadOptions& o) {
    auto over = [&](uint64_t n, uint64_t limit, const char* what) {
        if (n > limit)
            sceneFail(path, std::to_string(n) + " " + what + ": more than the limit of " + std::to_string(limit));
    };
    over(c.positions, o.maxVertices, "vertex positions (v)");
    over(c.normals, o.maxVertices, "normals (vn)");
    over(c.texcoords, o.maxVertices, "texture coordinates (vt)");
    over(c.triangles, o.maxTriangles, "triangles");
    over(c.corners, 3 * o.maxTriangles, "face, line and point corners");
    over(c.groups, kMaxObjGroups, "groups (o, g, usemtl)");
}

float unitValue(double v, float fallback) { return std::isfinite(v) ? std::clamp(float(v), 0.0f, 1.0f) : fallback; }
glm::vec3 unitColor(double r, double g, double b, glm::vec3 fallback) {
    return {unitValue(r, fallback.x), unitValue(g, fallback.y), unitValue(b, fallback.z)};
}

// tinyobjloader fills roughness/metallic with 0 when an MTL has no Pr/Pm line, which would
// turn every plain OBJ material into a mirror; it also fills illum and Ks with 0 when absent,
// which would make every one of them Lambert. This reader loads the .mtl like the library's
// own file reader, and also notes which materials actually state Pr / Pm / illum / Ks.
class MtlReader : public tinyobj::MaterialReader {
public:
    explicit MtlReader(SceneFiles& files) : files_(files) {}
    std::set<std::string> hasPr, hasPm, hasIllum, hasKs;
    std::vector<std::string> missing;
    uint64_t materialsSeen = 0;

    bool operator()(const std::string& matId, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
        const std::optional<std::string> read = files_.readReference(matId, "material library", true);
        if (!read) {
            missing.push_back(matId);
            return false;  // the library carries on with default materials
        }
        const std::string& text = *read;
        // Counted before the library sees them: a material costs it about a kilobyte.
        materialsSeen += countKeyword(text, "newmtl");
        if (materialsSeen > kMaxObjMaterials)
            sceneFail(files_.scenePath(), "material library '" + matId + "': more than " +
                                              std::to_string(kMaxObjMaterials) + " materials");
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
    SceneFiles& files_;
};

// A polygon's triangles, as corner numbers 0..n-1: a quad split along its shorter diagonal (as
// tinyobjloader does), a larger polygon fanned from corner 0. Linear in n.
template <class Emit>
void triangulatePolygon(size_t n, const glm::vec3* corner, Emit emit) {
    if (n == 4) {
        const float d02 = glm::dot(corner[2] - corner[0], corner[2] - corner[0]);
        const float d13 = glm::dot(corner[3] - corner[1], corner[3] - corner[1]);
        if (d02 <= d13 || !std::isfinite(d13)) emit(0, 1, 2), emit(0, 2, 3);
        else emit(0, 1, 3), emit(1, 2, 3);
        return;
    }
    for (size_t i = 1; i + 1 < n; ++i) emit(0, i, i + 1);
}

// Builds the meshes of one shape: one Mesh per material used, in material order (faces without
// one first), each with its faces in file order; vertices unique (position, normal) pairs, or
// unique positions (smoothed normals computed) where a corner has no normal. The faces are
// bucketed by material in one pass, so that the time grows with the faces, not with materials
// x faces (an MTL may name 65536 materials).
void addShape(const std::string& path, const tinyobj::shape_t& shape, const tinyobj::attrib_t& attrib,
              size_t materialCount, Scene& scene, SceneBudget& budget) {
    const size_t nPos = attrib.vertices.size() / 3, nNrm = attrib.normals.size() / 3;
    const auto& idx = shape.mesh.indices;
    const auto& counts = shape.mesh.num_face_vertices;
    struct Bucket {
        bool smoothed = false;                         // some corner lacks a normal
        std::vector<std::pair<size_t, size_t>> faces;  // first corner in idx, corners (>= 3)
    };
    // Check every index first, and whether each material's faces all have normals.
    std::map<int, Bucket> buckets;  // material -> its faces
    size_t at = 0;
    for (size_t f = 0; f < counts.size(); ++f) {
        const size_t n = counts[f];
        if (n > idx.size() - at) sceneFail(path, "face corners disagree with the face sizes");
        int mat = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
        if (mat < 0 || size_t(mat) >= materialCount) mat = -1;
        Bucket& bucket = buckets[mat];
        for (size_t k = 0; k < n; ++k) {
            const tinyobj::index_t& ix = idx[at + k];
            if (ix.vertex_index < 0 || size_t(ix.vertex_index) >= nPos) sceneFail(path, "vertex index out of range");
            if (ix.normal_index >= 0 && size_t(ix.normal_index) >= nNrm) sceneFail(path, "normal index out of range");
            if (ix.normal_index < 0) bucket.smoothed = true;
        }
        if (n >= 3) bucket.faces.emplace_back(at, n);
        at += n;
    }
    for (const auto& [mat, bucket] : buckets) {
        const bool smoothed = bucket.smoothed;
        Mesh mesh;
        mesh.material = uint32_t(mat + 1);
        std::unordered_map<uint64_t, uint32_t> ids;  // (position, normal) or position -> vertex
        std::vector<uint32_t> face;
        std::vector<glm::vec3> cornerPos;
        for (const auto& [first, n] : bucket.faces) {
            face.clear();
            cornerPos.clear();
            for (size_t k = 0; k < n; ++k) {
                const tinyobj::index_t& ix = idx[first + k];
                const int nrm = smoothed ? -1 : ix.normal_index;
                const uint64_t key = uint64_t(uint32_t(ix.vertex_index)) << 32 | uint32_t(nrm + 1);
                const float* p = &attrib.vertices[size_t(ix.vertex_index) * 3];
                auto [it, inserted] = ids.emplace(key, uint32_t(mesh.positions.size()));
                if (inserted) {
                    mesh.positions.emplace_back(p[0], p[1], p[2]);
                    if (!smoothed) {
                        const float* q = &attrib.normals[size_t(nrm) * 3];
                        const glm::vec3 nv(q[0], q[1], q[2]);
                        const float len = glm::length(nv);
                        mesh.normals.push_back(len > 0 && std::isfinite(len) ? nv / len : glm::vec3(0, 1, 0));
                    }
                }
                face.push_back(it->second);
                cornerPos.emplace_back(p[0], p[1], p[2]);
            }
            triangulatePolygon(n, cornerPos.data(), [&](size_t a, size_t b, size_t c) {
                mesh.indices.insert(mesh.indices.end(), {face[a], face[b], face[c]});
            });
        }
        if (mesh.indices.empty()) continue;
        budget.takeMesh(mesh.positions.size(), mesh.triangleCount());
        if (smoothed) computeVertexNormals(mesh);
        scene.meshes.push_back(std::move(mesh));
    }
}

}  // namespace

Scene loadObj(SceneFiles& files, SceneBudget& budget) {
    const std::string& path = files.scenePath();
    std::string text = files.readScene();
    const ObjCounts counts = countObj(text);
    checkCounts(path, counts, budget.options());
    if (counts.bigFaces || counts.skinWeights) text = forLibrary(text);
    std::istringstream stream(text);
    MtlReader mtl(files);
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> objMaterials;
    std::string warn, err;
    const bool ok = tinyobj::LoadObj(&attrib, &shapes, &objMaterials, &warn, &err, &stream, &mtl,
                                     /*triangulate=*/false, /*default_vcols_fallback=*/false);
    if (!ok) sceneFail(path, "OBJ parse error: " + oneLine(err.empty() ? "unknown" : err));

    Scene scene;
    scene.source = path;
    for (const std::string& m : mtl.missing)
        scene.warnings.push_back(printable(path) + ": material library '" + printable(m) + "' not found; default materials used");
    scene.materials.push_back(Material{});  // 0: faces without a material
    for (const tinyobj::material_t& om : objMaterials) {
        Material m;
        m.baseColor = unitColor(om.diffuse[0], om.diffuse[1], om.diffuse[2], m.baseColor);
        if (mtl.hasPr.count(om.name)) m.roughness = unitValue(om.roughness, m.roughness);
        if (mtl.hasPm.count(om.name)) m.metallic = unitValue(om.metallic, m.metallic);
        // The MTL spec's illum 0 (colour) and 1 (colour + ambient) have no highlight, and Ks 0 0 0
        // is a zero highlight: no specular lobe (Material::specular).
        const bool noHighlightModel = mtl.hasIllum.count(om.name) && (om.illum == 0 || om.illum == 1);
        const bool blackKs = mtl.hasKs.count(om.name) && om.specular[0] == 0 && om.specular[1] == 0 && om.specular[2] == 0;
        if (noHighlightModel || blackKs) m.specular = 0.0f;
        scene.materials.push_back(m);
    }

    for (const tinyobj::shape_t& shape : shapes) addShape(path, shape, attrib, objMaterials.size(), scene, budget);
    return scene;
}

}  // namespace envlight::detail
