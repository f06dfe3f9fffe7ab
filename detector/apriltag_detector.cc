#include "detector/apriltag_detector.h"
#include "core/option_check.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/tag_families.h"
#include "core/marker_geometry.h"
#include "core/timing.h"

namespace ringsim {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
#define RINGSIM_FAMILY_ENTRY(name) {#name, name##_create, name##_destroy},
    RINGSIM_APRILTAG_FAMILIES(RINGSIM_FAMILY_ENTRY)
#undef RINGSIM_FAMILY_ENTRY
};

const FamilyEntry* FindFamily(const std::string& name) {
  for (const FamilyEntry& e : kFamilies) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

// libapriltag p[] index for each of our corners (top_left, top_right, bottom_right, bottom_left).
constexpr std::array<int, 4> kCornerFromLibrary = {3, 2, 1, 0};

class AprilTagDetector : public Detector {
 public:
  explicit AprilTagDetector(const AprilTagDetectorOptions& options) : options_(options) {
    const FamilyEntry* entry = FindFamily(options.tag_family);
    RINGSIM_CHECK(entry != nullptr);
    destroy_family_ = entry->destroy;
    family_ = entry->create();
    td_ = apriltag_detector_create();
    apriltag_detector_add_family_bits(td_, family_, options.max_hamming);
    td_->quad_decimate = static_cast<float>(options.quad_decimate);
    td_->quad_sigma = static_cast<float>(options.quad_sigma);
    td_->refine_edges = options.refine_edges;
    td_->nthreads = options.nthreads;
    td_->decode_sharpening = options.decode_sharpening;
    td_->debug = false;
    td_->qtp.min_cluster_pixels = options.min_cluster_pixels;
    td_->qtp.max_nmaxima = options.max_nmaxima;
    td_->qtp.critical_rad = static_cast<float>(options.critical_angle_deg * M_PI / 180.0);
    td_->qtp.cos_critical_rad = std::cos(td_->qtp.critical_rad);
    td_->qtp.max_line_fit_mse = static_cast<float>(options.max_line_fit_mse);
    td_->qtp.min_white_black_diff = options.min_white_black_diff;
    td_->qtp.deglitch = options.deglitch;
  }
  ~AprilTagDetector() override {
    apriltag_detector_destroy(td_);
    destroy_family_(family_);
  }
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  std::string name() const override { return "apriltag"; }

  // libapriltag 3.3 reads out of bounds (SIGSEGV in apriltag_quad_thresh) when the image it
  // thresholds, the input decimated by quad_decimate, is 2 px high or has no column
  // (BaselineOptions.EveryDetectorTakesTinyImages found it at 1..4 rows with the default
  // decimation 2). Such an image holds no tag: one needs total_width cells, at least a pixel
  // each, and the quad search one 4 x 4 threshold tile. Below that there is nothing to find.
  bool LibraryCanSearch(int width, int height) const {
    const int min_side = std::max(4, family_->total_width);
    if (width < min_side || height < min_side) return false;
    // The decimated size as image_u8_decimate computes it (1.5 has its own 3-to-2 path).
    const float f = td_->quad_decimate;
    int w = width, h = height;
    if (f == 1.5f) {
      w = width / 3 * 2;
      h = height / 3 * 2;
    } else if (f > 1) {
      const int factor = static_cast<int>(f);
      w = 1 + (width - 1) / factor;
      h = 1 + (height - 1) / factor;
    }
    return w >= 4 && h >= 4;
  }

  std::vector<MarkerDetection> Detect(const ImageU8& image,
                                      const CameraIntrinsics& camera) override {
    const auto start = std::chrono::steady_clock::now();
    if (!LibraryCanSearch(image.width(), image.height())) return {};
    // libapriltag reads the image only; wrapping avoids a copy.
    image_u8_t im{image.width(), image.height(), image.width(),
                  const_cast<uint8_t*>(image.data())};
    zarray_t* found = apriltag_detector_detect(td_, &im);
    std::vector<MarkerDetection> detections;
    const auto keypoints = SquareTagKeypoints(options_.size_m);
    const std::vector<Eigen::Vector3d> corners_m = {keypoints[0].marker_m, keypoints[1].marker_m,
                                                    keypoints[2].marker_m, keypoints[3].marker_m};
    for (int i = 0; i < zarray_size(found); ++i) {
      apriltag_detection_t* d = nullptr;
      zarray_get(found, i, &d);
      if (d->decision_margin < options_.min_decision_margin) continue;
      MarkerDetection det;
      det.family = "apriltag";
      det.id = d->id;
      std::array<Eigen::Vector2d, 4> corners;
      for (int k = 0; k < 4; ++k) {
        const int j = kCornerFromLibrary[k];
        corners[k] = Eigen::Vector2d(d->p[j][0] - kAprilTagPixelOffset,
                                     d->p[j][1] - kAprilTagPixelOffset);
        det.keypoints.push_back({keypoints[k].name, corners[k]});
      }
      det.centre_px = SquareCentrePx(corners, camera);
      det.keypoints.push_back({keypoints[4].name, det.centre_px});
      if (options_.estimate_pose && camera.fx > 0) {
        PoseOptions pose_options;
        pose_options.method = options_.pose_method;
        SetDetectionPose({corners.begin(), corners.end()}, corners_m, camera, pose_options, &det);
      }
      detections.push_back(std::move(det));
    }
    apriltag_detections_destroy(found);
    const double ms =
        MsSince(start);
    for (auto& d : detections) d.time_ms = ms;
    return detections;
  }

 private:
  AprilTagDetectorOptions options_;
  apriltag_family_t* family_ = nullptr;
  void (*destroy_family_)(apriltag_family_t*) = nullptr;
  apriltag_detector_t* td_ = nullptr;
};

}  // namespace

const std::vector<std::string>& AprilTagFamilies() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const FamilyEntry& e : kFamilies) names.push_back(e.name);
    return names;
  }();
  return kNames;
}

namespace {

// The megabytes of libapriltag 3.3's decode table for `family` (quick_decode_init: capacity
// = codes * (1 + n + n(n-1) + n(n-1)(n-2)) up to max_hamming terms, ordered bit tuples,
// 3 slots per entry, 16 bytes a slot).
double DecodeTableMb(const FamilyEntry& entry, int max_hamming) {
  apriltag_family_t* family = entry.create();
  const double codes = family->ncodes, bits = family->nbits;
  entry.destroy(family);
  double variants = 0, term = 1;
  for (int k = 0; k <= max_hamming; ++k) {
    variants += term;
    term *= bits - k;
  }
  return codes * variants * 3 * 16 / (1024.0 * 1024.0);
}

}  // namespace

void AprilTagDetectorOptions::CheckInto(OptionCheck* c) const {
  const FamilyEntry* entry = FindFamily(tag_family);
  if (!entry) {
    std::string list;
    for (const auto& n : AprilTagFamilies()) list += (list.empty() ? "" : ", ") + n;
    c->Fail("tag_family", "unknown AprilTag family '" + tag_family + "' (expected one of: " + list + ")");
  }
  c->Above("size_m", size_m, 0.0);
  c->Below("size_m", size_m, HUGE_VAL);
  c->Within("quad_decimate", quad_decimate, 1.0, 100.0);  // 1: full resolution
  c->Within("quad_sigma", quad_sigma, -100.0, 100.0);     // px
  c->Within("nthreads", nthreads, 1, 64);
  c->Within("decode_sharpening", decode_sharpening, 0.0, 100.0);
  c->Within("max_hamming", max_hamming, 0, 3);
  c->AtLeast("max_decode_table_mb", max_decode_table_mb, 1);
  if (c->ok() && entry) {
    const double table_mb = DecodeTableMb(*entry, max_hamming);
    if (table_mb > max_decode_table_mb) {
      c->Fail("max_hamming", "with " + tag_family + " builds a decode table of about " +
                                 std::to_string(static_cast<long>(table_mb)) + " MB, above max_decode_table_mb (" +
                                 std::to_string(max_decode_table_mb) + "); lower max_hamming or raise the limit");
    }
  }
  c->AtLeast("min_cluster_pixels", min_cluster_pixels, 0);
  // libapriltag's quad_segment_maxima tries every 4 of the maxima it keeps (four nested
  // loops), so the time per candidate grows with the fourth power of this.
  c->Within("max_nmaxima", max_nmaxima, 1, 32);
  c->AtLeast("critical_angle_deg", critical_angle_deg, 0.0);
  c->Below("critical_angle_deg", critical_angle_deg, 90.0);
  c->AtLeast("max_line_fit_mse", max_line_fit_mse, 0.0);
  c->Within("min_white_black_diff", min_white_black_diff, 0, 255);
  c->AtLeast("min_decision_margin", min_decision_margin, 0.0);
}

AprilTagDetectorOptions ParseAprilTagOptions(const ConfigNode& node, AprilTagDetectorOptions o) {
  node.CheckKeys({"tag_family", "quad_decimate", "quad_sigma", "refine_edges", "nthreads",
                  "decode_sharpening", "max_hamming", "min_cluster_pixels", "max_nmaxima",
                  "critical_angle_deg", "max_line_fit_mse", "min_white_black_diff", "deglitch",
                  "min_decision_margin", "estimate_pose", "pose_method", "max_decode_table_mb"});
  // Values are read without ranges here: CheckInto holds them, and its first violation
  // becomes the error, with the key the user wrote.
  o.tag_family = node.String("tag_family", o.tag_family);
  o.quad_decimate = node.Number("quad_decimate", o.quad_decimate);
  o.quad_sigma = node.Number("quad_sigma", o.quad_sigma);
  o.refine_edges = node.Boolean("refine_edges", o.refine_edges);
  o.nthreads = node.Integer("nthreads", o.nthreads);
  o.decode_sharpening = node.Number("decode_sharpening", o.decode_sharpening);
  o.max_hamming = node.Integer("max_hamming", o.max_hamming);
  o.min_cluster_pixels = node.Integer("min_cluster_pixels", o.min_cluster_pixels);
  o.max_nmaxima = node.Integer("max_nmaxima", o.max_nmaxima);
  o.critical_angle_deg = node.Number("critical_angle_deg", o.critical_angle_deg);
  o.max_line_fit_mse = node.Number("max_line_fit_mse", o.max_line_fit_mse);
  o.min_white_black_diff = node.Integer("min_white_black_diff", o.min_white_black_diff);
  o.deglitch = node.Boolean("deglitch", o.deglitch);
  o.min_decision_margin = node.Number("min_decision_margin", o.min_decision_margin);
  o.max_decode_table_mb = node.Integer("max_decode_table_mb", o.max_decode_table_mb);
  o.estimate_pose = node.Boolean("estimate_pose", o.estimate_pose);
  if (node.Has("pose_method")) {
    o.pose_method = ParsePoseMethod(node.String("pose_method"), node.file(), node.KeyPath("pose_method"));
  }
  CheckInSection(node.key_path(), [&] { ThrowIfInvalid(o, node.file()); });
  return o;
}

std::unique_ptr<Detector> MakeAprilTagDetector(const AprilTagDetectorOptions& options) {
  RINGSIM_CHECK_OPTIONS(options);
  return std::make_unique<AprilTagDetector>(options);
}

std::unique_ptr<Detector> CreateAprilTagDetector(const DetectorRequest& request) {
  AprilTagDetectorOptions options;
  options.size_m = request.size_m;
  if (request.options) options = ParseAprilTagOptions(*request.options, options);
  ThrowIfInvalid(options);
  return MakeAprilTagDetector(options);
}

}  // namespace ringsim
