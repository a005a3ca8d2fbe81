find_package(GTest REQUIRED)

# Open MPI refuses to start as root without these; CI runs as root. No binding: ctest runs tests
# side by side, and each mpiexec would bind its first rank to the same core 0.
set(TUBEBED_MPI_TEST_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
                         OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_hwloc_base_binding_policy=none)

# tubebed_test(name SOURCES ... DEPENDS module ... [RANKS n] [LABELS ...] [ARGS ...])
# RANKS > 0 runs the test under mpiexec with tests/mpi/mpi_main.cpp as its main (label mpi).
function(tubebed_test name)
  cmake_parse_arguments(ARG "" "RANKS" "SOURCES;DEPENDS;LABELS;ARGS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE tubebed_warnings GTest::gtest)
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(${name} PRIVATE tubebed::${dep})
  endforeach()
  target_compile_definitions(${name} PRIVATE TUBEBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             TUBEBED_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_RANKS)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/mpi/mpi_main.cpp)
    target_link_libraries(${name} PRIVATE tubebed::parallel)
    add_test(NAME ${name}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ARG_RANKS} --oversubscribe
                     ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${name}> ${ARG_ARGS})
    set_tests_properties(${name} PROPERTIES LABELS "mpi;${ARG_LABELS}" PROCESSORS ${ARG_RANKS}
                                            ENVIRONMENT "${TUBEBED_MPI_TEST_ENV}")
  else()
    target_link_libraries(${name} PRIVATE GTest::gtest_main)
    add_test(NAME ${name} COMMAND ${name} ${ARG_ARGS})
    set_tests_properties(${name} PROPERTIES LABELS "unit;${ARG_LABELS}")
  endif()
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/* ${CMAKE_CURRENT_SOURCE_DIR}/mpi
     ${CMAKE_CURRENT_SOURCE_DIR}/app)
foreach(dir IN LISTS test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/postproc)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/jobs)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/stability)

# Every C++ file must be as .clang-format says; skipped (with a message) where clang-format is absent.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME format
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${CLANG_FORMAT} -DROOT=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
  set_tests_properties(format PROPERTIES LABELS "style")
else()
  message(STATUS "clang-format not found: the format test is skipped")
endif()

# The job and test scripts must parse and be shellcheck-clean (users run them on clusters).
find_program(SHELLCHECK shellcheck)
if(SHELLCHECK)
  file(GLOB job_scripts ${PROJECT_SOURCE_DIR}/jobs/*.sh ${PROJECT_SOURCE_DIR}/jobs/*/*.sh
       ${PROJECT_SOURCE_DIR}/jobs/*/*/*.sh
       ${PROJECT_SOURCE_DIR}/jobs/slurm/*.sbatch ${PROJECT_SOURCE_DIR}/tests/*.sh
       ${PROJECT_SOURCE_DIR}/tests/*/*.sh ${PROJECT_SOURCE_DIR}/.ci/run)
  add_test(NAME shellcheck COMMAND ${SHELLCHECK} -x ${job_scripts}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(shellcheck PROPERTIES LABELS "style")
else()
  message(STATUS "shellcheck not found: the script check is skipped")
endif()
