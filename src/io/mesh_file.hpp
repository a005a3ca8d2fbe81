#pragma once
// The mesh file (HDF5): points, hexahedra, faces and patches, and the extrusion. Layout in
// docs/mesh-file.md. Written serially by one process; read by every rank (read-only).

#include "mesh/mesh.hpp"

#include <string>

namespace tubebed::io {

inline constexpr long mesh_file_format_version = 1;

// Throws InputError if the file cannot be created or written.
void writeMeshFile(const std::string& path, const mesh::Mesh& mesh);

// Throws InputError naming the path and the reason if the file is missing, not a mesh file of a
// supported version, or inconsistent (faces that do not match the cells).
mesh::Mesh readMeshFile(const std::string& path);

} // namespace tubebed::io
