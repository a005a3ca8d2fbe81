# HDF5 file formats; the only module that includes hdf5.h (the parallel build's header includes
# mpi.h, hence MPI::MPI_C).
if(TARGET hdf5::hdf5)
  set(TUBEBED_HDF5_LIBS hdf5::hdf5)
else()
  set(TUBEBED_HDF5_LIBS ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
endif()
tubebed_module(io
  SOURCES mesh_file.cpp hdf5_support.cpp xdmf.cpp particle_writer.cpp field_writer.cpp monitor.cpp
          bed_heights.cpp case_mesh.cpp checkpoint.cpp
  DEPENDS mesh parallel particles config
  LIBS ${TUBEBED_HDF5_LIBS} MPI::MPI_C)
if(NOT TARGET hdf5::hdf5)
  target_include_directories(tubebed_io SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(tubebed_io PUBLIC ${HDF5_DEFINITIONS})
endif()
