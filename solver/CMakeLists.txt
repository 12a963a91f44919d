# solver/: the perception and learning pipeline, pure computation (no DDS).
#   core/   errors, JSON reading with paths, planar geometry (hv_core)
#   model/  hv-model/1: the relational constraint graph (hv_model)
#   observe/ viewpoint planning; carve/ the voxel volume (hv_scan)
add_subdirectory(core)

add_library(hv_model model/model.cc model/model_json.cc)
target_link_libraries(hv_model PUBLIC hv_core)
hv_project_target(hv_model)

# The scan: viewpoints, carving, decomposition into the initial graph.
add_library(hv_scan observe/viewpoints.cc carve/volume.cc decompose/decompose.cc)
target_link_libraries(hv_scan PUBLIC hv_model)
hv_project_target(hv_scan)
