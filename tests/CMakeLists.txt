find_package(GTest REQUIRED)
include(GoogleTest)

# hv_test(<name> SOURCES ... LIBS ...): one gtest binary, its tests discovered
# at test time (keeps builds cheap on 2 cores).
function(hv_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HV_SHARED_DIR="${HV_SHARED_DIR}"
    HV_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    HV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  hv_project_target(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST)
endfunction()

add_library(hv_test_support support/process.cc support/random_scene.cc support/sample_model.cc support/truth.cc support/scan_eval.cc support/explore_eval.cc)
target_link_libraries(hv_test_support PUBLIC hv_scene hv_model hv_devices hv_scan)
target_compile_definitions(hv_test_support PRIVATE HV_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
hv_project_target(hv_test_support)

hv_test(core_test SOURCES unit/footprint_test.cc unit/json_cursor_test.cc LIBS hv_core)
hv_test(scene_test SOURCES unit/scene_json_test.cc LIBS hv_scene hv_test_support)
hv_test(model_test SOURCES unit/model_json_test.cc LIBS hv_model hv_test_support)
hv_test(dds_model_test SOURCES dds_model_test.cc LIBS hv_dds hv_test_support)
hv_test(hvctl_test SOURCES hvctl_check_test.cc LIBS hv_test_support)
add_dependencies(hvctl_test hvctl)
hv_test(range_sensor_test SOURCES unit/range_sensor_test.cc LIBS hv_device_io hv_test_support)
hv_test(hvemu_test SOURCES hvemu_test.cc LIBS hv_device_io hv_test_support)
add_dependencies(hvemu_test hvemu)

# Benchmarks: programs that print figures, never timed assertions.
find_package(octomap REQUIRED)
add_executable(hvbench bench/hvbench.cc)
target_link_libraries(hvbench PRIVATE hv_sim hv_jobs hv_dds hv_test_support hv_physics hv_camera hv_devices hv_rig hv_scan ${OCTOMAP_LIBRARIES})
target_include_directories(hvbench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(hvbench PRIVATE HV_SHARED_DIR="${HV_SHARED_DIR}")
hv_project_target(hvbench)
hv_test(physics_test SOURCES unit/physics_test.cc LIBS hv_physics hv_scene)
hv_test(camera_test SOURCES unit/camera_test.cc LIBS hv_camera hv_scene)
hv_test(rig_test SOURCES unit/rig_test.cc LIBS hv_rig hv_scene)
hv_test(carve_test SOURCES unit/carve_test.cc LIBS hv_scan hv_rig hv_test_support)
hv_test(top_steps_test SOURCES unit/top_steps_test.cc LIBS hv_scan)
hv_test(scan_test SOURCES unit/scan_test.cc LIBS hv_jobs hv_test_support)
hv_test(motion_test SOURCES unit/motion_test.cc LIBS hv_learn)
hv_test(learn_test SOURCES unit/learn_test.cc LIBS hv_learn)
hv_test(outline_test SOURCES unit/outline_test.cc LIBS hv_learn hv_devices hv_scene)
hv_test(track_test SOURCES unit/track_test.cc LIBS hv_learn hv_camera hv_scene hv_test_support)
hv_test(explore_test SOURCES unit/explore_test.cc LIBS hv_jobs hv_test_support)

# Accuracy evaluation: a program that prints its figures (hveval scan).
add_executable(hveval eval/hveval.cc)
target_link_libraries(hveval PRIVATE hv_jobs hv_test_support)
target_compile_definitions(hveval PRIVATE HV_SHARED_DIR="${HV_SHARED_DIR}")
hv_project_target(hveval)
# Its usage at once, and a bad value named, before any evaluation runs.
add_test(NAME hveval_help COMMAND hveval explore --random 50 --help)
set_tests_properties(hveval_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: hveval scan" TIMEOUT 10)
add_test(NAME hveval_bad_value COMMAND hveval explore --noise three)
set_tests_properties(hveval_bad_value PROPERTIES
                     PASS_REGULAR_EXPRESSION "--noise \"three\": must be a number > 0" TIMEOUT 10)
add_test(NAME hveval_missing_value COMMAND hveval explore --first-seed)
set_tests_properties(hveval_missing_value PROPERTIES
                     PASS_REGULAR_EXPRESSION "--first-seed needs a value" TIMEOUT 10)
add_test(NAME hveval_bad_seed COMMAND hveval random-scene 12x)
set_tests_properties(hveval_bad_seed PROPERTIES
                     PASS_REGULAR_EXPRESSION "random-scene \"12x\": the seed must be a whole number"
                     TIMEOUT 10)
hv_test(hvd_once_test SOURCES hvd_once_test.cc LIBS hv_model hv_test_support)
hv_test(daemon_test SOURCES daemon_test.cc LIBS hv_dds hv_test_support)
add_dependencies(hvd_once_test hvd)
find_package(sdformat12 REQUIRED)
hv_test(sim_test SOURCES unit/sim_test.cc unit/export_test.cc support/reference_models.cc
        LIBS hv_sim hv_jobs hv_test_support sdformat12::sdformat12)
add_dependencies(sim_test hvctl)
hv_test(process_test SOURCES unit/process_test.cc LIBS hv_test_support)
hv_test(hvsim_test SOURCES hvsim_test.cc LIBS hv_dds hv_model hv_test_support)
add_dependencies(hvsim_test hvsim hvd)
add_dependencies(daemon_test hvsim hvd hvctl)

# A bounded libFuzzer run of each harness (scene, model, request decoding),
# built with clang by scripts/fuzz; alone, so that its build does not slow
# the timing-sensitive tests beside it.
add_test(NAME fuzz_bounded COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz 10)
set_tests_properties(fuzz_bounded PROPERTIES LABELS fuzz RUN_SERIAL TRUE TIMEOUT 1200)

# The compose scenario (docker/compose.yaml) as plain processes: these
# machines have no Docker engine.
add_test(NAME compose_scenario_without_containers
         COMMAND ${PROJECT_SOURCE_DIR}/docker/scenario.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(compose_scenario_without_containers PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# DDS Security (label `security`), alone: it uses one domain for all roles.
add_executable(security_test security_test.cc)
target_link_libraries(security_test PRIVATE hv_dds hv_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(security_test PRIVATE HV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hv_project_target(security_test)
add_dependencies(security_test hvd hvctl hvsim)
gtest_discover_tests(security_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS security RUN_SERIAL TRUE)

# Multi-host: hvd and two hvsim in network namespaces joined by veth pairs
# (a skip where namespaces are not permitted).
add_test(NAME netns_multi_host COMMAND ${PROJECT_SOURCE_DIR}/tests/netns_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(netns_multi_host PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
hv_test(range_fusion_test SOURCES unit/range_fusion_test.cc LIBS hv_scan)
