corner_refinement: SUBPIX
corner_refinement_win_size: 1000
