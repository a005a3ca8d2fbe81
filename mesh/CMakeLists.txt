# The tubebed-mesh program; the mesher's library part lives in src/mesh.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tubebed_mesh.cpp)
  add_executable(tubebed-mesh tubebed_mesh.cpp)
  target_link_libraries(tubebed-mesh PRIVATE tubebed::mesh tubebed::io tubebed::config tubebed_warnings)
endif()
