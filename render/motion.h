// Motion during the exposure: time samples, rolling shutter, and the poses a label records.
//
// Time t (seconds) is measured from the middle of the exposure of the image's middle row
// ((height - 1) / 2), where the scene's cam_from_marker holds. Row r is exposed during
//   [t_r - T/2, t_r + T/2],  t_r = (r - (height - 1) / 2) * rolling_shutter_line_us * 1e-6,
// T = shutter. A global shutter (line time 0) gives every row the same interval, and the
// label's cam_from_marker is then the mid-shutter pose exactly.
//
// Each pixel sample uses one of K = time_samples instants at the centres of K equal strata
// of the row's interval: t_k = t_r - T/2 + T (k + 1/2) / K. Pixel sample j of a pixel uses
// instant (j + o) mod K, o a hash of the pixel index, so neighbouring pixels cover different
// instants when samples_per_pixel < K, and each instant is used equally often when it is a
// multiple of K. The instants are symmetric about t_r, so for motion linear in t the
// average image position is the mid-exposure projection.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rigid3d.h"
#include "scene/physics_config.h"

namespace ringsim {

// Middle of row `row`'s exposure, s, relative to the middle row.
double RowMidTime_s(const MotionSettings& motion, int row, int height);

// The K instants of row `row`, s.
std::vector<double> RowInstants_s(const MotionSettings& motion, double shutter_us, int row,
                                  int height);

// Index in [0, K) of the instant used by sample `sample_index` of pixel `pixel_index`.
int InstantIndex(const MotionSettings& motion, uint64_t pixel_index, int sample_index);


// What a frame label records: the poses when the shutter of the first row opens, at t = 0,
// and when the shutter of the last row closes.
struct ShutterPoses {
  double open_s = 0;   // relative to t = 0
  double close_s = 0;
  Rigid3d open;
  Rigid3d mid;
  Rigid3d close;
};
ShutterPoses LabelPoses(const Rigid3d& cam_from_marker_mid, const MotionSettings& motion,
                        double shutter_us, int height);

}  // namespace ringsim
