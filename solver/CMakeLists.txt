# solver/: the perception and learning pipeline, pure computation (no DDS).
#   core/   errors, JSON reading with paths, planar geometry (hv_core)
#   model/  hv-model/1: the relational constraint graph (hv_model)
#   observe/ viewpoints, marks; carve/ the voxel volume; decompose/ objects;
#   scan/ the initial graph (hv_scan)
#   track/ marks through frames; motion/ rigid fits; learn/ plan, classify,
#   update the graph (hv_learn)
add_subdirectory(core)

add_library(hv_model model/model.cc model/model_json.cc model/model_dot.cc model/model_export.cc)
target_link_libraries(hv_model PUBLIC hv_core)
hv_project_target(hv_model)

# The scan: viewpoints, carving, decomposition into the initial graph.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(hv_scan observe/viewpoints.cc observe/marks.cc observe/range_fusion.cc carve/volume.cc decompose/decompose.cc decompose/top_steps.cc
                    scan/initial_model.cc scan/pictures.cc)
target_link_libraries(hv_scan PUBLIC hv_model PRIVATE ${OpenCV_LIBS})
target_include_directories(hv_scan SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
hv_project_target(hv_scan)

# Push and learn: mark tracking, rigid motion (formula (1) and Ceres), push
# planning, constraint classification, graph updates (hv_learn).
find_package(Ceres 2.1 REQUIRED)
add_library(hv_learn track/mark_tracker.cc track/outline_tracker.cc track/push_picture.cc motion/rigid_fit.cc
                     learn/classify.cc learn/push_planner.cc learn/model_update.cc)
target_link_libraries(hv_learn PUBLIC hv_scan PRIVATE Ceres::ceres ${OpenCV_LIBS})
target_include_directories(hv_learn SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
hv_project_target(hv_learn)
