// The AprilTag families and ArUco dictionaries ringsim supports, each listed once.
//
// scene/ renders them and detector/ detects them, and the detector may not link scene/
// (DESIGN §1). Core must not link libapriltag or OpenCV, so the lists are X-macros of bare
// names: each includer includes the library's own headers and defines X to build the table
// it needs (e.g. {"tag36h11", tag36h11_create, tag36h11_destroy}).
#pragma once

// libapriltag 3.3's families, tag36h11 (the default) first.
#define RINGSIM_APRILTAG_FAMILIES(X)                                                     \
  X(tag36h11) X(tag16h5) X(tag25h9) X(tag36h10) X(tagStandard41h12) X(tagStandard52h13) \
  X(tagCircle21h7) X(tagCircle49h12) X(tagCustom48h12)

// OpenCV 4.6 contrib's predefined dictionaries, in cv::aruco::PREDEFINED_DICTIONARY_NAME order.
#define RINGSIM_ARUCO_DICTIONARIES(X)                                                    \
  X(DICT_4X4_50) X(DICT_4X4_100) X(DICT_4X4_250) X(DICT_4X4_1000)                        \
  X(DICT_5X5_50) X(DICT_5X5_100) X(DICT_5X5_250) X(DICT_5X5_1000)                        \
  X(DICT_6X6_50) X(DICT_6X6_100) X(DICT_6X6_250) X(DICT_6X6_1000)                        \
  X(DICT_7X7_50) X(DICT_7X7_100) X(DICT_7X7_250) X(DICT_7X7_1000)                        \
  X(DICT_ARUCO_ORIGINAL) X(DICT_APRILTAG_16h5) X(DICT_APRILTAG_25h9)                     \
  X(DICT_APRILTAG_36h10) X(DICT_APRILTAG_36h11)
