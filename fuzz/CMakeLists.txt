# libFuzzer targets, one per parser (configured with -DDSPBENCH_FUZZ=ON and CXX=clang++; see
# scripts/setup.sh --test and scripts/fuzz.sh). Each links only the library its parser lives in.
# corpus/<name>/ holds the seed inputs; a run writes new inputs to a scratch copy, never here.
set(_fuzz_targets grid profile results dataset scores error_list filter_log filter_diagnosis reported)
set(_fuzz_lib_grid dspbench_harness)
set(_fuzz_lib_profile dspbench_harness)  # the methods' [method.*] sections
set(_fuzz_lib_results dspbench_report)
set(_fuzz_lib_dataset dspbench_core)
set(_fuzz_lib_scores dspbench_report)
set(_fuzz_lib_error_list dspbench_thresholds)
set(_fuzz_lib_filter_log dspbench_report)
set(_fuzz_lib_filter_diagnosis dspbench_report)
set(_fuzz_lib_reported dspbench_report)
foreach(_name ${_fuzz_targets})
  add_executable(fuzz_${_name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${_name}.cpp)
  target_link_libraries(fuzz_${_name} PRIVATE dspbench_warnings ${_fuzz_lib_${_name}})
  target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
endforeach()
list(TRANSFORM _fuzz_targets PREPEND fuzz_)
add_custom_target(fuzz_all DEPENDS ${_fuzz_targets})
