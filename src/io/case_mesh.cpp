#include "io/case_mesh.hpp"

#include "io/mesh_file.hpp"

namespace tubebed::io {

mesh::OGridSpec toOGridSpec(const config::MeshSpec& spec) {
    mesh::OGridSpec ogrid;
    ogrid.diameter = spec.diameter;
    ogrid.length = spec.length;
    ogrid.core_cells = spec.core_cells;
    ogrid.radial_cells = spec.radial_cells;
    ogrid.axial_layers = spec.axial_layers;
    ogrid.radial_grading = spec.radial_grading;
    ogrid.core_fraction = spec.core_fraction;
    return ogrid;
}

mesh::Mesh loadCaseMesh(const config::MeshConfig& mesh_config) {
    if (!mesh_config.file.empty())
        return readMeshFile(mesh_config.file);
    return mesh::buildOGrid(toOGridSpec(*mesh_config.spec));
}

} // namespace tubebed::io
