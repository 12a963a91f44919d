# clients/: thin programs that talk to hvd.
#   hvctl/  the command-line client
add_executable(hvctl hvctl/main.cc)
target_link_libraries(hvctl PRIVATE hv_scene hv_model hv_dds CLI11::CLI11)
hv_project_target(hvctl)

# sim/: the virtual space (the model as a Simbody system), the scripted
# haptic hand and the paced loop (hv_sim); hvsim/ the simulator client.
find_package(Simbody REQUIRED)
add_library(hv_sim sim/virtual_space.cc sim/haptic_script.cc sim/haptic_loop.cc)
target_link_libraries(hv_sim PUBLIC hv_model PRIVATE ${Simbody_LIBRARIES})
target_include_directories(hv_sim SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
hv_project_target(hv_sim)

add_executable(hvsim hvsim/main.cc)
target_link_libraries(hvsim PRIVATE hv_sim hv_dds CLI11::CLI11 nlohmann_json::nlohmann_json)
hv_project_target(hvsim)
