cmake_minimum_required(VERSION 3.25)
# C is needed for the sources idlc generates from idl/.
project(haptic_vision VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# Every program lands in build/bin (tests and the contract look there).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(HV_WERROR "Treat warnings in project code as errors" ON)
option(HV_BUILD_TESTS "Build the tests" ON)
set(HV_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address;undefined' or 'thread'")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Paths relative to the checkout and no working directory in the hash, so a
  # fresh clone elsewhere (as CI makes) reuses this machine's cache.
  set(_hv_ccache ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
                 CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_hv_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_hv_ccache})
endif()

if(HV_SANITIZE)
  list(JOIN HV_SANITIZE "," _hv_san)
  add_compile_options(-fsanitize=${_hv_san} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${_hv_san})
endif()

# Shared reference data (scenes, specs) beside the checkout, as in CI.
get_filename_component(HV_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

# Dependencies. Imported targets' headers are SYSTEM, so -Werror applies to
# our code only.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)  # C API and idlc

# hv_project_target(<target>): the warning policy for project code.
function(hv_project_target target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor)
  if(HV_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    if(HV_SANITIZE)
      # The sanitizers' instrumentation makes GCC 12's flow analysis report
      # uninitialised reads and out-of-bounds indices inside libstdc++'s
      # std::regex and Simbody's Row.h that cannot happen. The normal build
      # keeps both warnings as errors.
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized
                                               -Wno-array-bounds)
    endif()
  endif()
endfunction()

add_subdirectory(solver)
add_subdirectory(devices)
add_subdirectory(idl)
add_subdirectory(server)
add_subdirectory(clients)

if(HV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
