# The Circular-ring detector (detector/ring_detector.h). The preset is chosen apart from this
# file, by the detector's name (`--detector ring` or `--detector ring_paper` in detect, bench
# and validate), and this file's options apply on top of either preset, so it sets nothing by
# default: every key below is commented out and shows the value of each preset.
#
#   key                    paper   default   meaning
#   blur_kernel_px         5       3         Gaussian kernel side, odd, [1, 31] (1: no blur)
#   blur_sigma_px          1.0     0.8       Gaussian sigma, px
#   canny_low              40      40        Canny hysteresis thresholds (Sobel 3x3 units)
#   canny_high             100     100
#   h_min                  1.55    1.3       rule (4): u_outer / u_inner in [h_min, h_max]
#   h_max                  2.0     2.3
#   k                      0.06    0.1       rule (7): centre difference < k * u, per axis
#   max_line_distance_px   1.13    1.13      step 2: L, distance of E from line AC, px
#   max_cross_ratio_error  0.33    0.33      step 5 (paper): |R - R_id| tolerance
#   max_t_error            0.03    0.006     step 5/8 (default): |t - t_id| tolerance, below half
#                                            the spacing of the ids decoded (never rounded)
#   code_book_size         1       17        ids 0..N-1 decoded (DESIGN §3): 5, 17, 33 are
#                                            0.08, 0.02, 0.01 apart in t (paper: id 0 only)
#   candidate_t_error      0       0.03      step 5's looser tolerance on the decoder's centres
#                                            (default; step 8 then applies max_t_error)
#
# Not configurable here (fixed per preset, measured in tests/ring_*_test.cc): the default
# preset's sub-pixel edges, pose-corrected centres, small-marker pass (2x upsampled windows)
# and IPPE pose; the paper preset's EPnP pose.
detector: ring
# blur_kernel_px: 3
# blur_sigma_px: 0.8
