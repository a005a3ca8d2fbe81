tubebed_module(mesh SOURCES mesh.cpp ogrid.cpp predicates.cpp quarter_turn.cpp DEPENDS core)
# Error-free transformations in the exact predicate must not be fused into fma by the compiler.
set_source_files_properties(predicates.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
