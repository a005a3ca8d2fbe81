# Fails if a source file under SOURCE_DIR/src includes a library header outside the one module
# allowed to: mpi.h only in src/parallel, HDF5 only in src/io, PETSc only in src/linsolve.
# Usage: cmake -DSOURCE_DIR=<repository root> -P check_layering.cmake
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_layering: pass -DSOURCE_DIR=<repository root>")
endif()
file(GLOB_RECURSE sources LIST_DIRECTORIES false
     "${SOURCE_DIR}/src/*.h" "${SOURCE_DIR}/src/*.hh" "${SOURCE_DIR}/src/*.hpp"
     "${SOURCE_DIR}/src/*.hxx" "${SOURCE_DIR}/src/*.c" "${SOURCE_DIR}/src/*.cc"
     "${SOURCE_DIR}/src/*.cpp" "${SOURCE_DIR}/src/*.cxx" "${SOURCE_DIR}/src/*.inl")
if(NOT sources)
  message(FATAL_ERROR "check_layering: no sources found under ${SOURCE_DIR}/src")
endif()

# header regex ; the only module allowed to include it
set(rules
  "mpi\\.h|mpi\\.hpp|mpi\\+\\+\\.h" parallel
  "hdf5[A-Za-z0-9_]*\\.h|H5[A-Za-z0-9_]*\\.h" io
  "petsc[A-Za-z0-9_]*\\.h" linsolve)

set(violations "")
list(LENGTH rules rule_items)
math(EXPR last_rule "${rule_items} - 1")
foreach(file IN LISTS sources)
  file(RELATIVE_PATH relative "${SOURCE_DIR}/src" "${file}")
  string(REGEX MATCH "^[^/]+" module "${relative}")
  file(STRINGS "${file}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*$" "\\1" header "${line}")
    get_filename_component(header_name "${header}" NAME)
    foreach(index RANGE 0 ${last_rule} 2)
      math(EXPR owner_index "${index} + 1")
      list(GET rules ${index} pattern)
      list(GET rules ${owner_index} owner)
      if(header_name MATCHES "^(${pattern})$" AND NOT module STREQUAL owner)
        string(APPEND violations "  src/${relative}: includes <${header}> (only src/${owner} may)\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations)
  message(FATAL_ERROR "layering violations:\n${violations}")
endif()
list(LENGTH sources count)
message(STATUS "layering: ${count} source files checked, no violations")
