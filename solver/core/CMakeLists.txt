# hv_core: errors, JSON reading with paths, planar geometry. No heavy headers.
add_library(hv_core check.cc constraint_type.cc format_error.cc json_cursor.cc footprint.cc sensor_data.cc)
target_include_directories(hv_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hv_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
hv_project_target(hv_core)
