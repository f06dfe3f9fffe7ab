# OpenCV 4.6 aruco with its defaults, except SUBPIX corner refinement (OpenCV's default is
# NONE). Every cv::aruco::DetectorParameters field can be set by its snake_case name.
detector: aruco
dictionary: DICT_4X4_50
corner_refinement: SUBPIX
corner_refinement_win_size: 5
corner_refinement_max_iterations: 30
corner_refinement_min_accuracy: 0.1
