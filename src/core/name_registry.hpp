#pragma once
// A model family's name table: case-file name → enum, with a one-line description. Each family
// has exactly one table (the partitioners in config, drag laws and void fraction models in
// coupling, ...); the same table lists the valid names in error messages and in the generated key
// reference, so solver code never compares strings.

#include "core/error.hpp"

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tubebed {

template <typename Enum>
class NameRegistry {
public:
    struct Entry {
        std::string_view name;
        Enum value;
        std::string_view description;
    };

    NameRegistry(std::string_view family, std::initializer_list<Entry> entries)
        : family_(family), entries_(entries) {}

    std::string_view family() const { return family_; }
    const std::vector<Entry>& entries() const { return entries_; }

    std::optional<Enum> find(std::string_view name) const {
        for (const Entry& entry : entries_)
            if (entry.name == name)
                return entry.value;
        return std::nullopt;
    }

    // Like find, but an unknown name is an InputError naming the valid choices.
    Enum require(std::string_view name) const {
        if (const std::optional<Enum> value = find(name))
            return *value;
        throw InputError("unknown " + std::string(family_) + " '" + std::string(name) +
                         "' (valid: " + namesText() + ")");
    }

    std::string_view name(Enum value) const {
        for (const Entry& entry : entries_)
            if (entry.value == value)
                return entry.name;
        return "?";
    }

    std::vector<std::string> names() const {
        std::vector<std::string> result;
        for (const Entry& entry : entries_)
            result.emplace_back(entry.name);
        return result;
    }

    // "slab, metis": for messages and the key reference.
    std::string namesText(std::string_view separator = ", ") const {
        std::string text;
        for (const Entry& entry : entries_) {
            if (!text.empty())
                text += separator;
            text += entry.name;
        }
        return text;
    }

private:
    std::string_view family_;
    std::vector<Entry> entries_;
};

} // namespace tubebed
