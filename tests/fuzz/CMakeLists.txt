# The libFuzzer harnesses, a project of their own: built with clang and
# -fsanitize=fuzzer,address by scripts/fuzz (never part of the main build,
# which is g++). Only the code a harness reaches is compiled here.
cmake_minimum_required(VERSION 3.25)
project(hv_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
get_filename_component(HV_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)

# Everything instrumented for coverage and memory errors; the harnesses also
# get libFuzzer's main.
# UBSan's findings stop the run (by default it prints them and goes on).
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)

add_library(fuzz_formats STATIC
  ${HV_ROOT}/solver/core/check.cc ${HV_ROOT}/solver/core/constraint_type.cc
  ${HV_ROOT}/solver/core/format_error.cc ${HV_ROOT}/solver/core/json_cursor.cc
  ${HV_ROOT}/solver/core/footprint.cc ${HV_ROOT}/solver/core/sensor_data.cc
  ${HV_ROOT}/solver/model/model.cc ${HV_ROOT}/solver/model/model_json.cc
  ${HV_ROOT}/solver/model/model_dot.cc ${HV_ROOT}/solver/model/model_export.cc
  ${HV_ROOT}/devices/scene/scene.cc ${HV_ROOT}/devices/scene/scene_json.cc
  ${HV_ROOT}/devices/scene/markers.cc)
target_include_directories(fuzz_formats PUBLIC ${HV_ROOT})
target_link_libraries(fuzz_formats PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

idlc_generate(TARGET fuzz_idl FILES ${HV_ROOT}/idl/hv_model.idl ${HV_ROOT}/idl/hv_service.idl
              DEFAULT_EXTENSIBILITY final)
add_library(fuzz_requests STATIC ${HV_ROOT}/server/service/request_check.cc)
target_include_directories(fuzz_requests PUBLIC ${HV_ROOT})
target_link_libraries(fuzz_requests PUBLIC fuzz_idl CycloneDDS::ddsc)

foreach(h scene model request)
  add_executable(${h}_fuzz ${h}_fuzz.cc)
  target_link_options(${h}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(scene_fuzz PRIVATE fuzz_formats)
target_link_libraries(model_fuzz PRIVATE fuzz_formats)
target_link_libraries(request_fuzz PRIVATE fuzz_requests)
