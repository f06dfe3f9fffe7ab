// The Embree 3 side of the renderer: one device and one scene holding a quad per marker
// (its printed sheet, MarkerModel::HalfExtent_m, posed by cam_from_marker), in the
// camera frame. Embree only answers "which sheet does this ray meet first"; where on the
// sheet it lands is recomputed exactly, in double, from the ray and the sheet's plane
// (MarkerPlane below), because float barycentrics are off by ~1e-7 of the distance, which
// at 5 m is 0.5 um on the sheet: harmless for visibility, but not the reference we want
// for sub-0.01 px edges.
//
// The background plane is NOT an Embree primitive: it is infinite, and markers are often
// stuck onto it (coplanar), where a float-precision depth test would z-fight. It is
// intersected analytically in double (BackgroundPlane) and wins only when it is strictly
// in front of the marker hit.
//
// Lifetime follows the Embree tutorials: create device -> create geometry -> commit ->
// attach -> release geometry -> commit scene; one error callback for the device.
#pragma once

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/rigid3d.h"
#include "scene/scene.h"

namespace ringsim {

// A marker's sheet plane in the camera frame, for exact ray-plane hits.
struct MarkerPlane {
  Eigen::Matrix3d marker_from_cam_rotation;  // R^T of cam_from_marker
  Eigen::Vector3d origin_cam;                // marker centre in the camera frame
  Eigen::Vector3d normal_cam;                // marker +z (out of the printed face)
  Eigen::Vector2d half_extent_m;

  // Ray parameter t of origin + t * direction on the plane; nullopt when parallel or t <= 0.
  std::optional<double> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
  // Marker-plane coordinates (x, y) of a camera-frame point on the plane.
  Eigen::Vector2d ToMarker(const Eigen::Vector3d& point_cam) const;
  bool OnSheet(const Eigen::Vector2d& p_marker_m) const {
    return std::abs(p_marker_m.x()) <= half_extent_m.x() && std::abs(p_marker_m.y()) <= half_extent_m.y();
  }
};

MarkerPlane MakeMarkerPlane(const MarkerInstance& marker);

// The background as an analytic plane (or none).
struct BackgroundPlane {
  bool present = false;
  Eigen::Vector3d origin_cam = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_cam = Eigen::Vector3d::UnitZ();
  std::optional<double> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;
};

BackgroundPlane MakeBackgroundPlane(const Background& background);

class EmbreeScene {
 public:
  // Builds the device and the scene of marker sheets; geometry ID i is scene.markers[i].
  // Throws Error when Embree reports an error (out of memory, unsupported CPU).
  explicit EmbreeScene(const Scene& scene);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  RTCScene handle() const { return scene_; }
  RTCDevice device() const { return device_; }
  const std::vector<MarkerPlane>& planes() const { return planes_; }
  const BackgroundPlane& background() const { return background_; }

  // First marker sheet hit by the ray (camera frame), exact in double, honouring the
  // background plane's occlusion. Single-ray convenience for labels and tests; the
  // renderer traces packets. Returns the marker index and t, or nullopt.
  struct Hit {
    int marker_index = -1;
    double t = 0;
  };
  std::optional<Hit> FirstMarkerHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

  // Called by the device's error callback.
  void RecordError(const std::string& message);

 private:
  void ThrowIfError(const char* stage);

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<MarkerPlane> planes_;
  BackgroundPlane background_;
  std::string error_;
};

}  // namespace ringsim
