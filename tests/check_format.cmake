# Fails when any C++ source under src/, mesh/, tests/ or jobs/ differs from what clang-format makes.
file(GLOB_RECURSE sources ${ROOT}/src/*.cpp ${ROOT}/src/*.hpp ${ROOT}/mesh/*.cpp ${ROOT}/tests/*.cpp
     ${ROOT}/tests/*.hpp ${ROOT}/jobs/*.cpp ${ROOT}/jobs/*.hpp)
set(unformatted "")
foreach(file IN LISTS sources)
  execute_process(COMMAND ${CLANG_FORMAT} --dry-run --Werror ${file} RESULT_VARIABLE status
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT status EQUAL 0)
    list(APPEND unformatted ${file})
  endif()
endforeach()
if(unformatted)
  list(JOIN unformatted "\n  " listing)
  message(FATAL_ERROR "not formatted (run clang-format -i):\n  ${listing}")
endif()
