# server/: the daemon hvd and its DDS adapter.
#   dds/  RAII entities, loopback configuration, and the one place that
#         converts between IDL samples and the project's types (hv_dds)
add_library(hv_dds dds/entity.cc dds/model_codec.cc)
target_link_libraries(hv_dds PUBLIC hv_idl hv_model CycloneDDS::ddsc)
hv_project_target(hv_dds)
