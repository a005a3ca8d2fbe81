// The DEM driver: pair list upkeep, the pair and wall loops, integration and run-time guards.
#include "dem/dem_system.hpp"

#include "core/error.hpp"
#include "dem/integration.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <type_traits>

namespace tubebed::dem {

namespace {

MaterialSettings mixed(const MaterialSettings& a, const MaterialSettings& b) {
    MaterialSettings m = a;
    m.restitution = 0.5 * (a.restitution + b.restitution);
    m.friction = 0.5 * (a.friction + b.friction);
    m.rolling_friction = 0.5 * (a.rolling_friction + b.rolling_friction);
    return m;
}

PairMaterial pairOf(const MaterialSettings& a, const MaterialSettings& b) {
    const MaterialSettings m = mixed(a, b);
    return combineMaterials(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus, b.poisson_ratio,
                            m.restitution, m.friction, m.rolling_friction);
}

std::string describe(const particles::ParticleStore& s, std::size_t i, Real gravity) {
    std::ostringstream out;
    out.precision(9);
    out << "particle " << s.id[i] << " (species " << s.species[i] << ") at (" << s.position[i].x()
        << ", " << s.position[i].y() << ", " << s.position[i].z() << ") m, velocity ("
        << s.velocity[i].x() << ", " << s.velocity[i].y() << ", " << s.velocity[i].z() << ") m/s";
    // The fluid's force on an owned particle (a ghost's stays with its owner): when it dwarfs
    // the weight, the coupling, not the contact step, drove the particle.
    if (i < s.numOwned() && i < s.external_force.size()) {
        const Vec3 fluid = s.external_force[i] - s.drag_coefficient[i] * s.velocity[i];
        if (fluid.squaredNorm() > 0) {
            out.precision(4);
            out << ", fluid force (" << fluid.x() << ", " << fluid.y() << ", " << fluid.z()
                << ") N";
            if (gravity > 0)
                out << " = " << fluid.norm() / (s.mass[i] * gravity) << " × its weight";
        }
    }
    return out.str();
}

} // namespace

DemSystem::DemSystem(const DemSettings& settings, const TubeWalls& walls,
                     particles::ParticleStore& store)
    : settings_(settings), walls_(walls), store_(store) {
    settings_.validate();
    if (!(walls_.radius > 0) || !(walls_.top > walls_.bottom))
        throw InputError("DEM walls: the tube needs a radius > 0 and top > bottom");
    time_step_report_ = checkTimeStep(settings_);
    contact_law_ = makeContactLaw(settings_.contact_model);
    rolling_law_ = makeRollingLaw(settings_.rolling_model);
    num_species_ = settings_.species.size();
    largest_radius_ = settings_.largestRadius();
    pair_table_.resize(num_species_ * num_species_);
    for (std::size_t a = 0; a < num_species_; ++a)
        for (std::size_t b = 0; b < num_species_; ++b)
            pair_table_[a * num_species_ + b] =
                pairOf(settings_.species[a].material, settings_.species[b].material);
    const std::optional<MaterialSettings>* wall_materials[] = {
        &settings_.walls.tube, &settings_.walls.bottom, &settings_.walls.top};
    for (const auto* wall : wall_materials)
        for (std::size_t a = 0; a < num_species_; ++a) {
            const auto& own = settings_.species[a].material;
            wall_table_.push_back(pairOf(own, wall->has_value() ? **wall : own));
        }
    for (const auto& s : settings_.species) {
        const Real buoyancy =
            settings_.buoyancy_reduced_gravity ? settings_.fluid_density / s.density : 0;
        species_gravity_.push_back(settings_.gravity * (1 - buoyancy));
        species_drag_.push_back(settings_.stand_in_drag ? s.drag_coefficient : 0);
        species_mass_factor_.push_back(1 + s.added_mass_coefficient * settings_.fluid_density /
                                               s.density);
    }
}

void DemSystem::addParticles(particles::ParticleStore& store, const DemSettings& settings,
                             const std::vector<particles::PlacedSphere>& spheres,
                             GlobalId first_id) {
    GlobalId id = first_id;
    for (const auto& s : spheres) {
        TUBEBED_ASSERT(s.species >= 1 && s.species <= static_cast<int>(settings.species.size()));
        const auto& sp = settings.species[static_cast<std::size_t>(s.species - 1)];
        particles::NewParticle p;
        p.id = id++;
        p.species = s.species;
        p.radius = sp.radius();
        p.mass = sp.mass();
        p.inertia = sp.inertia();
        p.position = s.centre;
        store.addOwned(p);
    }
}

void DemSystem::insertParticles(particles::ParticleStore& store, const DemSettings& settings,
                                const TubeWalls& walls, GlobalId first_id) {
    std::vector<particles::InsertionBatch> batches;
    for (const auto& b : settings.insertion.batches) {
        TUBEBED_ASSERT(b.species >= 1 && b.species <= static_cast<int>(settings.species.size()));
        batches.push_back({b.species, b.count,
                           settings.species[static_cast<std::size_t>(b.species - 1)].radius(),
                           std::max(b.z_min, walls.bottom), std::min(b.z_max, walls.top)});
    }
    addParticles(store, settings,
                 particles::insertRandom(batches, walls.radius, settings.insertion.seed), first_id);
}

void DemSystem::initialize() {
    rebuildNeighbours();
    computeForces();
    checkGuards();
}

void DemSystem::contacts(std::vector<std::array<GlobalId, 2>>& pairs,
                         std::vector<Real>& force) const {
    pairs.clear();
    force.clear();
    const std::size_t num_owned = store_.numOwned();
    if (!forces_current_) { // the lists were rebuilt since the last force computation
        if (contacts_kept_) {
            pairs = kept_pairs_;
            force = kept_force_;
        }
        return;
    }
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
        const auto a = static_cast<std::size_t>(pairs_[p].i);
        if (!active_[p] || a >= num_owned)
            continue; // a pair whose lower id is a ghost is its owner's to report
        pairs.push_back({store_.id[a], store_.id[static_cast<std::size_t>(pairs_[p].j)]});
        force.push_back(results_[p].force.norm());
    }
    for (std::size_t i = 0; i < num_owned && 3 * i + 2 < wall_force_.size(); ++i)
        for (int w = 0; w < 3; ++w)
            if (const Real f = wall_force_[3 * i + static_cast<std::size_t>(w)]; f > 0) {
                pairs.push_back({store_.id[i], -1 - static_cast<GlobalId>(w)});
                force.push_back(f);
            }
}

void DemSystem::keepContacts() {
    contacts_kept_ = false;
    contacts(kept_pairs_, kept_force_);
    contacts_kept_ = true;
}

void DemSystem::beginStep() {
    if (owned_forces_done_)
        throw InternalError("DemSystem::beginStep: computeOwnedForces() has taken part of the last "
                            "step's forces (call finishStep() first)");
    // v(t+½Δt) = v + ½Δt a(t); x(t+Δt) = x + Δt v(t+½Δt). The forces then see v(t+½Δt),
    // as in LIGGGHTS: the shear displacement grows by v_t Δt with the mid-step velocity, which
    // keeps it second order like the positions.
    if (time_ >= next_release_) // a released species starts this step from rest, exactly
        updateInverseMasses();
    const Real dt = settings_.time_step;
    const std::size_t n = store_.numOwned();
    halfKickUnchecked(kickColumns(), n, 0.5 * dt);
    drift(store_.position.data()->data(), store_.velocity.data()->data(), 3 * n, dt);
    time_ += dt;
}

bool DemSystem::needsRebuild() const {
    return store_.numOwned() != 0 && verlet_.needsRebuild(store_);
}

MotionSinceRebuild DemSystem::motionSinceRebuild() const {
    MotionSinceRebuild motion;
    const std::size_t n = store_.numOwned();
    if (n == 0)
        return motion;
    motion.displacement = verlet_.maxDisplacement(store_);
    Real fastest_squared = 0;
    for (std::size_t i = 0; i < n; ++i)
        fastest_squared = std::max(fastest_squared, store_.velocity[i].squaredNorm());
    motion.speed = std::sqrt(fastest_squared);
    return motion;
}

int subStepsWithoutRebuildCheck(const MotionSinceRebuild& motion, Real skin, Real time_step,
                                int most) {
    const Real left = 0.5 * skin - motion.displacement;
    if (!(left >= 0))
        return 0;
    constexpr Real speed_factor = 2.0, speed_floor = 0.05; // m/s
    const Real per_step = (speed_factor * motion.speed + speed_floor) * time_step;
    const Real steps = std::floor(left / per_step);
    return steps >= most ? most : static_cast<int>(steps);
}

void DemSystem::computeOwnedForces() {
    computeForces(true);
}

void DemSystem::finishStep() {
    computeForces();
    const bool finite = halfKick(kickColumns(), store_.numOwned(), 0.5 * settings_.time_step);
    ++statistics_.steps;
    if (!finite || statistics_.largest_overlap_ratio > settings_.overlap_guard_fraction ||
        !unresolved_impact_.empty())
        checkGuards();
}

void DemSystem::step() {
    TUBEBED_ASSERT(store_.numGhosts() == 0);
    beginStep();
    if (needsRebuild()) {
        storeHistory();
        sortOwned();
        rebuildNeighbours();
    }
    finishStep();
}

void DemSystem::sortOwned() {
    particles::sortOwnedByBin(store_, interactionRange());
}

KickColumns DemSystem::kickColumns() {
    TUBEBED_ASSERT(inverse_mass_.size() == store_.numOwned());
    return {store_.velocity.data()->data(), store_.omega.data()->data(),
            store_.force.data()->data(),    store_.external_force.data()->data(),
            store_.torque.data()->data(),   store_.drag_coefficient.data(),
            inverse_mass_.data(),           inverse_inertia_.data()};
}

void DemSystem::updateParticleConstants() {
    const std::size_t n = store_.numOwned();
    wall_slot_.resize(3 * n);
    wall_shear_.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t w = 0; w < 3; ++w) {
            const int slot = store_.findHistory(i, -1 - static_cast<GlobalId>(w));
            wall_slot_[3 * i + w] = static_cast<std::int8_t>(slot);
            wall_shear_[3 * i + w] =
                slot >= 0 ? store_.historyDisplacement(i, slot) : Vec3::Zero().eval();
        }
    }
    updateInverseMasses();
}

void DemSystem::updateInverseMasses() {
    // A held particle has zero inverse mass: no force moves it, and its velocity stays zero.
    next_release_ = std::numeric_limits<Real>::infinity();
    for (const auto& s : settings_.species)
        if (s.release_time > time_)
            next_release_ = std::min(next_release_, s.release_time);
    const std::size_t n = store_.numOwned();
    inverse_mass_.resize(n);
    inverse_inertia_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto sp = static_cast<std::size_t>(store_.species[i] - 1);
        const bool held = settings_.species[sp].release_time > time_;
        inverse_mass_[i] = held ? 0 : 1 / (store_.mass[i] * species_mass_factor_[sp]);
        inverse_inertia_[i] = held ? 0 : 1 / store_.inertia[i];
    }
    body_weight_.resize(3 * n);
    body_drag_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto sp = static_cast<std::size_t>(store_.species[i] - 1);
        const Vec3 weight = store_.mass[i] * species_gravity_[sp];
        for (std::size_t k = 0; k < 3; ++k)
            body_weight_[3 * i + k] = weight[static_cast<Eigen::Index>(k)];
        body_drag_[i] = species_drag_[sp];
    }
}

template <typename Contact>
void DemSystem::updatePairConstants() {
    const auto& s = store_;
    auto constantsOf = [&](std::size_t species_a, Real radius_a, Real mass_a, std::size_t species_b,
                           Real radius_b, Real mass_b) {
        return Contact::constants(pairMaterial(static_cast<std::int32_t>(species_a),
                                               static_cast<std::int32_t>(species_b)),
                                  radius_a * radius_b / (radius_a + radius_b),
                                  mass_a * mass_b / (mass_a + mass_b));
    };
    bool uniform = true; // every particle has its species' radius and mass, bit for bit
    for (std::size_t i = 0; i < s.size() && uniform; ++i) {
        const auto& species = settings_.species[static_cast<std::size_t>(s.species[i] - 1)];
        uniform = s.radius[i] == species.radius() && s.mass[i] == species.mass();
    }
    pair_constants_.clear();
    species_touch_.clear();
    if (uniform) {
        for (std::size_t a = 1; a <= num_species_; ++a)
            for (std::size_t b = 1; b <= num_species_; ++b) {
                const auto& sa = settings_.species[a - 1];
                const auto& sb = settings_.species[b - 1];
                pair_constants_.push_back(
                    constantsOf(a, sa.radius(), sa.mass(), b, sb.radius(), sb.mass()));
                const Real touch = sa.radius() + sb.radius();
                species_touch_.push_back({touch, touch * touch});
            }
        for (Pair& pair : pairs_)
            pair.constants = static_cast<std::uint32_t>(
                static_cast<std::size_t>(s.species[static_cast<std::size_t>(pair.i)] - 1) *
                    num_species_ +
                static_cast<std::size_t>(s.species[static_cast<std::size_t>(pair.j)] - 1));
    } else {
        for (Pair& pair : pairs_) {
            const auto a = static_cast<std::size_t>(pair.i);
            const auto b = static_cast<std::size_t>(pair.j);
            pair.constants = static_cast<std::uint32_t>(pair_constants_.size());
            pair_constants_.push_back(
                constantsOf(static_cast<std::size_t>(s.species[a]), s.radius[a], s.mass[a],
                            static_cast<std::size_t>(s.species[b]), s.radius[b], s.mass[b]));
        }
    }
    wall_force_.assign(3 * s.numOwned(), 0.0);
    uniform_species_ = uniform;
    wall_constants_.clear();
    if (uniform) {
        for (std::size_t w = 0; w < 3; ++w)
            for (std::size_t sp = 0; sp < num_species_; ++sp)
                wall_constants_.push_back(Contact::constants(wall_table_[w * num_species_ + sp],
                                                             settings_.species[sp].radius(),
                                                             settings_.species[sp].mass()));
    } else {
        for (std::size_t i = 0; i < s.numOwned(); ++i)
            for (std::size_t w = 0; w < 3; ++w)
                wall_constants_.push_back(Contact::constants(
                    wall_table_[w * num_species_ + static_cast<std::size_t>(s.species[i] - 1)],
                    s.radius[i], s.mass[i]));
    }
}

void DemSystem::storeHistory() const {
    auto& s = store_;
    const std::size_t num_owned = s.numOwned();
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
        const Pair& pair = pairs_[p];
        const auto a = static_cast<std::size_t>(pair.i);
        const auto b = static_cast<std::size_t>(pair.j);
        if (a < num_owned && pair.slot_i >= 0)
            s.historyDisplacement(a, pair.slot_i) = shearOf(p);
        if (b < num_owned && pair.slot_j >= 0)
            s.historyDisplacement(b, pair.slot_j) = shearOf(p);
    }
    for (std::size_t k = 0; k < wall_slot_.size() && k / 3 < num_owned; ++k)
        if (wall_slot_[k] >= 0)
            s.historyDisplacement(k / 3, wall_slot_[k]) = wall_shear_[k];
    history_stored_ = true;
}

void DemSystem::rebuildNeighbours() {
    auto& s = store_;
    if (owned_forces_done_)
        throw InternalError("DemSystem::rebuildNeighbours: computeOwnedForces() has taken part of "
                            "this step's forces on the old lists (call finishStep() first)");
    if (!history_stored_)
        throw InternalError("DemSystem::rebuildNeighbours: the contact history of the last step "
                            "is still in the pair list (call storeHistory() before migrating)");
    verlet_.build(s, settings_.skin);
    updateParticleConstants();
    listWallCandidates();
    ++statistics_.rebuilds;
    const std::size_t num_owned = s.numOwned();
    // The candidates touching now first, then those apart, each group in the Verlet list's
    // order. Most stay as they are until the next rebuild, so the pair loop's test of touching
    // goes the same way for nearly all of a group and the branch predictor follows it. In list
    // order it went at random; in a large bed, a pattern too long to learn, it missed for half
    // the candidates (the wide bed of jobs/bench/dem.sh: jobs/bench/README.md). The touching
    // group is also the head whose shear the kernel updates in place (touching_end_).
    const auto listed = verlet_.pairs();
    statistics_.candidate_pairs = listed.size();
    std::vector<std::array<LocalIndex, 2>> candidates(listed.begin(), listed.end());
    const auto touching_now = [&s](const std::array<LocalIndex, 2>& c) {
        const auto ia = static_cast<std::size_t>(c[0]);
        const auto ib = static_cast<std::size_t>(c[1]);
        const Real touch = s.radius[ia] + s.radius[ib];
        return (s.position[ia] - s.position[ib]).squaredNorm() < touch * touch;
    };
    const auto num_touching = static_cast<std::size_t>(
        std::stable_partition(candidates.begin(), candidates.end(), touching_now) -
        candidates.begin());
    // Within each group by the species of the pair (the lower id's, then the other's), so that
    // the pair loop fills one block per species pair in turn, its constants given once.
    const auto species_pair = [&s, this](const std::array<LocalIndex, 2>& c) {
        auto ia = static_cast<std::size_t>(c[0]);
        auto ib = static_cast<std::size_t>(c[1]);
        if (s.id[ib] < s.id[ia])
            std::swap(ia, ib);
        return static_cast<std::size_t>(s.species[ia] - 1) * num_species_ +
               static_cast<std::size_t>(s.species[ib] - 1);
    };
    // The pairs of two owned particles first (computeOwnedForces), those with a ghost after.
    const auto with_ghost = [num_owned](const std::array<LocalIndex, 2>& c) {
        return static_cast<std::size_t>(std::max(c[0], c[1])) >= num_owned;
    };
    const auto by_ghost_and_species = [&](const auto& x, const auto& y) {
        return with_ghost(x) != with_ghost(y) ? with_ghost(y) : species_pair(x) < species_pair(y);
    };
    const auto touching_end = candidates.begin() + static_cast<std::ptrdiff_t>(num_touching);
    std::stable_sort(candidates.begin(), touching_end, by_ghost_and_species);
    touching_owned_end_ = static_cast<std::size_t>(
        std::find_if(candidates.begin(), touching_end, with_ghost) - candidates.begin());
    // Those apart: the owned pairs first as above, then within each species pair by the gap,
    // those with a contact history (a contact that ended at these positions, which the loop
    // must close) first.
    struct ApartCandidate {
        bool with_ghost = false;
        std::size_t species_pair = 0;
        Real gap = 0;
        std::array<LocalIndex, 2> pair{};
    };
    std::vector<ApartCandidate> apart;
    apart.reserve(candidates.size() - num_touching);
    for (auto c = touching_end; c != candidates.end(); ++c) {
        const auto ia = static_cast<std::size_t>((*c)[0]);
        const auto ib = static_cast<std::size_t>((*c)[1]);
        const bool history = (ia < num_owned && s.findHistory(ia, s.id[ib]) >= 0) ||
                             (ib < num_owned && s.findHistory(ib, s.id[ia]) >= 0);
        const Real gap =
            history ? -std::numeric_limits<Real>::infinity()
                    : (s.position[ia] - s.position[ib]).norm() - (s.radius[ia] + s.radius[ib]);
        apart.push_back({with_ghost(*c), species_pair(*c), gap, *c});
    }
    std::stable_sort(apart.begin(), apart.end(), [](const auto& x, const auto& y) {
        if (x.with_ghost != y.with_ghost)
            return y.with_ghost;
        return x.species_pair != y.species_pair ? x.species_pair < y.species_pair : x.gap < y.gap;
    });
    apart_gap_.resize(apart.size());
    apart_runs_.clear();
    apart_runs_owned_end_ = 0;
    for (std::size_t k = 0; k < apart.size(); ++k) {
        candidates[num_touching + k] = apart[k].pair;
        apart_gap_[k] = apart[k].gap;
        if (k == 0 || apart[k].with_ghost != apart[k - 1].with_ghost ||
            apart[k].species_pair != apart[k - 1].species_pair) {
            apart_runs_.push_back({num_touching + k, num_touching + k});
            if (!apart[k].with_ghost)
                apart_runs_owned_end_ = apart_runs_.size();
        }
        ++apart_runs_.back().end;
    }
    largest_owned_shift_ = 0;
    largest_ghost_shift_ = 0;
    pairs_.resize(candidates.size());
    for (auto& column : shear_)
        column.assign(candidates.size(), 0.0);
    touching_end_ = num_touching;
    std::vector<std::uint8_t> keep(num_owned * particles::history_capacity, 0);
    std::vector<std::size_t> count(num_owned + 1, 0);
    for (std::size_t p = 0; p < candidates.size(); ++p) {
        auto [a, b] = candidates[p];
        if (s.id[static_cast<std::size_t>(b)] < s.id[static_cast<std::size_t>(a)])
            std::swap(a, b);
        Pair pair{a, b, -1, -1, 0};
        const auto ia = static_cast<std::size_t>(a);
        const auto ib = static_cast<std::size_t>(b);
        if (ia < num_owned) {
            pair.slot_i = static_cast<std::int8_t>(s.findHistory(ia, s.id[ib]));
            if (pair.slot_i >= 0)
                keep[ia * particles::history_capacity + static_cast<std::size_t>(pair.slot_i)] = 1;
            ++count[ia + 1];
        }
        if (ib < num_owned) {
            pair.slot_j = static_cast<std::int8_t>(s.findHistory(ib, s.id[ia]));
            if (pair.slot_j >= 0)
                keep[ib * particles::history_capacity + static_cast<std::size_t>(pair.slot_j)] = 1;
            ++count[ib + 1];
        }
        if (pair.slot_i >= 0)
            setShear(p, s.historyDisplacement(ia, pair.slot_i));
        else if (pair.slot_j >= 0)
            setShear(p, s.historyDisplacement(ib, pair.slot_j));
        pairs_[p] = pair;
    }
    // History with particles that are no longer candidates cannot be a live contact.
    for (std::size_t i = 0; i < num_owned; ++i)
        for (int slot = 0; slot < particles::history_capacity; ++slot) {
            const std::size_t k = i * particles::history_capacity + static_cast<std::size_t>(slot);
            if (s.history_partner[k] >= 0 && !keep[k]) {
                s.history_partner[k] = particles::no_partner;
                s.history_displacement[k] = Vec3::Zero();
            }
        }
    // Each owned particle's entries for its sums, one per pair (CSR), ordered below.
    for (std::size_t i = 0; i < num_owned; ++i)
        count[i + 1] += count[i];
    accumulation_start_ = count;
    accumulation_.resize(count[num_owned]);
    std::vector<std::size_t> fill(count.begin(), count.end() - 1);
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
        const auto ia = static_cast<std::size_t>(pairs_[p].i);
        const auto ib = static_cast<std::size_t>(pairs_[p].j);
        if (ia < num_owned)
            accumulation_[fill[ia]++] = {static_cast<std::int32_t>(p), 0};
        if (ib < num_owned)
            accumulation_[fill[ib]++] = {static_cast<std::int32_t>(p), 1};
    }
    // The pairs touching now are the contacts the next force computation finds (at these same
    // positions), so they start live: each particle's live entries first, in ascending partner
    // id (the partition-free order of its sums), then the others.
    const auto live = [num_touching](const Accumulation& e) {
        return static_cast<std::size_t>(e.pair) < num_touching;
    };
    live_end_.resize(num_owned);
    for (std::size_t i = 0; i < num_owned; ++i) {
        const auto first =
            accumulation_.begin() + static_cast<std::ptrdiff_t>(accumulation_start_[i]);
        const auto end =
            accumulation_.begin() + static_cast<std::ptrdiff_t>(accumulation_start_[i + 1]);
        std::sort(first, end, [&](const Accumulation& x, const Accumulation& y) {
            return live(x) != live(y) ? live(x) : partnerOf(x) < partnerOf(y);
        });
        live_end_[i] = static_cast<std::size_t>(std::partition_point(first, end, live) -
                                                accumulation_.begin());
    }
    std::visit([this](const auto& law) { updatePairConstants<std::decay_t<decltype(law)>>(); },
               contact_law_);
    results_.resize(pairs_.size());
    rolling_torque_.assign(std::holds_alternative<NoRolling>(rolling_law_) ? 0 : pairs_.size(),
                           Vec3::Zero());
    active_.assign(pairs_.size(), 0);
    std::fill(active_.begin(), active_.begin() + static_cast<std::ptrdiff_t>(num_touching), 1);
    forces_current_ = false;
}

GlobalId DemSystem::partnerOf(const Accumulation& entry) const {
    const Pair& pair = pairs_[static_cast<std::size_t>(entry.pair)];
    return store_.id[static_cast<std::size_t>(entry.is_j ? pair.i : pair.j)];
}

void DemSystem::setActive(std::size_t p, bool active) {
    active_[p] = active ? 1 : 0;
    const Pair& pair = pairs_[p];
    const std::size_t num_owned = store_.numOwned();
    for (const auto particle :
         {static_cast<std::size_t>(pair.i), static_cast<std::size_t>(pair.j)}) {
        if (particle >= num_owned)
            continue;
        const std::size_t first = accumulation_start_[particle];
        const std::size_t end = accumulation_start_[particle + 1];
        std::size_t& live_end = live_end_[particle];
        std::size_t k = first;
        while (k < end && static_cast<std::size_t>(accumulation_[k].pair) != p)
            ++k;
        TUBEBED_ASSERT(k < end && (k < live_end) != active);
        if (active) { // into the live entries, at its place by partner id
            std::swap(accumulation_[k], accumulation_[live_end]);
            for (k = live_end++;
                 k > first && partnerOf(accumulation_[k - 1]) > partnerOf(accumulation_[k]); --k)
                std::swap(accumulation_[k - 1], accumulation_[k]);
        } else { // out of them, keeping the others in order
            for (; k + 1 < live_end; ++k)
                std::swap(accumulation_[k], accumulation_[k + 1]);
            --live_end;
        }
    }
}

void DemSystem::computeForces(bool owned_only) {
    std::visit(
        [this, owned_only](const auto& contact, const auto& rolling) {
            computeForcesWith<std::decay_t<decltype(contact)>, std::decay_t<decltype(rolling)>>(
                owned_only);
        },
        contact_law_, rolling_law_);
}

// Candidate p touches (δ > 0), or markApart(p): its contact, if it had one, ends; it is inactive.
inline bool DemSystem::stillTouching(std::size_t p, Real distance_squared, Real touch) {
    if (distance_squared < touch * touch)
        return true;
    markApart(p);
    return false;
}

inline void DemSystem::markApart(std::size_t p) {
    Pair& pair = pairs_[p];
    if (pair.slot_i >= 0 || pair.slot_j >= 0)
        endPairContact(p, static_cast<std::size_t>(pair.i), static_cast<std::size_t>(pair.j));
    if (active_[p])
        setActive(p, false);
}

template <typename Contact, typename Rolling>
void DemSystem::pairsOneByOne(Real& largest_ratio) {
    auto& s = store_;
    const Real dt = settings_.time_step;
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
        Pair& pair = pairs_[p];
        const auto a = static_cast<std::size_t>(pair.i);
        const auto b = static_cast<std::size_t>(pair.j);
        const Vec3 d = s.position[a] - s.position[b];
        const Real touch = s.radius[a] + s.radius[b];
        const Real distance_squared = d.squaredNorm();
        if (!stillTouching(p, distance_squared, touch))
            continue;
        PairKinematics k = pairKinematics(a, b, d, distance_squared, touch);
        if constexpr (!std::is_same_v<Rolling, NoRolling>) {
            k.effective_radius = s.radius[a] * s.radius[b] / touch;
            k.relative_spin = s.omega[a] - s.omega[b];
        }
        if (pair.slot_i < 0 && pair.slot_j < 0)
            startPairContact(p, a, b, k, touch);
        const PairConstants& constants = pair_constants_[pair.constants];
        Vec3 shear = shearOf(p);
        const ContactForce f = Contact::force(k, constants, dt, shear);
        setShear(p, shear);
        const Vec3 lever = k.normal.cross(f.tangential);
        const Vec3 rolling = Rolling::torque(k, constants, f.normal.dot(k.normal));
        PairResult& out = results_[p];
        out.force = f.normal + f.tangential;
        out.lever = lever;
        out.overlap = k.overlap;
        if constexpr (!std::is_same_v<Rolling, NoRolling>)
            rolling_torque_[p] = rolling;
        if (!active_[p]) [[unlikely]]
            setActive(p, true);
        largest_ratio = std::max(largest_ratio, k.overlap / std::min(s.radius[a], s.radius[b]));
    }
}

namespace {

// The particles' columns a pair's block entry reads, taken once per loop: through the store's
// vectors the loops reloaded their data pointers after each store.
struct PairColumns {
    const Real* __restrict position;
    const Real* __restrict velocity;
    const Real* __restrict omega;
};
PairColumns pairColumnsOf(const particles::ParticleStore& s) {
    return {s.position.data()->data(), s.velocity.data()->data(), s.omega.data()->data()};
}

// Entry n of the block: the kinematic inputs of pair (a, b), d = x_a − x_b; returns |d|².
inline Real fillPairEntry(ContactBlock& __restrict block, std::size_t n, std::size_t a,
                          std::size_t b, const PairColumns& c) {
    for (std::size_t k = 0; k < 3; ++k) {
        block.separation[k][n] = c.position[3 * a + k] - c.position[3 * b + k];
        block.velocity_difference[k][n] = c.velocity[3 * a + k] - c.velocity[3 * b + k];
        block.omega_a[k][n] = c.omega[3 * a + k];
        block.omega_b[k][n] = c.omega[3 * b + k];
    }
    // As Eigen's squaredNorm sums them.
    const Real distance_squared = (block.separation[0][n] * block.separation[0][n] +
                                   block.separation[1][n] * block.separation[1][n]) +
                                  block.separation[2][n] * block.separation[2][n];
    block.distance_squared[n] = distance_squared;
    return distance_squared;
}

} // namespace

inline void DemSystem::keepResult(std::size_t p, const ContactBlock& block, std::size_t q) {
    PairResult& out = results_[p];
    out.force = block.forceOf(q);
    out.lever = Vec3(block.lever[0][q], block.lever[1][q], block.lever[2][q]);
    out.overlap = block.overlap[q];
}

void DemSystem::hertzMindlinTouchingInPlace(Real& largest_ratio, std::size_t begin,
                                            std::size_t end) {
    ContactBlock& __restrict block = *contact_block_;
    // The loop over a run has no call: the rare events (a contact that opened, one that starts
    // or becomes live again) are listed, then taken in the same order after it.
    const Pair* __restrict const pairs = pairs_.data();
    const std::uint8_t* __restrict const active = active_.data();
    const PairColumns columns = pairColumnsOf(store_);
    std::array<std::uint8_t, ContactBlock::capacity> rare;
    // Runs of up to a block's capacity of one species pair, the block's entry q pair p0 + q.
    for (std::size_t p0 = begin; p0 < end;) {
        const std::uint32_t species = pairs[p0].constants;
        const SpeciesTouch species_touch = species_touch_[species];
        std::size_t n = 1;
        while (n < ContactBlock::capacity && p0 + n < end && pairs[p0 + n].constants == species)
            ++n;
        std::size_t num_rare = 0;
        for (std::size_t q = 0; q < n; ++q) {
            const Pair& pair = pairs[p0 + q];
            const Real distance_squared = fillPairEntry(block, q, static_cast<std::size_t>(pair.i),
                                                        static_cast<std::size_t>(pair.j), columns);
            const bool touching = distance_squared < species_touch.squared;
            block.touching[q] = touching ? 1 : 0;
            const bool unopened = pair.slot_i < 0 && pair.slot_j < 0;
            rare[num_rare] = static_cast<std::uint8_t>(q);
            num_rare += (!touching || unopened || !active[p0 + q]) ? 1 : 0;
        }
        for (std::size_t k = 0; k < num_rare; ++k) {
            const std::size_t p = p0 + rare[k];
            if (block.touching[rare[k]] == 0) { // an entry apart: its inputs are not read
                markApart(p);
                continue;
            }
            const Pair& pair = pairs_[p];
            const auto a = static_cast<std::size_t>(pair.i);
            const auto b = static_cast<std::size_t>(pair.j);
            if (pair.slot_i < 0 && pair.slot_j < 0)
                startPairContact(p, a, b,
                                 pairKinematics(a, b, block.separationOf(rare[k]),
                                                block.distance_squared[rare[k]],
                                                species_touch.distance),
                                 species_touch.distance);
            if (!active_[p])
                setActive(p, true);
        }
        const Real radius_a = settings_.species[species / num_species_].radius();
        const Real radius_b = settings_.species[species % num_species_].radius();
        Real* const shear[3] = {shear_[0].data() + p0, shear_[1].data() + p0,
                                shear_[2].data() + p0};
        const Real largest_overlap = hertzMindlinBlockInPlace(
            block, n, settings_.time_step, pair_constants_[species], radius_a, radius_b, shear);
        for (std::size_t q = 0; q < n; ++q)
            keepResult(p0 + q, block, q);
        largest_ratio = std::max(largest_ratio, largest_overlap / std::min(radius_a, radius_b));
        p0 += n;
    }
}

void DemSystem::hertzMindlinPairsInBlocks(Real& largest_ratio, bool ghost_pairs) {
    if (uniform_species_)
        hertzMindlinPairsInBlocksWith<true>(largest_ratio, ghost_pairs);
    else
        hertzMindlinPairsInBlocksWith<false>(largest_ratio, ghost_pairs);
}

template <bool by_species>
void DemSystem::hertzMindlinPairsInBlocksWith(Real& largest_ratio, bool ghost_pairs) {
    auto& s = store_;
    ContactBlock& block = *contact_block_;
    std::array<std::size_t, ContactBlock::capacity> pair_of;
    std::size_t n = 0;
    std::uint32_t block_species = 0; // by species: the species pair of the block's contacts
    const auto flush = [&] {
        Real radius_a = 0, radius_b = 0;
        if constexpr (by_species) {
            radius_a = settings_.species[block_species / num_species_].radius();
            radius_b = settings_.species[block_species % num_species_].radius();
            hertzMindlinBlock(block, n, settings_.time_step, pair_constants_[block_species],
                              radius_a, radius_b);
        } else {
            hertzMindlinBlock(block, n, settings_.time_step);
        }
        Real largest_overlap = 0;
        for (std::size_t q = 0; q < n; ++q) {
            const std::size_t p = pair_of[q];
            keepResult(p, block, q);
            for (std::size_t k = 0; k < 3; ++k)
                shear_[k][p] = block.shear[k][q];
            if constexpr (by_species)
                largest_overlap = std::max(largest_overlap, block.overlap[q]);
            else
                largest_ratio = std::max(largest_ratio, block.overlap_ratio[q]);
        }
        if constexpr (by_species)
            largest_ratio = std::max(largest_ratio, largest_overlap / std::min(radius_a, radius_b));
        n = 0;
    };
    const PairColumns columns = pairColumnsOf(store_);
    const auto take = [&](std::size_t p) {
        Pair& pair = pairs_[p];
        const auto a = static_cast<std::size_t>(pair.i);
        const auto b = static_cast<std::size_t>(pair.j);
        if constexpr (by_species)
            if (pair.constants != block_species) [[unlikely]] { // the list is sorted by it
                if (n > 0)
                    flush();
                block_species = pair.constants;
            }
        const Real distance_squared = fillPairEntry(block, n, a, b, columns); // kept if touching
        // By species, r_a + r_b and its square are the species pair's: two loads, no arithmetic.
        Real touch = 0;
        if constexpr (by_species) {
            const SpeciesTouch& species_touch = species_touch_[pair.constants];
            if (!(distance_squared < species_touch.squared)) {
                markApart(p);
                return;
            }
            touch = species_touch.distance;
        } else {
            touch = s.radius[a] + s.radius[b];
            if (!stillTouching(p, distance_squared, touch))
                return;
        }
        if (pair.slot_i < 0 && pair.slot_j < 0)
            startPairContact(p, a, b,
                             pairKinematics(a, b, block.separationOf(n), distance_squared, touch),
                             touch);
        for (std::size_t k = 0; k < 3; ++k)
            block.shear[k][n] = shear_[k][p];
        if constexpr (!by_species) {
            block.radius_a[n] = s.radius[a];
            block.radius_b[n] = s.radius[b];
            block.setConstants(n, pair_constants_[pair.constants]);
        }
        pair_of[n] = p;
        if (!active_[p]) [[unlikely]]
            setActive(p, true);
        if (++n == ContactBlock::capacity)
            flush();
    };
    const std::size_t head_begin = ghost_pairs ? touching_owned_end_ : 0;
    const std::size_t head_end = ghost_pairs ? touching_end_ : touching_owned_end_;
    if constexpr (by_species)
        hertzMindlinTouchingInPlace(largest_ratio, head_begin, head_end);
    else
        for (std::size_t p = head_begin; p < head_end; ++p)
            take(p);
    const Real closable = closableGap(ghost_pairs);
    const auto runs = std::span<const ApartRun>(apart_runs_);
    for (const ApartRun& run :
         ghost_pairs ? runs.subspan(apart_runs_owned_end_) : runs.first(apart_runs_owned_end_)) {
        const auto gaps =
            apart_gap_.begin() + static_cast<std::ptrdiff_t>(run.begin - touching_end_);
        const auto head =
            std::upper_bound(gaps, gaps + static_cast<std::ptrdiff_t>(run.end - run.begin),
                             closable) -
            gaps;
        for (std::size_t p = run.begin; p < run.begin + static_cast<std::size_t>(head); ++p)
            take(p);
    }
    if (n > 0)
        flush();
}

Real DemSystem::closableGap(bool ghost_pairs) {
    const auto& s = store_;
    const std::span<const Vec3> at_rebuild = verlet_.positionsAtBuild();
    if (at_rebuild.size() != s.size())
        return std::numeric_limits<Real>::infinity(); // the store changed: every pair is taken
    // Owned entries first, then ghosts, in the store as at the rebuild.
    const std::size_t first = ghost_pairs ? s.numOwned() : 0;
    const std::size_t end = ghost_pairs ? s.size() : s.numOwned();
    Real& largest = ghost_pairs ? largest_ghost_shift_ : largest_owned_shift_;
    if (end > first)
        largest = std::max(largest, largestDifference(s.position[first].data(),
                                                      at_rebuild[first].data(), 3 * (end - first)));
    const Real shift =
        ghost_pairs ? std::max(largest_owned_shift_, largest_ghost_shift_) : largest_owned_shift_;
    // Each partner has moved at most √3 times its largest coordinate change; the factor above
    // √3 and the femtometre cover the rounding of the gaps and the shifts.
    constexpr Real two_root_three = 3.4641016151377553;
    return two_root_three * shift * (1 + 1e-9) + 1e-15;
}

void DemSystem::hertzMindlinWallsInBlocks(Real& largest_ratio) {
    auto& s = store_;
    // Each particle's force and torque start here, with the body forces, and take its wall
    // contacts in the order tube, bottom, top: one wall after the other.
    TUBEBED_ASSERT(body_drag_.size() == s.numOwned());
    bodyForces(s.force.data()->data(), s.torque.data()->data(), body_weight_.data(),
               body_drag_.data(), s.velocity.data()->data(), s.numOwned());
    largest_wall_overlap_.assign(num_species_, 0);
    hertzMindlinWallInBlocks<0>(largest_ratio);
    hertzMindlinWallInBlocks<1>(largest_ratio);
    hertzMindlinWallInBlocks<2>(largest_ratio);
    if (uniform_species_) // the largest ratio is the largest overlap's over the radius
        for (std::size_t sp = 0; sp < num_species_; ++sp)
            largest_ratio =
                std::max(largest_ratio, largest_wall_overlap_[sp] / settings_.species[sp].radius());
}

template <int wall>
void DemSystem::hertzMindlinWallInBlocks(Real& largest_ratio) {
    auto& s = store_;
    WallContactBlock& block = *wall_block_;
    std::array<std::size_t, WallContactBlock::capacity> particle_of;
    std::size_t n = 0;
    // When every particle has its species' radius and mass, a block holds one species (the
    // candidates are listed by it), whose constants and radius the kernel takes once.
    const bool by_species = uniform_species_;
    std::size_t block_species = 0;
    const auto flush = [&] {
        if (by_species)
            hertzMindlinWallBlock(block, n, settings_.time_step,
                                  wall_constants_[wall * num_species_ + block_species],
                                  settings_.species[block_species].radius());
        else
            hertzMindlinWallBlock(block, n, settings_.time_step);
        for (std::size_t q = 0; q < n; ++q) {
            const std::size_t i = particle_of[q];
            const std::size_t k = 3 * i + wall;
            wall_shear_[k] = block.shearOf(q);
            s.force[i] += block.forceOf(q);
            s.torque[i] += Vec3(block.torque[0][q], block.torque[1][q], block.torque[2][q]);
            wall_force_[k] = block.force_magnitude[q];
        }
        n = 0;
    };
    for (const std::uint32_t candidate : wall_candidates_[wall]) {
        const std::size_t i = candidate;
        const std::size_t k = 3 * i + wall;
        const Vec3& x = s.position[i];
        const Real r = s.radius[i];
        Real rho = 0, overlap = 0;
        if constexpr (wall == 0) {
            rho = std::sqrt(x.x() * x.x() + x.y() * x.y());
            overlap = r - (walls_.radius - rho);
        } else if constexpr (wall == 1) {
            overlap = r - (x.z() - walls_.bottom);
        } else {
            overlap = r - (walls_.top - x.z());
        }
        std::int8_t& slot = wall_slot_[k];
        if (overlap <= 0) {
            wall_force_[k] = 0;
            if (slot >= 0) {
                s.eraseHistory(i, -1 - wall);
                slot = -1;
                wall_shear_[k] = Vec3::Zero();
            }
            continue;
        }
        // The normal's division is the kernel's (normal_length): the same quotients, vectorized.
        Vec3 unscaled_normal;
        Real normal_length = 1;
        if constexpr (wall == 0) {
            unscaled_normal = rho > 0 ? Vec3(-x.x(), -x.y(), 0) : Vec3(1, 0, 0);
            normal_length = rho > 0 ? rho : 1;
        } else {
            unscaled_normal = wall == 1 ? Vec3(0, 0, 1) : Vec3(0, 0, -1);
        }
        const auto sp = static_cast<std::size_t>(s.species[i] - 1);
        if (slot < 0) {
            const Vec3 normal = unscaled_normal / normal_length;
            slot = static_cast<std::int8_t>(s.insertHistory(i, -1 - wall));
            wall_shear_[k] = Vec3::Zero();
            ++statistics_.wall_contacts_started;
            const Real arm = r - 0.5 * overlap;
            const Vec3 relative_velocity = s.velocity[i] - arm * s.omega[i].cross(normal);
            const Real v_n = relative_velocity.dot(normal);
            statistics_.impact_energy += 0.5 * s.mass[i] * v_n * v_n;
            checkImpact(
                s.mass[i], r,
                wall_table_[static_cast<std::size_t>(wall) * num_species_ + sp].effective_youngs,
                v_n, i, -1 - wall);
        }
        if (by_species && sp != block_species) { // the candidates are listed by species
            if (n > 0)
                flush();
            block_species = sp;
        }
        for (int d = 0; d < 3; ++d) {
            block.normal[d][n] = unscaled_normal[d];
            block.velocity[d][n] = s.velocity[i][d];
            block.omega[d][n] = s.omega[i][d];
            block.shear[d][n] = wall_shear_[k][d];
        }
        block.normal_length[n] = normal_length;
        block.overlap[n] = overlap;
        particle_of[n] = i;
        if (by_species) { // a division for each species, in hertzMindlinWallsInBlocks
            Real& largest = largest_wall_overlap_[sp];
            largest = std::max(largest, overlap);
        } else {
            block.radius[n] = r;
            block.setConstants(n, wallConstants(i, static_cast<std::size_t>(wall)));
            largest_ratio = std::max(largest_ratio, overlap / r);
        }
        if (++n == WallContactBlock::capacity)
            flush();
    }
    if (n > 0)
        flush();
}

std::array<Real, 3> DemSystem::wallOverlaps(std::size_t i) const {
    const Vec3& x = store_.position[i];
    const Real r = store_.radius[i];
    return {r - (walls_.radius - std::sqrt(x.x() * x.x() + x.y() * x.y())),
            r - (x.z() - walls_.bottom), r - (walls_.top - x.z())};
}

void DemSystem::listWallCandidates() {
    // A wall within the skin now: the particle moves less than half the skin before the next
    // rebuild, so no other wall contact can start. For each wall, the particles touching it now
    // first, as the pair list's touching pairs (the loop's test of touching goes one way for most
    // of each group; over the particles in turn it went at random), each group by species.
    const Real skin = settings_.skin;
    for (std::size_t w = 0; w < 3; ++w) {
        std::vector<std::uint32_t>& candidates = wall_candidates_[w];
        candidates.clear();
        std::vector<std::uint32_t> apart;
        for (std::size_t i = 0; i < store_.numOwned(); ++i) {
            const Real overlap = wallOverlaps(i)[w];
            if (overlap > -skin)
                (overlap > 0 ? candidates : apart).push_back(static_cast<std::uint32_t>(i));
        }
        const auto by_species = [this](std::uint32_t a, std::uint32_t b) {
            return store_.species[a] < store_.species[b];
        };
        std::stable_sort(candidates.begin(), candidates.end(), by_species);
        std::stable_sort(apart.begin(), apart.end(), by_species);
        candidates.insert(candidates.end(), apart.begin(), apart.end());
    }
}

PairKinematics DemSystem::pairKinematics(std::size_t a, std::size_t b, const Vec3& d,
                                         Real distance_squared, Real touch) const {
    const auto& s = store_;
    const Real distance = std::sqrt(distance_squared);
    const Vec3 normal = d * (1 / distance);
    const Real overlap = touch - distance;
    const Real arm_a = s.radius[a] - 0.5 * overlap;
    const Real arm_b = s.radius[b] - 0.5 * overlap;
    PairKinematics k;
    k.overlap = overlap;
    k.normal = normal;
    k.relative_velocity =
        s.velocity[a] - s.velocity[b] - (arm_a * s.omega[a] + arm_b * s.omega[b]).cross(normal);
    return k;
}

void DemSystem::endPairContact(std::size_t p, std::size_t a, std::size_t b) {
    auto& s = store_;
    Pair& pair = pairs_[p];
    const std::size_t num_owned = s.numOwned();
    if (a < num_owned && pair.slot_i >= 0)
        s.eraseHistory(a, s.id[b]);
    if (b < num_owned && pair.slot_j >= 0)
        s.eraseHistory(b, s.id[a]);
    pair.slot_i = pair.slot_j = -1;
    setShear(p, Vec3::Zero());
}

void DemSystem::startPairContact(std::size_t p, std::size_t a, std::size_t b,
                                 const PairKinematics& k, Real touch) {
    auto& s = store_;
    Pair& pair = pairs_[p];
    const std::size_t num_owned = s.numOwned();
    const bool owned_a = a < num_owned;
    const bool owned_b = b < num_owned;
    if (owned_a)
        pair.slot_i = static_cast<std::int8_t>(s.insertHistory(a, s.id[b]));
    if (owned_b)
        pair.slot_j = static_cast<std::int8_t>(s.insertHistory(b, s.id[a]));
    setShear(p, Vec3::Zero());
    if (!owned_a)
        return;
    const Real v_n = k.relative_velocity.dot(k.normal);
    const Real m_eff = s.mass[a] * s.mass[b] / (s.mass[a] + s.mass[b]);
    ++statistics_.contacts_started;
    statistics_.impact_energy += 0.5 * m_eff * v_n * v_n;
    checkImpact(m_eff, s.radius[a] * s.radius[b] / touch,
                pairMaterial(s.species[a], s.species[b]).effective_youngs, v_n, a,
                static_cast<std::ptrdiff_t>(b));
}

template <typename Contact, typename Rolling>
void DemSystem::computeForcesWith(bool owned_only) {
    auto& s = store_;
    const Real dt = settings_.time_step;
    const Real skin = settings_.skin;
    const std::size_t num_owned = s.numOwned();
    Real largest_ratio = 0;

    // Pairs, each once, in the orientation of the lower id.
    constexpr bool in_blocks =
        std::is_same_v<Contact, HertzMindlin> && std::is_same_v<Rolling, NoRolling>;
    if constexpr (in_blocks) {
        if (!owned_forces_done_) { // what reads no ghost: computeOwnedForces()
            owned_largest_ratio_ = 0;
            hertzMindlinPairsInBlocks(owned_largest_ratio_, false);
            owned_forces_done_ = true;
        }
        if (owned_only)
            return;
        owned_forces_done_ = false;
        largest_ratio = owned_largest_ratio_;
        if (s.numGhosts() > 0) // on one rank nothing is left of the pairs
            hertzMindlinPairsInBlocks(largest_ratio, true);
        // The walls after the pairs, as on one rank before the split: their rare events (history
        // slots, the first unresolved impact) come in the same order.
        hertzMindlinWallsInBlocks(largest_ratio);
    } else {
        if (owned_only)
            return; // any other law: all of it in finishStep()
        pairsOneByOne<Contact, Rolling>(largest_ratio);
    }

    // Per owned particle, in one pass: body forces, the three walls, then its pairs in
    // ascending partner id (the partition-free order), and the sums written once.
    for (std::size_t i = 0; i < num_owned; ++i) {
        const auto sp = static_cast<std::size_t>(s.species[i] - 1);
        const Vec3& x = s.position[i];
        const Real r = s.radius[i];
        Vec3 force = Vec3::Zero();
        Vec3 torque = Vec3::Zero();
        if constexpr (in_blocks) {
            force = s.force[i]; // the body forces and walls (hertzMindlinWallsInBlocks)
            torque = s.torque[i];
        } else {
            force = Vec3(body_weight_[3 * i], body_weight_[3 * i + 1], body_weight_[3 * i + 2]) -
                    body_drag_[i] * s.velocity[i]; // as bodyForces forms it
            const Real rho = std::sqrt(x.x() * x.x() + x.y() * x.y());
            const Real wall_overlaps[3] = {r - (walls_.radius - rho), r - (x.z() - walls_.bottom),
                                           r - (walls_.top - x.z())};
            for (int w = 0; w < 3; ++w) {
                const Real overlap = wall_overlaps[w];
                if (overlap <= -skin)
                    continue; // too far to have touched last step: no history or force to clear
                const GlobalId wall_id = -1 - w;
                std::int8_t& slot = wall_slot_[3 * i + static_cast<std::size_t>(w)];
                Vec3& shear = wall_shear_[3 * i + static_cast<std::size_t>(w)];
                if (overlap <= 0) {
                    wall_force_[3 * i + static_cast<std::size_t>(w)] = 0;
                    if (slot >= 0) {
                        s.eraseHistory(i, wall_id);
                        slot = -1;
                        shear = Vec3::Zero();
                    }
                    continue;
                }
                Vec3 normal;
                if (w == 0)
                    normal = rho > 0 ? Vec3(-x.x() / rho, -x.y() / rho, 0) : Vec3(1, 0, 0);
                else
                    normal = w == 1 ? Vec3(0, 0, 1) : Vec3(0, 0, -1);
                const Real arm = r - 0.5 * overlap;
                PairKinematics k;
                k.overlap = overlap;
                k.normal = normal;
                k.relative_velocity = s.velocity[i] - arm * s.omega[i].cross(normal);
                k.effective_radius = r;
                k.effective_mass = s.mass[i];
                k.relative_spin = s.omega[i];
                if (slot < 0) {
                    slot = static_cast<std::int8_t>(s.insertHistory(i, wall_id));
                    shear = Vec3::Zero();
                    ++statistics_.wall_contacts_started;
                    const Real v_n = k.relative_velocity.dot(normal);
                    statistics_.impact_energy += 0.5 * k.effective_mass * v_n * v_n;
                    checkImpact(k.effective_mass, r,
                                wall_table_[static_cast<std::size_t>(w) * num_species_ + sp]
                                    .effective_youngs,
                                v_n, i, -1 - w);
                }
                const PairConstants& c = wallConstants(i, static_cast<std::size_t>(w));
                const ContactForce f = Contact::force(k, c, dt, shear);
                force += f.normal + f.tangential;
                wall_force_[3 * i + static_cast<std::size_t>(w)] = (f.normal + f.tangential).norm();
                torque +=
                    -arm * normal.cross(f.tangential) + Rolling::torque(k, c, f.normal.dot(normal));
                largest_ratio = std::max(largest_ratio, overlap / r);
            }
        }
        // Only the live entries: no test of active_, which goes at random in a large bed.
        for (std::size_t e = accumulation_start_[i]; e < live_end_[i]; ++e) {
            const auto p = static_cast<std::size_t>(accumulation_[e].pair);
            const PairResult& result = results_[p];
            const Real pair_arm = r - 0.5 * result.overlap;
            const Vec3 rolling =
                std::is_same_v<Rolling, NoRolling> ? Vec3::Zero().eval() : rolling_torque_[p];
            // j's share is −force, and its rolling torque is −rolling: the sign bit flipped
            // (exact), where a branch on is_j went at random in a large bed.
            const std::uint64_t flip = static_cast<std::uint64_t>(accumulation_[e].is_j) << 63;
            const auto flipped = [flip](Real value) {
                return std::bit_cast<Real>(std::bit_cast<std::uint64_t>(value) ^ flip);
            };
            force += Vec3(flipped(result.force.x()), flipped(result.force.y()),
                          flipped(result.force.z()));
            if constexpr (std::is_same_v<Rolling, NoRolling>)
                torque += -pair_arm * result.lever;
            else
                torque += -pair_arm * result.lever +
                          Vec3(flipped(rolling.x()), flipped(rolling.y()), flipped(rolling.z()));
        }
        s.force[i] = force;
        s.torque[i] = torque;
    }
    statistics_.largest_overlap_ratio = largest_ratio;
    history_stored_ = false;
    contacts_kept_ = false;
    forces_current_ = true;
}

void DemSystem::checkImpact(Real effective_mass, Real effective_radius, Real effective_youngs,
                            Real normal_speed, std::size_t i, std::ptrdiff_t partner) {
    const Real speed = std::abs(normal_speed);
    if (!unresolved_impact_.empty() || !(speed > 0))
        return;
    const Real contact_time =
        hertzContactTime(effective_mass, effective_radius, effective_youngs, speed);
    const Real dt = settings_.time_step;
    if (dt <= settings_.impact_guard_fraction * contact_time)
        return;
    std::ostringstream out;
    out.precision(4);
    static const char* const wall_names[3] = {"the tube wall", "the bottom wall", "the top wall"};
    out << "DEM stopped at DEM time " << time_
        << " s (from the insertion): a collision the step cannot resolve, between "
        << describe(store_, i, settings_.gravity.norm()) << " and "
        << (partner >= 0
                ? describe(store_, static_cast<std::size_t>(partner), settings_.gravity.norm())
                : std::string(wall_names[-1 - partner]))
        << " at impact speed " << speed << " m/s: Hertz contact time " << contact_time
        << " s, dt/T_H = " << dt / contact_time
        << " > impact_guard_fraction = " << settings_.impact_guard_fraction
        << " (a collision in fewer steps gains or loses energy at random); time.dem_dt must be "
           "at most "
        << settings_.impact_guard_fraction * contact_time << " s for this impact";
    unresolved_impact_ = out.str();
    unresolved_impact_ids_ = {store_.id[i]};
    if (partner >= 0)
        unresolved_impact_ids_.push_back(store_.id[static_cast<std::size_t>(partner)]);
}

void DemSystem::checkGuards() const {
    const auto& s = store_;
    if (!unresolved_impact_.empty())
        throw ParticleFault(unresolved_impact_, unresolved_impact_ids_);
    if (statistics_.largest_overlap_ratio > settings_.overlap_guard_fraction)
        reportOverlap();
    for (std::size_t i = 0; i < s.numOwned(); ++i) {
        const Real sum = s.position[i].sum() + s.velocity[i].sum() + s.omega[i].sum() +
                         s.force[i].sum() + s.torque[i].sum();
        if (!std::isfinite(sum))
            throw ParticleFault(
                "DEM stopped at DEM time " + std::to_string(time_) +
                    " s (from the insertion): non-finite position, velocity, spin, force or "
                    "torque of " +
                    describe(s, i, settings_.gravity.norm()),
                {s.id[i]});
    }
}

void DemSystem::reportOverlap() const {
    const auto& s = store_;
    const Real limit = settings_.overlap_guard_fraction;
    std::ostringstream out;
    out.precision(4);
    out << "DEM stopped at DEM time " << time_
        << " s (from the insertion): overlap beyond overlap_guard_fraction = " << limit
        << " of the radius (criterion δ/min(r_i, r_j) > " << limit
        << "; the step may be too long for the impact speeds, or particles were placed "
           "overlapping):";
    int reported = 0;
    std::vector<GlobalId> named;
    for (std::size_t p = 0; p < pairs_.size() && reported < 10; ++p) {
        const auto a = static_cast<std::size_t>(pairs_[p].i);
        const auto b = static_cast<std::size_t>(pairs_[p].j);
        const Real overlap = s.radius[a] + s.radius[b] - (s.position[a] - s.position[b]).norm();
        const Real ratio = overlap / std::min(s.radius[a], s.radius[b]);
        if (ratio > limit) {
            out << "\n  δ/r = " << ratio << " between " << describe(s, a, settings_.gravity.norm())
                << " and " << describe(s, b, settings_.gravity.norm());
            named.push_back(s.id[a]);
            named.push_back(s.id[b]);
            ++reported;
        }
    }
    for (std::size_t i = 0; i < s.numOwned() && reported < 10; ++i) {
        const Real r = s.radius[i];
        const std::array<Real, 3> wall_overlaps = wallOverlaps(i);
        const char* names[3] = {"tube wall", "bottom wall", "top wall"};
        for (int w = 0; w < 3; ++w)
            if (wall_overlaps[w] / r > limit) {
                out << "\n  δ/r = " << wall_overlaps[w] / r << " between "
                    << describe(s, i, settings_.gravity.norm()) << " and the " << names[w];
                named.push_back(s.id[i]);
                ++reported;
            }
    }
    throw ParticleFault(out.str(), named);
}

Real DemSystem::kineticEnergy() const {
    Real e = 0;
    for (std::size_t i = 0; i < store_.numOwned(); ++i)
        e += 0.5 * store_.mass[i] * store_.velocity[i].squaredNorm() +
             0.5 * store_.inertia[i] * store_.omega[i].squaredNorm();
    return e;
}

Real DemSystem::contactEnergy() const {
    const auto& s = store_;
    Real e = 0;
    const std::size_t num_owned = s.numOwned();
    for (const Pair& pair : pairs_) {
        const auto a = static_cast<std::size_t>(pair.i);
        const auto b = static_cast<std::size_t>(pair.j);
        const Real touch = s.radius[a] + s.radius[b];
        const Real overlap = touch - (s.position[a] - s.position[b]).norm();
        if (overlap <= 0)
            continue;
        const Real share = (a < num_owned ? 0.5 : 0.0) + (b < num_owned ? 0.5 : 0.0);
        e += share * HertzMindlin::normalEnergy(overlap, pair_constants_[pair.constants]);
    }
    for (std::size_t i = 0; i < num_owned; ++i) {
        const std::array<Real, 3> wall_overlaps = wallOverlaps(i);
        for (std::size_t w = 0; w < 3; ++w)
            if (wall_overlaps[w] > 0)
                e += HertzMindlin::normalEnergy(wall_overlaps[w], wallConstants(i, w));
    }
    return e;
}

Real DemSystem::gravitationalEnergy() const {
    Real e = 0;
    for (std::size_t i = 0; i < store_.numOwned(); ++i)
        e -= store_.mass[i] * species_gravity_[static_cast<std::size_t>(store_.species[i] - 1)].dot(
                                  store_.position[i]);
    return e;
}

} // namespace tubebed::dem
