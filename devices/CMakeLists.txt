# devices/: the emulated hardware and the ground truth it acts on.
#   scene/         hv-scene/1 types, reader, validator and writer (hv_scene)
#   world/         the solids at their current poses; analytic ray casting
#   range_sensor/  the range-sensor interface and its emulator
#   io/            range images as 16-bit PNG and colour previews (OpenCV)
#   hvemu/         the emulators on their own, from the command line
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(hv_scene scene/scene.cc scene/scene_json.cc)
target_link_libraries(hv_scene PUBLIC hv_core)
hv_project_target(hv_scene)

add_library(hv_devices world/solids.cc range_sensor/range_sensor.cc)
target_link_libraries(hv_devices PUBLIC hv_scene)
hv_project_target(hv_devices)

add_library(hv_device_io io/range_png.cc)
target_link_libraries(hv_device_io PUBLIC hv_devices PRIVATE ${OpenCV_LIBS})
target_include_directories(hv_device_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
hv_project_target(hv_device_io)

add_executable(hvemu hvemu/main.cc)
target_link_libraries(hvemu PRIVATE hv_device_io CLI11::CLI11)
hv_project_target(hvemu)
