adaptive_thresh_win_size_max: 100000
