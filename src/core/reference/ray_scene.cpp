#include "core/reference/ray_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

namespace envlight {

namespace {
std::string errorName(RTCError e) {
    switch (e) {
        case RTC_ERROR_NONE: return "none";
        case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
        case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
        case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
        case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
        case RTC_ERROR_CANCELLED: return "cancelled";
        default: return "unknown error";
    }
}

void check(RTCDevice device, const char* what) {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree: ") + what + ": " + errorName(e));
}

float clampFar(double t) { return t >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity() : float(t); }
}  // namespace

struct RayScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

RayScene::RayScene(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
    // "verbose=0": Embree prints nothing; threads for the BVH build come from its own pool.
    impl_->device = rtcNewDevice("verbose=0");
    if (!impl_->device) throw std::runtime_error("Embree: cannot create a device: " + errorName(rtcGetDeviceError(nullptr)));
    impl_->scene = rtcNewScene(impl_->device);
    check(impl_->device, "rtcNewScene");
    rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
    double maxAbs = 1.0;
    for (uint32_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        for (const glm::vec3& p : mesh.positions)
            maxAbs = std::max({maxAbs, double(std::fabs(p.x)), double(std::fabs(p.y)), double(std::fabs(p.z))});
        const size_t nt = mesh.indices.size() / 3;
        RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        check(impl_->device, "rtcNewGeometry");
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), std::max<size_t>(mesh.positions.size(), 1)));
        auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(uint32_t), std::max<size_t>(nt, 1)));
        if (!vb || !ib) {
            rtcReleaseGeometry(g);
            check(impl_->device, "rtcSetNewGeometryBuffer");
            throw std::runtime_error("Embree: cannot allocate geometry buffers");
        }
        std::memset(vb, 0, 3 * sizeof(float) * std::max<size_t>(mesh.positions.size(), 1));
        std::memset(ib, 0, 3 * sizeof(uint32_t) * std::max<size_t>(nt, 1));
        for (size_t i = 0; i < mesh.positions.size(); ++i) {
            vb[3 * i] = mesh.positions[i].x;
            vb[3 * i + 1] = mesh.positions[i].y;
            vb[3 * i + 2] = mesh.positions[i].z;
        }
        std::copy(mesh.indices.begin(), mesh.indices.begin() + std::ptrdiff_t(nt * 3), ib);
        rtcCommitGeometry(g);
        // Geometry ids are the mesh indices: attach in order, one per mesh (empty ones too).
        const unsigned id = rtcAttachGeometry(impl_->scene, g);
        rtcReleaseGeometry(g);
        check(impl_->device, "rtcAttachGeometry");
        if (id != m) throw std::runtime_error("Embree: unexpected geometry id");
    }
    rtcCommitScene(impl_->scene);
    check(impl_->device, "rtcCommitScene");
    epsilon_ = 1e-5 * maxAbs;
}

RayScene::~RayScene() = default;

RayHit RayScene::intersect(const glm::dvec3& o, const glm::dvec3& d, double tnear, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
    rh.ray.dir_x = float(d.x), rh.ray.dir_y = float(d.y), rh.ray.dir_z = float(d.z);
    rh.ray.tnear = float(tnear);
    rh.ray.tfar = clampFar(tfar);
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, &rh);
    RayHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.hit = true;
    h.mesh = rh.hit.geomID;
    h.triangle = rh.hit.primID;
    h.t = rh.ray.tfar;
    h.b1 = rh.hit.u;
    h.b2 = rh.hit.v;
    return h;
}

bool RayScene::occluded(const glm::dvec3& o, const glm::dvec3& d, double tnear, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r{};
    r.org_x = float(o.x), r.org_y = float(o.y), r.org_z = float(o.z);
    r.dir_x = float(d.x), r.dir_y = float(d.y), r.dir_z = float(d.z);
    r.tnear = float(tnear);
    r.tfar = clampFar(tfar);
    r.mask = 0xFFFFFFFFu;
    rtcOccluded1(impl_->scene, &ctx, &r);
    // Embree sets tfar to -inf when the ray is occluded.
    return r.tfar < 0.0f;
}

void RayScene::occluded(const glm::dvec3& o, const glm::dvec3* d, size_t n, uint8_t* out, double tnear) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    alignas(32) RTCRay8 r;
    alignas(32) int valid[8];
    for (size_t i0 = 0; i0 < n; i0 += 8) {
        const size_t m = std::min<size_t>(8, n - i0);
        for (size_t j = 0; j < 8; ++j) {
            // Lanes past n are switched off but filled, so no lane reads garbage.
            const glm::dvec3& dir = d[i0 + std::min(j, m - 1)];
            valid[j] = j < m ? -1 : 0;
            r.org_x[j] = float(o.x), r.org_y[j] = float(o.y), r.org_z[j] = float(o.z);
            r.dir_x[j] = float(dir.x), r.dir_y[j] = float(dir.y), r.dir_z[j] = float(dir.z);
            r.tnear[j] = float(tnear);
            r.tfar[j] = std::numeric_limits<float>::infinity();
            r.time[j] = 0.0f;
            r.mask[j] = 0xFFFFFFFFu;
            r.id[j] = unsigned(j);
            r.flags[j] = 0;
        }
        rtcOccluded8(valid, impl_->scene, &ctx, &r);
        for (size_t j = 0; j < m; ++j) out[i0 + j] = r.tfar[j] < 0.0f ? 1 : 0;
    }
}

bool ViewedPoint::lit(const glm::dvec3& l) const { return glm::dot(ng, l) > 0; }

ViewedPoint RayScene::view(const RayHit& h, const glm::dvec3& dir) const {
    ViewedPoint p;
    p.surface = surface(h);
    const glm::dvec3 v = -dir;
    p.ns = p.surface.shadingNormal, p.ng = p.surface.geometricNormal;
    if (glm::dot(p.ns, v) < 0) p.ns = -p.ns;
    if (glm::dot(p.ng, v) < 0) p.ng = -p.ng;
    p.shadowOrigin = p.surface.position + rayEpsilon() * p.ng;
    return p;
}

SurfacePoint RayScene::surface(const RayHit& h) const {
    const Mesh& mesh = scene_.meshes[h.mesh];
    const uint32_t i0 = mesh.indices[3 * size_t(h.triangle)], i1 = mesh.indices[3 * size_t(h.triangle) + 1],
                   i2 = mesh.indices[3 * size_t(h.triangle) + 2];
    const glm::dvec3 p0(mesh.positions[i0]), p1(mesh.positions[i1]), p2(mesh.positions[i2]);
    const double b0 = 1.0 - h.b1 - h.b2;
    SurfacePoint s;
    s.position = b0 * p0 + h.b1 * p1 + h.b2 * p2;
    const glm::dvec3 ng = glm::cross(p1 - p0, p2 - p0);
    const double lg = glm::length(ng);
    s.geometricNormal = lg > 0 ? ng / lg : glm::dvec3(0, 1, 0);
    s.shadingNormal = s.geometricNormal;
    if (mesh.normals.size() == mesh.positions.size()) {
        const glm::dvec3 n = b0 * glm::dvec3(mesh.normals[i0]) + h.b1 * glm::dvec3(mesh.normals[i1]) +
                             h.b2 * glm::dvec3(mesh.normals[i2]);
        const double ln = glm::length(n);
        if (ln > 1e-12) s.shadingNormal = n / ln;
    }
    s.material = mesh.material;
    return s;
}

}  // namespace envlight
