cmake_minimum_required(VERSION 3.20)
project(tubebed VERSION 0.1.0 LANGUAGES C CXX)

# One library per module under src/ (see src/README.md for who may use whom).
option(TUBEBED_WERROR "Treat compiler warnings as errors (CI builds)" OFF)
option(TUBEBED_BUILD_TESTS "Build the test suite" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# ---- dependencies (all from Debian 12 packages; see README "Building on a cluster") ----
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(PkgConfig REQUIRED)
pkg_search_module(PETSC REQUIRED IMPORTED_TARGET PETSc petsc)

set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
# FindHDF5 only guesses whether the build is parallel; the configuration header is the truth.
include(CheckSymbolExists)
set(CMAKE_REQUIRED_INCLUDES ${HDF5_INCLUDE_DIRS} ${MPI_C_INCLUDE_DIRS})
check_symbol_exists(H5_HAVE_PARALLEL "H5pubconf.h" TUBEBED_HDF5_PARALLEL)
unset(CMAKE_REQUIRED_INCLUDES)
if(NOT TUBEBED_HDF5_PARALLEL)
  message(FATAL_ERROR
    "The HDF5 found (${HDF5_INCLUDE_DIRS}) is not a parallel build (H5_HAVE_PARALLEL is not "
    "defined in H5pubconf.h). Install libhdf5-openmpi-dev (Debian) or point HDF5_ROOT at an "
    "MPI-enabled HDF5.")
endif()

find_path(METIS_INCLUDE_DIR metis.h HINTS ${METIS_DIR} ENV METIS_DIR PATH_SUFFIXES include)
find_library(METIS_LIBRARY metis HINTS ${METIS_DIR} ENV METIS_DIR PATH_SUFFIXES lib lib64)
if(NOT METIS_INCLUDE_DIR OR NOT METIS_LIBRARY)
  message(FATAL_ERROR "METIS not found: install libmetis-dev or set METIS_DIR to its prefix.")
endif()
add_library(tubebed_metis INTERFACE)
target_include_directories(tubebed_metis SYSTEM INTERFACE ${METIS_INCLUDE_DIR})
target_link_libraries(tubebed_metis INTERFACE ${METIS_LIBRARY})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# The void fraction's dense kernel products go to the system's BLAS (CBLAS interface, which
# Debian merges into libblas.so); with OpenBLAS installed (libopenblas0-serial, the
# alternative jobs/install-deps.sh installs) it runs the machine's vector kernels.
find_package(BLAS REQUIRED)
# cblas.h: on Debian in the multiarch include directory; elsewhere next to the BLAS found
# (OpenBLAS installs it under include/ or include/openblas/), or where CBLAS_INCLUDE_DIR says.
find_path(CBLAS_INCLUDE_DIR cblas.h HINTS ENV OPENBLAS_DIR
          PATH_SUFFIXES include include/openblas include/x86_64-linux-gnu)
if(NOT CBLAS_INCLUDE_DIR)
  message(FATAL_ERROR "cblas.h not found: install libblas-dev (Debian) or point CBLAS_INCLUDE_DIR "
                      "at the directory of your BLAS's cblas.h.")
endif()
add_library(tubebed_cblas INTERFACE)
target_include_directories(tubebed_cblas SYSTEM INTERFACE ${CBLAS_INCLUDE_DIR})
target_link_libraries(tubebed_cblas INTERFACE BLAS::BLAS)
find_package(yaml-cpp REQUIRED)

# ---- warnings ----
add_library(tubebed_warnings INTERFACE)
target_compile_options(tubebed_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                  -Wnon-virtual-dtor -Wconversion-null)
if(TUBEBED_WERROR)
  target_compile_options(tubebed_warnings INTERFACE -Werror)
endif()

# ---- code generation ----
# Opt-in: the vector units of the building machine (AVX2 and FMA where it has them). The
# coupling's sampling and deposit, whose dense products are Eigen's, take 10–35 % less time, a
# coupled step about 5 % (jobs/bench/README.md). Off by default: the results then change in the
# last bits, and a chaotic pour with them (the test suite's realisations are those of generic
# x86-64 code; with this option the Ergun and pack tests see other packings), and a binary so
# built may stop with "illegal instruction" on another CPU. AVX-512 is left out: GCC 12's
# AVX-512 headers trip -Werror=maybe-uninitialized inside Eigen (a false positive).
option(TUBEBED_NATIVE "Optimise for the building machine's CPU (-march=native -mno-avx512f)" OFF)
if(TUBEBED_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native -mno-avx512f" TUBEBED_HAVE_MARCH_NATIVE)
  if(TUBEBED_HAVE_MARCH_NATIVE)
    add_compile_options(-march=native -mno-avx512f)
  else()
    message(STATUS "TUBEBED_NATIVE: the compiler does not take -march=native; building generic code")
  endif()
endif()

# tubebed_module(name SOURCES a.cpp ... DEPENDS other_module ... LIBS external ...)
function(tubebed_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;LIBS" ${ARGN})
  add_library(tubebed_${name} ${ARG_SOURCES})
  add_library(tubebed::${name} ALIAS tubebed_${name})
  target_include_directories(tubebed_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(tubebed_${name} PRIVATE tubebed_warnings)
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(tubebed_${name} PUBLIC tubebed::${dep})
  endforeach()
  target_link_libraries(tubebed_${name} PUBLIC ${ARG_LIBS})
endfunction()

add_subdirectory(src)
add_subdirectory(mesh)

if(TUBEBED_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
