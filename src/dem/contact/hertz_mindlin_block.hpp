#pragma once
// HertzMindlin::force for a block of particle pairs at once, as columns. The pair loop spends
// its time in the kernel's chain of square roots and divisions; taken one pair at a time
// they wait on each other, and a block lets the CPU's vector units take several pairs a
// step. The operations are the scalar kernel's, in its order and without contraction into
// fused multiply-adds, so each pair gets bit for bit what HertzMindlin::force gives it
// (test_dem_kernels checks that over sticking, sliding and turning contacts): the branches
// become selects. The pair's kinematics (normal, overlap, relative velocity) are formed here
// too, from the two particles' states, exactly as the pair loop forms them.

#include "core/types.hpp"
#include "dem/contact/kinematics.hpp"

#include <cstddef>
#include <cstdint>

namespace tubebed::dem {

// The columns the law itself reads and writes, shared by both blocks.
struct LawColumns {
    static constexpr std::size_t capacity = 64;
    Real stiffness_n[capacity]; // the contact's PairConstants
    Real stiffness_t[capacity];
    Real damping_n[capacity];
    Real damping_t[capacity];
    Real friction[capacity];
    Real shear[3][capacity]; // δ_t, updated in place
    Real force[3][capacity]; // output: on the particle (a), normal + tangential

    void setConstants(std::size_t q, const PairConstants& c) {
        stiffness_n[q] = c.stiffness_n;
        stiffness_t[q] = c.stiffness_t;
        damping_n[q] = c.damping_n;
        damping_t[q] = c.damping_t;
        friction[q] = c.friction;
    }
    void setLaw(std::size_t q, const PairConstants& c, const Vec3& shear_displacement) {
        setConstants(q, c);
        for (int k = 0; k < 3; ++k)
            shear[k][q] = shear_displacement[k];
    }
    Vec3 shearOf(std::size_t q) const { return Vec3(shear[0][q], shear[1][q], shear[2][q]); }
    Vec3 forceOf(std::size_t q) const { return Vec3(force[0][q], force[1][q], force[2][q]); }
};

struct ContactBlock : LawColumns {
    // Inputs, per pair (a: the lower id, b: its partner).
    Real separation[3][capacity]; // x_a − x_b, m
    Real distance_squared[capacity];
    Real radius_a[capacity];
    Real radius_b[capacity];
    Real velocity_difference[3][capacity]; // v_a − v_b
    Real omega_a[3][capacity];
    Real omega_b[3][capacity];
    Vec3 separationOf(std::size_t q) const {
        return Vec3(separation[0][q], separation[1][q], separation[2][q]);
    }
    // Outputs.
    Real lever[3][capacity]; // n × F_t
    Real overlap[capacity];
    Real overlap_ratio[capacity]; // δ / min(r_a, r_b)
    // hertzMindlinBlockInPlace's: 1 for an entry that touches, 0 for one apart (as wide as the
    // other columns: the vectorizer takes as many entries a step as the narrowest type has
    // lanes, and more spilled the registers).
    std::int64_t touching[capacity];
};

// Contacts of particles with a wall: the same law, with the wall loop's kinematics.
struct WallContactBlock : LawColumns {
    // Inputs, per contact.
    // The unit normal from the wall towards the particle is normal / normal_length, divided here
    // (vectorized) rather than in the wall loop: (−x, −y, 0) over ρ for the tube, (0, 0, ±1)
    // over 1 for the bottom and top.
    Real normal[3][capacity];
    Real normal_length[capacity];
    Real overlap[capacity]; // m
    Real radius[capacity];
    Real velocity[3][capacity];
    Real omega[3][capacity];
    // Outputs.
    Real torque[3][capacity]; // −(r − δ/2) n × F_t
    Real force_magnitude[capacity];
};

// The first `count` entries of the block (count ≤ capacity); dt: the DEM step (s).
void hertzMindlinBlock(ContactBlock& block, std::size_t count, Real dt);
// The same where every entry has one pair of species of uniform radius: the constants and radii
// are given once, and the block's columns for them are not read. overlap_ratio is not written:
// the largest δ over min(r_a, r_b) is the largest overlap's, one division for the block (a
// correctly rounded quotient grows with its numerator).
void hertzMindlinBlock(ContactBlock& block, std::size_t count, Real dt,
                       const PairConstants& constants, Real radius_a, Real radius_b);
// The shared-constants form for consecutive pairs whose shear displacements stay where they are:
// entry q's is shear[0..2][q], read and updated there (the block's shear columns are not used).
// An entry apart (touching[q] == 0) keeps its shear and gets zero force, lever and overlap.
// Returns the largest δ of those touching (0 if none).
Real hertzMindlinBlockInPlace(ContactBlock& block, std::size_t count, Real dt,
                              const PairConstants& constants, Real radius_a, Real radius_b,
                              Real* const shear[3]);
void hertzMindlinWallBlock(WallContactBlock& block, std::size_t count, Real dt);
// The same where every entry has one species of uniform radius: its constants and radius are
// given once, and the block's columns for them are not read.
void hertzMindlinWallBlock(WallContactBlock& block, std::size_t count, Real dt,
                           const PairConstants& constants, Real radius);

} // namespace tubebed::dem
