tubebed_module(app SOURCES cli.cpp coupled_run.cpp domain.cpp load_balance.cpp physics_report.cpp selftest.cpp run_state.cpp simulation.cpp
               DEPENDS core config particles dem parallel mesh io fluid coupling)
add_executable(tubebed main.cpp)
target_link_libraries(tubebed PRIVATE tubebed::app tubebed_warnings)
target_compile_definitions(tubebed_app PRIVATE TUBEBED_VERSION="${PROJECT_VERSION}")
