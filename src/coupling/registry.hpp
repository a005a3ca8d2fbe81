#pragma once
// A model family's name table: case-file name → enum, with a one-line description. Each family
// has exactly one table (void_fraction_registry.cpp, drag_registry.cpp); the same table gives
// the valid names for error messages, so no other code compares model names.

#include "core/error.hpp"

#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace tubebed::coupling {

template <typename Enum>
class ModelRegistry {
public:
    struct Entry {
        std::string_view name;
        Enum value;
        std::string_view description;
    };

    ModelRegistry(std::string_view family, std::initializer_list<Entry> entries)
        : family_(family), entries_(entries) {}

    std::string_view family() const { return family_; }
    const std::vector<Entry>& entries() const { return entries_; }

    // Throws InputError naming the valid choices when `name` is not one of them.
    Enum find(std::string_view name) const {
        for (const Entry& entry : entries_)
            if (entry.name == name)
                return entry.value;
        throw InputError("unknown " + std::string(family_) + " '" + std::string(name) +
                         "' (valid: " + namesText() + ")");
    }

    std::string_view name(Enum value) const {
        for (const Entry& entry : entries_)
            if (entry.value == value)
                return entry.name;
        return "?";
    }

    std::string namesText() const {
        std::string text;
        for (const Entry& entry : entries_) {
            if (!text.empty())
                text += ", ";
            text += entry.name;
        }
        return text;
    }

private:
    std::string_view family_;
    std::vector<Entry> entries_;
};

} // namespace tubebed::coupling
