// Steps 1-2 of the Circular-ring detector (Yu et al. 2021, sections 4.1-4.2):
// preprocessing (Gaussian blur, Canny, flood fill from a corner) and union-find edge
// segmentation with the characteristic value G (eqs. 3-4) and the eight-region
// continuity test (eq. 5).
//
// Reading of section 4.2 (the paper is terse; eqs. 3-4 and the offsets 0.0511/-0.0285 are
// AprilTag 3's `do_gradient_clusters` / `fit_quad`, so we read them the AprilTag way):
//  - the "Floodfill image" holds 255 on Canny edges, 127 where the flood fill reached and
//    0 in regions the fill could not reach (regions enclosed by closed edges);
//  - union-find joins equal neighbours: 255-pixels 8-connected (Canny curves are 8-connected),
//    0-pixels 4-connected (a thin 8-connected curve separates only 4-connected regions, and the
//    flood fill is 4-connected too, so the two agree); 127 takes no part ("removed");
//  - every neighbour pair (x, y), (x + i, y + j) with f + f' = 255 (one edge pixel, one
//    enclosed pixel; (i, j) in {(1,0), (0,1), (-1,1), (1,1)} so each pair is seen once) gives
//    an edge point at the pair's midpoint, stored doubled (X, Y) = (2x + i, 2y + j);
//  - an "edge" is the set of points sharing the same (enclosed region, edge curve) pair, so
//    one ring yields one edge inside its outer curve (G > 0) and one outside its inner curve
//    (G < 0): the two boundaries of the black annulus;
//  - G = sum((X - Xbar) g_x + (Y - Ybar) g_y) with g pointing from the 0-pixel to the
//    255-pixel; the paper clamps negative g_x, g_y to 0 (kept as an option: with the clamp only
//
// Step 1, PreprocessForRings (ring_preprocess.h): NonFlatTileBox, NonFlatWindow,
// BlurAndCannyOnCandidateBox or BlurAndCannyOnWindow, ClearTexturedTiles, CloseCurveGaps,
// FloodBackground (FloodFromBorder, ring_runs.h). Step 2, SegmentEdges (ring_segment.h):
// labels (ComponentIds), pairs (CollectPairs), gather (GatherSegments), screen
// (ScreenSegments). The labels come first because a pair's segment is the pair of its two
// pixels' component labels.
#pragma once

#include "detector/ring_preprocess.h"  // step 1
#include "detector/ring_segment.h"     // step 2
