# devices/: the emulated hardware and the ground truth it acts on.
#   scene/  hv-scene/1 types, reader, validator and writer (hv_scene)
add_library(hv_scene scene/scene.cc scene/scene_json.cc)
target_link_libraries(hv_scene PUBLIC hv_core)
hv_project_target(hv_scene)
