#include "tests/test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace ringsim::testing {

std::string SourcePath(const std::string& relative) {
  return std::string(RINGSIM_SOURCE_DIR) + "/" + relative;
}

std::string MakeTempDir(const std::string& tag) {
  std::string pattern = (std::filesystem::temp_directory_path() / ("ringsim_" + tag + "_XXXXXX")).string();
  char* made = ::mkdtemp(pattern.data());
  if (!made) std::abort();
  return made;
}

namespace {
std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

CommandResult RunRingsim(const std::string& args) {
  const std::string dir = MakeTempDir("cmd");
  const std::string out_path = dir + "/stdout", err_path = dir + "/stderr";
  const std::string command = std::string(RINGSIM_BINARY) + " " + args + " >" + out_path +
                              " 2>" + err_path + " </dev/null";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = ReadAll(out_path);
  result.err = ReadAll(err_path);
  std::filesystem::remove_all(dir);
  return result;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

int CountFiles(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return 0;
  int n = 0;
  for (auto it = std::filesystem::directory_iterator(dir, ec);
       it != std::filesystem::directory_iterator(); ++it) {
    ++n;
  }
  return n;
}

CameraIntrinsics SmallCamera() {
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 800;
  camera.fy = 800;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

Rigid3d FacingPoseDeg(double tilt_deg, double axis_deg, double spin_deg, double distance_m,
                      const Eigen::Vector2d& offset) {
  const double d2r = M_PI / 180;
  const Eigen::Vector3d axis(std::cos(axis_deg * d2r), std::sin(axis_deg * d2r), 0);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(tilt_deg * d2r, axis) *
                             Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(spin_deg * d2r, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  return Rigid3d(r, Eigen::Vector3d(offset.x() * distance_m, offset.y() * distance_m, distance_m));
}

double RotationErrorDeg(const Rigid3d& a, const Rigid3d& b) {
  return a.rotation.angularDistance(b.rotation) * 180 / M_PI;
}

}  // namespace ringsim::testing
