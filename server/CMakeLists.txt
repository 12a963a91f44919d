# server/: the daemon hvd and its DDS adapter.
#   dds/  RAII entities, loopback configuration, and the one place that
#         converts between IDL samples and the project's types (hv_dds)
add_library(hv_dds dds/entity.cc dds/model_codec.cc)
target_link_libraries(hv_dds PUBLIC hv_idl hv_model CycloneDDS::ddsc)
hv_project_target(hv_dds)

# jobs/: the pipeline driven on the device interfaces (hv_jobs).
add_library(hv_jobs jobs/scan_job.cc jobs/explore_job.cc)
target_link_libraries(hv_jobs PUBLIC hv_learn hv_rig)
hv_project_target(hv_jobs)

add_executable(hvd hvd/main.cc)
target_link_libraries(hvd PRIVATE hv_jobs CLI11::CLI11)
hv_project_target(hvd)
