// Momentum exchange sources and the balance check (see exchange.hpp).

#include "coupling/exchange.hpp"

#include "core/error.hpp"

#include <sstream>

namespace tubebed::coupling {

void depositMomentumExchange(const VoidFraction& void_fraction, const CouplingCells& cells,
                             std::span<const ParticleFluidForce> forces,
                             std::span<const ParticleState> particles, MomentumSources& sources) {
    const std::size_t n = forces.size();
    if (particles.size() != n)
        throw InternalError("momentum exchange: sizes differ");
    constexpr int components = 7; // β, β v (3), −F_vm (3): one filter pass for all
    std::vector<Real> per_particle(n * components);
    for (std::size_t i = 0; i < n; ++i) {
        Real* row = &per_particle[i * components];
        const Real beta = forces[i].drag_coefficient;
        const Vec3 reaction =
            -(forces[i].virtual_mass_explicit - forces[i].added_mass * particles[i].acceleration);
        row[0] = beta;
        for (int j = 0; j < 3; ++j) {
            row[1 + j] = beta * particles[i].velocity[j];
            row[4 + j] = reaction[j];
        }
    }
    const auto local = static_cast<std::size_t>(cells.numLocal());
    std::vector<Real> per_cell(local * components);
    void_fraction.depositInterleaved(per_particle, per_cell, components);
    sources.drag_coefficient.assign(local, 0.0);
    sources.particle_velocity.assign(local, Vec3::Zero());
    sources.explicit_force.assign(local, Vec3::Zero());
    sources.cells_without_drag = 0;
    for (std::size_t c = 0; c < local; ++c) {
        const Real* row = &per_cell[c * components];
        const Real v = cells.volume(static_cast<LocalIndex>(c));
        const Vec3 beta_v(row[1], row[2], row[3]);
        sources.explicit_force[c] = Vec3(row[4], row[5], row[6]) / v;
        if (row[0] > 0) {
            sources.drag_coefficient[c] = row[0] / v;
            sources.particle_velocity[c] = beta_v / row[0];
        } else {
            sources.explicit_force[c] += beta_v / v;
            if (row[0] != 0 && c < static_cast<std::size_t>(cells.numOwned()))
                ++sources.cells_without_drag;
        }
    }
}

MomentumBalance momentumBalance(const parallel::Communicator& comm, const CouplingCells& cells,
                                std::span<const ParticleFluidForce> forces,
                                std::span<const ParticleState> particles,
                                const MomentumSources& sources,
                                std::span<const Vec3> fluid_velocity) {
    MomentumBalance balance;
    Vec3 on_particles = Vec3::Zero();
    for (std::size_t i = 0; i < forces.size(); ++i)
        on_particles += forces[i].exchanged(particles[i].acceleration);
    Vec3 on_fluid = Vec3::Zero();
    for (std::size_t c = 0; c < static_cast<std::size_t>(cells.numOwned()); ++c) {
        const Real k = sources.drag_coefficient[c];
        on_fluid +=
            cells.volume(static_cast<LocalIndex>(c)) *
            (k * (sources.particle_velocity[c] - fluid_velocity[c]) + sources.explicit_force[c]);
    }
    balance.on_particles = comm.sum(on_particles);
    balance.on_fluid = comm.sum(on_fluid);
    const Real scale = balance.on_particles.norm();
    balance.relative_imbalance =
        scale > 0 ? (balance.on_particles + balance.on_fluid).norm() / scale : 0.0;
    return balance;
}

std::string MomentumBalance::format() const {
    std::ostringstream out;
    out.precision(9);
    out << "momentum exchange: particles (" << on_particles.transpose() << ") N, fluid ("
        << on_fluid.transpose() << ") N, relative imbalance " << relative_imbalance;
    return out.str();
}

} // namespace tubebed::coupling
