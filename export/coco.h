// COCO keypoints export (cocodataset.org/#format-data) of a labelled ringsim dataset.
//
// Written under out_dir (docs/design.md §9):
//   annotations.json   info, licenses, images, categories, annotations
//   images/NNNNNN.png  the images as rendered
// info: description (the dataset folders), url, version, year, contributor, date_created (the
//   UTC date of the newest label, so a re-export is byte-identical), pixel_convention.
// licenses: one record (id 1); the images are rendered, their terms are the owner's.
// images: {id = frame + 1 (COCO ids start at 1), file_name "NNNNNN.png" (the label's
//   number), width, height, license 1, ringsim_frame (the label's frame number)}.
// Categories (ids from 1): one per family and keypoint layout ("ring", "apriltag", "aruco",
// "checkerboard_7x6"), with `keypoints` (the label's names, in order) and `skeleton` (1-based
// index pairs: the ring's square ABCD plus A-E-F; a tag's border; a board's grid), and the
// label's `family` and `variant`.
// Annotations (ids from 1): one per label marker with at least one visible pixel (the EXR's
//   marker_index), iscrowd 0: bbox [x, y, w, h] and area (pixel count) of the visible mask;
//   segmentation: that mask as polygons, one per 4-connected part with its holes bridged in
//   (export/mask_polygon.h: a pixel is in it exactly when its centre is, so the polygons'
//   area is `area`), as COCO's tools expect with iscrowd 0; keypoints [x, y, v]: v = 0 when
//   the point does not project into the image (x = y = 0), 1 when it does but another
//   surface is in front (the EXR pixel nearest to it is not this marker), 2 when visible;
//   num_keypoints (v > 0);
//   ringsim_marker {family, id, variant, size_m, label_index}.
// COORDINATES: COCO puts (0, 0) at the top-left CORNER of the top-left pixel, ringsim at its
// centre (docs/design.md §2), so x_coco = x_ringsim + 0.5 and y_coco = y_ringsim + 0.5, for
// keypoints and for bbox (a box of pixels x0..x1 is [x0, y0, x1 - x0 + 1, ...] in COCO, whose
// left edge x0 - 0.5 + 0.5 = x0).
#pragma once

#include <string>
#include <vector>

namespace ringsim {

struct CocoExportCounters {
  int images = 0;
  int annotations = 0;
  int categories = 0;
};

// Reads every frame of the dataset folders (render folders or sweep outputs, such as a
// sweep's shards: ListDatasetLabels, export/export_frame.h) and writes one annotations.json
// and images/ into `out_dir` (created; must not hold files), all or nothing. Throws Error.
CocoExportCounters ExportCoco(const std::vector<std::string>& dataset_dirs, const std::string& out_dir);

// COCO image id of frame f: f + kCocoImageIdOffset (COCO's ids start at 1).
constexpr int kCocoImageIdOffset = 1;

// The half-pixel shift between ringsim's pixel-centre and COCO's pixel-corner coordinates.
constexpr double kCocoPixelShift = 0.5;

}  // namespace ringsim
