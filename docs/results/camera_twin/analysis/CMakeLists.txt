# The measurements behind docs/results/camera_twin/corner_rms.md: two throw-away analysis
# programs built against an installed ringsim (as tests/install_consumer does):
#   cmake --install build --prefix /tmp/ringsim_inst
#   cmake -S docs/results/camera_twin/analysis -B /tmp/analysis -G Ninja -DCMAKE_PREFIX_PATH=/tmp/ringsim_inst
#   cmake --build /tmp/analysis
# They are not part of the build and not tested; corner_rms.md gives the command of every output.
cmake_minimum_required(VERSION 3.22)
project(twin13_analysis LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_BUILD_TYPE Release)
find_package(ringsim 0.1 CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core calib3d imgcodecs imgproc)
find_package(Ceres CONFIG REQUIRED)
add_executable(residuals residuals.cc)
target_link_libraries(residuals PRIVATE ringsim::ringsim_calib ringsim::ringsim_detector ${OpenCV_LIBS})
add_executable(shape shape.cc)
target_link_libraries(shape PRIVATE ringsim::ringsim_calib ringsim::ringsim_detector Ceres::ceres ${OpenCV_LIBS})
