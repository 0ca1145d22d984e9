include(GoogleTest)
# The CLI tests inject faults through dspbench_test_hooks (CMakeLists.txt), never through dspbench.
set(DSPBENCH_TEST_HOOKS ON PARENT_SCOPE)
# One test executable per source folder; files named *_test.cpp are unit tests,
# *_paper_test.cpp and *_nightly_test.cpp carry those labels instead.
set(_lib_core dspbench_core)
set(_lib_nn dspbench_nn)
set(_lib_envs dspbench_envs)
set(_lib_diffusion dspbench_diffusion)
set(_lib_dsp dspbench_dsp dspbench_harness)  # shipped profiles are read against every method's section
set(_lib_baselines dspbench_baselines dspbench_harness)
set(_lib_report dspbench_report dspbench_harness)  # the paper grid declares the tables (benchmark/grid_tables.hpp)
set(_lib_benchmark dspbench_harness)
set(_lib_data dspbench_data)
set(_lib_dsp/thresholds dspbench_thresholds)
foreach(dir core nn envs data diffusion dsp dsp/thresholds baselines benchmark report)
  string(REPLACE "/" "_" _exe ${dir})
  file(GLOB _unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  list(FILTER _unit EXCLUDE REGEX ".*_(paper|nightly)_test\\.cpp$")
  if(_unit)
    add_executable(${_exe}_tests ${_unit})
    target_link_libraries(${_exe}_tests PRIVATE dspbench_warnings ${_lib_${dir}} GTest::gtest_main)
    # The source dir is for test inputs (tests/benchmark/grids); the suite's own data comes
    # from build/share/dspbench, as the installed binaries get theirs (core/data_dir.hpp).
    target_compile_definitions(${_exe}_tests PRIVATE DSPBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      DSPBENCH_BINARY="$<TARGET_FILE:dspbench>" DSPBENCH_HOOKS_BINARY="$<TARGET_FILE:dspbench_test_hooks>"
      DSPBENCH_BUILD_DIR="${CMAKE_BINARY_DIR}" DSPBENCH_CMAKE="${CMAKE_COMMAND}")
    if(dir STREQUAL "benchmark")
      # CLI tests run the real executable (and its test-hook build); the install test installs both.
      add_dependencies(${_exe}_tests dspbench dspbench_test_hooks dspbench_micro)
    endif()
    gtest_discover_tests(${_exe}_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# `ctest -L paper`: the sweep of the built-in grid on the profile named by DSPBENCH_PROFILE
# (default quick), then one test per artefact that writes its table or figure data, and the report. Finished
# cells are cached in the results directory, so a rerun only re-aggregates.
set(_paper_results ${CMAKE_BINARY_DIR}/results/${DSPBENCH_PROFILE})
add_test(NAME paper_sweep
  COMMAND dspbench sweep --grid paper --profile ${DSPBENCH_PROFILE} --results ${_paper_results} --jobs 2)
# The sweep passes once it has run every cell (its summary line); a failed cell leaves its artefact
# incomplete, and that artefact's test fails, while the other artefacts are still written.
set_tests_properties(paper_sweep PROPERTIES LABELS paper TIMEOUT 0 FIXTURES_SETUP paper_results
                     PASS_REGULAR_EXPRESSION "[0-9]+ cells: [0-9]+ cached, [0-9]+ computed, [0-9]+ failed")
# One test per artefact the grid declares: the `name` that follows each [[artefact]] of
# grids/paper.toml (the grid is the one list; editing it re-runs CMake).
set(_paper_grid ${CMAKE_SOURCE_DIR}/grids/paper.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_paper_grid})
file(STRINGS ${_paper_grid} _grid_lines REGEX "^(\\[\\[artefact\\]\\]|name = \"[A-Za-z0-9_]+\")")
set(_paper_artefacts "")
set(_in_artefact FALSE)
foreach(_line IN LISTS _grid_lines)
  if(_line MATCHES "^\\[\\[artefact\\]\\]")
    set(_in_artefact TRUE)
  elseif(_in_artefact AND _line MATCHES "^name = \"([A-Za-z0-9_]+)\"")
    list(APPEND _paper_artefacts ${CMAKE_MATCH_1})
    set(_in_artefact FALSE)
  endif()
endforeach()
list(LENGTH _paper_artefacts _paper_artefact_count)
if(_paper_artefact_count EQUAL 0)
  message(FATAL_ERROR "${_paper_grid}: no [[artefact]] with a name line; the paper tests are made from them")
endif()
foreach(_artefact IN LISTS _paper_artefacts)
  add_test(NAME paper_${_artefact}
    COMMAND dspbench report --grid paper --profile ${DSPBENCH_PROFILE} --results ${_paper_results} --only ${_artefact})
  set_tests_properties(paper_${_artefact} PROPERTIES LABELS paper FIXTURES_REQUIRED paper_results)
endforeach()
# The paper's tables (LaTeX, CSV), the figures, the claim check and the HTML page over all of them.
add_test(NAME paper_report
  COMMAND dspbench page --results ${_paper_results} --profile ${DSPBENCH_PROFILE})
set_tests_properties(paper_report PROPERTIES LABELS paper FIXTURES_REQUIRED paper_results)

# `ctest -L cluster`: a real single-node Slurm on localhost (skipped when slurm-wlm is not installed).
add_test(NAME cluster_slurm COMMAND ${CMAKE_SOURCE_DIR}/scripts/slurm_test.sh $<TARGET_FILE:dspbench>)
set_tests_properties(cluster_slurm PROPERTIES LABELS cluster TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# The cache key's source digest (cmake/build_info.cmake) on a scratch tree.
add_test(NAME source_digest
  COMMAND ${CMAKE_COMMAND} -DREPO=${CMAKE_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/source_digest_work
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/source_digest_test.cmake)
set_tests_properties(source_digest PROPERTIES LABELS unit)

# Every dspbench_micro case once, as a smoke test (Google Benchmark's JSON with its context block
# is written beside; no timing is asserted anywhere).
add_test(NAME micro_smoke
  COMMAND dspbench_micro --benchmark_min_time=0 --benchmark_format=json
          --benchmark_out=${CMAKE_BINARY_DIR}/micro_smoke.json --benchmark_out_format=json)
set_tests_properties(micro_smoke PROPERTIES LABELS unit TIMEOUT 600)
