tubebed_module(linsolve SOURCES petsc_session.cpp sparse_solver.cpp DEPENDS core parallel LIBS
                   PkgConfig::PETSC)
