#include "render/motion.h"

#include <cmath>

#include "core/error.h"
#include "core/rng.h"

namespace ringsim {

double RowMidTime_s(const MotionSettings& motion, int row, int height) {
  return (row - 0.5 * (height - 1)) * motion.rolling_shutter_line_us * 1e-6;
}

std::vector<double> RowInstants_s(const MotionSettings& motion, double shutter_us, int row,
                                  int height) {
  RINGSIM_CHECK_GE(shutter_us, 0.0);
  const int k = motion.time_samples;
  const double mid = RowMidTime_s(motion, row, height);
  const double span = shutter_us * 1e-6;
  std::vector<double> t(k);
  for (int i = 0; i < k; ++i) t[i] = mid - 0.5 * span + span * (i + 0.5) / k;
  return t;
}

int InstantIndex(const MotionSettings& motion, uint64_t pixel_index, int sample_index) {
  const uint64_t k = static_cast<uint64_t>(motion.time_samples);
  const uint64_t offset = DeriveSeed(0x4D4F54494F4Eull /* "MOTION" */, pixel_index) % k;
  return static_cast<int>((static_cast<uint64_t>(sample_index) + offset) % k);
}

ShutterPoses LabelPoses(const Rigid3d& cam_from_marker_mid, const MotionSettings& motion,
                        double shutter_us, int height) {
  ShutterPoses p;
  p.open_s = RowMidTime_s(motion, 0, height) - 0.5 * shutter_us * 1e-6;
  p.close_s = RowMidTime_s(motion, height - 1, height) + 0.5 * shutter_us * 1e-6;
  p.open = PoseAtTime(cam_from_marker_mid, motion, p.open_s);
  p.mid = cam_from_marker_mid;
  p.close = PoseAtTime(cam_from_marker_mid, motion, p.close_s);
  return p;
}

}  // namespace ringsim
