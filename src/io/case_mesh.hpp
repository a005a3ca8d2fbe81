#pragma once
// The mesh a case names: read from mesh.file, or built from mesh.spec. The one place that turns
// the case file's mesh spec into the mesher's (config and mesh do not know each other).

#include "config/case.hpp"
#include "mesh/mesh.hpp"
#include "mesh/ogrid.hpp"

namespace tubebed::io {

mesh::OGridSpec toOGridSpec(const config::MeshSpec& spec);
mesh::Mesh loadCaseMesh(const config::MeshConfig& mesh_config);

} // namespace tubebed::io
