include(GoogleTest)
# One test executable per source folder; files named *_test.cpp are unit tests,
# *_paper_test.cpp and *_nightly_test.cpp carry those labels instead.
set(_lib_core dspbench_core)
set(_lib_nn dspbench_nn)
set(_lib_envs dspbench_envs)
set(_lib_dsp dspbench_dsp)
set(_lib_baselines dspbench_baselines)
set(_lib_report dspbench_report)
set(_lib_benchmark dspbench_harness)
set(_lib_data dspbench_data)
set(_lib_dsp/thresholds dspbench_thresholds)
foreach(dir core nn envs data dsp dsp/thresholds baselines benchmark report)
  string(REPLACE "/" "_" _exe ${dir})
  file(GLOB _unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  list(FILTER _unit EXCLUDE REGEX ".*_(paper|nightly)_test\\.cpp$")
  if(_unit)
    add_executable(${_exe}_tests ${_unit})
    target_link_libraries(${_exe}_tests PRIVATE dspbench_warnings ${_lib_${dir}} GTest::gtest_main)
    target_compile_definitions(${_exe}_tests PRIVATE DSPBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      DSPBENCH_BINARY="$<TARGET_FILE:dspbench>")
    if(dir STREQUAL "benchmark")
      add_dependencies(${_exe}_tests dspbench)  # CLI tests run the real executable
    endif()
    gtest_discover_tests(${_exe}_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# `ctest -L paper`: the paper's tables on the profile named by DSPBENCH_PROFILE (default quick).
# Finished cells are cached in the results directory, so a rerun only re-aggregates.
add_test(NAME paper_tables
  COMMAND dspbench sweep --grid paper --profile ${DSPBENCH_PROFILE}
          --results ${CMAKE_BINARY_DIR}/results/${DSPBENCH_PROFILE} --jobs 2)
set_tests_properties(paper_tables PROPERTIES LABELS paper TIMEOUT 0)
