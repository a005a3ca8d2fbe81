#pragma once
// Rolling resistance laws (the paper uses none; off by default).
//   NoRolling: no torque.
//   ConstantTorque: the constant directional torque model (Ai et al., Powder Technol. 206
//     (2011) 269, model A): M_r = −μ_r R* |F_n| ω_rel/|ω_rel| on particle i, ω_rel = ω_i − ω_j.
//     It resists rolling with a torque of fixed size; it can make a resting sphere rock by one
//     step's spin, which is why it is opt-in.

#include "dem/contact/kinematics.hpp"

namespace tubebed::dem {

struct NoRolling {
    static constexpr const char* name = "none";
    static Vec3 torque(const PairKinematics&, const PairConstants&, Real) { return Vec3::Zero(); }
};

struct ConstantTorqueRolling {
    static constexpr const char* name = "constant_torque";
    static Vec3 torque(const PairKinematics& k, const PairConstants& c, Real normal_force) {
        if (c.rolling_friction == 0)
            return Vec3::Zero();
        const Real spin = k.relative_spin.norm();
        if (spin == 0)
            return Vec3::Zero();
        return -(c.rolling_friction * k.effective_radius * std::abs(normal_force) / spin) *
               k.relative_spin;
    }
};

} // namespace tubebed::dem
