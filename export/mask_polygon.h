// A binary mask as COCO polygons (cocodataset.org/#format-data, "segmentation" of an
// annotation with iscrowd 0): lists of corner points [x1, y1, x2, y2, ...] whose union is the
// object, read by pycocotools' frPyObjects + merge.
//
// Method:
//   1. Every side of a set pixel whose neighbour across it is unset (or outside the image)
//      is a directed unit edge on the pixel-corner lattice, oriented clockwise on screen
//      (y down) around its pixel, so an outer boundary runs clockwise and a hole's
//      counter-clockwise.
//   2. The edges are linked into closed loops; at a corner where two set pixels touch only
//      diagonally the loop turns toward its own pixel, so the two stay separate loops
//      (4-connected components, as the mask's pixels are counted).
//   3. Corners where the loop goes straight on are dropped.
//   4. Each hole is joined to the smallest outer loop around it by a bridge: the polygon runs
//      along the outer loop to its vertex nearest the hole, once round the hole, and back
//      along the same zero-width segment. A segment run twice changes no point's even-odd
//      count, so the polygon still covers exactly the mask: COCO polygons have no holes
//      otherwise (frPyObjects merges a list's polygons as a union).
// COORDINATES: pixel (x, y) covers [x, x + 1] x [y, y + 1] (COCO's pixel-corner convention,
// export/coco.h), so a pixel is in the polygon exactly when its centre (x + 0.5, y + 0.5) is
// inside by the even-odd rule, and the polygon's area is the mask's pixel count.
#pragma once

#include <vector>

#include "core/image.h"

namespace ringsim {

// One polygon per 4-connected component of the set pixels (non-zero), its holes bridged in;
// each as flat [x1, y1, x2, y2, ...] integer corner coordinates, at least 4 points. Empty for
// an empty mask. Components in the order of their top-left pixel (row-major).
std::vector<std::vector<int>> MaskPolygons(const ImageU8& mask);

}  // namespace ringsim
