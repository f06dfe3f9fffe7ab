# Base scene of configs/experiments/dataset_random.yaml: the JHSM130Bs camera's 640 x 480
# setting with its preset optics (25 mm f/4, diffraction PSF, thin-lens defocus) and sensor
# (`optics: {}` and `sensor: {}` take the preset's sections as they are), lit by 1000 lx.
# The experiment's randomize: section draws the camera preset, markers, light, exposure,
# focus, aperture and motion of every frame.
camera: {preset: jhsm130bs_640x480}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90}
optics: {}
sensor: {}
light: {illuminance_lux: 1000}
exposure_us: 1000
randomize: {}
seed: 1
