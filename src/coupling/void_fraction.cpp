// Void fraction models and the particle ↔ cell weights (see void_fraction.hpp).

#include "coupling/void_fraction.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

namespace tubebed::coupling {

namespace {

enum class Where { inside, overhang, outside };
struct Located {
    GlobalId cell = -1;
    Where where = Where::inside;
};

// The cell a piece of particle volume at p goes to; never -1 (see the header on geometry).
Located locateForDeposit(const mesh::Mesh& mesh, const Vec3& p) {
    if (const GlobalId c = mesh.locate(p); c >= 0)
        return {c, Where::inside};
    if (const GlobalId c = mesh.locateNearest(p); c >= 0)
        return {c, Where::overhang};
    Vec3 q = p;
    const Real r = std::hypot(q.x(), q.y());
    const Real r_max = mesh.wallRadius() * (1 - 1e-9);
    if (r > r_max) {
        q.x() *= r_max / r;
        q.y() *= r_max / r;
    }
    const auto& layer_z = mesh.layerZ();
    const Real inset = 1e-9 * (layer_z.back() - layer_z.front());
    q.z() = std::clamp(q.z(), layer_z.front() + inset, layer_z.back() - inset);
    if (const GlobalId c = mesh.locateNearest(q); c >= 0)
        return {c, Where::outside};
    // Not a tube around the z axis (a box): the nearest cell centre of the layer.
    const auto layer = static_cast<GlobalId>(
        std::upper_bound(layer_z.begin(), layer_z.end(), q.z()) - layer_z.begin() - 1);
    GlobalId best = -1;
    Real best_distance = std::numeric_limits<Real>::max();
    for (GlobalId c = layer * mesh.cellsPerLayer(); c < (layer + 1) * mesh.cellsPerLayer(); ++c) {
        const Real d = (mesh.cellCentres()[static_cast<std::size_t>(c)] - q).squaredNorm();
        if (d < best_distance) {
            best_distance = d;
            best = c;
        }
    }
    TUBEBED_ASSERT(best >= 0);
    return {best, Where::outside};
}

Real sphereVolume(Real radius) {
    return 4.0 / 3.0 * constants::pi * radius * radius * radius;
}

// Rank-local geometric tallies of one compute(), m³.
struct Tallies {
    Real overhang = 0, outside = 0, truncated = 0;
};

// Adds `volume` to the particle's piece in located.cell (a new piece if it has none there yet:
// pieces of one cell are summed in the order they come) and to the tally of where it lies.
void addPiece(const Located& located, Real volume, std::vector<std::pair<GlobalId, Real>>& out,
              Tallies& tallies) {
    // Neighbouring points mostly share a cell: the last piece first, then the rest.
    const auto same = !out.empty() && out.back().first == located.cell
                          ? out.end() - 1
                          : std::find_if(out.begin(), out.end(), [&](const auto& piece) {
                                return piece.first == located.cell;
                            });
    if (same == out.end())
        out.emplace_back(located.cell, volume);
    else
        same->second += volume;
    if (located.where == Where::overhang)
        tallies.overhang += volume;
    else if (located.where == Where::outside)
        tallies.outside += volume;
}

} // namespace

int requiredHaloDepth(const mesh::Mesh& mesh, const VoidFractionSettings& settings) {
    // centroid reaches only the cell holding the centre; the others the sphere or its cloud.
    Real support =
        settings.model == VoidFractionModelKind::centroid ? 0.0 : settings.max_particle_radius;
    if (settings.model == VoidFractionModelKind::big_particle)
        support *= std::cbrt(std::max<Real>(settings.big_particle.porosity, 1));
    return haloDepthFor(mesh, support + settings.drift_margin);
}

Real VoidFractionReport::relativeDefect() const {
    if (particle_volume <= 0)
        return 0;
    return (deposited_volume + clipped_volume - particle_volume) / particle_volume;
}

std::string VoidFractionReport::format() const {
    std::ostringstream out;
    out.precision(6);
    out << "void fraction: particles " << particle_volume << " m3, deposited " << deposited_volume
        << " m3 (defect " << relativeDefect() << "), clipped " << clipped_volume
        << " m3, wall overhang " << wall_overhang_volume << " m3, outside tube "
        << outside_tube_volume << " m3, wall-truncated " << wall_truncated_volume << " m3, min eps "
        << min_eps << " in cell " << min_eps_cell << ", max eps " << max_eps << ", "
        << cells_below_floor << " cells below floor";
    return out.str();
}

VoidFraction::VoidFraction(const CouplingCells& cells, const parallel::Communicator& comm,
                           const VoidFractionSettings& settings)
    : cells_(&cells), comm_(comm), settings_(settings), model_(detail::makeModel(settings)) {
    if (settings.model == VoidFractionModelKind::diffusion) {
        DiffusionSmoothingSettings smoothing;
        smoothing.bandwidth = settings.diffusion.bandwidth_diameters * settings.reference_diameter;
        smoothing.scheme = settings.diffusion.scheme;
        smoothing.steps = settings.diffusion.steps;
        smoothing.tolerance = settings.diffusion.tolerance;
        smoother_ = std::make_unique<DiffusionSmoother>(cells, smoothing);
    }
    stamp_.assign(static_cast<std::size_t>(cells.mesh().numCells()), 0);
}

ParticlePieces VoidFraction::locate(const particles::ParticleStore& store) {
    const mesh::Mesh& mesh = cells_->mesh();
    const std::size_t n = store.numOwned();
    ParticlePieces result;
    result.start.reserve(n + 1);
    Tallies tallies;
    std::vector<std::pair<GlobalId, Real>> pieces; // (global cell, weight) of one particle
    std::vector<GlobalId> queue;
    std::vector<GlobalId> section_cells; // diffusion: per distinct (x, y) offset of a particle
    std::vector<int> layers;             // diffusion: per distinct z offset
    try {
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3& x = store.position[i];
            const Real radius = store.radius[i];
            const Real volume = sphereVolume(radius);
            pieces.clear();
            // One dispatch per particle on a variant held fixed for the run; the work per particle
            // (point location) dwarfs it.
            std::visit(
                [&](const auto& model) {
                    using M = std::decay_t<decltype(model)>;
                    if constexpr (std::is_same_v<M, detail::CentroidModel>) {
                        Tallies t;
                        addPiece(locateForDeposit(mesh, x), 1.0, pieces, t);
                        tallies.overhang += volume * t.overhang;
                        tallies.outside += volume * t.outside;
                    } else if constexpr (std::is_same_v<M, detail::DiffusionModel>) {
                        const Real share = 1.0 / static_cast<Real>(model.unit_points.size());
                        section_cells.clear();
                        for (const auto& [ux, uy] : model.section_offsets)
                            section_cells.push_back(
                                mesh.locateInSection(x.x() + radius * ux, x.y() + radius * uy));
                        layers.clear();
                        for (const Real uz : model.axial_offsets)
                            layers.push_back(mesh.layerContaining(x.z() + radius * uz));
                        Tallies t;
                        for (std::size_t k = 0; k < model.unit_points.size(); ++k) {
                            const GlobalId q =
                                section_cells[static_cast<std::size_t>(model.section_of[k])];
                            const int layer = layers[static_cast<std::size_t>(model.axial_of[k])];
                            // Inside the mesh, as locate() would find it; near the wall or the
                            // ends, the full search with its fallbacks.
                            const Located located =
                                q >= 0 && layer >= 0
                                    ? Located{layer * mesh.cellsPerLayer() + q, Where::inside}
                                    : locateForDeposit(mesh, x + radius * model.unit_points[k]);
                            // Pieces of one cell are summed in point order: they all weigh
                            // `share`, so the sum is the one sorting them gave.
                            addPiece(located, share, pieces, t);
                        }
                        tallies.overhang += volume * t.overhang;
                        tallies.outside += volume * t.outside;
                    } else {
                        const Real search = radius * std::cbrt(model.settings.porosity);
                        const Located start = locateForDeposit(mesh, x);
                        if (start.where == Where::outside)
                            tallies.outside += volume;
                        ++generation_;
                        queue.assign(1, start.cell);
                        stamp_[static_cast<std::size_t>(start.cell)] = generation_;
                        for (std::size_t q = 0; q < queue.size(); ++q) {
                            const auto c = static_cast<std::size_t>(queue[q]);
                            for (auto k = mesh.adjacencyOffsets()[c];
                                 k < mesh.adjacencyOffsets()[c + 1]; ++k) {
                                const auto nb = static_cast<std::size_t>(
                                    mesh.adjacency()[static_cast<std::size_t>(k)]);
                                if (stamp_[nb] == generation_ ||
                                    (mesh.cellCentres()[nb] - x).norm() > search)
                                    continue;
                                stamp_[nb] = generation_;
                                queue.push_back(static_cast<GlobalId>(nb));
                            }
                            if (static_cast<int>(queue.size()) >
                                model.settings.max_cells_per_particle)
                                throw Fault("big_particle: particle " +
                                            std::to_string(store.id[i]) +
                                            " covers more than max_cells_per_particle = " +
                                            std::to_string(model.settings.max_cells_per_particle) +
                                            " cells");
                        }
                        const Real share = 1.0 / static_cast<Real>(queue.size());
                        for (GlobalId c : queue)
                            pieces.emplace_back(c, share);
                        int outside_mesh = 0;
                        for (const Vec3& u : model.unit_points)
                            outside_mesh += mesh.locate(x + search * u) < 0 ? 1 : 0;
                        tallies.truncated +=
                            volume * outside_mesh / static_cast<Real>(model.unit_points.size());
                    }
                },
                model_);
            for (const auto& [cell, w] : pieces)
                result.piece.push_back({cell, w});
            result.start.push_back(static_cast<std::int32_t>(result.piece.size()));
        }
    } catch (const Fault& fault) {
        result.failure = fault.what();
    }
    result.wall_overhang_volume = tallies.overhang;
    result.outside_tube_volume = tallies.outside;
    result.wall_truncated_volume = tallies.truncated;
    return result;
}

void VoidFraction::computeWeights(const particles::ParticleStore& store,
                                  const ParticlePieces& located, VoidFractionReport& report) {
    const mesh::Mesh& mesh = cells_->mesh();
    const std::size_t n = store.numOwned();
    weights_.start.assign(1, 0);
    weights_.cell.clear();
    weights_.weight.clear();
    std::vector<std::pair<LocalIndex, Real>> local;
    // A particle this rank cannot deposit fails every rank at once: throwing here alone would
    // leave the others waiting in the reductions below.
    std::string failure = located.failure;
    if (failure.empty() && located.numParticles() != n)
        failure = "void fraction: " + std::to_string(located.numParticles()) +
                  " located particles for " + std::to_string(n) + " owned (internal error)";
    try {
        for (std::size_t i = 0; i < n && failure.empty(); ++i) {
            local.clear();
            for (std::int32_t k = located.start[i]; k < located.start[i + 1]; ++k) {
                const auto& [global, w] = located.piece[static_cast<std::size_t>(k)];
                const LocalIndex l = cells_->localOf(global);
                if (l < 0)
                    throw Fault("void fraction: particle " + std::to_string(store.id[i]) +
                                " reaches cell " + std::to_string(global) +
                                ", beyond this rank's halo (depth " +
                                std::to_string(cells_->halo().depth()) + ", needed " +
                                std::to_string(requiredHaloDepth(mesh, settings_)) + ")");
                local.emplace_back(l, w);
            }
            std::sort(local.begin(), local.end());
            for (std::size_t k = 0; k < local.size(); ++k) {
                if (k > 0 && local[k].first == local[k - 1].first)
                    weights_.weight.back() += local[k].second;
                else {
                    weights_.cell.push_back(local[k].first);
                    weights_.weight.push_back(local[k].second);
                }
            }
            weights_.start.push_back(static_cast<std::int32_t>(weights_.cell.size()));
        }
    } catch (const Fault& fault) {
        failure = fault.what();
    }
    if (comm_.max(failure.empty() ? 0 : 1) > 0)
        throw Fault(failure.empty() ? "void fraction: a particle could not be deposited on "
                                      "another rank (see its message)"
                                    : failure);
    if (smoother_ && smoother_->isSeparable()) {
        // The layers holding weights: the separable filter works on them (and its band) only.
        const auto per_layer = static_cast<std::size_t>(mesh.cellsPerLayer());
        int first = std::numeric_limits<int>::max(), last = -1;
        for (const LocalIndex l : weights_.cell) {
            const auto layer =
                static_cast<int>(static_cast<std::size_t>(cells_->globalOf(l)) / per_layer);
            first = std::min(first, layer);
            last = std::max(last, layer);
        }
        active_first_ = comm_.min(first);
        active_last_ = comm_.max(last);
        smoother_->setActiveLayers(active_first_, active_last_);
    }
    report.wall_overhang_volume = comm_.sum(located.wall_overhang_volume);
    report.outside_tube_volume = comm_.sum(located.outside_tube_volume);
    report.wall_truncated_volume = comm_.sum(located.wall_truncated_volume);
}

VoidFractionReport VoidFraction::compute(const particles::ParticleStore& store, std::span<Real> eps,
                                         const ParticlePieces* located) {
    const auto num_local = static_cast<std::size_t>(cells_->numLocal());
    const auto num_owned = static_cast<std::size_t>(cells_->numOwned());
    if (eps.size() != num_local)
        throw InternalError("void fraction: ε needs one entry per local cell");
    VoidFractionReport report;
    if (located != nullptr)
        computeWeights(store, *located, report);
    else
        computeWeights(store, locate(store), report);

    std::vector<Real> volume(store.numOwned());
    Real particle_volume = 0;
    for (std::size_t i = 0; i < volume.size(); ++i) {
        volume[i] = sphereVolume(store.radius[i]);
        particle_volume += volume[i];
    }
    std::vector<Real> solid(num_local, 0.0);
    deposit(volume, solid);

    const bool clip = settings_.model == VoidFractionModelKind::big_particle;
    const Real alpha_min = settings_.big_particle.alpha_min;
    Real deposited = 0, clipped = 0, min_eps = std::numeric_limits<Real>::max();
    Real max_eps = -std::numeric_limits<Real>::max();
    GlobalId min_cell = -1;
    std::vector<LocalIndex> violating;
    for (std::size_t c = 0; c < num_owned; ++c) {
        const Real v = cells_->volume(static_cast<LocalIndex>(c));
        const Real raw = 1 - solid[c] / v;
        if (raw < min_eps) {
            min_eps = raw;
            min_cell = cells_->globalOf(static_cast<LocalIndex>(c));
        }
        max_eps = std::max(max_eps, raw);
        if (raw < settings_.floor)
            violating.push_back(static_cast<LocalIndex>(c));
        eps[c] = raw;
        if (clip && raw < alpha_min) {
            clipped += solid[c] - (1 - alpha_min) * v;
            eps[c] = alpha_min;
        }
        deposited += clip && raw < alpha_min ? (1 - alpha_min) * v : solid[c];
    }
    cells_->halo().exchange(eps);

    report.particle_volume = comm_.sum(particle_volume);
    report.deposited_volume = comm_.sum(deposited);
    report.clipped_volume = comm_.sum(clipped);
    report.cells_below_floor = comm_.sum(static_cast<std::int64_t>(violating.size()));
    const std::vector<double> mins = comm_.allgather(num_owned > 0 ? min_eps : 2.0);
    const std::vector<std::int64_t> min_cells =
        comm_.allgather(static_cast<std::int64_t>(min_cell));
    const auto best = std::min_element(mins.begin(), mins.end()) - mins.begin();
    report.min_eps = mins[static_cast<std::size_t>(best)];
    report.min_eps_cell = min_cells[static_cast<std::size_t>(best)];
    report.max_eps = comm_.max(num_owned > 0 ? max_eps : -1.0);

    // Name the particles in each violating cell: owned ones by their weights, ghosts by centre.
    for (LocalIndex c : violating) {
        FloorViolation violation;
        violation.cell = cells_->globalOf(c);
        violation.eps = 1 - solid[static_cast<std::size_t>(c)] / cells_->volume(c);
        for (std::size_t i = 0; i < weights_.numParticles(); ++i) {
            const auto cells = weights_.cellsOf(i);
            if (std::find(cells.begin(), cells.end(), c) != cells.end())
                violation.particles.push_back(store.id[i]);
        }
        for (std::size_t i = store.numOwned(); i < store.size(); ++i)
            if (cells_->mesh().locateNearest(store.position[i]) == violation.cell)
                violation.particles.push_back(store.id[i]);
        report.below_floor.push_back(std::move(violation));
    }
    return report;
}

void VoidFraction::depositRaw(std::span<const Real> per_particle, std::span<Real> cells,
                              int components) const {
    const auto k = static_cast<std::size_t>(components);
    if (per_particle.size() != weights_.numParticles() * k ||
        cells.size() != static_cast<std::size_t>(cells_->numLocal()) * k)
        throw InternalError("void fraction deposit: sizes do not match the last compute()");
    std::fill(cells.begin(), cells.end(), 0.0);
    for (std::size_t i = 0; i < weights_.numParticles(); ++i) {
        const auto cell = weights_.cellsOf(i);
        const auto weight = weights_.weightsOf(i);
        for (std::size_t m = 0; m < cell.size(); ++m)
            for (std::size_t j = 0; j < k; ++j)
                cells[static_cast<std::size_t>(cell[m]) * k + j] +=
                    weight[m] * per_particle[i * k + j];
    }
    cells_->halo().sumToOwners(cells, components);
}

void VoidFraction::depositInterleaved(std::span<const Real> per_particle, std::span<Real> cells,
                                      int components) const {
    depositRaw(per_particle, cells, components);
    if (smoother_)
        smoother_->smoothDeposit(cells, components);
    else
        cells_->halo().exchange(cells, components);
}

void VoidFraction::smoothNearDeposit(std::span<Real> cell_values) {
    if (cell_values.size() != static_cast<std::size_t>(cells_->numLocal()))
        throw InternalError("void fraction smoothing: the field is not one value per local cell");
    if (!smoother_) {
        cells_->halo().exchange(cell_values, 1);
        return;
    }
    if (smoother_->isSeparable())
        smoother_->setActiveLayers(active_first_ - 1, active_last_ + 1);
    smoother_->smoothDeposit(cell_values, 1);
    if (smoother_->isSeparable())
        smoother_->setActiveLayers(active_first_, active_last_);
}

bool VoidFraction::sampleInputMask(std::vector<char>& mask) const {
    return smoother_ && smoother_->sampleInputMask(mask);
}

void VoidFraction::sampleInterleaved(std::span<const Real> field, std::span<Real> per_particle,
                                     int components, bool filtered) const {
    const auto k = static_cast<std::size_t>(components);
    if (per_particle.size() != weights_.numParticles() * k ||
        field.size() != static_cast<std::size_t>(cells_->numLocal()) * k)
        throw InternalError("void fraction sample: sizes do not match the last compute()");
    if (filtered && smoother_ && smoother_->isSeparable()) {
        // The particles' cells lie in the active layers, which is all this writes.
        scratch_.resize(field.size());
        smoother_->sampleActiveLayers(field, scratch_, components);
    } else {
        scratch_.assign(field.begin(), field.end());
        if (filtered && smoother_)
            smoother_->smoothSample(scratch_, components);
        else
            cells_->halo().exchange(std::span<Real>(scratch_), components);
    }
    for (std::size_t i = 0; i < weights_.numParticles(); ++i) {
        const auto cell = weights_.cellsOf(i);
        const auto weight = weights_.weightsOf(i);
        for (std::size_t j = 0; j < k; ++j) {
            Real sum = 0;
            for (std::size_t m = 0; m < cell.size(); ++m)
                sum += weight[m] * scratch_[static_cast<std::size_t>(cell[m]) * k + j];
            per_particle[i * k + j] = sum;
        }
    }
}

namespace {
// Vec3 is three contiguous doubles (Eigen fixed-size, no padding), so a span of them is 3n reals.
static_assert(sizeof(Vec3) == 3 * sizeof(Real));
std::span<const Real> flat(std::span<const Vec3> v) {
    return v.empty() ? std::span<const Real>{}
                     : std::span<const Real>{v.data()->data(), 3 * v.size()};
}
std::span<Real> flat(std::span<Vec3> v) {
    return v.empty() ? std::span<Real>{} : std::span<Real>{v.data()->data(), 3 * v.size()};
}
} // namespace

void VoidFraction::deposit(std::span<const Real> per_particle, std::span<Real> cell_values) const {
    depositInterleaved(per_particle, cell_values, 1);
}
void VoidFraction::deposit(std::span<const Vec3> per_particle, std::span<Vec3> cell_values) const {
    depositInterleaved(flat(per_particle), flat(cell_values), 3);
}
void VoidFraction::depositUnfiltered(std::span<const Vec3> per_particle,
                                     std::span<Vec3> cell_values) const {
    depositRaw(flat(per_particle), flat(cell_values), 3);
    cells_->halo().exchange(flat(cell_values), 3);
}
void VoidFraction::sample(std::span<const Real> cell_field, std::span<Real> per_particle) const {
    sampleInterleaved(cell_field, per_particle, 1, true);
}
void VoidFraction::sample(std::span<const Vec3> cell_field, std::span<Vec3> per_particle) const {
    sampleInterleaved(flat(cell_field), flat(per_particle), 3, true);
}
void VoidFraction::sampleUnfiltered(std::span<const Real> cell_field,
                                    std::span<Real> per_particle) const {
    sampleInterleaved(cell_field, per_particle, 1, false);
}

} // namespace tubebed::coupling
