# The stability suite (tests/stability/STABILITY.md): per series, its ci subset of quick
# points (a few seconds each), which must meet their expected outcomes and have no silent
# failure; --fresh, so that each run judges the binary just built. The full map is
# jobs/stability.sh. ${TUBEBED_PYTHON} needs numpy and h5py.
foreach(series IN ITEMS dem_step fluid_courant void_fraction coupling)
  add_test(NAME stability_${series}
           COMMAND ${TUBEBED_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/stability.py run
                   ${CMAKE_CURRENT_BINARY_DIR}/stability-${series} --subset ci --series ${series}
                   --tubebed $<TARGET_FILE:tubebed> --fresh)
  set_tests_properties(stability_${series} PROPERTIES
    LABELS "stability" PROCESSORS 1 TIMEOUT 300 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
endforeach()
