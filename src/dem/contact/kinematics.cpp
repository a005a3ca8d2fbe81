// Pair constants from two materials (docs/models.md 3.1).
#include "dem/contact/kinematics.hpp"

#include <cmath>

namespace tubebed::dem {

Real restitutionBeta(Real restitution) {
    if (restitution >= 1)
        return 0;
    const Real log_e = std::log(restitution);
    return log_e / std::sqrt(log_e * log_e + constants::pi * constants::pi);
}

PairMaterial combineMaterials(Real youngs_i, Real poisson_i, Real youngs_j, Real poisson_j,
                              Real restitution, Real friction, Real rolling_friction) {
    PairMaterial m;
    m.effective_youngs =
        1 / ((1 - poisson_i * poisson_i) / youngs_i + (1 - poisson_j * poisson_j) / youngs_j);
    m.effective_shear = 1 / (2 * (2 - poisson_i) * (1 + poisson_i) / youngs_i +
                             2 * (2 - poisson_j) * (1 + poisson_j) / youngs_j);
    m.beta = restitutionBeta(restitution);
    m.friction = friction;
    m.rolling_friction = rolling_friction;
    return m;
}

} // namespace tubebed::dem
