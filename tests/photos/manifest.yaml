# The photo set: real photographs with no ring marker, from Debian packages
# (provenance and licences: tests/photos/README.md). Read by tests/ring_photo_test.cc and
# `ringsim bench --manifest tests/photos/manifest.yaml` (format: validate/photo_set.h).
# `shows:` lists the marker families an image shows; a detection of any other family on
# it is false. A later entry overrides an earlier one for its files.
images:
  # Every PNG/JPEG of OpenCV's sample data (91 files in opencv-doc 4.6.0).
  - path: /usr/share/doc/opencv-doc/examples/data
    package: opencv-doc
    shows: []
  # OpenCV's stereo calibration views: a 9 x 6 inner-corner checkerboard.
  - path: /usr/share/doc/opencv-doc/examples/data/left01.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left02.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left03.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left04.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left05.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left06.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left07.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left08.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left09.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left11.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left12.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left13.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/left14.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right01.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right02.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right03.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right04.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right05.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right06.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right07.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right08.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right09.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right11.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right12.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right13.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/right14.jpg
    package: opencv-doc
    shows: [checkerboard]
  - path: /usr/share/doc/opencv-doc/examples/data/chessboard.png
    package: opencv-doc
    shows: [checkerboard]
  # Photographs of the Ubuntu Touch 16.04 wallpaper contest (2018), 1.5-16 MP.
  - path: /usr/share/backgrounds/Bridge_by_Sander_Klootwijk.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/Dragonfly_by_Bolly.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/Picture_0B_by_freespace.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/Picture_1A_by_freespace.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/Wine_by_Jakkub_Mede.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/aitzgorri_by_Aitzol_Berasategi.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/analogpattern_by_Peter_Nerlich.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/free_by_Peter_Nerlich.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/friends_by_Aitzol_Berasategi.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/greentock_by_Peter_Nerlich.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/life_by_Aitzol_Berasategi.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/picosdeeuropa_by_Aitzol_Berasategi.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/seeding_by_Clements_Engelhardt.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/sunset_by_Aitzol_Berasategi.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  - path: /usr/share/backgrounds/umang_by_Abhishek_Mudgal.jpg
    package: lomiri-wallpapers-16.04
    shows: []
  # A portrait (Grace Hopper), matplotlib's sample data.
  - path: /usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg
    package: python-matplotlib-data
    shows: []
