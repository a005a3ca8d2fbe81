tubebed_module(fields SOURCES local_mesh.cpp cell_field.cpp DEPENDS mesh parallel)
