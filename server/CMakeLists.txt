# server/: the daemon hvd and its DDS adapter.
#   dds/  RAII entities, loopback configuration, and the one place that
#         converts between IDL samples and the project's types (hv_dds)
add_library(hv_dds dds/entity.cc dds/model_codec.cc dds/service_topics.cc dds/rpc_client.cc
                   dds/model_subscriber.cc)
target_link_libraries(hv_dds PUBLIC hv_idl hv_model CycloneDDS::ddsc)
hv_project_target(hv_dds)

# jobs/: the pipeline driven on the device interfaces (hv_jobs).
add_library(hv_jobs jobs/scan_job.cc jobs/explore_job.cc)
target_link_libraries(hv_jobs PUBLIC hv_learn hv_rig)
hv_project_target(hv_jobs)

# store/: every model version in SQLite (hv_store).
find_package(SQLite3 REQUIRED)
add_library(hv_store store/model_store.cc)
target_link_libraries(hv_store PUBLIC hv_model PRIVATE SQLite::SQLite3)
hv_project_target(hv_store)

# service/: the daemon over DDS (hv_service).
add_library(hv_service service/daemon.cc service/device_taps.cc service/json_log.cc
                       service/request_check.cc)
target_link_libraries(hv_service PUBLIC hv_jobs hv_dds hv_store spdlog::spdlog
                                  PRIVATE nlohmann_json::nlohmann_json)
hv_project_target(hv_service)

add_executable(hvd hvd/main.cc)
target_link_libraries(hvd PRIVATE hv_service hv_jobs CLI11::CLI11 spdlog::spdlog)
hv_project_target(hvd)
