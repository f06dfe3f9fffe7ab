// Helpers shared by the tests: paths, running the CLI, temporary folders, the small test
// camera, poses facing it, and gmock matchers for pixels and poses.
#pragma once

#include <gmock/gmock.h>

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3d.h"

namespace ringsim::testing {

// Absolute path of a file in the source tree ("configs/cameras/x.yaml").
std::string SourcePath(const std::string& relative);

// A fresh empty folder under the system temp dir, unique to this test.
std::string MakeTempDir(const std::string& tag);

struct CommandResult {
  int exit_code = 0;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs `build/ringsim <args>` (args already shell-quoted where needed).
CommandResult RunRingsim(const std::string& args);

// The message of the ringsim::Error that `f` throws, or "<no error>" when it throws none.
std::string ErrorOf(const std::function<void()>& f);

// Number of entries in a folder (0 when it does not exist).
int CountFiles(const std::string& dir);

// The 640 x 480 pinhole camera of the render tests: f = 800 px, principal point at the
// image centre (319.5, 239.5), no distortion.
CameraIntrinsics SmallCamera();

// The upper median (element n / 2 after sorting); NaN for no values.
double Median(std::vector<double> values);

// A marker facing the camera (its z toward the camera), tilted by `tilt_deg` about the
// camera-frame axis in the image plane at `axis_deg`, spun by `spin_deg` about its normal,
// centred at (offset * distance_m, distance_m).
Rigid3d FacingPoseDeg(double tilt_deg, double axis_deg, double spin_deg, double distance_m,
                      const Eigen::Vector2d& offset);

// Angle of the rotation between two poses, degrees.
double RotationErrorDeg(const Rigid3d& a, const Rigid3d& b);

// An Eigen::Vector2d within `tol_px` (Euclidean) of `expected`.
MATCHER_P2(PixelNear, expected, tol_px,
           "is within " + ::testing::PrintToString(tol_px) + " px of (" +
               ::testing::PrintToString(Eigen::Vector2d(expected).x()) + ", " +
               ::testing::PrintToString(Eigen::Vector2d(expected).y()) + ")") {
  const double d = (Eigen::Vector2d(arg) - Eigen::Vector2d(expected)).norm();
  *result_listener << "which is " << d << " px away";
  return d <= tol_px;
}

// A Rigid3d whose translation is within `tol_m` and rotation within `tol_deg` of `expected`.
MATCHER_P3(PoseNear, expected, tol_m, tol_deg,
           "is within " + ::testing::PrintToString(tol_m) + " m and " +
               ::testing::PrintToString(tol_deg) + " deg of the expected pose") {
  const double dt = (arg.translation - expected.translation).norm();
  const double dr = RotationErrorDeg(arg, expected);
  *result_listener << "which is " << dt << " m and " << dr << " deg away";
  return dt <= tol_m && dr <= tol_deg;
}

}  // namespace ringsim::testing
