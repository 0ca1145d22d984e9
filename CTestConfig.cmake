# CDash submission settings for the nightly dashboard (scripts/nightly.cmake, `ctest -S`).
# Point CTEST_SUBMIT_URL at your CDash server (or set DSPBENCH_CDASH_URL for the script);
# the project must exist on that server under CTEST_PROJECT_NAME.
set(CTEST_PROJECT_NAME "dspbench")
set(CTEST_NIGHTLY_START_TIME "01:00:00 UTC")
if(DEFINED ENV{DSPBENCH_CDASH_URL})
  set(CTEST_SUBMIT_URL "$ENV{DSPBENCH_CDASH_URL}")
else()
  set(CTEST_SUBMIT_URL "https://my.cdash.org/submit.php?project=dspbench")
endif()
set(CTEST_DROP_SITE_CDASH TRUE)
