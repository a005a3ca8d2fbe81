tubebed_test(test_mesh SOURCES test_predicates.cpp test_mesh.cpp test_locate.cpp test_mesh_file.cpp
             test_quarter_turn.cpp
             DEPENDS mesh io)
