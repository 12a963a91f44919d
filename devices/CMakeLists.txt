# devices/: the emulated hardware and the ground truth it acts on.
#   scene/         hv-scene/1 types, reader, validator and writer (hv_scene)
#   world/         the solids at their current poses; analytic ray casting
#   range_sensor/  the range-sensor interface and its emulator
#   camera/        the camera interface and its OpenCV renderer (hv_camera)
#   physics/       the tabletop as a Simbody system; pushes (hv_physics)
#   manipulator/   the manipulator interface and its emulator
#   rig/           the emulated cell: physics + range sensor + camera + manipulator (hv_rig)
#   io/            range images as 16-bit PNG and colour previews (OpenCV)
#   hvemu/         the emulators on their own, from the command line
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(hv_scene scene/scene.cc scene/scene_json.cc scene/markers.cc)
target_link_libraries(hv_scene PUBLIC hv_core)
hv_project_target(hv_scene)

add_library(hv_devices world/solids.cc range_sensor/range_sensor.cc)
target_link_libraries(hv_devices PUBLIC hv_scene)
hv_project_target(hv_devices)

find_package(Simbody REQUIRED)
add_library(hv_physics physics/tabletop_physics.cc)
target_link_libraries(hv_physics PUBLIC hv_devices PRIVATE ${Simbody_LIBRARIES})
target_include_directories(hv_physics SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
hv_project_target(hv_physics)

add_library(hv_camera camera/camera.cc)
target_link_libraries(hv_camera PUBLIC hv_devices PRIVATE ${OpenCV_LIBS})
target_include_directories(hv_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
hv_project_target(hv_camera)

add_library(hv_rig manipulator/manipulator.cc rig/emulated_rig.cc)
target_link_libraries(hv_rig PUBLIC hv_physics hv_camera)
hv_project_target(hv_rig)

add_library(hv_device_io io/images.cc)
target_link_libraries(hv_device_io PUBLIC hv_devices hv_camera PRIVATE ${OpenCV_LIBS})
target_include_directories(hv_device_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
hv_project_target(hv_device_io)

add_executable(hvemu hvemu/main.cc)
target_link_libraries(hvemu PRIVATE hv_device_io hv_physics CLI11::CLI11)
hv_project_target(hvemu)
