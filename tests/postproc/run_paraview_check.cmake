# Runs paraview_check.py with pvbatch on the files the Xdmf test of test_io_mpi wrote.
# Where pvbatch is absent the test is skipped with a message, except in CI (CI=true), where
# it must run. -DPVBATCH=... -DSCRIPT=... -DFOLDER=...
if(NOT PVBATCH OR NOT EXISTS "${PVBATCH}")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "pvbatch not found: CI must run the ParaView test "
                        "(install Debian's paraview and python3-paraview)")
  endif()
  message("SKIPPED: pvbatch not found; install Debian's paraview and python3-paraview to run "
          "the ParaView check")
  return()
endif()
# The expected values are those of Xdmf.SidecarsAreWellFormedAndPointAtTheData
# (tests/unit/io/test_io_mpi.cpp): 13 particles, a 2×3×2 box of cells, times 0.5, 0.51, 0.52,
# radius = 1000·id + 0.125 and eps = cell − 7 in the first snapshot.
execute_process(COMMAND ${PVBATCH} ${SCRIPT} ${FOLDER} --particles 13 --cells 12
                        --times 0.5,0.51,0.52 --radius-range=0.125,12000.125 --eps-range=-7,4
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "ParaView does not read the XDMF sidecars as expected")
endif()
