# Order follows the dependency direction: nothing below may use what comes after it.
foreach(module core config particles dem parallel mesh fields linsolve fluid coupling io app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
