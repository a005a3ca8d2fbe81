// Names of the scheme choices and range checks of the fluid settings.
#include "fluid/settings.hpp"

#include "core/error.hpp"

#include <array>
#include <cmath>
#include <string>
#include <utility>

namespace tubebed::fluid {

namespace {

template <typename Enum, std::size_t N>
Enum fromName(std::string_view text, const std::array<std::pair<Enum, std::string_view>, N>& table,
              std::string_view what) {
    std::string valid;
    for (const auto& [value, entry] : table) {
        if (entry == text)
            return value;
        valid += (valid.empty() ? "" : ", ") + std::string(entry);
    }
    throw InputError("unknown " + std::string(what) + " '" + std::string(text) +
                     "' (valid: " + valid + ")");
}

constexpr std::array<std::pair<ConvectionScheme, std::string_view>, 4> convection_names{
    {{ConvectionScheme::upwind, "upwind"},
     {ConvectionScheme::linear, "linear"},
     {ConvectionScheme::linear_upwind, "linear_upwind"},
     {ConvectionScheme::limited_linear, "limited_linear"}}};
constexpr std::array<std::pair<PressurePreconditioner, std::string_view>, 3> preconditioner_names{
    {{PressurePreconditioner::automatic, "auto"},
     {PressurePreconditioner::extruded, "extruded"},
     {PressurePreconditioner::petsc, "petsc"}}};
constexpr std::array<std::pair<InletProfile, std::string_view>, 2> profile_names{
    {{InletProfile::uniform, "uniform"}, {InletProfile::parabolic, "parabolic"}}};
constexpr std::array<std::pair<MomentumSolver, std::string_view>, 2> momentum_names{
    {{MomentumSolver::gauss_seidel, "gauss_seidel"}, {MomentumSolver::petsc, "petsc"}}};

template <typename Enum, std::size_t N>
std::string_view toName(Enum value, const std::array<std::pair<Enum, std::string_view>, N>& table) {
    for (const auto& [entry, text] : table)
        if (entry == value)
            return text;
    return "unknown";
}

void require(bool condition, const std::string& message) {
    if (!condition)
        throw InputError("fluid settings: " + message);
}

} // namespace

std::string_view name(ConvectionScheme scheme) {
    return toName(scheme, convection_names);
}
std::string_view name(InletProfile profile) {
    return toName(profile, profile_names);
}
std::string_view name(MomentumSolver solver) {
    return toName(solver, momentum_names);
}
ConvectionScheme convectionSchemeFromName(std::string_view text) {
    return fromName(text, convection_names, "convection scheme");
}
InletProfile inletProfileFromName(std::string_view text) {
    return fromName(text, profile_names, "inlet profile");
}
PressurePreconditioner pressurePreconditionerFromName(std::string_view text) {
    return fromName(text, preconditioner_names, "fluid.pressure_preconditioner");
}
std::string_view name(PressurePreconditioner preconditioner) {
    return toName(preconditioner, preconditioner_names);
}
MomentumSolver momentumSolverFromName(std::string_view text) {
    return fromName(text, momentum_names, "momentum solver");
}

void FluidSettings::validate() const {
    require(density > 0 && std::isfinite(density), "density must be > 0");
    require(viscosity > 0 && std::isfinite(viscosity), "viscosity must be > 0");
    require(gravity.allFinite(), "gravity must be finite");
    require(inlet_velocity >= 0 && std::isfinite(inlet_velocity), "inlet velocity must be ≥ 0");
    require(dt > 0 && std::isfinite(dt), "dt must be > 0");
    require(n_correctors >= 1, "at least one PISO corrector");
    require(n_non_orth_correctors >= 0, "non-orthogonal correctors must be ≥ 0");
    require(pressure_absolute_tolerance > 0, "pressure absolute tolerance must be > 0");
    require(pressure_relative_tolerance >= 0 && pressure_relative_tolerance < 1,
            "pressure relative tolerance must be in [0, 1)");
    require(pressure_final_relative_tolerance >= 0 && pressure_final_relative_tolerance < 1,
            "pressure final relative tolerance must be in [0, 1)");
    require(pressure_max_iterations >= 1, "pressure max iterations must be ≥ 1");
    require(pressure_rebuild_interval >= 0, "pressure rebuild interval must be ≥ 0");
    require(momentum_absolute_tolerance > 0, "momentum absolute tolerance must be > 0");
    require(momentum_relative_tolerance >= 0 && momentum_relative_tolerance < 1,
            "momentum relative tolerance must be in [0, 1)");
    require(momentum_max_iterations >= 1, "momentum max iterations must be ≥ 1");
}

} // namespace tubebed::fluid
