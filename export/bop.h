// BOP export (the Benchmark for 6D Object Pose Estimation's dataset format,
// github.com/thodan/bop_toolkit, docs/bop_datasets_format.md) of a labelled ringsim dataset.
//
// Written under out_dir (docs/design.md §9):
//   camera.json                      when every frame shares one camera: fx, fy, cx, cy, width,
//                                    height, depth_scale (of the first frame)
//   objects.json                     obj_id -> {family, variant, id, size_m}
//   test_targets_bop19.json          [{im_id, inst_count, obj_id, scene_id}]: per image the
//                                    objects with visib_fract >= 0.1 and their instance
//                                    count (bop_toolkit's enumerate_test_targets)
//   models/obj_NNNNNN.ply            the printed sheet, two triangles, mm, marker frame, with
//                                    texture_u/texture_v and "comment TextureFile"
//   models/obj_NNNNNN.png            the printed marker as its texture (1024 px on the
//                                    longer side, grey; v = 0 is the sheet's -y edge)
//   models/models_info.json          diameter, min_x/y/z, size_x/y/z, mm; symmetries_discrete
//                                    (row-major 4x4, mm) of turns that leave the print unchanged
//   models_eval/                     the same files (bop_toolkit's evaluation reads these)
//   <split>/<scene>/scene_camera.json    per image: cam_K (row-major 3x3, px), depth_scale
//                                        (mm per depth unit)
//   <split>/<scene>/scene_gt.json        per image: [{cam_R_m2c (row-major), cam_t_m2c (mm),
//                                        obj_id}], one entry per label marker, in label order
//   <split>/<scene>/scene_gt_info.json   per entry: bbox_obj, bbox_visib ([x, y, w, h] px,
//                                        [-1, -1, -1, -1] when empty), px_count_all,
//                                        px_count_valid, px_count_visib, visib_fract
//   <split>/<scene>/gray/NNNNNN.png      the image as rendered (grey, 8 or 16 bit; BOP keeps
//                                        single-channel images in gray/, as ITODD does)
//   <split>/<scene>/depth/NNNNNN.png     16-bit depth, depth_mm = value * depth_scale
//   <split>/<scene>/mask/NNNNNN_AAAAAA.png, mask_visib/...   0/255, image id and entry index
//
// BOP's camera is K alone, so a frame whose camera has distortion is refused (cam_K would
// not reproject the labels). Object ids: one per (family, variant, id, size), numbered from
// 1 in sorted order: a model has one size, so the same marker at two sizes is two objects.
// Image ids are the label numbers (000042.json -> 42), unique across the folders of one
// export (a sweep's shards hold disjoint frames). As in bop_toolkit's calc_gt_info,
// bbox_obj and px_count_all count the whole silhouette, also outside the image; px_count_valid
// the silhouette pixels inside the image with depth; px_count_visib those of mask_visib.
#pragma once

#include <string>
#include <vector>

#include "core/option_check.h"

namespace ringsim {

struct BopExportOptions {
  std::string split = "test";  // split folder name, non-empty [a-z0-9_]
  int scene_id = 0;            // scene folder number, [0, 999999]
  // The first bad value under its command-line key (--split, --scene-id).
  void CheckInto(OptionCheck* c) const;
};

struct BopExportCounters {
  int images = 0;
  int annotations = 0;  // scene_gt entries
  int objects = 0;      // distinct obj_ids
};

// Reads every frame of the dataset folders (labels, images, EXRs; render folders or sweep
// outputs such as a sweep's shards, ListDatasetLabels in export/export_frame.h) and writes
// one BOP dataset into `out_dir` (created; must not hold files). All or nothing: files are
// written into a staging folder moved into place at the end. Throws Error on bad input.
BopExportCounters ExportBop(const std::vector<std::string>& dataset_dirs, const std::string& out_dir,
                         const BopExportOptions& options);

}  // namespace ringsim
