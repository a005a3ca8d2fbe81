#pragma once
// The DEM driver for one rank: contact forces, walls, body forces and velocity-Verlet
// integration of the owned particles of a ParticleStore, given current ghosts. It never
// communicates; the caller moves particles between steps:
//
//   dem.initialize();                       // ghosts current: neighbours + forces at t = 0
//   loop:
//     dem.beginStep();                      // half kick + drift of the owned particles
//     if (any rank's dem.needsRebuild()) {  // someone moved more than skin/2
//         dem.storeHistory();               // the pair list's shear history into the store
//         migrate; [dem.sortOwned();] build ghosts (distance interactionRange());
//         dem.rebuildNeighbours();
//     } else {
//         start the gather of ghost positions, velocities, spins;
//         [dem.computeOwnedForces();]       // optional: what needs no ghost, meanwhile
//         finish the gather;
//     }
//     dem.finishStep();                     // forces at the new positions + half kick + guards
//
// Cross-rank pairs are computed on both ranks, with no reverse (scatter-add) exchange: each pair
// is evaluated with the lower global id as "i", from identical inputs, and each particle sums
// its contacts in ascending partner id, so every owned particle gets bit-for-bit the force it
// would get on one rank, whatever the partition. The shear history of a pair is kept by both
// particles, in that same orientation. Between rebuilds the shear displacements live in the
// pair list (and a per-particle list for the walls), read and written in the order of the
// loops, not in the store's 16 slots a particle; storeHistory() writes them back, so the store
// is current only after it (migration, reordering, checkpoints). Gravity, stand-in drag, walls and
// the external force (store.external_force, set by the coupling) are applied per particle.
//
// Velocity Verlet: v ← v + ½Δt a; x ← x + Δt v; forces(x, v); v ← v + ½Δt a, with
// a = (F + F_ext)/(m + m_added) and the same for spins with the torques (I = 2/5 m r²).
// Damping, friction and drag see the mid-step velocity, as in LIGGGHTS; that keeps the shear
// displacement (δ_t += v_t Δt) second order like the positions. (A velocity predicted to the
// end of the step makes the tangential rebound first order in Δt: measured, then dropped.)
// Between beginStep() and finishStep() store.velocity is the mid-step velocity (what the
// ghosts carry); after finishStep() positions and velocities belong to the same instant.

#include "dem/contact/hertz_mindlin_block.hpp"
#include "dem/contact_registry.hpp"
#include "dem/integration.hpp"
#include "dem/settings.hpp"
#include "dem/timestep.hpp"
#include "particles/insertion.hpp"
#include "particles/neighbours.hpp"
#include "particles/store.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tubebed::dem {

// Wall ids in the contact history (particle ids are ≥ 0).
inline constexpr GlobalId tube_wall_id = -1;
inline constexpr GlobalId bottom_wall_id = -2;
inline constexpr GlobalId top_wall_id = -3;

struct DemStatistics {
    std::int64_t steps = 0;
    std::int64_t rebuilds = 0;
    std::int64_t contacts_started = 0; // particle-particle (counted where the lower id is owned)
    std::int64_t wall_contacts_started = 0;
    Real impact_energy = 0;          // Σ ½ m* v_n² at the start of those (and wall) contacts, J
    Real largest_overlap_ratio = 0;  // max δ/min(r) seen in the last step
    std::size_t candidate_pairs = 0; // in the current Verlet list
};

// Since the neighbour lists were built: the largest displacement of an owned particle, m, and
// the largest speed now, m/s (both 0 without particles).
struct MotionSinceRebuild {
    Real displacement = 0;
    Real speed = 0;
};

// How many sub-steps after this one may skip the rebuild check (needsRebuild) over every rank,
// from the largest displacement and speed of all particles: while no particle can have moved
// more than half the skin, taking its speed as at most twice the fastest one's plus 0.05 m/s
// (a collision of the heavier bead with the lighter one gives at most 1.46 times, the held
// fluid force a few mm/s over `most` sub-steps). 0: a particle is beyond it now, rebuild.
int subStepsWithoutRebuildCheck(const MotionSinceRebuild& motion, Real skin, Real time_step,
                                int most);

// The rebuild check of a sub-step loop, which takes an allreduce: made every sub-step it cost
// more than the check. Each sub-step, after beginStep():
//   bool rebuild = false;
//   if (schedule.checkDue())   // else no particle can have crossed half the skin yet
//       rebuild = schedule.rebuildAfter(maxima over the ranks of motionSinceRebuild(), ...);
class RebuildSchedule {
public:
    static constexpr int most_unchecked = 50; // sub-steps between checks at most

    bool checkDue() {
        if (unchecked_ == 0)
            return true;
        --unchecked_;
        return false;
    }
    // With the largest displacement and speed over all ranks: whether to rebuild now.
    bool rebuildAfter(const MotionSinceRebuild& largest, Real skin, Real time_step) {
        unchecked_ = subStepsWithoutRebuildCheck(largest, skin, time_step, most_unchecked);
        return unchecked_ == 0;
    }

private:
    int unchecked_ = 0;
};

class DemSystem {
public:
    // Validates the settings, checks the time step (InputError unless accepted) and selects
    // the contact laws. The store is used, not owned; it may already hold particles.
    DemSystem(const DemSettings& settings, const TubeWalls& walls, particles::ParticleStore& store);

    // Owned particles for placed spheres (mass, inertia from their species), ids from first_id.
    static void addParticles(particles::ParticleStore& store, const DemSettings& settings,
                             const std::vector<particles::PlacedSphere>& spheres,
                             GlobalId first_id);
    // Random insertion of settings.insertion (the batches in order) into the tube, as owned
    // particles with ids first_id, first_id + 1, ... (call on one rank, then migrate).
    static void insertParticles(particles::ParticleStore& store, const DemSettings& settings,
                                const TubeWalls& walls, GlobalId first_id = 0);

    void initialize();
    void beginStep();
    // Local: has an owned particle moved more than half the skin since the last rebuild?
    bool needsRebuild() const;
    // Local (owned particles); with subStepsWithoutRebuildCheck over the ranks' maxima.
    MotionSinceRebuild motionSinceRebuild() const;
    // Writes the shear history the pair list carries into the store's history columns. Before
    // the store's particles move, are reordered or have their history read; rebuildNeighbours()
    // refuses to run without it after a step. Idempotent.
    void storeHistory() const;
    void rebuildNeighbours();
    // Optional, between beginStep() and finishStep() when the lists were not rebuilt: the part of
    // the force computation that reads no ghost (the pairs of two owned particles), so that it
    // can run while the ghosts are refreshed; finishStep() then does the rest (the pairs with a
    // ghost, the walls and body forces, the sums). The same numbers either way. No rebuild or
    // new step may come between it and finishStep().
    void computeOwnedForces();
    void finishStep();
    // One whole step for a single rank without ghosts (sorts the particles at each rebuild).
    void step();
    // Optional, for memory locality: reorders the owned particles bin by bin. Only while there
    // are no ghosts, i.e. after migration and before the ghost plan is built (the plan holds
    // owned indices).
    void sortOwned();

    // Ghost distance the caller must use: every particle within it may touch an owned one
    // before the next rebuild (2 r_max + skin).
    Real interactionRange() const { return 2 * largest_radius_ + settings_.skin; }
    Real timeStep() const { return settings_.time_step; }
    Real time() const { return time_; }
    // A restart: the clock of the run it continues (time and steps taken).
    void setClock(Real time, std::int64_t steps) {
        time_ = time;
        statistics_.steps = steps;
        updateInverseMasses();
    }
    const TimeStepReport& timeStepReport() const { return time_step_report_; }
    const DemStatistics& statistics() const { return statistics_; }
    const DemSettings& settings() const { return settings_; }

    // Diagnostics over the owned particles (sum over ranks for the total):
    Real kineticEnergy() const; // translational + rotational, J
    // Normal elastic energy of the contacts (pairs with a ghost count half), J. The tangential
    // spring energy is left out (it is zero without friction).
    Real contactEnergy() const;
    Real gravitationalEnergy() const; // Σ m g_eff·(−x) with the effective gravity, J
    // The contacts of the last force computation that this rank reports (each contact once over
    // all ranks: a pair where its lower-id particle is owned, a wall contact of an owned
    // particle): the two ids (a wall is tube_wall_id, bottom_wall_id or top_wall_id) and the
    // magnitude of the contact force, N.
    void contacts(std::vector<std::array<GlobalId, 2>>& pairs, std::vector<Real>& force) const;
    // Keeps the contact network of the last force computation by particle id, so that
    // contacts() still reports it after the particles migrate and the lists are rebuilt (until
    // the next force computation).
    void keepContacts();

private:
    struct Pair {
        LocalIndex i = 0; // lower global id
        LocalIndex j = 0;
        std::int8_t slot_i = -1; // history slot in i (if owned) / j (if owned), −1 none
        std::int8_t slot_j = -1;
        std::uint32_t constants = 0; // entry of pair_constants_
    };
    // What each owned partner sums: the torques follow from the lever n × F_t and the overlap
    // (arm = r − δ/2), so a pair stores 56 bytes instead of 72 (a large bed streams them).
    struct PairResult {
        Vec3 force = Vec3::Zero(); // on i
        Vec3 lever = Vec3::Zero(); // n × F_t
        Real overlap = 0;
    };
    struct Accumulation {
        std::int32_t pair = 0;
        std::int8_t is_j = 0;
    };

    template <typename Contact, typename Rolling>
    void computeForcesWith(bool owned_only);
    // The pair half of computeForcesWith, which writes results_, active_ and the pairs' shear:
    // any law, one pair at a time, or Hertz–Mindlin without rolling resistance (the paper's
    // contact) through the block kernel; the same numbers either way.
    template <typename Contact, typename Rolling>
    void pairsOneByOne(Real& largest_ratio);
    // The pairs of two owned particles (ghost_pairs false), or those with a ghost.
    void hertzMindlinPairsInBlocks(Real& largest_ratio, bool ghost_pairs);
    // by_species: every particle has its species' radius and mass, and the blocks hold one
    // species pair each (the list is sorted by it), whose constants and radii the kernel takes
    // once instead of from 7 columns filled per contact.
    template <bool by_species>
    void hertzMindlinPairsInBlocksWith(Real& largest_ratio, bool ghost_pairs);
    // By species, the pairs touching at the last rebuild: blocks of consecutive pairs of one
    // species pair, whose shear the kernel updates in place (hertzMindlinBlockInPlace); the
    // contacts that open since are entries apart, the few that close go by the block path.
    void hertzMindlinTouchingInPlace(Real& largest_ratio, std::size_t begin, std::size_t end);
    void keepResult(std::size_t p, const ContactBlock& block, std::size_t q); // entry q → pair p
    // The walls' part of it, before the per-particle sums: each owned particle's force and
    // torque from its body forces and wall contacts, for the sums to add the pairs to.
    void hertzMindlinWallsInBlocks(Real& largest_ratio);
    template <int wall> // 0 the tube, 1 the bottom, 2 the top
    void hertzMindlinWallInBlocks(Real& largest_ratio);
    void listWallCandidates(); // at a rebuild: wall_candidates_
    // δ of owned particle i with the tube, the bottom and the top (negative: the gap).
    std::array<Real, 3> wallOverlaps(std::size_t i) const;
    PairKinematics pairKinematics(std::size_t a, std::size_t b, const Vec3& separation,
                                  Real distance_squared, Real touch) const;
    // Whether candidate p touches (δ > 0); if not, ends its contact and marks it inactive.
    bool stillTouching(std::size_t p, Real distance_squared, Real touch);
    void markApart(std::size_t p); // its second half
    // r_a + r_b of a species pair, and its square (uniform species).
    struct SpeciesTouch {
        Real distance = 0;
        Real squared = 0;
    };
    std::vector<SpeciesTouch> species_touch_;
    // A contact's end clears its history (the pair has one); its start opens one (in each owned
    // partner), counts it and checks that the step resolves its impact.
    void endPairContact(std::size_t p, std::size_t a, std::size_t b);
    // Pair p becomes a contact the sums add, or stops being one: active_ and the live entries
    // of its owned partners (a rare event; the list stays in ascending partner id).
    void setActive(std::size_t p, bool active);
    GlobalId partnerOf(const Accumulation& entry) const;
    void startPairContact(std::size_t p, std::size_t a, std::size_t b, const PairKinematics& k,
                          Real touch);
    // All of the force computation, or (owned_only) the part computeOwnedForces() takes.
    void computeForces(bool owned_only = false);
    bool owned_forces_done_ = false; // computeOwnedForces() ran for this step
    Real owned_largest_ratio_ = 0;   // its largest overlap ratio
    KickColumns kickColumns();       // the owned particles' columns for halfKick (integration.hpp)
    void updateParticleConstants();  // per owned particle, after every reordering
    void updateInverseMasses();      // zero for a species not yet released
    template <typename Contact>
    void updatePairConstants();
    void checkGuards() const; // throws Fault naming what went wrong
    // At a contact's onset: notes it (for checkGuards) when the step cannot resolve the
    // collision at its impact speed (impact_guard_fraction). partner: a particle's index, or
    // −1 − w for wall w.
    void checkImpact(Real effective_mass, Real effective_radius, Real effective_youngs,
                     Real normal_speed, std::size_t i, std::ptrdiff_t partner);
    [[noreturn]] void reportOverlap() const;
    const PairMaterial& pairMaterial(std::int32_t species_i, std::int32_t species_j) const {
        return pair_table_[static_cast<std::size_t>(species_i - 1) * num_species_ +
                           static_cast<std::size_t>(species_j - 1)];
    }

    DemSettings settings_;
    TubeWalls walls_;
    particles::ParticleStore& store_;
    TimeStepReport time_step_report_;
    ContactLaw contact_law_;
    RollingLaw rolling_law_;
    std::size_t num_species_ = 0;
    std::vector<PairMaterial> pair_table_;  // species × species
    std::vector<PairMaterial> wall_table_;  // 3 walls × species
    std::vector<Vec3> species_gravity_;     // effective gravity per species
    std::vector<Real> species_drag_;        // N s/m, 0 when the stand-in is off
    std::vector<Real> species_mass_factor_; // (m + m_added)/m
    Real largest_radius_ = 0;
    Real time_ = 0;
    Real next_release_ = 0; // the next species release after the inverse masses were set, s
    DemStatistics statistics_;
    std::string unresolved_impact_; // the first collision of the step the step cannot resolve
    std::vector<GlobalId> unresolved_impact_ids_; // its particles (one, at a wall)

    particles::VerletList verlet_;
    // Those touching at the last rebuild first, each group by species pair (rebuildNeighbours).
    std::vector<Pair> pairs_;
    // δ_t of each pair's live contact (the store's copy: storeHistory; zero for a pair apart),
    // apart from the pairs so that the many candidates apart are read at 16 bytes each, and as
    // one column per component so that the kernel updates a run of pairs in place.
    std::array<std::vector<Real>, 3> shear_;
    Vec3 shearOf(std::size_t p) const { return Vec3(shear_[0][p], shear_[1][p], shear_[2][p]); }
    void setShear(std::size_t p, const Vec3& shear) {
        for (std::size_t k = 0; k < 3; ++k)
            shear_[k][p] = shear[static_cast<Eigen::Index>(k)];
    }
    std::size_t touching_end_ = 0; // the pairs touching at the last rebuild: [0, touching_end_)
    // Both the touching and the apart group list the pairs of two owned particles first, those
    // with a ghost after: the first touching ones are [0, touching_owned_end_), the first runs
    // apart [0, apart_runs_owned_end_).
    std::size_t touching_owned_end_ = 0;
    std::size_t apart_runs_owned_end_ = 0;
    // The pairs apart at the last rebuild, in runs of one species pair (the runs of two owned
    // particles first, then those with a ghost), each run in ascending
    // order of the pair's gap at the rebuild (|x_a − x_b| − r_a − r_b; −∞ for a pair with a
    // contact history, whose end the loop must record). Two particles that have each moved less
    // than u since are still apart if their gap was more than 2u: the pair loop takes only the
    // head of each run that could have closed (closableGap).
    struct ApartRun {
        std::size_t begin = 0, end = 0; // pairs [begin, end)
    };
    std::vector<ApartRun> apart_runs_;
    std::vector<Real> apart_gap_; // of pair touching_end_ + k
    // ≥ the largest coordinate change of any owned particle, and of any ghost, since the rebuild:
    // each only grows until the next rebuild, so that a pair the loop has taken (and may have
    // made a contact) stays taken. A pair of two owned particles is bounded by the first alone,
    // which computeOwnedForces() can take before the ghosts are refreshed.
    Real largest_owned_shift_ = 0;
    Real largest_ghost_shift_ = 0;
    // The gap below which a pair apart at the rebuild may touch now (its run's head): of two
    // owned particles, or (ghost_pairs) of an owned particle and a ghost.
    Real closableGap(bool ghost_pairs);
    std::vector<PairResult> results_;
    std::vector<Vec3> rolling_torque_; // per pair, on i; filled only with a rolling law
    std::vector<std::uint8_t> active_; // per pair: touching at the last force computation
    std::unique_ptr<ContactBlock> contact_block_ = std::make_unique<ContactBlock>();
    // Per owned particle, CSR: its pairs' entries, the live ones (the pairs touching at the last
    // force computation) first, up to live_end_, in ascending partner id, the others after.
    std::vector<std::size_t> accumulation_start_;
    std::vector<Accumulation> accumulation_;
    std::vector<std::size_t> live_end_;
    std::vector<Real> inverse_mass_; // 1/(m + m_added) of the owned particles
    std::vector<Real> inverse_inertia_;
    // Per owned particle, m g_eff of its species (3 a particle) and its stand-in drag β, so
    // that the body forces are one loop without a lookup (bodyForces).
    std::vector<Real> body_weight_;
    std::vector<Real> body_drag_;
    // The law's constants of the pairs: one per species pair when every particle of a species
    // has its radius and mass (a small table the loop keeps in cache), else one per pair.
    std::vector<PairConstants> pair_constants_;
    // Likewise for the walls: per wall and species, else 3 per owned particle (tube, bottom, top).
    std::vector<PairConstants> wall_constants_;
    bool uniform_species_ = false;
    const PairConstants& wallConstants(std::size_t particle, std::size_t wall) const {
        return uniform_species_
                   ? wall_constants_[wall * num_species_ +
                                     static_cast<std::size_t>(store_.species[particle] - 1)]
                   : wall_constants_[3 * particle + wall];
    }
    std::vector<std::int8_t> wall_slot_; // history slots of the 3 wall contacts, −1 none
    std::vector<Vec3> wall_shear_;       // their δ_t (the store's copy: storeHistory)
    std::vector<Real> wall_force_;       // |F| of the 3 wall contacts per owned particle
    // Per wall (tube, bottom, top), the owned particles that may touch it before the next
    // rebuild (those touching it at the rebuild first, each group by species), for
    // hertzMindlinWallsInBlocks.
    std::array<std::vector<std::uint32_t>, 3> wall_candidates_;
    std::vector<Real> largest_wall_overlap_; // per species, in the wall pass
    std::unique_ptr<WallContactBlock> wall_block_ = std::make_unique<WallContactBlock>();
    mutable bool history_stored_ = true;              // the store's history is the pair list's
    std::vector<std::array<GlobalId, 2>> kept_pairs_; // keepContacts()
    std::vector<Real> kept_force_;
    bool contacts_kept_ = false;
    bool forces_current_ = false; // the pair and wall results are those of the current lists
};

} // namespace tubebed::dem
