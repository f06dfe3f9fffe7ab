// COCO keypoints export (cocodataset.org/#format-data) of a labelled ringsim dataset.
//
// Written under out_dir (docs/design.md §9):
//   annotations.json   info, images [{id, file_name, width, height}], categories, annotations
//   images/NNNNNN.png  the images as rendered
// Categories: one per family and keypoint layout ("ring", "apriltag", "aruco",
// "checkerboard_7x6"), with `keypoints` (the label's names, in order) and `skeleton` (1-based
// index pairs: the ring's square ABCD plus A-E-F; a tag's border; a board's grid).
// Annotations: one per label marker with at least one visible pixel (the EXR's marker_index):
//   bbox [x, y, w, h] and area of the visible mask; segmentation: uncompressed RLE of that
//   mask ({"counts", "size": [h, w]}, column-major runs starting with a run of 0s, as
//   pycocotools' frPyObjects reads it); keypoints [x, y, v]: v = 0 when the point does not
//   project into the image (x = y = 0), 1 when it does but another surface is in front (the
//   EXR pixel nearest to it is not this marker), 2 when visible; num_keypoints (v > 0);
//   ringsim_marker {family, id, variant, size_m, label_index}.
// COORDINATES: COCO puts (0, 0) at the top-left CORNER of the top-left pixel, ringsim at its
// centre (docs/design.md §2), so x_coco = x_ringsim + 0.5 and y_coco = y_ringsim + 0.5, for
// keypoints and for bbox (a box of pixels x0..x1 is [x0, y0, x1 - x0 + 1, ...] in COCO, whose
// left edge x0 - 0.5 + 0.5 = x0).
#pragma once

#include <string>

namespace ringsim {

struct CocoExportStats {
  int images = 0;
  int annotations = 0;
  int categories = 0;
};

// Reads every frame of `dataset_dir` (export/export_frame.h) and writes annotations.json and
// images/ into `out_dir` (created; must not hold files), all or nothing. Throws Error.
CocoExportStats ExportCoco(const std::string& dataset_dir, const std::string& out_dir);

// The half-pixel shift between ringsim's pixel-centre and COCO's pixel-corner coordinates.
constexpr double kCocoPixelShift = 0.5;

}  // namespace ringsim
