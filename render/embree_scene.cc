#include "render/embree_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"

namespace ringsim {
namespace {

void DeviceErrorCallback(void* user, RTCError code, const char* message) {
  auto* owner = static_cast<EmbreeScene*>(user);
  owner->RecordError("code " + std::to_string(static_cast<int>(code)) + ": " +
                     (message ? message : "(no message)"));
}

// Plane hit shared by markers and background. Parallel rays and hits at t <= 0 miss.
std::optional<double> IntersectPlane(const Eigen::Vector3d& plane_origin,
                                     const Eigen::Vector3d& normal, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction) {
  const double denom = normal.dot(direction);
  if (denom == 0.0) return std::nullopt;
  const double t = normal.dot(plane_origin - origin) / denom;
  if (!(t > 0.0) || !std::isfinite(t)) return std::nullopt;
  return t;
}

// Ray parameter and barycentrics (weights of vertices 1 and 2) of the ray on the triangle's
// plane, in double (Moller-Trumbore); nullopt when the ray is parallel to it. The point may
// lie a hair outside the triangle (Embree decided the hit in float): the barycentrics are
// then clamped onto it by the caller.
struct TriangleHit {
  double t, u, v;
};
std::optional<TriangleHit> IntersectTriangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& p2, const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction) {
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
  const Eigen::Vector3d p = direction.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0 || !std::isfinite(det)) return std::nullopt;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = origin - p0;
  const double u = s.dot(p) * inv;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = direction.dot(q) * inv;
  const double t = e2.dot(q) * inv;
  if (!std::isfinite(t)) return std::nullopt;
  return TriangleHit{t, u, v};
}

void InitRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, RTCRayHit* rayhit) {
  rayhit->ray.org_x = static_cast<float>(origin.x());
  rayhit->ray.org_y = static_cast<float>(origin.y());
  rayhit->ray.org_z = static_cast<float>(origin.z());
  rayhit->ray.dir_x = static_cast<float>(direction.x());
  rayhit->ray.dir_y = static_cast<float>(direction.y());
  rayhit->ray.dir_z = static_cast<float>(direction.z());
  rayhit->ray.tnear = 0.0f;
  rayhit->ray.tfar = std::numeric_limits<float>::infinity();
  rayhit->ray.time = 0.0f;
  rayhit->ray.mask = 0xffffffffu;
  rayhit->ray.id = 0;
  rayhit->ray.flags = 0;
  rayhit->hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit->hit.primID = RTC_INVALID_GEOMETRY_ID;
  rayhit->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// Rec. 709 / sRGB luminance of linear RGB.
double Luminance(const Eigen::Vector4d& rgba) {
  return 0.2126 * rgba.x() + 0.7152 * rgba.y() + 0.0722 * rgba.z();
}

}  // namespace

std::optional<double> MarkerPlane::Intersect(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction) const {
  return IntersectPlane(origin_cam, normal_cam, origin, direction);
}

Eigen::Vector2d MarkerPlane::ToMarker(const Eigen::Vector3d& point_cam) const {
  const Eigen::Vector3d p = marker_from_cam_rotation * (point_cam - origin_cam);
  return p.head<2>();
}

MarkerPlane MakeMarkerPlane(const MarkerInstance& marker) {
  RINGSIM_CHECK(marker.model != nullptr);
  MarkerPlane plane;
  const Eigen::Matrix3d r = marker.cam_from_marker.RotationMatrix();
  plane.marker_from_cam_rotation = r.transpose();
  plane.origin_cam = marker.cam_from_marker.translation;
  plane.normal_cam = r.col(2);
  plane.half_extent_m = marker.model->HalfExtent_m();
  return plane;
}

std::optional<double> BackgroundPlane::Intersect(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& direction) const {
  if (!present) return std::nullopt;
  return IntersectPlane(origin_cam, normal_cam, origin, direction);
}

BackgroundPlane MakeBackgroundPlane(const Background& background) {
  BackgroundPlane plane;
  if (background.cam_from_plane) {
    plane.present = true;
    plane.origin_cam = background.cam_from_plane->translation;
    plane.normal_cam = background.cam_from_plane->RotationMatrix().col(2);
  }
  return plane;
}

EmbreeScene::EmbreeScene(const Scene& scene) {
  device_ = rtcNewDevice("verbose=0");
  if (!device_) {
    throw Error("", "", "Embree: cannot create device (error " +
                            std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  }
  rtcSetDeviceErrorFunction(device_, DeviceErrorCallback, this);
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  // Robust (watertight) traversal: without it, rays exactly on a quad's diagonal (the edge
  // between its two triangles) can fall through the sheet, which the visible-fraction grid
  // hit 2 times in 10^4 (cells i + j = grid - 1 lie on the diagonal).
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
  ThrowIfError("scene creation");

  planes_.reserve(scene.markers.size());
  for (size_t i = 0; i < scene.markers.size(); ++i) {
    const MarkerInstance& marker = scene.markers[i];
    planes_.push_back(MakeMarkerPlane(marker));
    const Eigen::Vector2d h = planes_.back().half_extent_m;
    RINGSIM_CHECK(h.x() > 0 && h.y() > 0);

    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_QUAD);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(unsigned), 1));
    ThrowIfError("geometry buffers");
    const Eigen::Vector2d corners[4] = {{-h.x(), -h.y()}, {h.x(), -h.y()}, {h.x(), h.y()}, {-h.x(), h.y()}};
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector3d p = marker.cam_from_marker * Eigen::Vector3d(corners[c].x(), corners[c].y(), 0.0);
      for (int k = 0; k < 3; ++k) vertices[3 * c + k] = static_cast<float>(p[k]);
      indices[c] = static_cast<unsigned>(c);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(scene_, geometry, static_cast<unsigned>(i));
    rtcReleaseGeometry(geometry);
    ThrowIfError("geometry");
  }
  background_ = MakeBackgroundPlane(scene.background);
  rtcCommitScene(scene_);
  ThrowIfError("scene commit");

  // Meshes: vertices moved into the camera frame in double, then handed to Embree in float.
  size_t num_triangles = 0;
  for (const auto& gltf : scene.meshes) {
    RINGSIM_CHECK(gltf != nullptr);
    for (const GltfMesh& mesh : gltf->meshes) {
      MeshGeometry g;
      g.mesh = &mesh;
      g.source = gltf;
      if (mesh.material >= 0) {
        RINGSIM_CHECK_LT(mesh.material, static_cast<int>(gltf->materials.size()));
        g.material = &gltf->materials[static_cast<size_t>(mesh.material)];
      }
      g.vertices_cam.reserve(mesh.vertices_world.size());
      for (const Eigen::Vector3d& v : mesh.vertices_world) g.vertices_cam.push_back(scene.cam_from_world * v);
      num_triangles += mesh.triangles.size();
      meshes_.push_back(std::move(g));
    }
  }
  if (num_triangles == 0) return;
  mesh_scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(mesh_scene_, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(mesh_scene_, RTC_SCENE_FLAG_ROBUST);  // watertight between triangles
  ThrowIfError("mesh scene creation");
  for (size_t k = 0; k < meshes_.size(); ++k) {
    const MeshGeometry& g = meshes_[k];
    if (g.mesh->triangles.empty()) continue;
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), g.vertices_cam.size()));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), g.mesh->triangles.size()));
    ThrowIfError("mesh buffers");
    for (size_t v = 0; v < g.vertices_cam.size(); ++v) {
      for (int c = 0; c < 3; ++c) vertices[3 * v + c] = static_cast<float>(g.vertices_cam[v][c]);
    }
    for (size_t t = 0; t < g.mesh->triangles.size(); ++t) {
      for (int c = 0; c < 3; ++c) {
        RINGSIM_CHECK_LT(g.mesh->triangles[t][c], g.vertices_cam.size());
        indices[3 * t + c] = g.mesh->triangles[t][c];
      }
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(mesh_scene_, geometry, static_cast<unsigned>(k));
    rtcReleaseGeometry(geometry);
    ThrowIfError("mesh geometry");
  }
  rtcCommitScene(mesh_scene_);
  ThrowIfError("mesh scene commit");
}

EmbreeScene::~EmbreeScene() {
  if (mesh_scene_) rtcReleaseScene(mesh_scene_);
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::RecordError(const std::string& message) {
  if (error_.empty()) error_ = message;
}

void EmbreeScene::ThrowIfError(const char* stage) {
  if (error_.empty()) return;
  const std::string message = "Embree error during " + std::string(stage) + ": " + error_;
  if (mesh_scene_) rtcReleaseScene(mesh_scene_);
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
  scene_ = nullptr;
  mesh_scene_ = nullptr;
  device_ = nullptr;
  throw Error("", "", message);
}

std::optional<EmbreeScene::Hit> EmbreeScene::FirstMarkerHit(const Eigen::Vector3d& origin,
                                                            const Eigen::Vector3d& direction) const {
  const SurfacePick pick = Trace(origin, direction);
  if (pick.kind != SurfacePick::Kind::kMarker) return std::nullopt;
  return Hit{pick.index, pick.t};
}

SurfacePick EmbreeScene::Trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit marker;
  InitRay(origin, direction, &marker);
  rtcIntersect1(scene_, &context, &marker);
  RTCRayHit mesh;
  InitRay(origin, direction, &mesh);
  if (mesh_scene_) rtcIntersect1(mesh_scene_, &context, &mesh);
  return Resolve(origin, direction, marker.hit.geomID, marker.ray.tfar, mesh.hit.geomID,
                 mesh.hit.primID, mesh.ray.tfar, mesh.hit.u, mesh.hit.v);
}

SurfacePick EmbreeScene::Resolve(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                 unsigned marker_geom, float marker_tfar, unsigned mesh_geom,
                                 unsigned mesh_prim, float mesh_tfar, float mesh_u,
                                 float mesh_v) const {
  SurfacePick pick;
  if (marker_geom != RTC_INVALID_GEOMETRY_ID) {
    const int index = static_cast<int>(marker_geom);
    const auto t_exact = planes_[static_cast<size_t>(index)].Intersect(origin, direction);
    pick.kind = SurfacePick::Kind::kMarker;
    pick.index = index;
    pick.t = t_exact ? *t_exact : static_cast<double>(marker_tfar);
  }
  if (mesh_geom != RTC_INVALID_GEOMETRY_ID) {
    const MeshGeometry& g = meshes_[mesh_geom];
    const auto& tri = g.mesh->triangles[mesh_prim];
    const auto exact = IntersectTriangle(g.vertices_cam[tri[0]], g.vertices_cam[tri[1]],
                                         g.vertices_cam[tri[2]], origin, direction);
    double t = mesh_tfar, u = mesh_u, v = mesh_v;
    if (exact && exact->t > 0) {
      t = exact->t;
      // Clamp onto the triangle: Embree's float test decided the hit.
      u = std::clamp(exact->u, 0.0, 1.0);
      v = std::clamp(exact->v, 0.0, 1.0 - u);
    }
    const double length = direction.norm();
    const bool mesh_wins = pick.kind == SurfacePick::Kind::kNothing ||
                           t * length < pick.t * length - kCoplanarTolerance_m;
    if (mesh_wins) {
      pick.kind = SurfacePick::Kind::kMesh;
      pick.index = static_cast<int>(mesh_geom);
      pick.triangle = static_cast<int>(mesh_prim);
      pick.t = t;
      pick.barycentric = Eigen::Vector2d(u, v);
    }
  }
  if (const auto t_background = background_.Intersect(origin, direction)) {
    // The background wins only when strictly in front (markers stuck on it stay visible).
    if (pick.kind == SurfacePick::Kind::kNothing || *t_background < pick.t * (1.0 - 1e-9)) {
      pick = SurfacePick();
      pick.kind = SurfacePick::Kind::kBackground;
      pick.t = *t_background;
    }
  }
  return pick;
}

double EmbreeScene::MeshReflectance(const SurfacePick& pick) const {
  RINGSIM_CHECK(pick.kind == SurfacePick::Kind::kMesh);
  const MeshGeometry& g = meshes_[static_cast<size_t>(pick.index)];
  if (!g.material) return 1.0;  // glTF's default material: white
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  if (!g.mesh->uv.empty()) {
    const auto& tri = g.mesh->triangles[static_cast<size_t>(pick.triangle)];
    const double u = pick.barycentric.x(), v = pick.barycentric.y();
    uv = (1.0 - u - v) * g.mesh->uv[tri[0]] + u * g.mesh->uv[tri[1]] + v * g.mesh->uv[tri[2]];
  }
  return std::clamp(Luminance(g.material->BaseColor(g.source->textures, uv)), 0.0, 1.0);
}

Eigen::Vector3d EmbreeScene::MeshNormal(const SurfacePick& pick, const Eigen::Vector3d& direction) const {
  RINGSIM_CHECK(pick.kind == SurfacePick::Kind::kMesh);
  const MeshGeometry& g = meshes_[static_cast<size_t>(pick.index)];
  const auto& tri = g.mesh->triangles[static_cast<size_t>(pick.triangle)];
  Eigen::Vector3d n = (g.vertices_cam[tri[1]] - g.vertices_cam[tri[0]])
                          .cross(g.vertices_cam[tri[2]] - g.vertices_cam[tri[0]]);
  const double length = n.norm();
  if (!(length > 0)) return -direction.normalized();  // degenerate: face the ray
  n /= length;
  return n.dot(direction) < 0 ? n : Eigen::Vector3d(-n);
}

}  // namespace ringsim
