tubebed_module(parallel
  SOURCES communicator.cpp partition.cpp halo.cpp migration.cpp ghosts.cpp
  DEPENDS core particles
  LIBS MPI::MPI_CXX tubebed_metis)
