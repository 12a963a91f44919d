# clients/: thin programs that talk to hvd.
#   hvctl/  the command-line client
add_executable(hvctl hvctl/main.cc)
target_link_libraries(hvctl PRIVATE hv_scene hv_model hv_dds CLI11::CLI11)
hv_project_target(hvctl)
