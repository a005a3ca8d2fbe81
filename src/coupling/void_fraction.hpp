#pragma once
// Void fraction ε = 1 − V_s/V_cell from the particles, and the particle ↔ cell weights that
// every other particle–fluid transfer reuses. Three models, chosen once by name
// (void_fraction_registry.cpp):
//
// - `diffusion` (default): each particle's volume is split over the cells holding the points
//   of an equal-volume sphere quadrature (sphere_quadrature.hpp), then smoothed by diffusion
//   over τ = b²/4 (exact heat kernel by default, or implicit Euler steps) with the bandwidth b =
//   bandwidth_diameters · reference diameter and zero flux through the boundary (Sun & Xiao 2015;
//   diffusion_smoother.hpp). Conserves the volume to round-off on any partition and is
//   mesh-independent once b spans a few cells.
// - `big_particle`: CFDEM's bigParticleVoidFraction as the paper ran it (docs/models.md 1.1): the
//   cells whose centres lie within R_s = R·porosity^{1/3} of the particle centre, collected by a
//   flood fill from the centre cell over face neighbours, share the volume equally (V/N each,
//   weight 1/N), then ε is clipped from below at alpha_min. The clipped volume is lost (as in
//   CFDEM) and reported; the part of the porous sphere outside the mesh, which the model crams
//   into the cells inside, is reported too. Unlike CFDEM the flood fill runs on the replicated
//   mesh, so a cloud crossing a rank boundary is not squeezed into one rank's cells.
// - `centroid`: the whole volume into the cell holding the centre (kept for the stability
//   study). When cells are smaller than particles this drives ε below the floor, even below 0;
//   ε is not clipped (volume stays exact) and every such cell is reported with its particles.
//
// Geometry. Volume the mesh does not cover is never dropped: a point outside the inscribed wall
// polygon but inside the tube goes to the nearest wall cell (mesh::locateNearest), a point
// beyond the cylinder or the end planes (a DEM overlap with a wall) is first pulled back onto
// it; both volumes are reported.
//
// Parallel. Each rank deposits its owned particles only, into its local cells (owned and halo),
// and halo contributions are summed to their owners (HaloPlan::sumToOwners); ghosts are not
// deposited (their owner does it, so they would count twice). The halo must hold every cell an
// owned particle reaches: the particle's support (sphere radius for diffusion and centroid,
// R_s for big_particle) plus how far its centre may have drifted out of the owned cells since
// the last migration (drift_margin, the neighbour-list skin). requiredHaloDepth() says how deep;
// a particle reaching beyond the halo is a Fault, never silently clipped. The smoothing itself
// only needs depth 1.
//
// Weights. For owned particle i, weights() lists the local cells c and w_ic (Σ_c w_ic = 1).
// deposit() puts Σ_i q_i w_ic into cell c and, for `diffusion`, smooths it with the same filter
// as the volume; sample() returns Σ_c w_ic (Gᵀφ)_c, Gᵀ the transpose of that filter (identity for
// the other models). So depositing a force and sampling a velocity use one kernel, and
// Σ_c (deposited q)_c φ_c = Σ_i q_i (sampled φ)_i holds exactly: this is what makes the drag
// exchange balance.

#include "core/name_registry.hpp"
#include "core/types.hpp"
#include "coupling/cells.hpp"
#include "coupling/diffusion_smoother.hpp"
#include "coupling/sphere_quadrature.hpp"
#include "parallel/communicator.hpp"
#include "particles/store.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace tubebed::coupling {

enum class VoidFractionModelKind { big_particle, diffusion, centroid };

const NameRegistry<VoidFractionModelKind>& voidFractionModels();

struct BigParticleSettings {
    Real porosity = 5.0;  // R_s = R·porosity^{1/3} (CFDEM's doc example uses 5; CFDEM default 1)
    Real alpha_min = 0.1; // lower clip of ε (CFDEM alphaMin)
    int max_cells_per_particle = 1000; // more collected cells is a Fault (CFDEM: FatalError)
};

struct DiffusionSettings {
    // b / reference diameter. Sun & Xiao advise 1.5–3 (docs/models.md 1.5), but in tubes of 4–5
    // bead diameters 2 makes packed plugs look fluidized to the drag (jobs/expansion-study).
    Real bandwidth_diameters = 1.0;
    DiffusionScheme scheme = DiffusionScheme::heat_kernel;
    int steps = 1; // implicit_euler only
    Real tolerance = 1e-6;
    SphereQuadratureSpec quadrature;
};

struct VoidFractionSettings {
    VoidFractionModelKind model = VoidFractionModelKind::diffusion;
    Real reference_diameter = 0;  // m, the diffusion bandwidth unit (the largest species)
    Real max_particle_radius = 0; // m, for the halo depth
    Real drift_margin = 0;        // m, how far an owned centre may lie outside the owned cells
    Real floor = 0.1;             // ε below this (before any clip) is reported
    BigParticleSettings big_particle;
    DiffusionSettings diffusion;
};

// Halo depth the chosen model needs on this mesh (see the header comment).
int requiredHaloDepth(const mesh::Mesh& mesh, const VoidFractionSettings& settings);

// Cells and weights of the owned particles, in compressed rows.
struct ParticleWeights {
    std::vector<std::int32_t> start{0};
    std::vector<LocalIndex> cell;
    std::vector<Real> weight;

    std::size_t numParticles() const { return start.size() - 1; }
    std::span<const LocalIndex> cellsOf(std::size_t i) const {
        return {cell.data() + start[i], cell.data() + start[i + 1]};
    }
    std::span<const Real> weightsOf(std::size_t i) const {
        return {weight.data() + start[i], weight.data() + start[i + 1]};
    }
};

// The same before the cells are a rank's: global cells and their weights, per particle, and the
// volumes the geometry sent elsewhere. Geometry only (the replicated mesh), so whichever rank
// holds a particle can locate it: the coupled loop does it on the DEM's slabs, where the
// particles are spread evenly, and sends the rows along as they go back (parallel::migrateRows).
struct ParticlePieces {
    struct Piece {
        GlobalId cell = -1;
        Real weight = 0;
    };
    std::vector<std::int32_t> start{0};
    std::vector<Piece> piece;
    // This rank's tallies, m³ (VoidFractionReport's of the same names).
    Real wall_overhang_volume = 0, outside_tube_volume = 0, wall_truncated_volume = 0;
    std::string failure; // a particle that could not be located, or empty
    std::size_t numParticles() const { return start.size() - 1; }
};

struct FloorViolation {
    GlobalId cell = -1;
    Real eps = 1;                    // before any clip
    std::vector<GlobalId> particles; // ids of this rank's particles (owned or ghost) in it
};

struct VoidFractionReport {
    // Global sums over all ranks, m³.
    Real particle_volume = 0;       // Σ V_p of the owned particles
    Real deposited_volume = 0;      // Σ_c (1 − ε_c) V_c over the owned cells
    Real clipped_volume = 0;        // lost to the alpha_min clip (big_particle only)
    Real wall_overhang_volume = 0;  // outside the wall polygon, put into the nearest wall cell
    Real outside_tube_volume = 0;   // beyond the cylinder or the end planes, pulled back in
    Real wall_truncated_volume = 0; // big_particle: porous sphere outside the mesh, crammed in
    Real min_eps = 1;               // global, before any clip
    GlobalId min_eps_cell = -1;
    Real max_eps = 1; // global; above 1 only by the diffusion filter's ripples (≤ tolerance)
    std::int64_t cells_below_floor = 0;      // global
    std::vector<FloorViolation> below_floor; // this rank's owned cells only

    // Relative volume defect (Σ deposited + clipped − Σ V_p) / Σ V_p.
    Real relativeDefect() const;
    std::string format() const; // one log line
};

namespace detail {
struct CentroidModel {};
struct BigParticleModel {
    BigParticleSettings settings;
    std::vector<Vec3> unit_points; // for the share of the porous sphere outside the mesh
};
struct DiffusionModel {
    explicit DiffusionModel(std::vector<Vec3> points);
    std::vector<Vec3> unit_points;
    // The points share far fewer distinct (x, y) and z offsets (the bands pair up in ±z, the
    // sectors repeat over the bands), so a particle locates each in the section and in the
    // layers once: per point, its index into each list.
    std::vector<std::array<Real, 2>> section_offsets;
    std::vector<Real> axial_offsets;
    std::vector<std::int32_t> section_of, axial_of;
};
using Model = std::variant<CentroidModel, BigParticleModel, DiffusionModel>;
// The registry's factory: the model the settings name, with its parameters checked.
Model makeModel(const VoidFractionSettings& settings);
} // namespace detail

class VoidFraction {
public:
    VoidFraction(const CouplingCells& cells, const parallel::Communicator& comm,
                 const VoidFractionSettings& settings);

    // ε per local cell (owned computed, halo refreshed) from the owned particles of `store`, and
    // the weights of those particles. Collective. Throws Fault if the halo is too shallow.
    // `located`: the pieces of the store's owned particles, in their order, from locate() on
    // whichever rank held them; null locates them here.
    VoidFractionReport compute(const particles::ParticleStore& store, std::span<Real> eps,
                               const ParticlePieces* located = nullptr);
    // The pieces of the owned particles of `store`. Not collective, never throws for a
    // particle (the failure is recorded and compute() fails every rank with it).
    ParticlePieces locate(const particles::ParticleStore& store);

    const ParticleWeights& weights() const { return weights_; }
    const VoidFractionSettings& settings() const { return settings_; }
    // The smoother of `diffusion`, null for the other models.
    const DiffusionSmoother* smoother() const { return smoother_.get(); }

    // Per-cell sums Σ_i q_i w_ic (filtered for `diffusion`) into cell_values (numLocal entries:
    // owned computed, halo refreshed). per_particle: one entry per owned particle of the last
    // compute(). Collective.
    void deposit(std::span<const Real> per_particle, std::span<Real> cell_values) const;
    void deposit(std::span<const Vec3> per_particle, std::span<Vec3> cell_values) const;
    // The same sums without the filter (halo refreshed).
    void depositUnfiltered(std::span<const Vec3> per_particle, std::span<Vec3> cell_values) const;
    // The filter of deposit() applied to amounts that lie in the cells of the last compute()'s
    // weights or their face neighbours (owned entries read; on return the owned entries hold
    // the filtered amounts, the halo refreshed). Collective.
    void smoothNearDeposit(std::span<Real> cell_values);
    // Σ_c w_ic (Gᵀφ)_c per owned particle; cell_field: numLocal entries, owned ones read.
    void sample(std::span<const Real> cell_field, std::span<Real> per_particle) const;
    void sample(std::span<const Vec3> cell_field, std::span<Vec3> per_particle) const;
    // Σ_c w_ic φ_c without the filter: for ε itself, which is already the filtered field.
    void sampleUnfiltered(std::span<const Real> cell_field, std::span<Real> per_particle) const;
    // The same for `components` interleaved values per particle / per cell (one filter pass
    // for all of them).
    void depositInterleaved(std::span<const Real> per_particle, std::span<Real> cells,
                            int components) const;
    void sampleInterleaved(std::span<const Real> field, std::span<Real> per_particle,
                           int components, bool filtered = true) const;
    // After compute(): marks the owned cells whose field values a filtered sample reads (the
    // separable filter reads the particles' layers and its band) and returns true; false when
    // it reads every owned cell. mask: numLocal() entries.
    bool sampleInputMask(std::vector<char>& mask) const;

private:
    void computeWeights(const particles::ParticleStore& store, const ParticlePieces& located,
                        VoidFractionReport& report);
    // Σ_i q_i w_ic into the local cells, halo contributions summed to their owners (owned
    // entries complete, halo entries not refreshed).
    void depositRaw(std::span<const Real> per_particle, std::span<Real> cells,
                    int components) const;

    const CouplingCells* cells_;
    parallel::Communicator comm_;
    VoidFractionSettings settings_;
    detail::Model model_;
    std::unique_ptr<DiffusionSmoother> smoother_;
    ParticleWeights weights_;
    mutable std::vector<Real> scratch_;
    std::vector<std::uint32_t> stamp_; // per global cell, flood-fill visits
    std::uint32_t generation_ = 0;
    int active_first_ = 0, active_last_ = -1; // the layers holding weights (separable filter)
};

} // namespace tubebed::coupling
