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

# Digest of the sources a result cell is computed from (every file of the folders below, and
# the build scripts), so a cached cell is reused across commits that leave them unchanged
# (a README or report change) and recomputed after any change to them, committed or not.
# Recomputed at every build, so new and deleted files count too.
set(_digest_text "")
file(GLOB_RECURSE _digest_files RELATIVE ${SOURCE_DIR}
  ${SOURCE_DIR}/core/* ${SOURCE_DIR}/envs/* ${SOURCE_DIR}/data/* ${SOURCE_DIR}/nn/* ${SOURCE_DIR}/diffusion/*
  ${SOURCE_DIR}/dsp/* ${SOURCE_DIR}/baselines/* ${SOURCE_DIR}/benchmark/* ${SOURCE_DIR}/cmake/* ${SOURCE_DIR}/CMakeLists.txt)
list(SORT _digest_files)
foreach(_file IN LISTS _digest_files)
  file(SHA256 ${SOURCE_DIR}/${_file} _hash)
  string(APPEND _digest_text "${_file} ${_hash}\n")
endforeach()
string(SHA256 _digest "${_digest_text}")
string(SUBSTRING "${_digest}" 0 16 DSPBENCH_SOURCE_DIGEST)
configure_file(${SOURCE_DIR}/core/build_info.hpp.in ${OUTPUT} @ONLY)
