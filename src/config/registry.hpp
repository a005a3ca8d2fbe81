#pragma once
// Model names from the case file become enums here, once, through one small table per family
// (name → enum, with a one-line description). The same table lists the valid names in error
// messages and in the generated key reference, so solver code never compares strings.

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tubebed::config {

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

enum class Partitioner { slab, metis };

const NameRegistry<Partitioner>& partitioners();

} // namespace tubebed::config
