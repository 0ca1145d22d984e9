# The nightly dashboard run, as a CTest script:
#
#   ctest -S scripts/nightly.cmake -VV                       # build, unit tests, nightly sweep, compare
#   DSPBENCH_SUBMIT=1 ctest -S scripts/nightly.cmake -VV     # ... and submit to CDash (CTestConfig.cmake)
#
# Steps: configure + build (Release) → `ctest -L unit` → `dspbench sweep --profile nightly` into
# $DSPBENCH_NIGHTLY_ROOT/<date>/ → dspbench_micro JSON beside it → `dspbench page` → `dspbench
# compare` against the stored baseline ($DSPBENCH_NIGHTLY_ROOT/baseline.txt names it). The gate
# decides per artefact with Holm across artefacts (run-level false-alarm rate <= 5 %, README). The
# baseline is an anchor: the first run sets it and it moves only when asked for
# (DSPBENCH_NIGHTLY_PROMOTE=1 on a run without regression), because a rolling baseline would turn
# every drop the gate misses into the new normal and let small drops add up unseen. A regression
# fails the script (exit non-zero); the comparison, report page and speed JSON are uploaded either way.
#
# Environment: DSPBENCH_NIGHTLY_BUILD (default <source>/build-nightly), DSPBENCH_NIGHTLY_ROOT
# (default <source>/results/nightly-runs), DSPBENCH_NIGHTLY_PROFILE (default nightly),
# DSPBENCH_NIGHTLY_JOBS (default 2), DSPBENCH_NIGHTLY_ONLY (one artefact of the grid; default:
# all), DSPBENCH_NIGHTLY_PROMOTE (make this run the baseline if it passes), DSPBENCH_SUBMIT,
# DSPBENCH_SITE, DSPBENCH_CDASH_URL.
#
# A dry rehearsal of the whole chain in minutes (the existing build, one small artefact):
#   DSPBENCH_NIGHTLY_BUILD=build DSPBENCH_NIGHTLY_PROFILE=smoke DSPBENCH_NIGHTLY_ONLY=needle_reach \
#     ctest -S scripts/nightly.cmake
cmake_minimum_required(VERSION 3.25)

get_filename_component(CTEST_SOURCE_DIRECTORY "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
macro(env_or var name default)
  if(DEFINED ENV{${name}} AND NOT "$ENV{${name}}" STREQUAL "")
    set(${var} "$ENV{${name}}")
  else()
    set(${var} "${default}")
  endif()
endmacro()
env_or(CTEST_BINARY_DIRECTORY DSPBENCH_NIGHTLY_BUILD "${CTEST_SOURCE_DIRECTORY}/build-nightly")
env_or(_root DSPBENCH_NIGHTLY_ROOT "${CTEST_SOURCE_DIRECTORY}/results/nightly-runs")
env_or(_profile DSPBENCH_NIGHTLY_PROFILE "nightly")
env_or(_jobs DSPBENCH_NIGHTLY_JOBS "2")
env_or(_only DSPBENCH_NIGHTLY_ONLY "")
env_or(_promote DSPBENCH_NIGHTLY_PROMOTE "")
set(_only_args "")
if(_only)
  set(_only_args --only ${_only})
endif()
cmake_host_system_information(RESULT _host QUERY HOSTNAME)
env_or(CTEST_SITE DSPBENCH_SITE "${_host}")
set(CTEST_BUILD_NAME "debian12-gcc-release-${_profile}")
set(CTEST_CMAKE_GENERATOR "Unix Makefiles")
set(CTEST_BUILD_CONFIGURATION Release)
set(CTEST_BUILD_FLAGS "-j${_jobs}")
set(CTEST_CONFIGURE_COMMAND
    "${CMAKE_COMMAND} -S ${CTEST_SOURCE_DIRECTORY} -B ${CTEST_BINARY_DIRECTORY} -DCMAKE_BUILD_TYPE=Release")

string(TIMESTAMP _stamp "%Y%m%dT%H%M%SZ" UTC)
set(_run "${_root}/${_stamp}")
file(MAKE_DIRECTORY "${_run}")

ctest_start(Nightly)
ctest_configure(RETURN_VALUE _configure)
ctest_build(TARGET dspbench RETURN_VALUE _build_main)
ctest_build(RETURN_VALUE _build)
set(_failed FALSE)
if(_configure OR _build OR _build_main)
  message(SEVERE_ERROR "nightly: configure or build failed")
  set(_failed TRUE)
else()
  ctest_test(INCLUDE_LABEL unit PARALLEL_LEVEL ${_jobs} RETURN_VALUE _tests)
  if(_tests)
    message(SEVERE_ERROR "nightly: unit tests failed")
    set(_failed TRUE)
  endif()
  set(_dspbench "${CTEST_BINARY_DIRECTORY}/dspbench")
  # The nightly profile (resumable: a rerun of the same run directory only re-aggregates).
  execute_process(COMMAND "${_dspbench}" sweep --grid paper --profile ${_profile} --results "${_run}" --jobs ${_jobs} ${_only_args}
                  RESULT_VARIABLE _sweep OUTPUT_FILE "${_run}/sweep.log" ERROR_FILE "${_run}/sweep.err")
  if(NOT _sweep EQUAL 0)
    message(SEVERE_ERROR "nightly: sweep exited with ${_sweep} (see ${_run}/sweep.err)")
    set(_failed TRUE)
  endif()
  # Speed: Google Benchmark JSON beside the results; `compare` reads DIR/micro.json.
  execute_process(COMMAND "${CTEST_BINARY_DIRECTORY}/dspbench_micro" --benchmark_format=json
                          --benchmark_repetitions=3 --benchmark_out=${_run}/micro.json --benchmark_out_format=json
                  RESULT_VARIABLE _micro OUTPUT_QUIET ERROR_FILE "${_run}/micro.err")
  if(NOT _micro EQUAL 0)
    message(WARNING "nightly: dspbench_micro exited with ${_micro}; speed is not compared tonight")
    file(REMOVE "${_run}/micro.json")
  endif()
  execute_process(COMMAND "${_dspbench}" page --results "${_run}" --profile ${_profile}
                  RESULT_VARIABLE _page OUTPUT_FILE "${_run}/page.log" ERROR_FILE "${_run}/page.err")
  if(NOT _page EQUAL 0)
    message(SEVERE_ERROR "nightly: dspbench page exited with ${_page}")
    set(_failed TRUE)
  endif()
  # Compare with the last stored baseline or, before there is one, the measured reference set the
  # suite ships (reference/: nightly's schedule, 3 seeds; cells it lacks are not compared). The
  # reference set is at nightly's schedule only: a run at another profile (a smoke rehearsal) sets
  # the first baseline instead, since `compare` refuses sides trained on different schedules.
  set(_uploads "${_run}/report/report.html")
  set(_baseline "")
  if(EXISTS "${_root}/baseline.txt")
    file(READ "${_root}/baseline.txt" _baseline)
    string(STRIP "${_baseline}" _baseline)
  elseif(EXISTS "${CTEST_BINARY_DIRECTORY}/share/dspbench/reference/results.csv" AND _profile STREQUAL "nightly")
    set(_baseline "${CTEST_BINARY_DIRECTORY}/share/dspbench/reference")
  endif()
  if(_baseline)
    execute_process(COMMAND "${_dspbench}" compare --baseline "${_baseline}" --candidate "${_run}"
                    RESULT_VARIABLE _cmp OUTPUT_FILE "${_run}/compare.txt" ERROR_FILE "${_run}/compare.err")
    execute_process(COMMAND "${_dspbench}" compare --baseline "${_baseline}" --candidate "${_run}" --json
                    OUTPUT_FILE "${_run}/compare.json" ERROR_QUIET)
    file(READ "${_run}/compare.txt" _cmp_text)
    message(STATUS "nightly: comparison with ${_baseline}:\n${_cmp_text}")
    list(APPEND _uploads "${_run}/compare.txt" "${_run}/compare.json")
    if(_cmp EQUAL 1)
      message(SEVERE_ERROR "nightly: regression against ${_baseline} (see ${_run}/compare.txt)")
      set(_failed TRUE)
    elseif(NOT _cmp EQUAL 0)
      message(SEVERE_ERROR "nightly: dspbench compare exited with ${_cmp} (see ${_run}/compare.err)")
      set(_failed TRUE)
    endif()
  else()
    message(STATUS "nightly: no baseline yet (no ${_root}/baseline.txt; the shipped reference set is at the nightly schedule, this run at ${_profile}); this run becomes the first")
  endif()
  if(EXISTS "${_run}/micro.json")
    list(APPEND _uploads "${_run}/micro.json")
  endif()
  if(NOT _failed AND (_promote OR NOT EXISTS "${_root}/baseline.txt"))
    file(WRITE "${_root}/baseline.txt" "${_run}\n")
    message(STATUS "nightly: ${_run} is the new baseline")
  elseif(NOT _failed)
    message(STATUS "nightly: no regression; the baseline stays ${_baseline} (DSPBENCH_NIGHTLY_PROMOTE=1 moves it)")
  endif()
  set(_existing "")
  foreach(f IN LISTS _uploads)
    if(EXISTS "${f}")
      list(APPEND _existing "${f}")
    endif()
  endforeach()
  if(_existing)
    ctest_upload(FILES ${_existing})
  endif()
endif()

if(DEFINED ENV{DSPBENCH_SUBMIT} AND NOT "$ENV{DSPBENCH_SUBMIT}" STREQUAL "")
  ctest_submit(RETRY_COUNT 3 RETRY_DELAY 30)
endif()
if(_failed)
  message(FATAL_ERROR "nightly: failed (results in ${_run})")
endif()
