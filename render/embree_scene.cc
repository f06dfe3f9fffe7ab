#include "render/embree_scene.h"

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
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::RecordError(const std::string& message) {
  if (error_.empty()) error_ = message;
}

void EmbreeScene::ThrowIfError(const char* stage) {
  if (error_.empty()) return;
  const std::string message = "Embree error during " + std::string(stage) + ": " + error_;
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
  scene_ = nullptr;
  device_ = nullptr;
  throw Error("", "", message);
}

std::optional<EmbreeScene::Hit> EmbreeScene::FirstMarkerHit(const Eigen::Vector3d& origin,
                                                            const Eigen::Vector3d& direction) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayhit;
  rayhit.ray.org_x = static_cast<float>(origin.x());
  rayhit.ray.org_y = static_cast<float>(origin.y());
  rayhit.ray.org_z = static_cast<float>(origin.z());
  rayhit.ray.dir_x = static_cast<float>(direction.x());
  rayhit.ray.dir_y = static_cast<float>(direction.y());
  rayhit.ray.dir_z = static_cast<float>(direction.z());
  rayhit.ray.tnear = 0.0f;
  rayhit.ray.tfar = std::numeric_limits<float>::infinity();
  rayhit.ray.time = 0.0f;
  rayhit.ray.mask = 0xffffffffu;
  rayhit.ray.id = 0;
  rayhit.ray.flags = 0;
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rayhit);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const int index = static_cast<int>(rayhit.hit.geomID);
  // Exact t from the plane; Embree's float t is only used as a fallback for a ray that is
  // parallel to the plane in double but not in float (grazing, measure zero).
  const auto t_exact = planes_[static_cast<size_t>(index)].Intersect(origin, direction);
  const double t = t_exact ? *t_exact : static_cast<double>(rayhit.ray.tfar);
  if (const auto t_background = background_.Intersect(origin, direction)) {
    // The background wins only when strictly in front (markers stuck on it stay visible).
    if (*t_background < t * (1.0 - 1e-9)) return std::nullopt;
  }
  return Hit{index, t};
}

}  // namespace ringsim
