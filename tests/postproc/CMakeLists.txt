# Post-processing tests. postproc_pytest runs the pytest suite of postproc on synthetic runs
# with ${TUBEBED_PYTHON} (an interpreter with numpy, h5py, matplotlib and pytest; tests/run.sh
# sets it), and gives it the C++ bed-height tool so that z_top and z_int are compared with
# the simulator's. postproc_paraview opens the XDMF sidecars written by test_io_mpi in
# ParaView (pvbatch); it skips with a message where ParaView is absent, except in CI.
if(NOT TUBEBED_PYTHON)
  set(TUBEBED_PYTHON /usr/bin/python3 CACHE FILEPATH
      "Python with numpy, h5py, matplotlib and pytest for the postproc tests")
endif()

add_test(NAME postproc_pytest
         COMMAND ${TUBEBED_PYTHON} -m pytest -q -p no:cacheprovider
                 --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(postproc_pytest PROPERTIES
                     LABELS postproc TIMEOUT 900
                     WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     ENVIRONMENT "TUBEBED_BED_HEIGHTS_TOOL=$<TARGET_FILE:io_bed_heights_tool>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

find_program(PVBATCH pvbatch)
add_test(NAME postproc_paraview
         COMMAND ${CMAKE_COMMAND} -DPVBATCH=${PVBATCH}
                 -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.py
                 -DFOLDER=${PROJECT_BINARY_DIR}/test-output/io/xdmf
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_paraview_check.cmake)
set_tests_properties(postproc_paraview PROPERTIES
                     LABELS paraview TIMEOUT 300
                     FIXTURES_REQUIRED io_xdmf_files
                     SKIP_REGULAR_EXPRESSION "SKIPPED: pvbatch not found"
                     ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}")
