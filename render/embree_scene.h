// The Embree 3 side of the renderer: one device and two scenes, in the camera frame.
//
// Markers: a quad per marker (its printed sheet, MarkerModel::HalfExtent_m, posed by
// cam_from_marker). Embree only answers "which sheet does this ray meet first"; where on the
// sheet it lands is recomputed exactly, in double, from the ray and the sheet's plane
// (MarkerPlane below), because float barycentrics are off by ~1e-7 of the distance, which
// at 5 m is 0.5 um on the sheet: harmless for visibility, but not the reference we want
// for sub-0.01 px edges.
//
// Meshes (Scene::meshes: glTF files, arm links): one RTC_GEOMETRY_TYPE_TRIANGLE geometry per
// GltfMesh, in a second Embree scene, so that a marker stuck on a wall (coplanar) is never
// lost to a float depth test between the two. Its hit is also recomputed in double
// (Moller-Trumbore on the triangle Embree found, vertices moved into the camera frame in
// double). Every triangle occludes from both sides (glTF's doubleSided only concerns
// back-face culling of open surfaces; a solid's back faces are never seen); shading is
// matte with reflectance = Rec. 709 luminance of the linear base colour (factor * texture
// at the interpolated TEXCOORD_0), the same Lambertian model as the background; alpha is
// ignored (every mesh is opaque). A scene with meshes traces every ray against both Embree
// scenes (render_bench --mesh: 1.5x the marker-only frame); without meshes the second scene
// does not exist and costs nothing.
//
// The background plane is NOT an Embree primitive: it is infinite, and markers are often
// stuck onto it (coplanar), where a float-precision depth test would z-fight. It is
// intersected analytically in double (BackgroundPlane).
//
// Who wins a ray (Resolve): the nearest marker, unless a mesh hit lies more than
// kCoplanarTolerance_m (along the ray) in front of it (a marker stuck on a mesh surface
// wins over it); then the background plane, only when strictly in front (relative 1e-9) of
// whichever surface won.
//
// Lifetime follows the Embree tutorials: create device -> create geometry -> commit ->
// attach -> release geometry -> commit scene; one error callback for the device.
#pragma once

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rigid3d.h"
#include "scene/scene.h"

namespace ringsim {

// One lane of a 16-ray packet set to the camera-frame ray origin_cam + t direction_cam (m;
// the direction need not be unit), t in [0, inf), at `time` in [0, 1] of the exposure,
// id = lane, every mask bit, and no hit yet. The renderer and the benches fill their packets
// through this, so they trace the same rays.
inline void SetPacketRay(RTCRayHit16* rh, int lane, const Eigen::Vector3d& origin_cam,
                         const Eigen::Vector3d& direction_cam, float time) {
  rh->ray.org_x[lane] = static_cast<float>(origin_cam.x());
  rh->ray.org_y[lane] = static_cast<float>(origin_cam.y());
  rh->ray.org_z[lane] = static_cast<float>(origin_cam.z());
  rh->ray.dir_x[lane] = static_cast<float>(direction_cam.x());
  rh->ray.dir_y[lane] = static_cast<float>(direction_cam.y());
  rh->ray.dir_z[lane] = static_cast<float>(direction_cam.z());
  rh->ray.tnear[lane] = 0.0f;
  rh->ray.tfar[lane] = std::numeric_limits<float>::infinity();
  rh->ray.time[lane] = time;
  rh->ray.mask[lane] = 0xffffffffu;
  rh->ray.id[lane] = static_cast<unsigned>(lane);
  rh->ray.flags[lane] = 0;
  rh->hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
  rh->hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
}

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

// A GltfMesh moved into the camera frame, with what shading a hit needs.
struct MeshGeometry {
  const GltfMesh* mesh = nullptr;           // owned by `source`
  std::shared_ptr<const GltfScene> source;  // its materials and textures
  std::vector<Eigen::Vector3d> vertices_cam;
  const GltfMaterial* material = nullptr;   // nullptr: glTF's default (white) material
};

// The surface a ray sees first (EmbreeScene::Resolve).
struct SurfacePick {
  enum class Kind { kNothing, kMarker, kMesh, kBackground };
  Kind kind = Kind::kNothing;
  int index = -1;      // marker index (kMarker) or index into EmbreeScene::meshes() (kMesh)
  int triangle = -1;   // kMesh: index into the mesh's triangles
  double t = 0;        // ray parameter of the hit (direction need not be unit)
  Eigen::Vector2d barycentric = Eigen::Vector2d::Zero();  // kMesh: weights of vertices 1 and 2
};

class EmbreeScene {
 public:
  // A mesh surface must be this far in front of a marker (along the ray) to hide it.
  static constexpr double kCoplanarTolerance_m = 1e-6;

  // Builds the device and the scenes: marker-sheet geometry ID i is scene.markers[i]; mesh
  // geometry ID k is meshes()[k] (every GltfMesh of scene.meshes in order, moved by
  // scene.cam_from_world). Throws Error when Embree reports an error (out of memory,
  // unsupported CPU).
  explicit EmbreeScene(const Scene& scene);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  RTCScene handle() const { return scene_; }
  // The scene of meshes; nullptr when the scene has no triangles (then nothing to trace).
  RTCScene mesh_handle() const { return mesh_scene_; }
  const std::vector<MeshGeometry>& meshes() const { return meshes_; }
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

  // The first surface along the ray (camera frame), exact in double, traced here (single
  // ray; the renderer passes its packets' results to Resolve instead).
  SurfacePick Trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

  // Decides the first surface from Embree's answers for the ray (RTC_INVALID_GEOMETRY_ID:
  // none): marker_geom / marker_tfar from the marker scene, mesh_geom, mesh_prim, mesh_tfar,
  // mesh_u, mesh_v from the mesh scene. Exact in double; Embree's float values are used only
  // for rays parallel to the surface in double but not in float (grazing, measure zero).
  SurfacePick Resolve(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                      unsigned marker_geom, float marker_tfar, unsigned mesh_geom,
                      unsigned mesh_prim, float mesh_tfar, float mesh_u, float mesh_v) const;

  // Reflectance at a kMesh pick: luminance of the linear base colour, in [0, 1].
  double MeshReflectance(const SurfacePick& pick) const;
  // Unit geometric normal of a kMesh pick's triangle, turned toward the ray's origin side.
  Eigen::Vector3d MeshNormal(const SurfacePick& pick, const Eigen::Vector3d& direction) const;

  // Called by the device's error callback.
  void RecordError(const std::string& message);

 private:
  void ThrowIfError(const char* stage);

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  RTCScene mesh_scene_ = nullptr;
  std::vector<MarkerPlane> planes_;
  std::vector<MeshGeometry> meshes_;
  BackgroundPlane background_;
  std::string error_;
};

}  // namespace ringsim
