# ringsim camera fit: a camera model for scenes (`camera_model: configs/camera_models/opencv_left.yaml`), scene/camera_model.h
camera_model:
  psf_sigma_px: 0.72130448623562893
  psf_sigma_edge_px: 1.2796114219832451
  black_level_dn: 0
  white_level_dn: 267.93021638677681
  gamma: 1.2636414965703331
  vignetting_k2: -0.437495571469591
  vignetting_k4: 0
  read_noise_dn: 2.4996306788504845
  shot_noise_gain_dn: 0.077728016615202525
  saturation_dn: 246
  jpeg_quality: 50
fit: {"camera":"/usr/share/doc/opencv-doc/examples/data/left_intrinsics.yml","detector_config":"configs/detectors/checkerboard_9x6.yaml","exposures":[0.9833210533636679,0.9001576045509236,1.0889537300406682,1.033521005664664,0.80218374012234],"iterations":8,"photo":{"edge_width_px":2.25,"ink_dn":22.0,"noise_ink_dn":1.0277581770153479,"noise_paper_dn":2.4533251869162096,"paper_dn":234.0},"photos":["/usr/share/doc/opencv-doc/examples/data/left01.jpg","/usr/share/doc/opencv-doc/examples/data/left02.jpg","/usr/share/doc/opencv-doc/examples/data/left03.jpg","/usr/share/doc/opencv-doc/examples/data/left06.jpg","/usr/share/doc/opencv-doc/examples/data/left09.jpg"],"quality":{"jpeg_table_error":0.0,"levels_from_exposures":true,"noise_rms_dn2":0.20039755042956162,"profile_gamma":0.65,"saturated_squares":32,"tone_rms":0.012956951701709853,"vignetting_rms":0.07824783774544514,"width_slope_px":1.1467581207238011},"seed":1,"twin":{"edge_width_px":2.376237623762376,"ink_dn":24.0,"noise_ink_dn":1.0927295183380608,"noise_paper_dn":2.5008240735410734,"paper_dn":234.0}}
