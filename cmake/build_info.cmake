# Runs at every build (not only at configure time), so the commit recorded in result files is
# the one the binary was built from. configure_file rewrites the header only when it changes.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE DSPBENCH_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DSPBENCH_GIT_COMMIT)
  set(DSPBENCH_GIT_COMMIT "unknown")
elseif(_dirty)
  set(DSPBENCH_GIT_COMMIT "${DSPBENCH_GIT_COMMIT}-dirty")
endif()
configure_file(${SOURCE_DIR}/core/build_info.hpp.in ${OUTPUT} @ONLY)
