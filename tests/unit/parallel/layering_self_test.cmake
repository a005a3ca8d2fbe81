# Proves that check_layering.cmake catches a violation: writes a scratch tree whose physics
# module includes mpi.h and expects the check to fail, then a clean tree and expects it to pass.
# Usage: cmake -DSCRIPT=<check_layering.cmake> -DWORK_DIR=<scratch dir> -P layering_self_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
file(WRITE "${WORK_DIR}/src/parallel/comm.cpp" "#include <mpi.h>\n")
file(WRITE "${WORK_DIR}/src/io/out.cpp" "#include \"hdf5.h\"\n")
file(WRITE "${WORK_DIR}/src/dem/contact.hpp" "#pragma once\n#include <vector>\n")
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${WORK_DIR} -P ${SCRIPT}
                RESULT_VARIABLE clean_result OUTPUT_QUIET ERROR_QUIET)
if(NOT clean_result EQUAL 0)
  message(FATAL_ERROR "check_layering rejected a clean tree")
endif()
foreach(bad "dem/contact.hpp|  #  include <mpi.h>" "fluid/piso.cpp|#include \"petscksp.h\""
            "mesh/read.cpp|#include <hdf5/openmpi/hdf5.h>")
  string(REPLACE "|" ";" parts "${bad}")
  list(GET parts 0 path)
  list(GET parts 1 line)
  file(WRITE "${WORK_DIR}/src/${path}" "${line}\n")
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${WORK_DIR} -P ${SCRIPT}
                  RESULT_VARIABLE bad_result OUTPUT_QUIET ERROR_QUIET)
  if(bad_result EQUAL 0)
    message(FATAL_ERROR "check_layering accepted src/${path}: ${line}")
  endif()
  file(REMOVE "${WORK_DIR}/src/${path}")
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
message(STATUS "layering self-test: violations detected, clean tree accepted")
