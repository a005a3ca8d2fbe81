# DEM tests: contact kernels and collisions (unit), packing and partition independence (2 ranks).

tubebed_test(test_dem_kernels SOURCES test_kernels.cpp DEPENDS dem particles core)
# Its reference for the block kernels is the scalar kernel without fused multiply-adds, as the
# block kernels are built (GCC fuses by default where the target has FMA: TUBEBED_NATIVE).
set_source_files_properties(test_kernels.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
tubebed_test(test_dem_restitution SOURCES test_restitution.cpp DEPENDS dem particles core)
set_tests_properties(test_dem_kernels test_dem_restitution PROPERTIES TIMEOUT 120)
tubebed_test(test_dem_oblique SOURCES test_oblique.cpp DEPENDS dem particles core)
set_tests_properties(test_dem_oblique PROPERTIES TIMEOUT 120)
tubebed_test(test_dem_release SOURCES test_release.cpp DEPENDS dem particles core)
tubebed_test(test_dem_rolling SOURCES test_rolling.cpp DEPENDS dem particles core)
tubebed_test(test_dem_energy SOURCES test_energy.cpp DEPENDS dem particles core)
set_tests_properties(test_dem_energy PROPERTIES TIMEOUT 300)
tubebed_test(test_dem_partition SOURCES test_partition.cpp DEPENDS dem particles parallel mesh core
             RANKS 2)
set_tests_properties(test_dem_partition PROPERTIES TIMEOUT 300)
tubebed_test(test_dem_pack SOURCES test_pack.cpp DEPENDS dem particles core)
set_tests_properties(test_dem_pack PROPERTIES TIMEOUT 300)

# Not a test: the pack and bench jobs (jobs/bench/dem.sh) run it.
add_executable(tubebed-dem-tool dem_tool.cpp)
target_link_libraries(tubebed-dem-tool PRIVATE tubebed::dem tubebed::parallel tubebed::mesh
                                               tubebed_warnings)
