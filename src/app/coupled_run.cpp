// The coupled CFD-DEM loop and the fluid-only loop (see coupled_run.hpp).

#include "app/coupled_run.hpp"

#include "app/load_balance.hpp"
#include "app/run_state.hpp"
#include "app/simulation.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "coupling/cells.hpp"
#include "coupling/drag.hpp"
#include "fields/cell_field.hpp"
#include "io/bed_heights.hpp"
#include "io/field_writer.hpp"
#include "io/monitor.hpp"
#include "io/particle_writer.hpp"
#include "parallel/migration.hpp"
#include "parallel/partition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <string_view>

namespace tubebed::app {

namespace {

std::size_t idx(LocalIndex i) {
    return static_cast<std::size_t>(i);
}

// The derivatives below are wanted on the owned cells a mask marks (numLocal() entries, or all
// when null): a face none of whose cells is marked is skipped, so a marked cell's sums are the
// same, term for term, as without the mask, and an unmarked cell's are left incomplete.
bool skipFace(const std::vector<char>* mask, std::size_t o, std::size_t n) {
    return mask != nullptr && (*mask)[o] == 0 && (*mask)[n] == 0;
}
bool skipCell(const std::vector<char>* mask, std::size_t c) {
    return mask != nullptr && (*mask)[c] == 0;
}

// Gauss gradient of a cell field on the owned cells; zero gradient on the inlet and the wall,
// `outlet_value` on the outlet (p_rgh = 0 there) or zero gradient when it is not given.
void gaussGradient(const fields::LocalMesh& mesh, std::span<const Real> phi, bool outlet_zero,
                   const std::vector<char>* mask, std::vector<Vec3>& gradient) {
    const auto owned = idx(mesh.numOwned());
    gradient.assign(idx(mesh.numLocal()), Vec3::Zero());
    for (std::size_t f = 0; f < mesh.numFaces(); ++f) {
        const auto o = idx(mesh.face_owner[f]), n = idx(mesh.face_neighbour[f]);
        if (skipFace(mask, o, n))
            continue;
        const Real w = mesh.face_weight[f];
        const Vec3 flux = (w * phi[o] + (1 - w) * phi[n]) * mesh.face_area[f];
        if (o < owned)
            gradient[o] += flux;
        if (n < owned)
            gradient[n] -= flux;
    }
    for (int p = 0; p < mesh::num_patches; ++p) {
        const fields::BoundaryFaces& faces = mesh.patch[static_cast<std::size_t>(p)];
        const bool zero = outlet_zero && p == static_cast<int>(mesh::Patch::outlet);
        for (std::size_t b = 0; b < faces.size(); ++b) {
            const auto c = idx(faces.owner[b]);
            if (!skipCell(mask, c))
                gradient[c] += (zero ? 0.0 : phi[c]) * faces.area[b];
        }
    }
    for (std::size_t c = 0; c < owned; ++c)
        if (!skipCell(mask, c))
            gradient[c] /= mesh.volume[c];
}

// The Gauss gradients of the three velocity components (zero-gradient boundaries) on the owned
// cells a mask marks, gradient[3c + j] = ∇u_j at c, in one pass over the faces: the same sums,
// term for term, as three passes of gaussGradient.
void velocityGradients(const fields::LocalMesh& mesh, const fields::VectorField& u,
                       const std::vector<char>* mask, std::vector<Vec3>& gradient) {
    const auto owned = idx(mesh.numOwned()), local = idx(mesh.numLocal());
    gradient.assign(3 * local, Vec3::Zero());
    for (std::size_t f = 0; f < mesh.numFaces(); ++f) {
        const auto o = idx(mesh.face_owner[f]), n = idx(mesh.face_neighbour[f]);
        if (skipFace(mask, o, n))
            continue;
        const Real w = mesh.face_weight[f];
        for (std::size_t j = 0; j < 3; ++j) {
            const Vec3 flux =
                (w * u[o][static_cast<int>(j)] + (1 - w) * u[n][static_cast<int>(j)]) *
                mesh.face_area[f];
            if (o < owned)
                gradient[3 * o + j] += flux;
            if (n < owned)
                gradient[3 * n + j] -= flux;
        }
    }
    for (int p = 0; p < mesh::num_patches; ++p) {
        const fields::BoundaryFaces& faces = mesh.patch[static_cast<std::size_t>(p)];
        for (std::size_t b = 0; b < faces.size(); ++b) {
            const auto c = idx(faces.owner[b]);
            if (skipCell(mask, c))
                continue;
            for (std::size_t j = 0; j < 3; ++j)
                gradient[3 * c + j] += u[c][static_cast<int>(j)] * faces.area[b];
        }
    }
    for (std::size_t c = 0; c < owned; ++c)
        if (!skipCell(mask, c))
            for (std::size_t j = 0; j < 3; ++j)
                gradient[3 * c + j] /= mesh.volume[c];
}

// Per owned cell: ∂u/∂t + (u·∇)u (m/s², the fluid's material acceleration), from the velocity
// gradients.
void materialAcceleration(const fields::LocalMesh& mesh, const fields::VectorField& u,
                          const fields::VectorField& u_old, Real dt, const std::vector<char>* mask,
                          const std::vector<Vec3>& gradient, fields::VectorField& material) {
    for (std::size_t c = 0; c < idx(mesh.numOwned()); ++c) {
        if (skipCell(mask, c))
            continue;
        Vec3 convection;
        for (std::size_t j = 0; j < 3; ++j)
            convection[static_cast<int>(j)] = u[c].dot(gradient[3 * c + j]);
        material[c] = (u[c] - u_old[c]) / dt + convection;
    }
}

// Per owned cell: μ∇²u (N/m³, the divergence of the viscous stress of an incompressible fluid;
// walls as no-slip unless slip, inlet and outlet zero gradient). Each face's gradient as the
// fluid's momentum equation takes it: the orthogonal part from the two cells' values and the
// non-orthogonal part k·∇u from the interpolated cell gradients (halo cells' current), without
// which the O-grid's core, whose faces stay non-orthogonal at every resolution, was 12 % off.
void viscousStressDivergence(const fields::LocalMesh& mesh, const fields::VectorField& u,
                             Real viscosity, bool slip_wall, const std::vector<char>* mask,
                             const std::vector<Vec3>& gradient,
                             fields::VectorField& stress_divergence) {
    const auto owned = idx(mesh.numOwned());
    for (std::size_t f = 0; f < mesh.numFaces(); ++f) {
        const auto o = idx(mesh.face_owner[f]), n = idx(mesh.face_neighbour[f]);
        if (skipFace(mask, o, n))
            continue;
        const Real w = mesh.face_weight[f];
        const Vec3& k = mesh.face_correction[f];
        Vec3 non_orthogonal;
        for (std::size_t j = 0; j < 3; ++j)
            non_orthogonal[static_cast<int>(j)] =
                k.dot(w * gradient[3 * o + j] + (1 - w) * gradient[3 * n + j]);
        const Vec3 flux = viscosity * (mesh.face_delta[f] * (u[n] - u[o]) + non_orthogonal);
        if (o < owned)
            stress_divergence[o] += flux;
        if (n < owned)
            stress_divergence[n] -= flux;
    }
    if (!slip_wall) {
        const fields::BoundaryFaces& wall = mesh.boundary(mesh::Patch::wall);
        for (std::size_t b = 0; b < wall.size(); ++b) {
            const auto c = idx(wall.owner[b]);
            if (!skipCell(mask, c))
                stress_divergence[c] -= viscosity * wall.delta[b] * u[c];
        }
    }
    for (std::size_t c = 0; c < owned; ++c)
        if (!skipCell(mask, c))
            stress_divergence[c] /= mesh.volume[c];
}

// Monitor rows, written by rank 0 only.
class MonitorFile {
public:
    MonitorFile(const parallel::Communicator& comm, const std::string& run_dir,
                bool append = false) {
        if (comm.rank() != 0 || run_dir.empty())
            return;
        const std::string path = (std::filesystem::path(run_dir) / "coupling.csv").string();
        const bool keep = append && std::filesystem::exists(path);
        out_.open(path, keep ? std::ios::app : std::ios::trunc);
        if (keep)
            return;
        out_ << "step,time,inlet_velocity,pressure_iterations,mass_imbalance,max_courant,"
                "inlet_pressure,momentum_imbalance,min_eps,void_fraction_defect,particles,"
                "mean_vz,mean_z,clipped_volume_fraction\n";
    }
    void write(const CouplingStepReport& r) {
        if (!out_.is_open())
            return;
        char line[512];
        std::snprintf(line, sizeof(line),
                      "%ld,%.9g,%.9g,%d,%.6e,%.6g,%.9g,%.6e,%.9g,%.6e,%lld,%.9g,%.9g,%.6e\n",
                      r.step, r.time, r.inlet_velocity, r.fluid.pressureIterations(),
                      r.fluid.mass_imbalance, r.fluid.max_courant, r.fluid.inlet_pressure,
                      r.balance.relative_imbalance, r.void_fraction.min_eps,
                      r.void_fraction.relativeDefect(), static_cast<long long>(r.particles),
                      r.mean_particle_velocity.z(), r.mean_particle_height,
                      r.void_fraction.particle_volume > 0
                          ? r.void_fraction.clipped_volume / r.void_fraction.particle_volume
                          : 0.0);
        out_ << line;
    }

private:
    std::ofstream out_;
};

} // namespace

void voidFractionRateFromFlux(const fields::LocalMesh& mesh, coupling::VoidFraction& void_fraction,
                              const particles::ParticleStore& store, std::span<Real> rate) {
    const std::size_t n = store.numOwned();
    std::vector<Vec3> volume_flux(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Real r = store.radius[i];
        volume_flux[i] = 4.0 / 3.0 * constants::pi * r * r * r * store.velocity[i];
    }
    std::vector<Vec3> solid_flux(idx(mesh.numLocal())); // J, m/s
    void_fraction.depositUnfiltered(volume_flux, solid_flux);
    for (std::size_t c = 0; c < solid_flux.size(); ++c)
        solid_flux[c] /= mesh.volume[c];
    // The volume each cell gains per second, with linear face interpolation and no solid flux
    // through the boundary (so Σ_c V_c ∂ε/∂t = 0 exactly), then the filter that makes ε: the
    // rate of the ε the fluid sees. Filtering J before the divergence instead left a wall cell
    // gaining what the filtered J carried through the wall (tests/unit/coupling_run).
    std::vector<Real> gained(idx(mesh.numLocal()), 0.0);
    const auto owned = idx(mesh.numOwned());
    for (std::size_t f = 0; f < mesh.numFaces(); ++f) {
        const auto o = idx(mesh.face_owner[f]), nb = idx(mesh.face_neighbour[f]);
        const Real w = mesh.face_weight[f];
        const Real flux = (w * solid_flux[o] + (1 - w) * solid_flux[nb]).dot(mesh.face_area[f]);
        if (o < owned)
            gained[o] += flux;
        if (nb < owned)
            gained[nb] -= flux;
    }
    void_fraction.smoothNearDeposit(gained);
    for (std::size_t c = 0; c < owned; ++c)
        rate[c] = gained[c] / mesh.volume[c];
}

void fluidDerivatives(const fields::LocalMesh& mesh, const fields::VectorField& u,
                      const fields::VectorField& u_old, Real dt, Real viscosity, bool slip_wall,
                      bool with_material, bool with_stress, const std::vector<char>* mask,
                      fields::VectorField& material, fields::VectorField& stress_divergence) {
    const auto local = idx(mesh.numLocal());
    material.assign(local, Vec3::Zero());
    stress_divergence.assign(local, Vec3::Zero());
    if (!with_material && !with_stress)
        return;
    // ∇·τ's non-orthogonal part reads the gradients of both cells of every face it takes, halo
    // cells' too: then every owned cell's, exchanged. A masked cell's own sums are the same.
    std::vector<Vec3> gradient;
    velocityGradients(mesh, u, with_stress ? nullptr : mask, gradient);
    if (with_stress)
        fields::exchange(mesh, std::span<Real>(gradient.data()->data(), 9 * local), 9);
    if (with_material)
        materialAcceleration(mesh, u, u_old, dt, mask, gradient, material);
    if (with_stress)
        viscousStressDivergence(mesh, u, viscosity, slip_wall, mask, gradient, stress_divergence);
}

int subStepsFor(const config::Case& c) {
    const Real ratio = c.time.fluid_dt / c.time.dem_dt;
    const long n = std::lround(ratio);
    if (n < 1 || std::abs(ratio - static_cast<Real>(n)) > 1e-6 * ratio)
        throw InputError(c.source_path + ": time.fluid_dt = " + std::to_string(c.time.fluid_dt) +
                         " s must be a whole multiple of time.dem_dt = " +
                         std::to_string(c.time.dem_dt) + " s (the DEM sub-steps of a fluid step)");
    return static_cast<int>(n);
}

fluid::FluidSettings fluidSettingsFor(const config::Case& c) {
    fluid::FluidSettings s;
    s.density = c.fluid.density;
    s.viscosity = c.fluid.viscosity;
    s.gravity = c.gravity;
    s.inlet_velocity = c.fluid.inlet_velocity;
    s.inlet_profile = fluid::inletProfileFromName(c.fluid.inlet_profile);
    s.dt = c.time.fluid_dt;
    s.n_correctors = c.fluid.correctors;
    s.n_non_orth_correctors = c.fluid.non_orth_correctors;
    s.convection = fluid::convectionSchemeFromName(c.fluid.convection);
    s.slip_wall = c.fluid.slip_wall;
    s.pressure_absolute_tolerance = c.fluid.pressure_tolerance;
    s.pressure_relative_tolerance = c.fluid.pressure_relative_tolerance;
    s.pressure_final_relative_tolerance = c.fluid.pressure_final_relative_tolerance;
    s.pressure_max_iterations = c.fluid.pressure_max_iterations;
    s.pressure_rebuild_interval = c.fluid.pressure_rebuild_interval;
    s.pressure_options = c.fluid.pressure_options;
    s.pressure_preconditioner =
        fluid::pressurePreconditionerFromName(c.fluid.pressure_preconditioner);
    s.momentum_solver = fluid::momentumSolverFromName(c.fluid.momentum_solver);
    s.momentum_absolute_tolerance = c.fluid.momentum_tolerance;
    s.momentum_max_iterations = c.fluid.momentum_max_iterations;
    s.validate();
    return s;
}

coupling::ForceSettings forceSettingsFor(const config::Case& c) {
    coupling::ForceSettings s;
    s.drag.law = coupling::dragLaws().require(c.coupling.drag);
    s.drag.newton_cap = c.coupling.newton_cap;
    s.pressure_gradient = c.coupling.pressure_gradient_force;
    s.viscous = c.coupling.viscous_force;
    s.virtual_mass = c.coupling.virtual_mass;
    s.virtual_mass_coefficient = c.coupling.virtual_mass_coefficient;
    if (c.coupling.virtual_mass_form == "code")
        s.virtual_mass_form = coupling::VirtualMassForm::code;
    else if (c.coupling.virtual_mass_form == "paper")
        s.virtual_mass_form = coupling::VirtualMassForm::paper;
    else
        throw InputError(c.source_path + ": coupling.virtual_mass_form = '" +
                         c.coupling.virtual_mass_form + "' (valid: code, paper)");
    // The fluid solves for p_rgh: its gradient leaves out the hydrostatic part.
    s.pressure = coupling::PressureKind::modified_pressure;
    s.gravity = c.gravity;
    return s;
}

void checkCouplingKeys(const config::Case& c) {
    forceSettingsFor(c); // the drag law and the virtual mass form
    if (c.coupling.void_fraction_rate != "flux" && c.coupling.void_fraction_rate != "difference")
        throw InputError(c.source_path + ": coupling.void_fraction_rate = '" +
                         c.coupling.void_fraction_rate + "' (valid: flux, difference)");
    const std::string& vm_treatment = c.coupling.virtual_mass_treatment;
    if (vm_treatment != "auto" && vm_treatment != "implicit" && vm_treatment != "explicit")
        throw InputError(c.source_path + ": coupling.virtual_mass_treatment = '" + vm_treatment +
                         "' (valid: auto, implicit, explicit)");
    if (vm_treatment == "implicit" && c.coupling.virtual_mass_form != "code")
        throw InputError(
            c.source_path +
            ": coupling.virtual_mass_treatment = 'implicit' needs "
            "coupling.virtual_mass_form = 'code' (the paper form's added mass "
            "C (1 - eps) rho_f V_p changes with eps at every particle; it is explicit)");
    if (c.coupling.drag_treatment != "explicit" && c.coupling.drag_treatment != "semi_implicit")
        throw InputError(c.source_path + ": coupling.drag_treatment = '" +
                         c.coupling.drag_treatment + "' (valid: explicit, semi_implicit)");
    subStepsFor(c);
    measuredBalance(c);
}

std::string CouplingStepReport::format() const {
    std::ostringstream line;
    line << "step " << step << " t = " << time << " s: " << fluid.format()
         << "; void fraction: " << void_fraction.format() << "; momentum " << balance.format();
    return line.str();
}

CoupledLoop::CoupledLoop(const config::Case& c, const Domain& domain,
                         const parallel::Communicator& comm, particles::ParticleStore& store,
                         const io::CheckpointData* restart)
    : case_(c), domain_(domain), comm_(comm), store_(store) {
    if (c.dem.stand_in_drag || c.dem.buoyancy_reduced_gravity)
        throw InputError(c.source_path +
                         ": dem.stand_in_drag and dem.buoyancy_reduced_gravity stand in for the "
                         "liquid in DEM-only scenes; set them false when physics.fluid is true");
    fluid_dt_ = c.time.fluid_dt;
    sub_steps_ = subStepsFor(c);
    two_way_ = c.coupling.two_way;
    force_settings_ = forceSettingsFor(c);
    checkCouplingKeys(c);
    flux_rate_ = c.coupling.void_fraction_rate == "flux";
    const std::string& vm_treatment = c.coupling.virtual_mass_treatment;
    const bool code_form = force_settings_.virtual_mass_form == coupling::VirtualMassForm::code;
    implicit_added_mass_ = force_settings_.virtual_mass && vm_treatment != "explicit" && code_form;
    semi_implicit_drag_ = c.coupling.drag_treatment == "semi_implicit";
    if (c.parallel.dem_partition != "fluid" && c.parallel.dem_partition != "particles")
        throw InputError(c.source_path + ": parallel.dem_partition = '" + c.parallel.dem_partition +
                         "' (valid: fluid, particles)");
    if (c.parallel.dem_partition == "particles" && c.parallel.balance != "cells")
        throw InputError(c.source_path +
                         ": parallel.dem_partition = 'particles' needs parallel.balance = "
                         "'cells' (not '" +
                         c.parallel.balance +
                         "'): the measured balance times the DEM on the "
                         "fluid's slabs");
    separate_dem_ = c.parallel.dem_partition == "particles" && comm_.size() > 1;

    // ---- DEM
    const Real tube_radius = domain.mesh.wallRadius();
    const Real tube_length = domain.mesh.layerZ().back();
    dem_settings_ = demSettingsFor(c, tube_radius, tube_length);
    for (dem::SpeciesSettings& species : dem_settings_.species)
        species.added_mass_coefficient =
            implicit_added_mass_ ? force_settings_.virtual_mass_coefficient : 0.0;
    const dem::TubeWalls walls{tube_radius, domain.mesh.layerZ().front(), tube_length};
    dem_ = std::make_unique<dem::DemSystem>(dem_settings_, walls, store_);
    logInfo() << dem_->timeStepReport().format();
    if (restart != nullptr) {
        restoreParticles(*restart);
        // The DEM's clock counts from the insertion, through the settling stage, and decides
        // the species' releases; a checkpoint written before it was stored held no species.
        const auto dem_time = restart->attributes.find("dem_time");
        dem_->setClock(
            dem_time != restart->attributes.end() ? dem_time->second : c.latestReleaseTime(), 0);
    } else if (comm_.sum(static_cast<std::int64_t>(store_.numOwned())) == 0) {
        ScopedTimer timer("dem.insert");
        if (comm_.rank() == 0)
            dem::DemSystem::insertParticles(store_, dem_settings_, walls, 0);
    }
    migrateToOwners();
    logInfo() << "dem: " << comm_.sum(static_cast<std::int64_t>(store_.numOwned()))
              << " particles, " << sub_steps_ << " DEM sub-steps per fluid step";
    for (const config::Species& species : c.species)
        if (species.release_time > dem_->time())
            logInfo() << "dem: " << species.name << " held where it was inserted until "
                      << species.release_time << " s after the insertion (species[].release_time)";
    const Real range = dem_->interactionRange();
    regions_ =
        std::make_unique<parallel::GhostRegions>(comm_, domain.partition, domain.cell_boxes, range);
    ghosts_ = std::make_unique<parallel::GhostPlan>(
        parallel::GhostPlan::build(comm_, store_, *regions_, range));
    dem_->rebuildNeighbours();
    // A restart keeps the forces of the checkpoint: computing them again would also advance
    // the tangential springs a second time.
    if (restart == nullptr)
        dem_->initialize();

    // ---- void fraction, on a halo deep enough for its support
    coupling::VoidFractionSettings vf;
    vf.model = coupling::voidFractionModels().require(c.coupling.void_fraction);
    vf.reference_diameter = c.largestParticleDiameter();
    vf.max_particle_radius = dem_settings_.largestRadius();
    vf.drift_margin = c.dem.skin;
    vf.floor = c.coupling.void_fraction_floor;
    vf.big_particle.porosity = c.coupling.big_particle_porosity;
    vf.big_particle.alpha_min = c.coupling.big_particle_alpha_min;
    vf.diffusion.bandwidth_diameters = c.coupling.bandwidth;
    if (vf.model == coupling::VoidFractionModelKind::big_particle) {
        // Each particle shares its volume among the cells whose centres its enlarged sphere
        // holds (and its own): when a cell's half-diagonal exceeds that sphere, a particle may
        // reach no centre but its own cell's, and ε jumps as it crosses a face (measured: a
        // fluidized bed's pressure drop 2.8 times its weight on such a mesh, tests/stability).
        Real smallest_radius = std::numeric_limits<Real>::max();
        for (const config::Species& species : c.species)
            smallest_radius = std::min(smallest_radius, species.diameter / 2);
        const Real search = smallest_radius * std::cbrt(c.coupling.big_particle_porosity);
        // The cube of the largest cell's volume (bounding boxes would overstate the curved and
        // slanted cells of the O-grid's ring).
        Real largest_volume = 0;
        for (const Real volume : domain.mesh.cellVolumes())
            largest_volume = std::max(largest_volume, volume);
        const Real half_diagonal = 0.5 * std::sqrt(3.0) * std::cbrt(largest_volume);
        if (search < half_diagonal)
            throw InputError(
                c.source_path +
                ": coupling.void_fraction = 'big_particle' needs cells no larger "
                "than the particles' enlarged spheres: the smallest particle's radius times "
                "big_particle_porosity^(1/3) is " +
                std::to_string(search) + " m, the largest cell's half-diagonal " +
                std::to_string(half_diagonal) +
                " m (allowed: at most the former); refine the mesh, raise "
                "coupling.big_particle_porosity, or use the diffusion model");
    }
    // Measured (tests/stability): with 5 cells per cross-section every void fraction model put
    // the pressure drop of a fluidized bed at 1.4–7.6 times its weight, and no guard saw it;
    // with 12, diffusion held it within 2 %. Below 12 a two-way run is refused, below 20 warned.
    constexpr GlobalId fewest_section_cells = 12, advised_section_cells = 20;
    const GlobalId section_cells = domain.mesh.cellsPerLayer();
    if (two_way_ && section_cells < fewest_section_cells && !c.coupling.accept_coarse_mesh)
        throw InputError(c.source_path + ": the mesh has " + std::to_string(section_cells) +
                         " cells per cross-section (allowed for a two-way coupled run: at least " +
                         std::to_string(fewest_section_cells) +
                         "; with 5, every void fraction model put a fluidized bed's pressure drop "
                         "at 1.4-7.6 times its weight); refine mesh.spec (core_cells, "
                         "radial_cells) or set coupling.accept_coarse_mesh: true");
    if (section_cells < advised_section_cells)
        logWarning() << "the mesh has " << section_cells
                     << " cells per cross-section: a coupled bed needs more (with 5, the "
                        "pressure drop of a fluidized bed came out 1.4-7.6 times its weight)";
    if (two_way_ && vf.model == coupling::VoidFractionModelKind::centroid) {
        // Each bead's whole volume jumps from cell to cell as its centre crosses a face. Measured
        // (tests/stability): on cells of about one diameter a fluidized bed's mean pressure drop
        // came out 0.63 and 3.8 times its weight on two builds, silently; on two diameters
        // (5 cells a section) 0.87 and 7.6 times.
        constexpr Real fewest_diameters = 2;
        Real total_volume = 0;
        for (const Real volume : domain.mesh.cellVolumes())
            total_volume += volume;
        const Real cell_size =
            std::cbrt(total_volume / static_cast<Real>(domain.mesh.cellVolumes().size()));
        const Real diameters = cell_size / c.largestParticleDiameter();
        if (diameters < fewest_diameters)
            throw InputError(c.source_path +
                             ": coupling.void_fraction = 'centroid' in a two-way coupled run "
                             "needs cells of at least " +
                             std::to_string(fewest_diameters) +
                             " diameters of the largest particle; the mesh's mean cell (the "
                             "cube root of its volume) is " +
                             std::to_string(diameters) +
                             " diameters (on cells of about one diameter a fluidized bed's "
                             "pressure drop came out 0.6-3.8 times its weight); use "
                             "coupling.void_fraction: diffusion (the default), which holds on "
                             "cells smaller than the beads");
    }
    const int depth = std::max(domain.halo.depth(), coupling::requiredHaloDepth(domain.mesh, vf));
    {
        ScopedTimer timer("setup.halo");
        plan_ = parallel::HaloPlan::build(comm_, domain.graph, domain.partition, depth);
    }
    local_ = std::make_unique<fields::LocalMesh>(domain.mesh, domain.partition, plan_, comm_);
    cells_ = std::make_unique<coupling::CouplingCells>(domain.mesh, plan_);
    void_fraction_ = std::make_unique<coupling::VoidFraction>(*cells_, comm_, vf);
    logInfo() << "coupling: " << (two_way_ ? "two-way" : "one-way") << ", void fraction "
              << c.coupling.void_fraction << " (halo depth " << depth << "), drag "
              << c.coupling.drag << ", virtual mass "
              << (force_settings_.virtual_mass ? c.coupling.virtual_mass_form : "off");
    if (const coupling::DiffusionSmoother* smoother = void_fraction_->smoother();
        smoother != nullptr && smoother->isSeparable())
        logInfo() << "coupling: the diffusion filter as the exact separable heat kernel, "
                  << smoother->crossSectionModes() << " of " << domain.mesh.cellsPerLayer()
                  << " cross-section modes"
                  << (smoother->crossSectionSplit() ? ", split by the quarter-turn symmetry" : "");

    // ---- fluid, started from the superficial inflow through the bed
    // A settling stage or a ramp starts from still water.
    inlet_velocity_ = c.time.settle > 0 ? 0.0 : inletVelocityAt(c, 0.0);
    fluid::FluidSettings fluid_settings = fluidSettingsFor(c);
    fluid_settings.inlet_velocity = inlet_velocity_;
    fluid_ = std::make_unique<fluid::FluidSolver>(*local_, fluid_settings);
    logInfo() << "fluid: pressure solve " << fluid_->describePressureSolve();
    const auto local = idx(local_->numLocal());
    eps_.assign(local, 1.0);
    if (restart != nullptr) {
        restoreFluid(*restart);
        return;
    }
    fields::VectorField u0(local, Vec3::Zero());
    if (two_way_) {
        last_void_fraction_ = void_fraction_->compute(store_, eps_);
        logInfo() << "void fraction at t = 0: " << last_void_fraction_.format();
        fluid_->setInitialVoidFraction(eps_);
    }
    const Vec3 axis = -c.gravity.normalized();
    for (std::size_t i = 0; i < local; ++i)
        u0[i] = inlet_velocity_ / (two_way_ ? eps_[i] : 1.0) * axis;
    fluid_->setVelocity(u0);
    previous_velocity_ = fluid_->velocity();
    CouplingStepReport initial;
    couple(initial);
}

CoupledLoop::~CoupledLoop() = default;

io::CheckpointData CoupledLoop::checkpointData() const {
    dem_->storeHistory(); // the shear history lives in the pair list between rebuilds
    io::CheckpointData data;
    data.case_yaml = config::resolvedYaml(case_);
    markRunKind(data, RunKind::coupled);
    data.attributes["dem_time"] = dem_->time(); // since the insertion: the species' releases
    addParticleArrays(comm_, store_, data);
    addFluidArrays(comm_, domain_.mesh, *fluid_, data);
    // Du_f/Dt needs the velocity of the step before.
    const auto cells = static_cast<std::size_t>(domain_.mesh.numCells());
    std::vector<Vec3> previous(cells, Vec3::Zero());
    for (std::size_t c = 0; c < idx(local_->numOwned()); ++c)
        previous[idx(local_->cell_global[c])] = previous_velocity_[c];
    std::vector<double> before = flatten(previous, cells);
    comm_.sumInPlace(std::span<double>(before));
    data.reals["fluid_previous_velocity"] = std::move(before);
    return data;
}

void CoupledLoop::rebuildAsRestarted() {
    dem_->storeHistory();
    migrateToOwners();
    const Real range = dem_->interactionRange();
    *ghosts_ = parallel::GhostPlan::build(comm_, store_, *regions_, range);
    dem_->rebuildNeighbours();
    fluid_->resetPressureSolver();
}

void CoupledLoop::restoreParticles(const io::CheckpointData& data) {
    requireRunKind(data, RunKind::coupled, "the checkpoint");
    restoreParticleArrays(data, domain_, comm_, store_);
}

void CoupledLoop::restoreFluid(const io::CheckpointData& data) {
    const fluid::FluidSolver::State state = fluidStateFrom(data, domain_.mesh);
    fluid_->importState(state);
    inlet_velocity_ = state.inlet_velocity;
    const auto& before = data.real("fluid_previous_velocity", "checkpoint.h5");
    previous_velocity_.assign(idx(local_->numLocal()), Vec3::Zero());
    for (std::size_t c = 0; c < previous_velocity_.size(); ++c) {
        const auto g = idx(local_->cell_global[c]);
        previous_velocity_[c] = vec3At(before, g);
        eps_[c] = state.eps[g];
    }
}

void CoupledLoop::setInletVelocity(Real superficial_velocity) {
    if (superficial_velocity == inlet_velocity_)
        return;
    inlet_velocity_ = superficial_velocity;
    fluid_->setInletVelocity(superficial_velocity);
}

void CoupledLoop::restartClock() {
    fluid_->setClock(0.0, 0);
}

void CoupledLoop::freezeParticles(bool frozen) {
    frozen_ = frozen;
    if (!frozen)
        return;
    for (std::size_t i = 0; i < store_.numOwned(); ++i) {
        store_.velocity[i] = Vec3::Zero();
        store_.omega[i] = Vec3::Zero();
    }
    acceleration_.clear();
}

Real inletVelocityAt(const config::Case& c, Real time) {
    const Real ramp = c.coupling.inlet_ramp_time;
    if (ramp <= 0 || time >= ramp)
        return c.fluid.inlet_velocity;
    return c.fluid.inlet_velocity * std::max<Real>(0, time) / ramp;
}

void CoupledLoop::migrateToOwners(const parallel::Partition* partition,
                                  coupling::ParticlePieces* rows) {
    ScopedTimer timer("dem.migrate");
    if (rows == nullptr)
        located_.reset(); // rows of the order before
    store_.clearGhosts();
    std::vector<int> destination(store_.numOwned());
    for (std::size_t i = 0; i < store_.numOwned(); ++i) {
        destination[i] = domain_.ownerOf(store_.position[i], partition);
        if (destination[i] < 0) {
            const Vec3& x = store_.position[i];
            throw Fault("particle " + std::to_string(store_.id[i]) + " left the tube at (" +
                        std::to_string(x.x()) + ", " + std::to_string(x.y()) + ", " +
                        std::to_string(x.z()) + ") m");
        }
    }
    if (rows != nullptr)
        parallel::migrateRows(comm_, destination, rows->start, rows->piece);
    parallel::migrate(comm_, store_, destination);
}

void CoupledLoop::updateDemPartition() {
    const mesh::Mesh& mesh = domain_.mesh;
    // Per layer, the particles whose centres lie in it; an empty layer costs a thousandth of a
    // particle, so that cuts through empty stretches still split the cells evenly.
    std::vector<double> cost = particlesPerLayer(comm_, mesh, store_);
    for (double& c : cost)
        c += 1e-3;
    const int cells_per_layer = static_cast<int>(mesh.cellsPerLayer());
    parallel::Partition next =
        parallel::partitionSlabs(mesh.numLayers(), cells_per_layer, cost, comm_.size());
    if (dem_regions_ && next.owner == dem_partition_.owner)
        return;
    (dem_regions_ ? logDebug() : logInfo())
        << "dem: sub-steps on slabs of their own, cut by the particles per layer: layers "
        << describeCuts(next, cells_per_layer) << " (parallel.dem_partition: particles)";
    dem_partition_ = std::move(next);
    dem_regions_ = std::make_unique<parallel::GhostRegions>(
        comm_, dem_partition_, domain_.cell_boxes, dem_->interactionRange());
}

void CoupledLoop::demSubSteps() {
    if (frozen_)
        return;
    std::unordered_map<GlobalId, Vec3> start_velocity;
    start_velocity.reserve(store_.numOwned());
    for (std::size_t i = 0; i < store_.numOwned(); ++i)
        start_velocity.emplace(store_.id[i], store_.velocity[i]);
    const Real range = dem_->interactionRange();
    const parallel::Partition* dem_owners = separate_dem_ ? &dem_partition_ : nullptr;
    const parallel::GhostRegions* dem_regions = regions_.get();
    if (separate_dem_) {
        // Off the fluid's slabs onto the DEM's own for the sub-steps (a bed inside one fluid
        // slab would leave the other ranks idle), and back for the coupling below.
        updateDemPartition();
        dem_regions = dem_regions_.get();
        dem_->storeHistory();
        migrateToOwners(dem_owners);
        ScopedTimer timer("dem.ghosts");
        *ghosts_ = parallel::GhostPlan::build(comm_, store_, *dem_regions, range);
        dem_->rebuildNeighbours();
    }
    dem::RebuildSchedule schedule;
    for (int sub = 0; sub < sub_steps_; ++sub) {
        {
            ScopedTimer timer("dem.step");
            dem_->beginStep();
        }
        if (demRebuildDue(schedule, *dem_, comm_)) {
            dem_->storeHistory();
            migrateToOwners(dem_owners);
            ScopedTimer timer("dem.ghosts");
            *ghosts_ = parallel::GhostPlan::build(comm_, store_, *dem_regions, range);
            dem_->rebuildNeighbours();
        } else {
            refreshGhostsWithOwnedForces(*ghosts_, *dem_, store_);
        }
        ScopedTimer timer("dem.step");
        dem_->finishStep();
    }
    if (separate_dem_) {
        // The contact network of the last sub-step for the output, the shear history into the
        // store, and every particle back on the fluid's slabs with lists as after a rebuild.
        dem_->keepContacts();
        dem_->storeHistory();
        // The void fraction's point location here, where the particles are spread evenly over
        // the ranks: in the fluid's slabs one rank holds the bed and the others would wait.
        {
            ScopedTimer locate_timer("coupling.void_fraction");
            located_ = void_fraction_->locate(store_);
        }
        migrateToOwners(nullptr, &*located_);
        ScopedTimer timer("dem.ghosts");
        *ghosts_ = parallel::GhostPlan::build(comm_, store_, *regions_, range);
        dem_->rebuildNeighbours();
    }
    // A particle that changed rank during the step has no start velocity here: its fluid share
    // of the added mass uses zero acceleration for one step.
    acceleration_.clear();
    for (std::size_t i = 0; i < store_.numOwned(); ++i) {
        auto found = start_velocity.find(store_.id[i]);
        if (found != start_velocity.end())
            acceleration_.emplace(store_.id[i], (store_.velocity[i] - found->second) / fluid_dt_);
    }
}

void CoupledLoop::sampleFluid(std::vector<coupling::FluidAtParticle>& at) {
    const std::size_t n = store_.numOwned();
    const auto local = idx(local_->numLocal()), owned = idx(local_->numOwned());
    const fields::VectorField& u = fluid_->velocity();
    std::vector<Real> eps_p(n, 1.0);
    if (two_way_)
        void_fraction_->sampleUnfiltered(eps_, eps_p);
    std::vector<Vec3> gradient;
    fields::VectorField material, stress;
    // Only the cells the filter reads (the bed's layers and the band around them, when it says
    // so): the derivatives and the copy into its input cost nothing in the empty tube above.
    const std::vector<char>* mask =
        void_fraction_->sampleInputMask(sample_mask_) ? &sample_mask_ : nullptr;
    {
        ScopedTimer timer("coupling.fluid_derivatives"); // per cell: the load balance's model
        if (force_settings_.pressure_gradient)
            gaussGradient(*local_, fluid_->modifiedPressure(), true, mask, gradient);
        else
            gradient.assign(local, Vec3::Zero());
        fluidDerivatives(*local_, u, previous_velocity_, fluid_dt_, case_.fluid.viscosity,
                         case_.fluid.slip_wall, force_settings_.virtual_mass,
                         force_settings_.viscous, mask, material, stress);
    }
    // u and those of ∇p_rgh, ∇·τ and Du_f/Dt that the forces use, interleaved: one pass of the
    // filter samples them all, and a scene without a force pays neither its derivative nor its
    // sampling.
    std::vector<const fields::VectorField*> fields{&u};
    std::vector<Vec3 coupling::FluidAtParticle::*> targets{&coupling::FluidAtParticle::velocity};
    if (force_settings_.pressure_gradient) {
        fields.push_back(&gradient);
        targets.push_back(&coupling::FluidAtParticle::pressure_gradient);
    }
    if (force_settings_.viscous) {
        fields.push_back(&stress);
        targets.push_back(&coupling::FluidAtParticle::stress_divergence);
    }
    if (force_settings_.virtual_mass) {
        fields.push_back(&material);
        targets.push_back(&coupling::FluidAtParticle::material_acceleration);
    }
    const std::size_t components = 3 * fields.size();
    // Kept between steps: with a mask the filter reads the marked cells only, so the others need
    // no clearing.
    std::vector<Real>& cells = sample_input_;
    if (mask == nullptr)
        cells.assign(local * components, 0.0);
    else
        cells.resize(local * components);
    std::vector<Real> sampled(n * components);
    for (std::size_t c = 0; c < owned; ++c) {
        if (skipCell(mask, c))
            continue;
        Real* row = cells.data() + c * components;
        for (std::size_t f = 0; f < fields.size(); ++f)
            for (int k = 0; k < 3; ++k)
                row[3 * f + static_cast<std::size_t>(k)] = (*fields[f])[c][k];
    }
    void_fraction_->sampleInterleaved(cells, sampled, static_cast<int>(components), true);
    at.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Real* row = sampled.data() + i * components;
        at[i] = coupling::FluidAtParticle{};
        at[i].eps = eps_p[i];
        for (std::size_t f = 0; f < fields.size(); ++f)
            at[i].*targets[f] = Vec3(row[3 * f], row[3 * f + 1], row[3 * f + 2]);
        at[i].density = case_.fluid.density;
        at[i].viscosity = case_.fluid.viscosity;
    }
}

void CoupledLoop::couple(CouplingStepReport& report) {
    const std::size_t n = store_.numOwned();
    {
        ScopedTimer timer("coupling.void_fraction");
        const coupling::VoidFractionReport vf =
            void_fraction_->compute(store_, eps_, located_ ? &*located_ : nullptr);
        located_.reset();
        if (two_way_) {
            last_void_fraction_ = vf;
            report.void_fraction = vf;
            checkVirtualMassFeedback(vf);
            if (vf.cells_below_floor > 0 &&
                void_fraction_->settings().model == coupling::VoidFractionModelKind::centroid)
                throw Fault("the centroid void fraction fell below its floor " +
                            std::to_string(void_fraction_->settings().floor) + " in " +
                            std::to_string(vf.cells_below_floor) + " cells (min " +
                            std::to_string(vf.min_eps) + "): " + vf.format());
            std::copy(eps_.begin(), eps_.begin() + local_->numOwned(),
                      fluid_->voidFraction().begin());
            if (flux_rate_) {
                voidFractionRateFromFlux(*local_, *void_fraction_, store_,
                                         fluid_->voidFractionRate());
                fluid_->useVoidFractionRate(true);
            }
        }
    }
    ScopedTimer timer("coupling.forces");
    std::vector<coupling::FluidAtParticle>& at = sampled_;
    sampleFluid(at);
    sampled_ids_.assign(store_.id.begin(), store_.id.begin() + static_cast<std::ptrdiff_t>(n));
    states_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        states_[i].diameter = 2 * store_.radius[i];
        states_[i].velocity = store_.velocity[i];
        auto found = acceleration_.find(store_.id[i]);
        states_[i].acceleration = found == acceleration_.end() ? Vec3::Zero() : found->second;
    }
    forces_.resize(n);
    coupling::fluidForces(force_settings_, at, states_, forces_);
    checkExplicitStability();
    for (std::size_t i = 0; i < n; ++i) {
        store_.external_force[i] = forces_[i].held();
        // Semi-implicit: the integrator takes −β v_p itself, so β v_p0 comes back out of the drag.
        store_.drag_coefficient[i] = semi_implicit_drag_ ? forces_[i].drag_coefficient : 0.0;
        if (semi_implicit_drag_)
            store_.external_force[i] += forces_[i].drag_coefficient * states_[i].velocity;
        // Explicit added mass (the paper form's depends on ε): with the last step's dv/dt.
        if (!implicit_added_mass_)
            store_.external_force[i] -= forces_[i].added_mass * states_[i].acceleration;
    }
    if (two_way_) {
        coupling::depositMomentumExchange(*void_fraction_, *cells_, forces_, states_, sources_);
        const auto owned = static_cast<std::ptrdiff_t>(local_->numOwned());
        std::copy(sources_.drag_coefficient.begin(), sources_.drag_coefficient.begin() + owned,
                  fluid_->dragCoefficient().begin());
        std::copy(sources_.particle_velocity.begin(), sources_.particle_velocity.begin() + owned,
                  fluid_->particleVelocity().begin());
        std::copy(sources_.explicit_force.begin(), sources_.explicit_force.begin() + owned,
                  fluid_->explicitForce().begin());
        last_balance_ = coupling::momentumBalance(comm_, *cells_, forces_, states_, sources_,
                                                  fluid_->velocity());
        report.balance = last_balance_;
    }
}

std::optional<std::size_t> CoupledLoop::sampledIndex(GlobalId id) const {
    const auto found = std::find(sampled_ids_.begin(), sampled_ids_.end(), id);
    const auto k = static_cast<std::size_t>(found - sampled_ids_.begin());
    if (found == sampled_ids_.end() || k >= sampled_.size() || k >= forces_.size() ||
        k >= states_.size())
        return std::nullopt;
    return k;
}

std::string CoupledLoop::describeFluidAt(GlobalId id) const {
    const std::optional<std::size_t> index = sampledIndex(id);
    if (!index && separate_dem_)
        return "fluid at particle " + std::to_string(id) +
               ": sampled on the rank of its fluid cell, not this one (parallel.dem_partition: "
               "particles runs the DEM on slabs of its own; with fluid this line names it)";
    if (!index)
        return {};
    const std::size_t k = *index;
    const coupling::FluidAtParticle& at = sampled_[k];
    const coupling::ParticleFluidForce& f = forces_[k];
    const auto vec = [](const Vec3& v) {
        std::ostringstream out;
        out.precision(4);
        out << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
        return out.str();
    };
    std::ostringstream out;
    out.precision(4);
    out << "fluid at particle " << id << " over this step (sampled at its start, t = " << time()
        << " s): eps " << at.eps << ", u_f " << vec(at.velocity) << " m/s, grad p "
        << vec(at.pressure_gradient) << " Pa/m, Du_f/Dt " << vec(at.material_acceleration)
        << " m/s², v_p then " << vec(states_[k].velocity) << " m/s; forces: drag " << vec(f.drag)
        << " N (beta " << f.drag_coefficient << " kg/s), pressure gradient "
        << vec(f.pressure_gradient) << " N, viscous " << vec(f.viscous) << " N, buoyancy "
        << vec(f.buoyancy) << " N, virtual mass " << vec(f.virtual_mass_explicit)
        << " N (added mass " << f.added_mass << " kg)";
    return out.str();
}

std::string CoupledLoop::explicitDragAdvice(const std::vector<GlobalId>& ids) const {
    // In a fluidized bed the liquid carries about a bead's buoyant weight; ten times it means
    // the liquid threw the bead, as the held drag and pressure gradient did in case II's first
    // second at a fluid step of 2e-3 s (cases/presets/README.md).
    constexpr Real thrown = 10.0;
    if (semi_implicit_drag_ || frozen_)
        return {};
    const Real g = force_settings_.gravity.norm();
    Real largest = 0;
    for (GlobalId id : ids) {
        const std::optional<std::size_t> k = sampledIndex(id);
        if (!k)
            continue;
        for (std::size_t i = 0; i < store_.numOwned(); ++i)
            if (store_.id[i] == id && store_.mass[i] > 0 && g > 0)
                largest = std::max(largest, forces_[*k].held().norm() / (store_.mass[i] * g));
    }
    if (!(largest > thrown))
        return {};
    std::ostringstream out;
    out.precision(3);
    out << "the fluid pushed these beads with up to " << largest
        << " times their weight, held over the fluid step of " << fluid_dt_
        << " s with the drag explicit (coupling.drag_treatment: explicit): the bed and the "
           "liquid can swing into each other; coupling.drag_treatment: semi_implicit or a "
           "shorter time.fluid_dt damps it";
    return out.str();
}

void CoupledLoop::checkVirtualMassFeedback(const coupling::VoidFractionReport& report) {
    // Where the particles' added mass C ρ_f (1 − ε) V exceeds the cell's own fluid mass ε ρ_f V,
    // the virtual mass couples the accelerations of the two phases with a gain C (1 − ε)/ε > 1,
    // and its explicit, lagged treatment can oscillate. Measured on the preview case I bed
    // settling with big_particle: clipped at ε = 0.1, 0.15 and 0.25 (gain 4.5, 2.8, 1.5) the
    // beds oscillated until two beads overlapped by a tenth of their radius; at 0.35 (0.93),
    // with C = 0.1 at 0.1 (0.9) and without virtual mass they settled. Taking the fluid's share
    // implicitly did not cure it, so the loop runs through the particles' force too. A lone
    // dense cell is held by its neighbours (bandwidth 0.5 d ran at ε = 0.21, gain 1.8): a
    // warning with the figures, not a stop.
    if (virtual_mass_feedback_warned_ || !force_settings_.virtual_mass)
        return;
    const auto& settings = void_fraction_->settings();
    const Real eps = settings.model == coupling::VoidFractionModelKind::big_particle
                         ? std::max(report.min_eps, settings.big_particle.alpha_min)
                         : report.min_eps; // as the fluid sees it (only big_particle clips)
    if (!(eps > 0 && eps < 1))
        return;
    const Real coefficient =
        force_settings_.virtual_mass_coefficient *
        (force_settings_.virtual_mass_form == coupling::VirtualMassForm::paper ? 1 - eps : 1.0);
    const Real gain = coefficient * (1 - eps) / eps;
    if (gain <= 1)
        return;
    virtual_mass_feedback_warned_ = true;
    logWarning() << "virtual mass: cell " << report.min_eps_cell << " has eps = " << eps
                 << ", where the particles' added mass is " << gain
                 << " times the cell's fluid mass (criterion C_vm (1 - eps)/eps > 1): the "
                    "virtual mass, lagged by a step, can grow into an oscillation where many "
                    "cells are so dense ("
                 << (settings.model == coupling::VoidFractionModelKind::big_particle
                         ? "raise coupling.big_particle_alpha_min above C_vm/(1 + C_vm), use "
                           "coupling.void_fraction: diffusion, or "
                         : "widen coupling.bandwidth, or ")
                 << "lower coupling.virtual_mass_coefficient)";
}

void CoupledLoop::checkExplicitStability() const {
    // Linearised, a held force makes each fluid step an explicit Euler step of the particle's
    // response: the drag's amplification is |1 − β' Δt_f/m| with β' = dF/d(slip) the tangent
    // coefficient, which lies between β and 2β for drag laws between linear and quadratic in the
    // slip; β Δt_f/m < 1 keeps it stable for all of them (at 1.9, ρ_p/ρ_f = 1.1, the speed still
    // flipped between 0.05 and 1.9 times the terminal value after 40 steps: tests/stability). A
    // lagged added mass feeds −m_a/m of the last acceleration back (unstable past 1). Either
    // stops the run here, before the oscillation grows, naming the particle.
    const std::size_t n = store_.numOwned();
    std::string failure;
    for (std::size_t i = 0; i < n && failure.empty(); ++i) {
        // The integrator's mass: with an implicit added mass, m + m_a.
        const Real mass = store_.mass[i] + (implicit_added_mass_ ? forces_[i].added_mass : 0.0);
        const Real drag_ratio = forces_[i].drag_coefficient * fluid_dt_ / mass;
        const Real mass_ratio = forces_[i].added_mass / store_.mass[i];
        const bool drag_unstable = !semi_implicit_drag_ && drag_ratio >= 1;
        const bool mass_unstable =
            !implicit_added_mass_ && force_settings_.virtual_mass && mass_ratio >= 1;
        if (!drag_unstable && !mass_unstable)
            continue; // the message is built only for a failure
        std::ostringstream why;
        why.precision(4);
        if (drag_unstable) {
            why << "explicit drag unstable at particle " << store_.id[i] << " (species "
                << store_.species[i] << ", at " << store_.position[i].transpose()
                << " m): beta dt_f / m = " << drag_ratio
                << " >= 1 (response time m/beta = " << mass / forces_[i].drag_coefficient
                << " s, fluid step " << fluid_dt_
                << " s); use coupling.drag_treatment: semi_implicit or time.fluid_dt < "
                << mass / forces_[i].drag_coefficient << " s";
            failure = why.str();
        } else {
            why << "explicit virtual mass unstable at particle " << store_.id[i] << " (species "
                << store_.species[i] << "): added mass / particle mass = " << mass_ratio
                << " >= 1; use coupling.virtual_mass_treatment: implicit (form code)";
            failure = why.str();
        }
    }
    // Every rank stops together, with the message of the lowest rank that found a failure.
    const std::vector<int> failed = comm_.allgather(failure.empty() ? 0 : 1);
    const auto first = std::find(failed.begin(), failed.end(), 1);
    if (first != failed.end())
        throw Fault(comm_.broadcast(failure, static_cast<int>(first - failed.begin())));
}

CouplingStepReport CoupledLoop::step() {
    CouplingStepReport report;
    demSubSteps();
    couple(report);
    previous_velocity_ = fluid_->velocity();
    {
        ScopedTimer timer("fluid.step");
        report.fluid = fluid_->step();
    }
    report.step = fluid_->stepCount();
    report.time = fluid_->time();
    report.inlet_velocity = inlet_velocity_;
    double sums[5] = {static_cast<double>(store_.numOwned()), 0, 0, 0, 0};
    for (std::size_t i = 0; i < store_.numOwned(); ++i) {
        sums[1] += store_.velocity[i].x();
        sums[2] += store_.velocity[i].y();
        sums[3] += store_.velocity[i].z();
        sums[4] += store_.position[i].z();
    }
    comm_.sumInPlace(std::span<double>(sums, 5));
    report.particles = std::llround(sums[0]);
    if (report.particles > 0) {
        report.mean_particle_velocity = Vec3(sums[1], sums[2], sums[3]) / sums[0];
        report.mean_particle_height = sums[4] / sums[0];
    }
    return report;
}

namespace {

// One monitor.csv row: the fluid columns from a step's report, the particle ones (kinetic
// energy, overlap, bed heights) when there is a DEM. Collective.
io::MonitorRow monitorRow(const parallel::Communicator& comm, const CouplingStepReport& report,
                          const RunStart& run_start, const dem::DemSystem* dem,
                          const particles::ParticleStore* store) {
    io::MonitorRow row;
    row.time = report.time;
    row.wall_time = wallSeconds() - run_start.wall;
    row.cpu_time = comm.sum(cpuSeconds() - run_start.cpu);
    row.ksp_iterations = report.fluid.pressureIterations();
    row.mass_imbalance = report.fluid.mass_imbalance;
    row.pressure_drop = report.fluid.inlet_pressure; // p_rgh is 0 on the outlet
    if (dem != nullptr && store != nullptr) {
        row.kinetic_energy = comm.sum(dem->kineticEnergy());
        row.max_overlap = comm.max(dem->statistics().largest_overlap_ratio);
        const io::BedHeights heights = io::bedHeights(comm, *store);
        row.z_top = heights.z_top;
        row.z_int = heights.z_int;
    }
    return row;
}

// The run's files (docs/output.md): particles.h5, fields.h5 and monitor.csv,
// each at its own whole number of fluid steps. Every call is collective.
class CoupledOutput {
public:
    // resume_after_step ≥ 0: a restarted run, whose files keep their snapshots up to that step.
    CoupledOutput(const config::Case& c, const parallel::Communicator& comm,
                  const std::string& run_dir, const mesh::Mesh& mesh, std::int64_t total_steps,
                  bool with_particles, const RunStart& run_start,
                  std::int64_t resume_after_step = -1)
        : comm_(comm), run_start_(run_start),
          particles_due_(outputCadence(c.output.particles_interval, c.time.fluid_dt, total_steps)),
          fields_due_(outputCadence(c.output.fields_interval, c.time.fluid_dt, total_steps)),
          monitor_due_(outputCadence(c.output.monitor_interval, c.time.fluid_dt, total_steps)),
          contacts_(c.output.contacts_interval) {
        ScopedTimer timer("output.open");
        const std::filesystem::path folder(run_dir);
        const std::string yaml = config::resolvedYaml(c);
        const bool resume = resume_after_step >= 0;
        const std::string particles_path = (folder / "particles.h5").string();
        const std::string fields_path = (folder / "fields.h5").string();
        if (with_particles)
            particles_ = resume ? std::make_unique<io::ParticleWriter>(comm, particles_path, yaml,
                                                                       resume_after_step)
                                : std::make_unique<io::ParticleWriter>(comm, particles_path, yaml);
        fields_ = resume ? std::make_unique<io::FieldWriter>(comm, fields_path, yaml, mesh,
                                                             resume_after_step)
                         : std::make_unique<io::FieldWriter>(comm, fields_path, yaml, mesh);
        monitor_ = std::make_unique<io::MonitorWriter>(comm, (folder / "monitor.csv").string(),
                                                       resume ? io::MonitorWriter::Mode::append
                                                              : io::MonitorWriter::Mode::create);
    }

    // A restarted run: the next contact network falls due when the checkpoint says.
    void resumeAt(const io::CheckpointData& checkpoint) { contacts_.resumeFrom(checkpoint); }
    // What a checkpoint needs of the output: when the next contact network falls due.
    void addTo(io::CheckpointData& data) const { contacts_.addTo(data); }

    // Before a checkpoint (collective): every snapshot written so far committed to its file and
    // listed in its sidecar.
    void updateSidecars() {
        if (particles_) {
            particles_->commit();
            particles_->updateSidecar();
        }
        fields_->updateSidecar();
    }

    bool particlesDue(std::int64_t step) const { return particles_ && particles_due_.due(step); }
    bool fieldsDue(std::int64_t step) const { return fields_due_.due(step); }
    bool monitorDue(std::int64_t step) const { return monitor_due_.due(step); }

    // With the contact network when output.contacts_interval has passed since the last one.
    void writeParticles(std::int64_t step, Real time, const particles::ParticleStore& store,
                        const dem::DemSystem& dem) {
        ScopedTimer timer("output.particles");
        contacts_.write(*particles_, step, time, store, dem);
    }

    void writeFields(std::int64_t step, Real time, const fluid::FluidSolver& fluid) {
        ScopedTimer timer("output.fields");
        const fields::LocalMesh& local = fluid.mesh();
        const auto owned = idx(local.numOwned());
        const fields::ScalarField p = fluid.staticPressure();
        io::CellFields cells;
        cells.cells = std::span<const GlobalId>(local.cell_global.data(), owned);
        cells.eps = std::span<const Real>(fluid.voidFractionOld().data(), owned);
        cells.U = std::span<const Vec3>(fluid.velocity().data(), owned);
        cells.p = std::span<const Real>(p.data(), owned);
        fields_->write(step, time, cells);
    }

    // The fluid columns from the last step's report; the particle ones when there is a DEM.
    void writeMonitor(const CouplingStepReport& report, const dem::DemSystem* dem,
                      const particles::ParticleStore* store) {
        ScopedTimer timer("output.monitor");
        monitor_->write(monitorRow(comm_, report, run_start_, dem, store));
    }

private:
    const parallel::Communicator& comm_;
    RunStart run_start_;
    OutputCadence particles_due_, fields_due_, monitor_due_;
    ContactNetworkCadence contacts_;
    std::unique_ptr<io::ParticleWriter> particles_;
    std::unique_ptr<io::FieldWriter> fields_;
    std::unique_ptr<io::MonitorWriter> monitor_;
};

// Root-mean-square speed of all particles, m/s. Collective.
Real rmsSpeed(const parallel::Communicator& comm, const particles::ParticleStore& store) {
    double sums[2] = {static_cast<double>(store.numOwned()), 0.0};
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        sums[1] += store.velocity[i].squaredNorm();
    comm.sumInPlace(std::span<double>(sums, 2));
    return sums[0] > 0 ? std::sqrt(sums[1] / sums[0]) : 0.0;
}

// A checkpoint of the settling stage: the loop's state marked so that a restart settles on.
constexpr const char* settling_attribute = "settling";

bool isSettlingCheckpoint(const io::CheckpointData& data) {
    const auto found = data.attributes.find(settling_attribute);
    return found != data.attributes.end() && found->second != 0;
}

void writeSettlingCheckpoint(const parallel::Communicator& comm, CoupledLoop& loop,
                             const std::string& path, const char* why) {
    ScopedTimer timer("output.checkpoint");
    io::CheckpointData data = loop.checkpointData();
    data.attributes[settling_attribute] = 1;
    io::writeCheckpoint(comm, path, data);
    loop.rebuildAsRestarted(); // as the restart from it does
    logInfo() << "checkpoint at t = " << loop.time() << " s of the settling stage (" << why
              << "): " << path;
}

// A fault names the stage and the step's start on the stage's clock: the DEM reports its own
// clock, which counts from the insertion and so runs ahead of the flow stage's. A fault found
// by one rank (a DEM guard, a particle leaving the tube) leaves the others in a collective of
// the step, and unwinding would wait for them in the output files' collective close: with
// several ranks the finding rank reports and aborts here. The files keep what was committed:
// every field snapshot, and the particle snapshots up to at most 2 s of wall time before.
CouplingStepReport stepInStage(CoupledLoop& loop, const char* stage, std::string_view advice = {}) {
    try {
        return loop.step();
    } catch (const Fault& fault) {
        std::ostringstream out;
        out.precision(6);
        out << stage << ", fluid step from t = " << loop.time() << " s: " << fault.what();
        if (const auto* named = dynamic_cast<const ParticleFault*>(&fault)) {
            std::vector<GlobalId> ids = named->particles();
            std::sort(ids.begin(), ids.end());
            ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
            constexpr std::size_t most = 4; // the fluid of a handful says where it went wrong
            for (std::size_t k = 0; k < std::min(most, ids.size()); ++k)
                if (const std::string fluid = loop.describeFluidAt(ids[k]); !fluid.empty())
                    out << "\n  " << fluid;
            if (const std::string drag = loop.explicitDragAdvice(ids); !drag.empty())
                out << "\n  " << drag;
        }
        if (!advice.empty())
            out << "\n  " << advice;
        if (loop.comm().size() > 1) {
            log().error(out.str());
            loop.comm().abort(exit_fault);
        }
        throw Fault(out.str());
    }
}

// The settling stage: still water until the rms particle speed falls below
// time.rest_velocity (no earlier than 0.1 s after the insertion and after the last species'
// release, so that a free fall counts, not a bed held still) or
// time.settle has passed; its monitors in settling.csv, a checkpoint every
// output.checkpoint_interval. `resumed`: the loop comes from a settling checkpoint and goes on
// from its time. Returns false when a signal stopped it (after a checkpoint).
bool settle(const config::Case& c, std::unique_ptr<CoupledLoop>& loop_holder,
            LoadBalancer& balancer, const parallel::Communicator& comm,
            particles::ParticleStore& store, const std::string& run_dir, const RunStart& run_start,
            bool resumed) {
    constexpr Real free_fall_time = 0.1; // s
    const Real earliest_rest = c.latestReleaseTime() + free_fall_time;
    const auto max_steps =
        static_cast<std::int64_t>(std::ceil(c.time.settle / c.time.fluid_dt - 1e-9));
    const auto check_every =
        std::max<std::int64_t>(1, std::llround(c.output.monitor_interval / c.time.fluid_dt));
    const std::int64_t checkpoint_every =
        stepsBetweenCheckpoints(c.output.checkpoint_interval, c.time.fluid_dt);
    const std::filesystem::path folder(run_dir);
    const std::string checkpoint_path = (folder / "checkpoint.h5").string();
    const std::string monitor_path = (folder / "settling.csv").string();
    const std::int64_t first_step = resumed ? loop_holder->fluid().stepCount() + 1 : 1;
    if (resumed && comm.isRoot())
        truncateRowsAfter(monitor_path, 0, loop_holder->time());
    io::MonitorWriter monitor(comm, monitor_path,
                              resumed ? io::MonitorWriter::Mode::append
                                      : io::MonitorWriter::Mode::create);
    if (resumed)
        logInfo() << "settling stage continued at t = " << loop_holder->time() << " s";
    else
        logInfo() << "settling stage: still water for up to " << c.time.settle
                  << " s, until the rms particle speed is below " << c.time.rest_velocity << " m/s";
    ProgressReporter progress(loop_holder->time(), c.time.settle);
    for (std::int64_t step = first_step; step <= max_steps; ++step) {
        // Between steps, after the last one's output (a rebuilt loop has no contact forces yet).
        if (step > first_step)
            balancer.afterStep(loop_holder, store);
        const CouplingStepReport report = stepInStage(*loop_holder, "settling stage");
        const CoupledLoop& loop = *loop_holder;
        if (checkpoint_every > 0 && step % checkpoint_every == 0 && step != max_steps)
            writeSettlingCheckpoint(comm, *loop_holder, checkpoint_path,
                                    "every output.checkpoint_interval");
        if (step % check_every != 0 && step != max_steps)
            continue;
        const Real speed = rmsSpeed(comm, store);
        const io::MonitorRow row = monitorRow(comm, report, run_start, &loop.dem(), &store);
        monitor.write(row);
        const io::BedHeights heights{row.z_top, row.z_int};
        const std::string line = progress.update(report.time, static_cast<long>(step), false);
        if (!line.empty())
            logInfo() << "settling: " << line << ", rms particle speed " << speed << " m/s, z_top "
                      << heights.z_top << " m, z_int " << heights.z_int << " m";
        if (report.time >= earliest_rest && speed < c.time.rest_velocity) {
            logInfo() << "settling stage: at rest after " << report.time
                      << " s (rms particle speed " << speed << " m/s); z_top " << heights.z_top
                      << " m, z_int " << heights.z_int << " m";
            return true;
        }
        // After the row (the restart's rows follow it without a gap) and the rest check (a bed
        // at rest goes on to the flow stage, whose first step stops on the same request); at the
        // stage's last step the flow stage stops too, so the restart never starts beyond it.
        if (step != max_steps && stopRequested(comm)) {
            writeSettlingCheckpoint(comm, *loop_holder, checkpoint_path,
                                    "stop requested by a signal");
            logInfo() << "stopped at t = " << report.time
                      << " s of the settling stage on request; continue with: tubebed run CASE "
                         "--restart "
                      << run_dir;
            return false;
        }
    }
    logWarning() << "settling stage: not at rest after time.settle = " << c.time.settle
                 << " s (rms particle speed " << rmsSpeed(comm, store)
                 << " m/s); the flow starts anyway";
    return true;
}

} // namespace

bool runCoupled(const config::Case& c, const Domain& domain, const parallel::Communicator& comm,
                particles::ParticleStore& store, const std::string& run_dir,
                const std::string& restart_dir, const std::string& from_dir) {
    const RunStart run_start;
    const std::filesystem::path folder(run_dir);
    const std::string checkpoint_path = (folder / "checkpoint.h5").string();
    std::optional<io::CheckpointData> start;
    if (!restart_dir.empty()) {
        start = io::readCheckpoint((std::filesystem::path(restart_dir) / "checkpoint.h5").string());
        logInfo() << "restart from " << restart_dir
                  << "/checkpoint.h5 at t = " << start->attribute("time", checkpoint_path) << " s";
    } else if (!from_dir.empty()) {
        start = io::readCheckpoint((std::filesystem::path(from_dir) / "settled.h5").string());
        logInfo() << "flow stage from the settled bed of " << from_dir << "/settled.h5";
    }
    // A restart continues the run's files (from the settling stage: settling.csv, and the flow
    // stage's files are new); --from starts new ones from the settled bed.
    const bool resume_settling = start && from_dir.empty() && isSettlingCheckpoint(*start);
    const bool restart = start.has_value() && from_dir.empty() && !resume_settling;
    LoadBalancer balancer(c, comm, domain);
    auto loop_holder =
        std::make_unique<CoupledLoop>(c, domain, comm, store, start ? &*start : nullptr);
    std::error_code not_comparable; // equivalent() of a folder that went away: not this one
    const bool from_here =
        !from_dir.empty() && std::filesystem::equivalent(from_dir, run_dir, not_comparable);
    beginRunFolder(c, comm, run_dir,
                   restart || resume_settling ? RunStartKind::continued
                   : from_here                ? RunStartKind::fresh_from_here
                                              : RunStartKind::fresh);
    const bool settled_here = (!start && c.time.settle > 0) || resume_settling;
    const StopSignals stop_signals;
    if (settled_here) {
        if (!settle(c, loop_holder, balancer, comm, store, run_dir, run_start, resume_settling))
            return false;
        loop_holder->restartClock();
    }
    // The loop of the moment: a rebalance replaces it.
    const auto loop = [&loop_holder]() -> CoupledLoop& { return *loop_holder; };
    const auto total_steps =
        static_cast<std::int64_t>(std::ceil(c.time.end / loop().fluidTimeStep() - 1e-9));
    const std::int64_t first_step = restart ? loop().fluid().stepCount() + 1 : 1;
    if (restart && comm.isRoot())
        for (const auto& [name, column] :
             {std::pair{"monitor.csv", 0}, std::pair{"coupling.csv", 1}})
            truncateRowsAfter((folder / name).string(), column, loop().time());
    MonitorFile steps_file(comm, run_dir, restart);
    CoupledOutput output(c, comm, run_dir, domain.mesh, total_steps, true, run_start,
                         restart ? first_step - 1 : -1);
    if (restart)
        output.resumeAt(*start);
    else {
        // The bed before the inflow acts, at t = 0.
        output.writeParticles(0, 0.0, store, loop().dem());
        output.writeFields(0, 0.0, loop().fluid());
    }
    const std::int64_t checkpoint_every =
        stepsBetweenCheckpoints(c.output.checkpoint_interval, loop().fluidTimeStep());
    if (settled_here) {
        // The settled bed for runs started --from this one (after the t = 0 snapshot, whose
        // contact network needs the pair list of the last force computation); as the flow
        // stage's first checkpoint too, so that a restart no longer settles.
        output.updateSidecars(); // the t = 0 snapshot committed before the checkpoint
        const io::CheckpointData settled = loop().checkpointData();
        io::writeCheckpoint(comm, (folder / "settled.h5").string(), settled);
        if (checkpoint_every > 0 || std::filesystem::exists(checkpoint_path))
            io::writeCheckpoint(comm, checkpoint_path, settled); // replaces a settling one
        loop().rebuildAsRestarted(); // as a run started --from this file does
    }
    const auto writeCheckpoint = [&](const char* why) {
        ScopedTimer timer("output.checkpoint");
        output.updateSidecars();
        io::CheckpointData data = loop().checkpointData();
        output.addTo(data);
        io::writeCheckpoint(comm, checkpoint_path, data);
        loop().rebuildAsRestarted();
        logInfo() << "checkpoint at t = " << loop().time() << " s (" << why
                  << "): " << checkpoint_path;
    };
    ProgressReporter progress(loop().time(), c.time.end);
    // The full inflow at once can lift a packed bed as a plug and press its beads together.
    constexpr Real sudden_inflow_window = 1.0; // s
    const std::string sudden_inflow_advice =
        c.coupling.inlet_ramp_time > 0
            ? ""
            : "the full inflow started less than 1 s before; coupling.inlet_ramp_time ramps it "
              "in, which lowers the first fluid forces on the bed";
    bool completed = true;
    for (std::int64_t step = first_step; step <= total_steps; ++step) {
        if (step > first_step)
            balancer.afterStep(loop_holder, store);
        loop().setInletVelocity(inletVelocityAt(c, loop().time() + loop().fluidTimeStep()));
        const CouplingStepReport report = stepInStage(loop(), "flow stage",
                                                      loop().time() < sudden_inflow_window
                                                          ? std::string_view(sudden_inflow_advice)
                                                          : std::string_view());
        steps_file.write(report);
        logDebug() << report.format();
        if (output.particlesDue(step))
            output.writeParticles(step, report.time, store, loop().dem());
        if (output.fieldsDue(step))
            output.writeFields(step, report.time, loop().fluid());
        if (output.monitorDue(step)) {
            output.writeMonitor(report, &loop().dem(), &store);
            const std::string line =
                progress.update(report.time, static_cast<long>(step), step == total_steps);
            if (!line.empty())
                logInfo() << line << ": pressure iterations " << report.fluid.pressureIterations()
                          << ", max Courant " << report.fluid.max_courant << ", momentum imbalance "
                          << report.balance.relative_imbalance << ", min eps "
                          << report.void_fraction.min_eps << ", inlet p_rgh "
                          << report.fluid.inlet_pressure << " Pa, mean particle height "
                          << report.mean_particle_height << " m";
        }
        if (stopRequested(comm)) {
            writeCheckpoint("stop requested by a signal");
            logInfo() << "stopped at t = " << loop().time()
                      << " s on request; continue with: tubebed run CASE --restart " << run_dir;
            completed = false;
            break;
        }
        if (checkpoint_every > 0 && step % checkpoint_every == 0 && step != total_steps)
            writeCheckpoint("every output.checkpoint_interval");
    }
    return completed;
}

bool runFluid(const config::Case& c, const Domain& domain, const parallel::Communicator& comm,
              const std::string& run_dir, const std::string& restart_dir) {
    const RunStart run_start;
    const std::filesystem::path folder(run_dir);
    const std::string checkpoint_path = (folder / "checkpoint.h5").string();
    const fields::LocalMesh local(domain.mesh, domain.partition, domain.halo, comm);
    fluid::FluidSettings settings = fluidSettingsFor(c);
    settings.inlet_velocity = inletVelocityAt(c, 0.0);
    fluid::FluidSolver solver(local, settings);
    const bool restart = !restart_dir.empty();
    if (restart) {
        const std::string path = (std::filesystem::path(restart_dir) / "checkpoint.h5").string();
        const io::CheckpointData start = io::readCheckpoint(path);
        requireRunKind(start, RunKind::fluid_only, path);
        solver.importState(fluidStateFrom(start, domain.mesh));
        logInfo() << "restart from " << path << " at t = " << solver.time() << " s";
    } else {
        const Vec3 axis = -c.gravity.normalized();
        solver.setVelocity(
            fields::VectorField(idx(local.numLocal()), settings.inlet_velocity * axis));
    }
    const auto total_steps =
        static_cast<std::int64_t>(std::ceil(c.time.end / c.time.fluid_dt - 1e-9));
    const std::int64_t first_step = restart ? solver.stepCount() + 1 : 1;
    beginRunFolder(c, comm, run_dir, restart ? RunStartKind::continued : RunStartKind::fresh);
    if (restart && comm.isRoot())
        for (const auto& [name, column] :
             {std::pair{"monitor.csv", 0}, std::pair{"coupling.csv", 1}})
            truncateRowsAfter((folder / name).string(), column, solver.time());
    MonitorFile steps_file(comm, run_dir, restart);
    CoupledOutput output(c, comm, run_dir, domain.mesh, total_steps, false, run_start,
                         restart ? first_step - 1 : -1);
    if (!restart)
        output.writeFields(0, 0.0, solver);
    const std::int64_t checkpoint_every =
        stepsBetweenCheckpoints(c.output.checkpoint_interval, c.time.fluid_dt);
    const auto writeCheckpoint = [&](const char* why) {
        ScopedTimer timer("output.checkpoint");
        output.updateSidecars();
        io::CheckpointData data;
        data.case_yaml = config::resolvedYaml(c);
        markRunKind(data, RunKind::fluid_only);
        addFluidArrays(comm, domain.mesh, solver, data);
        io::writeCheckpoint(comm, checkpoint_path, data);
        solver.resetPressureSolver(); // as the restart from it starts
        logInfo() << "checkpoint at t = " << solver.time() << " s (" << why
                  << "): " << checkpoint_path;
    };
    const StopSignals stop_signals;
    ProgressReporter progress(solver.time(), c.time.end);
    for (std::int64_t step = first_step; step <= total_steps; ++step) {
        solver.setInletVelocity(inletVelocityAt(c, solver.time() + c.time.fluid_dt));
        CouplingStepReport report;
        {
            ScopedTimer timer("fluid.step");
            report.fluid = solver.step();
        }
        report.step = solver.stepCount();
        report.time = solver.time();
        report.inlet_velocity = solver.settings().inlet_velocity;
        steps_file.write(report);
        logDebug() << report.fluid.format();
        if (output.fieldsDue(step))
            output.writeFields(step, report.time, solver);
        if (output.monitorDue(step)) {
            output.writeMonitor(report, nullptr, nullptr);
            const std::string line =
                progress.update(report.time, static_cast<long>(step), step == total_steps);
            if (!line.empty())
                logInfo() << line << ": " << report.fluid.format();
        }
        if (stopRequested(comm)) {
            writeCheckpoint("stop requested by a signal");
            logInfo() << "stopped at t = " << solver.time()
                      << " s on request; continue with: tubebed run CASE --restart " << run_dir;
            return false;
        }
        if (checkpoint_every > 0 && step % checkpoint_every == 0 && step != total_steps)
            writeCheckpoint("every output.checkpoint_interval");
    }
    return true;
}

} // namespace tubebed::app
