#include "validate/frame_rows.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/marker_geometry.h"
#include "detector/ring_decode.h"

namespace ringsim {
namespace {

// Column order of frames.csv. Poses: translation in metres, rotation as a unit quaternion.
const std::vector<std::string>& Columns() {
  static const std::vector<std::string> columns = {
      "frame", "detector", "marker", "family", "id", "group", "seed", "point",
      "distance_m", "yaw_deg", "pitch_deg", "roll_deg", "exposure_us", "size_mm",
      "offset_x_mm", "offset_y_mm", "width_px", "height_px",
      "detected", "wrong_id", "has_pose", "false_positives", "flip",
      "truth_tx_m", "truth_ty_m", "truth_tz_m", "truth_qw", "truth_qx", "truth_qy", "truth_qz",
      "est_tx_m", "est_ty_m", "est_tz_m", "est_qw", "est_qx", "est_qy", "est_qz",
      "has_arm", "arm_tx_m", "arm_ty_m", "arm_tz_m", "arm_qw", "arm_qx", "arm_qy", "arm_qz",
      "err_tx_mm", "err_ty_mm", "err_tz_mm", "err_t_mm",
      "err_rx_deg", "err_ry_deg", "err_rz_deg", "err_r_deg",
      "keypoint_err_px", "reprojection_px", "visible_fraction", "time_ms",
      "ring_h_A", "ring_h_B", "ring_h_C", "ring_h_D", "ring_h_E",
      "ring_dphi_A_deg", "ring_dphi_B_deg", "ring_dphi_C_deg", "ring_dphi_D_deg", "ring_dphi_E_deg",
      "ring_uv_A", "ring_uv_B", "ring_uv_C", "ring_uv_D", "ring_uv_E", "decoded_id", "ring_t",
      "frame_rows", "over_budget"};
  return columns;
}

std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// t of a ring detection from its keypoints A, C, E, F (by name); NaN when one is missing.
double RingTOfDetection(const MarkerDetection& d) {
  const Eigen::Vector2d* p[4] = {nullptr, nullptr, nullptr, nullptr};  // A, E, F, C
  for (const DetectedKeypoint& k : d.keypoints) {
    if (k.name == "A") p[0] = &k.image_px;
    if (k.name == "E") p[1] = &k.image_px;
    if (k.name == "F") p[2] = &k.image_px;
    if (k.name == "C") p[3] = &k.image_px;
  }
  for (const auto* q : p) {
    if (!q) return NAN;
  }
  return RingTForCrossRatio(CrossRatioAEFC(*p[0], *p[1], *p[2], *p[3]));
}

std::string Clean(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (c == ',' || c == '\n' || c == '\r' || c == '"') c = ';';
  }
  return out;
}

void AppendPose(const Rigid3d& p, std::vector<std::string>* f) {
  f->push_back(Num(p.translation.x()));
  f->push_back(Num(p.translation.y()));
  f->push_back(Num(p.translation.z()));
  f->push_back(Num(p.rotation.w()));
  f->push_back(Num(p.rotation.x()));
  f->push_back(Num(p.rotation.y()));
  f->push_back(Num(p.rotation.z()));
}

}  // namespace

std::vector<FrameRow> MakeFrameRows(int64_t frame, const std::string& detector,
                                    const std::string& family, const FrameTruth& label,
                                    const std::vector<MarkerDetection>& detections,
                                    double detect_time_ms, const SweepValues& sweep,
                                    const RowOptions& options) {
  std::vector<TruthMarker> truths;
  std::vector<int> truth_indices;
  for (size_t i = 0; i < label.markers.size(); ++i) {
    if (label.markers[i].family == family) {
      truths.push_back(label.markers[i]);
      truth_indices.push_back(static_cast<int>(i));
    }
  }
  std::vector<MarkerDetection> own;
  for (const auto& d : detections) {
    if (d.family == family) own.push_back(d);
  }
  const FrameMatch match = MatchDetections(truths, own, label.camera, options.match);
  // Detections of another family than the detector's are false positives too.
  const int false_positives = static_cast<int>(match.false_positive_indices.size() +
                                               (detections.size() - own.size()));
  FrameRow base;
  base.frame = frame;
  base.detector = detector;
  base.family = family;
  base.group = label.group;
  base.seed = label.seed;
  base.sweep = sweep;
  std::vector<FrameRow> rows;
  if (truths.empty()) {
    FrameRow row = base;
    row.false_positives = false_positives;
    row.time_ms = detect_time_ms;
    rows.push_back(row);
    return rows;
  }
  for (size_t t = 0; t < truths.size(); ++t) {
    FrameRow row = base;
    const TruthMarker& truth = truths[t];
    row.marker = truth_indices[t];
    row.id = truth.id;
    row.truth = truth.cam_from_marker.ToRigid();
    row.visible_fraction = truth.visible_fraction;
    if (truth.arm_cam_from_marker) {
      row.has_arm = true;
      row.arm = truth.arm_cam_from_marker->ToRigid();
    }
    const TruthMatch& m = match.truths[t];
    row.wrong_id = m.wrong_id;
    if (m.wrong_id && m.wrong_detection_index >= 0) {
      const MarkerDetection& d = own[m.wrong_detection_index];
      row.decoded_id = d.id;
      if (family == "ring") row.ring_t = RingTOfDetection(d);
    }
    if (m.detection_index >= 0) {
      const MarkerDetection& d = own[m.detection_index];
      row.detected = true;
      row.decoded_id = d.id;
      if (family == "ring") row.ring_t = RingTOfDetection(d);
      if (auto kp = KeypointErrorPx(d, truth)) row.keypoint_error_px = *kp;
      if (d.cam_from_marker) {
        row.has_pose = true;
        row.estimate = *d.cam_from_marker;
        row.error = ComputePoseError(row.estimate, row.truth);
        row.flip = row.error.rotation_geodesic_deg > options.flip_threshold_deg;
        row.reprojection_px = d.reprojection_error_px;
      }
      for (const RingShape& shape : d.ring_shapes) {
        if (shape.name.size() != 1 || shape.name[0] < 'A' || shape.name[0] > 'E') continue;
        const size_t k = static_cast<size_t>(shape.name[0] - 'A');
        row.ring_h[k] = shape.h;
        row.ring_delta_phi_deg[k] = shape.delta_phi_deg;
        row.ring_u_over_v[k] = shape.u_over_v;
      }
    }
    if (t == 0) {
      row.false_positives = false_positives;
      row.time_ms = detect_time_ms;
    }
    rows.push_back(row);
  }
  return rows;
}

std::string FramesCsvHeader() {
  std::string out;
  for (size_t i = 0; i < Columns().size(); ++i) out += (i ? "," : "") + Columns()[i];
  return out + "\n";
}

std::string FormatRowLine(const FrameRow& r) {
  std::vector<std::string> f;
  f.reserve(Columns().size());
  f.push_back(std::to_string(r.frame));
  f.push_back(Clean(r.detector));
  f.push_back(std::to_string(r.marker));
  f.push_back(Clean(r.family));
  f.push_back(std::to_string(r.id));
  f.push_back(Clean(r.group));
  f.push_back(std::to_string(r.seed));
  f.push_back(std::to_string(r.sweep.point));
  for (double v : {r.sweep.distance_m, r.sweep.yaw_deg, r.sweep.pitch_deg, r.sweep.roll_deg,
                   r.sweep.exposure_us, r.sweep.size_mm, r.sweep.offset_x_mm, r.sweep.offset_y_mm,
                   r.sweep.width_px, r.sweep.height_px}) {
    f.push_back(Num(v));
  }
  f.push_back(r.detected ? "1" : "0");
  f.push_back(r.wrong_id ? "1" : "0");
  f.push_back(r.has_pose ? "1" : "0");
  f.push_back(std::to_string(r.false_positives));
  f.push_back(r.flip ? "1" : "0");
  AppendPose(r.truth, &f);
  AppendPose(r.estimate, &f);
  f.push_back(r.has_arm ? "1" : "0");
  AppendPose(r.arm, &f);
  const double nan = NAN;
  f.push_back(Num(r.has_pose ? r.error.translation_mm.x() : nan));
  f.push_back(Num(r.has_pose ? r.error.translation_mm.y() : nan));
  f.push_back(Num(r.has_pose ? r.error.translation_mm.z() : nan));
  f.push_back(Num(r.has_pose ? r.error.translation_norm_mm : nan));
  f.push_back(Num(r.has_pose ? r.error.rotation_deg.x() : nan));
  f.push_back(Num(r.has_pose ? r.error.rotation_deg.y() : nan));
  f.push_back(Num(r.has_pose ? r.error.rotation_deg.z() : nan));
  f.push_back(Num(r.has_pose ? r.error.rotation_geodesic_deg : nan));
  f.push_back(Num(r.keypoint_error_px));
  f.push_back(Num(r.reprojection_px));
  f.push_back(Num(r.visible_fraction));
  f.push_back(Num(r.time_ms));
  for (const auto* a : {&r.ring_h, &r.ring_delta_phi_deg, &r.ring_u_over_v}) {
    for (double v : *a) f.push_back(Num(v));
  }
  f.push_back(std::to_string(r.decoded_id));
  f.push_back(Num(r.ring_t));
  f.push_back(std::to_string(r.frame_rows));
  f.push_back(r.over_budget ? "1" : "0");
  RINGSIM_CHECK_EQ(f.size(), Columns().size());
  std::string line;
  for (size_t i = 0; i < f.size(); ++i) line += (i ? "," : "") + f[i];
  return line + "\n";
}

namespace {

// The cells of one frames.csv line, read in column order; a cell that does not parse is one
// error naming the file, the line and the column.
class RowCells {
 public:
  RowCells(const std::string& line_in, const std::string& file, int line_number)
      : file_(file), key_("line " + std::to_string(line_number)) {
    std::string line = line_in;
    if (!line.empty() && line.back() == '\n') line.pop_back();
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells_.push_back(cell);
    if (!line.empty() && line.back() == ',') cells_.push_back("");
    if (cells_.size() != Columns().size()) {
      throw Error(file, key_, "expected " + std::to_string(Columns().size()) + " columns, found " +
                                  std::to_string(cells_.size()));
    }
  }

  [[noreturn]] void Fail(const std::string& column, const std::string& what) const {
    throw Error(file_, key_ + " " + column, what);
  }

  const std::string& Text() { return cells_[i_++]; }

  double Number() {
    const std::string& s = cells_[i_];
    const std::string& col = Columns()[i_];
    ++i_;
    if (s == "nan") return static_cast<double>(NAN);
    try {
      size_t used = 0;
      const double v = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      Fail(col, "not a number: '" + s + "'");
    }
  }

  int64_t Integer() {
    const std::string& s = cells_[i_];
    const std::string& col = Columns()[i_];
    ++i_;
    try {
      size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      Fail(col, "not an integer: '" + s + "'");
    }
  }

  uint64_t Seed() {
    const std::string& s = cells_[i_++];
    try {
      return std::stoull(s);
    } catch (const std::exception&) {
      Fail("seed", "not an integer: '" + s + "'");
    }
  }

  Rigid3d Pose() {
    Eigen::Vector3d t;
    t.x() = Number();
    t.y() = Number();
    t.z() = Number();
    Eigen::Quaterniond q;
    q.w() = Number();
    q.x() = Number();
    q.y() = Number();
    q.z() = Number();
    Rigid3d p;
    p.rotation = q;  // written normalised; keep the bits as they were
    p.translation = t;
    return p;
  }

 private:
  const std::string& file_;
  const std::string key_;
  std::vector<std::string> cells_;
  size_t i_ = 0;
};

void ReadSweepValues(RowCells* c, SweepValues* sweep) {
  sweep->point = static_cast<int>(c->Integer());
  sweep->distance_m = c->Number();
  sweep->yaw_deg = c->Number();
  sweep->pitch_deg = c->Number();
  sweep->roll_deg = c->Number();
  sweep->exposure_us = c->Number();
  sweep->size_mm = c->Number();
  sweep->offset_x_mm = c->Number();
  sweep->offset_y_mm = c->Number();
  sweep->width_px = c->Number();
  sweep->height_px = c->Number();
}

void ReadPoseError(RowCells* c, PoseError* error) {
  error->translation_mm.x() = c->Number();
  error->translation_mm.y() = c->Number();
  error->translation_mm.z() = c->Number();
  error->translation_norm_mm = c->Number();
  error->rotation_deg.x() = c->Number();
  error->rotation_deg.y() = c->Number();
  error->rotation_deg.z() = c->Number();
  error->rotation_geodesic_deg = c->Number();
}

}  // namespace

FrameRow ParseRowLine(const std::string& line_in, const std::string& file, int line_number) {
  RowCells c(line_in, file, line_number);
  FrameRow r;
  r.frame = c.Integer();
  r.detector = c.Text();
  r.marker = static_cast<int>(c.Integer());
  r.family = c.Text();
  r.id = static_cast<int>(c.Integer());
  r.group = c.Text();
  r.seed = c.Seed();
  ReadSweepValues(&c, &r.sweep);
  r.detected = c.Integer() != 0;
  r.wrong_id = c.Integer() != 0;
  r.has_pose = c.Integer() != 0;
  r.false_positives = static_cast<int>(c.Integer());
  r.flip = c.Integer() != 0;
  r.truth = c.Pose();
  r.estimate = c.Pose();
  r.has_arm = c.Integer() != 0;
  r.arm = c.Pose();
  ReadPoseError(&c, &r.error);
  r.keypoint_error_px = c.Number();
  r.reprojection_px = c.Number();
  r.visible_fraction = c.Number();
  r.time_ms = c.Number();
  for (auto* a : {&r.ring_h, &r.ring_delta_phi_deg, &r.ring_u_over_v}) {
    for (double& v : *a) v = c.Number();
  }
  r.decoded_id = static_cast<int>(c.Integer());
  r.ring_t = c.Number();
  const int64_t frame_rows = c.Integer();
  if (frame_rows < 0 || frame_rows > 1000000) c.Fail("frame_rows", "out of range");
  r.frame_rows = static_cast<int>(frame_rows);
  r.over_budget = c.Integer() != 0;
  return r;
}

std::vector<FrameRow> ReadFramesCsv(const std::string& path, size_t* partial_tail_bytes,
                                    std::vector<std::string>* row_lines) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "", "cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  if (partial_tail_bytes) *partial_tail_bytes = 0;
  std::vector<FrameRow> rows;
  size_t pos = 0;
  int line_number = 0;
  while (pos < text.size()) {
    const size_t end = text.find('\n', pos);
    if (end == std::string::npos) {
      if (partial_tail_bytes) *partial_tail_bytes = text.size() - pos;
      break;
    }
    ++line_number;
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    if (line_number == 1) {
      if (line + "\n" != FramesCsvHeader()) {
        // Also what a folder written by an earlier version gives (frames.csv gained
        // over_budget): resuming or merging it would mix two row formats.
        throw Error(path, "line 1",
                    "not this ringsim's frames.csv header (columns differ; a folder written by another "
                    "ringsim version cannot be resumed or merged: write to a new folder)");
      }
      continue;
    }
    if (line.empty()) continue;
    rows.push_back(ParseRowLine(line, path, line_number));
    if (row_lines) row_lines->push_back(line + "\n");
  }
  if (line_number == 0 && text.empty()) throw Error(path, "", "empty file");
  return rows;
}

std::set<int64_t> WholeFrames(const std::vector<FrameRow>& rows) {
  std::map<int64_t, std::pair<int64_t, int>> count;  // frame -> rows seen, frame_rows stated
  for (const FrameRow& r : rows) {
    auto& c = count[r.frame];
    ++c.first;
    c.second = std::max(c.second, r.frame_rows);
  }
  std::set<int64_t> whole;
  for (const auto& [frame, c] : count) {
    if (c.second == 0 || c.first == c.second) whole.insert(frame);
  }
  return whole;
}

void SortRows(std::vector<FrameRow>* rows) {
  std::stable_sort(rows->begin(), rows->end(), [](const FrameRow& a, const FrameRow& b) {
    if (a.frame != b.frame) return a.frame < b.frame;
    if (a.detector != b.detector) return a.detector < b.detector;
    return a.marker < b.marker;
  });
}

}  // namespace ringsim
