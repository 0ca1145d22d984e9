cmake_minimum_required(VERSION 3.25)
project(dspbench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -march=native -DNDEBUG")
# Robustness builds (scripts/setup.sh --test builds both; see README "Robustness").
#   -DDSPBENCH_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer, every target (build-asan)
#   -DDSPBENCH_FUZZ=ON      libFuzzer targets in fuzz/ (needs CXX=clang++; build-fuzz)
#   -DDSPBENCH_WERROR=ON    every warning of our code is an error (CI: scripts/setup.sh --test)
option(DSPBENCH_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(DSPBENCH_FUZZ "Build the libFuzzer targets of fuzz/ (clang++ only)" OFF)
#   -DDSPBENCH_TEST_HOOKS=ON also builds dspbench_test_hooks, the executable whose fault injection
#   (DSPBENCH_FAULT, core/fault.hpp) works; tests/ turns it on. `dspbench` never has it.
option(DSPBENCH_TEST_HOOKS "Also build dspbench_test_hooks (fault injection for the tests)" OFF)
option(DSPBENCH_WERROR "Treat warnings in dspbench's own code as errors" OFF)
if(DSPBENCH_SANITIZE)
  # -O2 instead of -O3: shorter builds, and GCC 12.2's -O3 -march=native miscompiles braced
  # constants; -march=native stays (the GEMM in nn/ needs AVX-512). No -DNDEBUG: the sanitizer
  # build is where DSP_ASSERT's shape checks (and Eigen's own assertions) run.
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -g1 -march=native")
elseif(DSPBENCH_FUZZ)
  # Parsers need no speed; -O1 keeps the clang build of every library short.
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -g1 -march=native -DNDEBUG")
endif()
if(DSPBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DSPBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DSPBENCH_FUZZ=ON needs clang++ (configure with CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
set(DSPBENCH_PROFILE "quick" CACHE STRING "Profile that `ctest -L paper` runs (profiles/<name>.toml)")

# Every dependency comes from Debian's packages (scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Bullet REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_path(FCCP_INCLUDE_DIR libfccp/csv.h REQUIRED)
find_package(Threads REQUIRED)
include(GNUInstallDirs)

# Debian's BulletConfig.cmake sets variables only; wrap them in an imported target.
add_library(Bullet::Bullet INTERFACE IMPORTED)
set(_bullet_libs "")
foreach(_lib BulletDynamics BulletCollision LinearMath)
  find_library(_bullet_${_lib} ${_lib} PATHS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS} REQUIRED)
  list(APPEND _bullet_libs ${_bullet_${_lib}})
endforeach()
set_target_properties(Bullet::Bullet PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}"
  INTERFACE_LINK_LIBRARIES "${_bullet_libs}")

# Our code builds without a warning; dependencies are SYSTEM includes (imported targets), so
# their headers do not count. GCC 12 still reports two of its own false positives inside system
# headers after inlining; cmake/gcc12_false_positives.hpp silences exactly those lines.
add_library(dspbench_warnings INTERFACE)
target_compile_options(dspbench_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-sign-compare
  "$<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:SHELL:-include ${CMAKE_SOURCE_DIR}/cmake/gcc12_false_positives.hpp>"
  $<$<BOOL:${DSPBENCH_WERROR}>:-Werror>)

# Provenance recorded in every result file: regenerated at every build (cmake/build_info.cmake).
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(DSPBENCH_CXX_FLAGS_BUILD "${CMAKE_CXX_FLAGS_${_bt}}")
add_custom_target(dspbench_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_BINARY_DIR}/generated/core/build_info.hpp
          -DPROJECT_VERSION=${PROJECT_VERSION} -DCMAKE_CXX_COMPILER_ID=${CMAKE_CXX_COMPILER_ID}
          -DCMAKE_CXX_COMPILER_VERSION=${CMAKE_CXX_COMPILER_VERSION} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
          "-DDSPBENCH_CXX_FLAGS=${CMAKE_CXX_FLAGS} ${DSPBENCH_CXX_FLAGS_BUILD}"
          -DDSPBENCH_PROFILE=${DSPBENCH_PROFILE}
          -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/core/build_info.hpp
  COMMENT "Recording the git commit and build flags")

# One static library per concern; sources are globbed so a new task or method is one file.
function(dspbench_library name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  # A folder may still be empty while it is being written; keep the target valid.
  set(_anchor ${CMAKE_BINARY_DIR}/generated/anchor_${name}.cpp)
  if(NOT EXISTS ${_anchor})
    file(WRITE ${_anchor} "// keeps ${name} non-empty\n")
  endif()
  add_library(${name} STATIC ${_srcs} ${_anchor})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(${name} PRIVATE dspbench_warnings PUBLIC ${ARGN})
endfunction()

dspbench_library(dspbench_core core Eigen3::Eigen nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
add_dependencies(dspbench_core dspbench_build_info)
target_include_directories(dspbench_core SYSTEM PUBLIC ${FCCP_INCLUDE_DIR})
# The data the binaries read (core/data_dir.hpp): installed under <prefix>/share/dspbench and, in
# the build tree, copied to build/share/dspbench, so a build finds it without its source tree.
file(RELATIVE_PATH _data_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/dspbench)
set_source_files_properties(${CMAKE_SOURCE_DIR}/core/data_dir.cpp PROPERTIES
  COMPILE_DEFINITIONS DSPBENCH_INSTALL_DATA_FROM_BIN="${_data_from_bin}")
file(GLOB _data_files CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}
  ${CMAKE_SOURCE_DIR}/profiles/*.toml ${CMAKE_SOURCE_DIR}/grids/*.toml ${CMAKE_SOURCE_DIR}/experiments/*.toml
  ${CMAKE_SOURCE_DIR}/paper/*
  ${CMAKE_SOURCE_DIR}/reference/results.csv ${CMAKE_SOURCE_DIR}/reference/results.csv.meta.json)
set(_data_copies "")
foreach(_file ${_data_files})
  set(_copy ${CMAKE_BINARY_DIR}/share/dspbench/${_file})
  get_filename_component(_copy_dir ${_copy} DIRECTORY)
  add_custom_command(OUTPUT ${_copy}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_copy_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/${_file} ${_copy}
    DEPENDS ${CMAKE_SOURCE_DIR}/${_file} VERBATIM)
  list(APPEND _data_copies ${_copy})
endforeach()
add_custom_target(dspbench_share ALL DEPENDS ${_data_copies})
add_dependencies(dspbench_core dspbench_share)
# The Bullet version recorded in rows comes from its headers (core/provenance.cpp).
target_include_directories(dspbench_core SYSTEM PRIVATE $<TARGET_PROPERTY:Bullet::Bullet,INTERFACE_INCLUDE_DIRECTORIES>)
dspbench_library(dspbench_nn nn dspbench_core)
dspbench_library(dspbench_envs envs dspbench_core Bullet::Bullet Threads::Threads)
dspbench_library(dspbench_data data dspbench_envs)
dspbench_library(dspbench_thresholds dsp/thresholds dspbench_core)
# The conditional diffusion model and its training loop, shared by dsp/ and baselines/.
dspbench_library(dspbench_diffusion diffusion dspbench_nn)
dspbench_library(dspbench_dsp dsp dspbench_diffusion dspbench_thresholds)
dspbench_library(dspbench_baselines baselines dspbench_nn dspbench_diffusion)
dspbench_library(dspbench_report report dspbench_core)
file(GLOB _bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmark/*.cpp)
list(FILTER _bench_srcs EXCLUDE REGEX ".*/(main|micro|cli_[a-z_]+)\\.cpp$")
add_library(dspbench_harness STATIC ${_bench_srcs} ${CMAKE_BINARY_DIR}/generated/anchor_dspbench_core.cpp)
target_include_directories(dspbench_harness PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(dspbench_harness PRIVATE dspbench_warnings
  PUBLIC dspbench_data dspbench_dsp dspbench_baselines dspbench_report Threads::Threads)

# Each subcommand group lives in its own benchmark/cli_*.cpp, registered from main.cpp.
file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmark/cli_*.cpp)
# Compiled once, linked into dspbench and (for the tests) dspbench_test_hooks.
add_library(dspbench_cli OBJECT benchmark/main.cpp ${_cli_srcs})
target_link_libraries(dspbench_cli PRIVATE dspbench_warnings dspbench_harness CLI11::CLI11)
add_executable(dspbench $<TARGET_OBJECTS:dspbench_cli>)
target_link_libraries(dspbench PRIVATE dspbench_harness CLI11::CLI11)

add_executable(dspbench_micro benchmark/micro.cpp)
target_link_libraries(dspbench_micro PRIVATE dspbench_warnings dspbench_harness benchmark::benchmark)

# `cmake --install build --prefix P`: P/bin/dspbench{,_micro}, P/share/dspbench/{profiles,grids,experiments,paper}.
install(TARGETS dspbench dspbench_micro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY profiles grids experiments DESTINATION ${CMAKE_INSTALL_DATADIR}/dspbench FILES_MATCHING PATTERN "*.toml")
install(DIRECTORY paper DESTINATION ${CMAKE_INSTALL_DATADIR}/dspbench)
install(FILES reference/results.csv reference/results.csv.meta.json DESTINATION ${CMAKE_INSTALL_DATADIR}/dspbench/reference OPTIONAL)

if(DSPBENCH_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
# The same executable with the hooks of core/fault.cpp compiled in: its own copy of fault.cpp
# is an object file, so the linker never takes the hook-less one from libdspbench_core.a.
if(DSPBENCH_TEST_HOOKS)
  add_executable(dspbench_test_hooks $<TARGET_OBJECTS:dspbench_cli> core/fault.cpp)
  target_compile_definitions(dspbench_test_hooks PRIVATE DSPBENCH_TEST_HOOKS)
  target_link_libraries(dspbench_test_hooks PRIVATE dspbench_warnings dspbench_harness CLI11::CLI11)
endif()
