// Registry of contact and rolling laws: name → law, and the lists of valid names.
#include "dem/contact_registry.hpp"

#include "core/error.hpp"

#include <array>
#include <functional>

namespace tubebed::dem {

namespace {

template <typename Variant>
struct Row {
    const char* name;
    Variant (*make)();
};

// One row per law: add a row here (and the type to the variant) to make a law selectable.
const std::array contact_rows = {
    Row<ContactLaw>{HertzMindlin::name, [] { return ContactLaw{HertzMindlin{}}; }},
};
const std::array rolling_rows = {
    Row<RollingLaw>{NoRolling::name, [] { return RollingLaw{NoRolling{}}; }},
    Row<RollingLaw>{ConstantTorqueRolling::name,
                    [] { return RollingLaw{ConstantTorqueRolling{}}; }},
};

template <typename Rows>
auto lookup(const Rows& rows, std::string_view name, const char* what) {
    for (const auto& row : rows)
        if (name == row.name)
            return row.make();
    std::string valid;
    for (const auto& row : rows)
        valid += std::string(valid.empty() ? "" : ", ") + row.name;
    throw InputError(std::string("unknown ") + what + " '" + std::string(name) +
                     "' (valid: " + valid + ")");
}

template <typename Rows>
std::vector<std::string> names(const Rows& rows) {
    std::vector<std::string> out;
    for (const auto& row : rows)
        out.emplace_back(row.name);
    return out;
}

} // namespace

ContactLaw makeContactLaw(std::string_view name) {
    return lookup(contact_rows, name, "contact model");
}
RollingLaw makeRollingLaw(std::string_view name) {
    return lookup(rolling_rows, name, "rolling model");
}
std::vector<std::string> contactLawNames() {
    return names(contact_rows);
}
std::vector<std::string> rollingLawNames() {
    return names(rolling_rows);
}

} // namespace tubebed::dem
