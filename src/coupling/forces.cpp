// Fluid forces on particles and the single-sphere terminal velocity (see forces.hpp).

#include "coupling/forces.hpp"

#include "core/error.hpp"

#include <string>

namespace tubebed::coupling {

namespace {

template <typename Law>
ParticleFluidForce force(const ForceSettings& s, const Law& law, const FluidAtParticle& fluid,
                         const ParticleState& particle) {
    ParticleFluidForce f;
    const Real volume = particleVolume(particle.diameter);
    DragInput in;
    in.eps = fluid.eps;
    in.slip = fluid.velocity - particle.velocity;
    in.diameter = particle.diameter;
    in.fluid_density = fluid.density;
    in.fluid_viscosity = fluid.viscosity;
    f.drag_coefficient = law(in);
    f.drag = f.drag_coefficient * in.slip;
    if (s.pressure_gradient)
        f.pressure_gradient = -volume * fluid.pressure_gradient;
    if (s.viscous)
        f.viscous = volume * fluid.stress_divergence;
    if (!s.pressure_gradient || s.pressure == PressureKind::modified_pressure)
        f.buoyancy = -fluid.density * volume * s.gravity;
    if (s.virtual_mass) {
        const Real c = s.virtual_mass_form == VirtualMassForm::paper
                           ? s.virtual_mass_coefficient * (1 - fluid.eps)
                           : s.virtual_mass_coefficient;
        f.added_mass = c * fluid.density * volume;
        f.virtual_mass_explicit = f.added_mass * fluid.material_acceleration;
    }
    return f;
}

void checkEps(Real eps, std::size_t index) {
    if (!(eps > 0 && eps <= 1 + 1e-9))
        throw Fault("fluid force: particle " + std::to_string(index) +
                    " sees ε = " + std::to_string(eps) + ", outside (0, 1]");
}

} // namespace

ParticleFluidForce fluidForce(const ForceSettings& settings, const DragLaw& law,
                              const FluidAtParticle& fluid, const ParticleState& particle) {
    return std::visit([&](const auto& l) { return force(settings, l, fluid, particle); }, law);
}

void fluidForces(const ForceSettings& settings, std::span<const FluidAtParticle> fluid,
                 std::span<const ParticleState> particles, std::span<ParticleFluidForce> out) {
    if (fluid.size() != particles.size() || out.size() != particles.size())
        throw InternalError("fluid forces: sizes differ");
    const DragLaw law = makeDragLaw(settings.drag);
    std::visit(
        [&](const auto& l) {
            for (std::size_t i = 0; i < particles.size(); ++i) {
                checkEps(fluid[i].eps, i);
                out[i] = force(settings, l, fluid[i], particles[i]);
            }
        },
        law);
}

Real terminalVelocity(const DragLaw& law, Real diameter, Real particle_density, Real fluid_density,
                      Real fluid_viscosity, Real gravity, Real eps) {
    const Real weight = (particle_density - fluid_density) * particleVolume(diameter) * gravity;
    if (!(weight > 0))
        throw InputError("terminal velocity: the particle must be denser than the fluid");
    auto excess = [&](Real v) {
        DragInput in;
        in.eps = eps;
        in.slip = Vec3(0, 0, v);
        in.diameter = diameter;
        in.fluid_density = fluid_density;
        in.fluid_viscosity = fluid_viscosity;
        return dragCoefficient(law, in) * v - weight;
    };
    Real lo = 0, hi = 1;
    while (excess(hi) < 0)
        hi *= 2;
    while (hi - lo > 1e-12 * hi) {
        const Real mid = 0.5 * (lo + hi);
        (excess(mid) < 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

} // namespace tubebed::coupling
