#pragma once
// Cell fields on a LocalMesh: plain vectors over the local cells (owned first, then halo), with
// the halo refresh and the gathering of a whole field into global cell order (for output,
// tests and comparisons between decompositions).

#include "core/types.hpp"
#include "fields/local_mesh.hpp"

#include <span>
#include <vector>

namespace tubebed::fields {

using ScalarField = std::vector<Real>;
using VectorField = std::vector<Vec3>;

// Copies the owners' values into the halo entries. Collective over the neighbours.
void exchange(const LocalMesh& mesh, ScalarField& field);
void exchange(const LocalMesh& mesh, VectorField& field);
// `components` values per cell.
void exchange(const LocalMesh& mesh, std::span<Real> values, int components);

// The owned values of every rank, in global cell order, on every rank. Collective.
std::vector<Real> gatherGlobal(const LocalMesh& mesh, std::span<const Real> field);
std::vector<Vec3> gatherGlobal(const LocalMesh& mesh, std::span<const Vec3> field);

// A field over the local cells from one over all mesh cells.
ScalarField localFromGlobal(const LocalMesh& mesh, std::span<const Real> global);
VectorField localFromGlobal(const LocalMesh& mesh, std::span<const Vec3> global);

} // namespace tubebed::fields
