tubebed_module(core SOURCES error.cpp log.cpp timer.cpp LIBS Eigen3::Eigen)
