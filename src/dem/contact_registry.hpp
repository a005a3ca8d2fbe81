#pragma once
// The one place that maps model names to contact and rolling laws. A run picks its laws once
// (makeContactLaw, makeRollingLaw) and the pair loop is instantiated for that pair of types
// through a single std::visit outside the loop. To add a law: write a struct with a static
// `name` and the kernel (see contact/hertz_mindlin.hpp), add it to the variant and to the
// table in contact_registry.cpp.

#include "dem/contact/hertz_mindlin.hpp"
#include "dem/contact/rolling.hpp"

#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tubebed::dem {

using ContactLaw = std::variant<HertzMindlin>;
using RollingLaw = std::variant<NoRolling, ConstantTorqueRolling>;

// Throw InputError listing the valid names when `name` is unknown.
ContactLaw makeContactLaw(std::string_view name);
RollingLaw makeRollingLaw(std::string_view name);

std::vector<std::string> contactLawNames();
std::vector<std::string> rollingLawNames();

} // namespace tubebed::dem
