#pragma once
// The declarative schema behind the case file: each key is declared once (path, type, default
// or required, allowed range or names, unit, one-line description), and that one declaration
// reads and checks the value, fills in the default, writes the resolved echo and renders the
// key reference. A Schema<Target> covers one scope (the case, a mesh spec, one species); keys
// that hold a nested scope (mesh.spec, species) are custom keys that call the inner schema.
// Used by case.cpp only; yaml-cpp stays an implementation detail of the config module.

#include "config/registry.hpp"
#include "core/error.hpp"
#include "core/types.hpp"

#include <algorithm>
#include <concepts>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace tubebed::config::schema {

// Where a document came from: it names the file in messages and anchors relative paths.
struct Document {
    std::string name;
    std::filesystem::path folder;
    // A tree merged from several files (`base:`): its nodes' lines mean nothing, so messages
    // name the key alone.
    bool merged = false;
};

// The line of values given on the command line (tubebed --set KEY=VALUE), not in the file.
inline constexpr int from_command_line = -1;

struct ParseContext {
    const Document* document = nullptr;
    std::string prefix;                                // the scope in the case: "", "species[2]."
    std::map<std::string, int>* key_lines = nullptr;   // full key → line, for checks across keys
    const std::set<std::string>* overridden = nullptr; // full keys set on the command line
};

// Throws InputError "name:line: message" ("name: message" when the line is unknown, 0, and
// "name (--set): message" for from_command_line).
[[noreturn]] void fail(const Document& document, int line, const std::string& message);
// 1-based line of node, else fallback; inside a command-line value, from_command_line.
int lineOf(const YAML::Node& node, int fallback);

// Parses one YAML document that must be a map; empty files, binary data, several documents
// and syntax errors become one-line InputErrors.
YAML::Node parseTopLevelMap(const std::string& text, const Document& document);

struct Range {
    std::optional<Real> lower, upper;
    bool lower_open = false, upper_open = false;

    bool contains(Real value) const;
    std::string text() const; // "> 0", "≥ 0", "[0, 0.5)"; empty when unbounded
};
Range greaterThan(Real bound);
Range atLeast(Real bound);
Range closed(Real lower, Real upper);    // [lower, upper]
Range openBelow(Real lower, Real upper); // (lower, upper]
Range openAbove(Real lower, Real upper); // [lower, upper)
inline const Range unbounded{};

struct Required {};
inline constexpr Required required{};

// A key's default, or `required`.
template <typename T>
struct Fallback {
    std::optional<T> value;
    Fallback(Required) {}
    template <typename U>
    requires std::constructible_from<T, U> Fallback(U&& given) : value(T(std::forward<U>(given))) {}
};

// A value being read, with what messages need to name it.
struct Value {
    const YAML::Node& node;
    std::string key; // full path, e.g. "species[1].density"
    int line;
    const Document& document;
};

Real readReal(const Value& value, const Range& range, std::string_view unit);
int readInteger(const Value& value, const Range& range, std::string_view unit);
std::string readString(const Value& value);
bool readBoolean(const Value& value); // exactly true or false
Vec3 readVector3(const Value& value, std::string_view unit);
// Returns the scalar when it is one of `names`; otherwise fails, listing them.
std::string readName(const Value& value, const std::vector<std::string>& names,
                     std::string_view family);

std::string formatReal(Real value);           // shortest text that reads back to the same double
std::string formatString(const std::string&); // double-quoted YAML scalar
std::string formatVector3(const Vec3& value);
std::string describeNode(const YAML::Node& node); // "a list", "a map", "the value 'x'"

std::size_t editDistance(std::string_view a, std::string_view b);
// The known path a mistyped one most likely meant, or empty when none is close.
std::string closestPath(const std::string& wrong, const std::vector<std::string>& known);
std::string markdownCell(std::string_view text); // escapes '|'

template <typename Target>
struct Key {
    std::string path; // dotted, relative to the scope: "fluid.density"
    std::string type;
    bool required = false;
    std::string default_text;
    std::string allowed;
    std::string unit;
    std::string description;
    std::function<void(Target&, const ParseContext&)> apply_default; // empty: nothing to fill
    std::function<void(Target&, const YAML::Node&, int line, const ParseContext&)> read;
    // The value as YAML text: a scalar for the same line, or indented lines starting with '\n'
    // for a block (child_indent is their indentation); nullopt leaves the key out.
    std::function<std::optional<std::string>(const Target&, int child_indent)> write;
};

template <typename Target>
class Schema {
public:
    Schema& add(Key<Target> key) {
        TUBEBED_ASSERT(std::none_of(keys_.begin(), keys_.end(),
                                    [&](const Key<Target>& k) { return k.path == key.path; }));
        std::string::size_type dot = key.path.find('.');
        while (dot != std::string::npos) {
            sections_.insert(key.path.substr(0, dot));
            dot = key.path.find('.', dot + 1);
        }
        keys_.push_back(std::move(key));
        return *this;
    }

    template <typename Access>
    Schema& real(std::string path, Access access, Fallback<Real> fallback, Range range,
                 std::string unit, std::string description) {
        Key<Target> key = basics(path, "real", fallback, range.text(), unit, description);
        if (fallback.value)
            key.apply_default = [access, v = *fallback.value](Target& t, const ParseContext&) {
                access(t) = v;
            };
        key.read = [access, range, unit, path](Target& t, const YAML::Node& node, int line,
                                               const ParseContext& context) {
            access(t) =
                readReal({node, context.prefix + path, line, *context.document}, range, unit);
        };
        key.write = [access](const Target& t, int) -> std::optional<std::string> {
            return formatReal(access(t));
        };
        return add(std::move(key));
    }

    template <typename Access>
    Schema& integer(std::string path, Access access, Fallback<int> fallback, Range range,
                    std::string unit, std::string description) {
        Key<Target> key = basics(path, "integer", fallback, range.text(), unit, description);
        if (fallback.value)
            key.apply_default = [access, v = *fallback.value](Target& t, const ParseContext&) {
                access(t) = v;
            };
        key.read = [access, range, unit, path](Target& t, const YAML::Node& node, int line,
                                               const ParseContext& context) {
            access(t) =
                readInteger({node, context.prefix + path, line, *context.document}, range, unit);
        };
        key.write = [access](const Target& t, int) -> std::optional<std::string> {
            return std::to_string(access(t));
        };
        return add(std::move(key));
    }

    template <typename Access>
    Schema& text(std::string path, Access access, Fallback<std::string> fallback,
                 std::string description) {
        Key<Target> key = basics(path, "string", fallback, "", "", description);
        if (fallback.value)
            key.apply_default = [access, v = *fallback.value](Target& t, const ParseContext&) {
                access(t) = v;
            };
        key.read = [access, path](Target& t, const YAML::Node& node, int line,
                                  const ParseContext& context) {
            access(t) = readString({node, context.prefix + path, line, *context.document});
        };
        key.write = [access](const Target& t, int) -> std::optional<std::string> {
            return formatString(access(t));
        };
        return add(std::move(key));
    }

    template <typename Access>
    Schema& boolean(std::string path, Access access, Fallback<bool> fallback,
                    std::string description) {
        Key<Target> key = basics(path, "boolean", fallback, "true, false", "", description);
        if (fallback.value)
            key.apply_default = [access, v = *fallback.value](Target& t, const ParseContext&) {
                access(t) = v;
            };
        key.read = [access, path](Target& t, const YAML::Node& node, int line,
                                  const ParseContext& context) {
            access(t) = readBoolean({node, context.prefix + path, line, *context.document});
        };
        key.write = [access](const Target& t, int) -> std::optional<std::string> {
            return std::string(access(t) ? "true" : "false");
        };
        return add(std::move(key));
    }

    template <typename Access>
    Schema& vector3(std::string path, Access access, Fallback<Vec3> fallback, std::string unit,
                    std::string description) {
        Key<Target> key = basics(path, "[x, y, z]", fallback, "finite", unit, description);
        if (fallback.value)
            key.apply_default = [access, v = *fallback.value](Target& t, const ParseContext&) {
                access(t) = v;
            };
        key.read = [access, unit, path](Target& t, const YAML::Node& node, int line,
                                        const ParseContext& context) {
            access(t) = readVector3({node, context.prefix + path, line, *context.document}, unit);
        };
        key.write = [access](const Target& t, int) -> std::optional<std::string> {
            return formatVector3(access(t));
        };
        return add(std::move(key));
    }

    // A model name chosen from a registry, stored as its enum.
    template <typename Access, typename Enum>
    Schema& choice(std::string path, Access access, Fallback<std::type_identity_t<Enum>> fallback,
                   const NameRegistry<Enum>& registry, std::string description) {
        Key<Target> key;
        key.path = path;
        key.type = "name";
        key.required = !fallback.value;
        if (fallback.value)
            key.default_text = std::string(registry.name(*fallback.value));
        key.allowed = registry.namesText();
        key.description = std::move(description);
        if (fallback.value)
            key.apply_default = [access, v = *fallback.value](Target& t, const ParseContext&) {
                access(t) = v;
            };
        const NameRegistry<Enum>* table = &registry;
        key.read = [access, table, path](Target& t, const YAML::Node& node, int line,
                                         const ParseContext& context) {
            std::string name = readName({node, context.prefix + path, line, *context.document},
                                        table->names(), table->family());
            access(t) = *table->find(name);
        };
        key.write = [access, table](const Target& t, int) -> std::optional<std::string> {
            return std::string(table->name(access(t)));
        };
        return add(std::move(key));
    }

    const std::vector<Key<Target>>& keys() const { return keys_; }

    // Reads a map into target: fills defaults, then rejects unknown and duplicate keys, wrong
    // types and values out of range, then missing required keys. map_line anchors messages
    // about the map as a whole (0: the top of the file).
    void read(Target& target, const YAML::Node& map, int map_line,
              const ParseContext& context) const {
        for (const Key<Target>& key : keys_)
            if (key.apply_default)
                key.apply_default(target, context);
        std::vector<bool> seen(keys_.size(), false);
        std::map<std::string, int> section_lines;
        readSection(target, map, "", map_line, context, seen, section_lines);
        for (std::size_t i = 0; i < keys_.size(); ++i) {
            if (!keys_[i].required || seen[i])
                continue;
            // Point at the innermost section that is there, else at the enclosing map.
            int line = map_line;
            for (const auto& [section, section_line] : section_lines)
                if (keys_[i].path.starts_with(section + "."))
                    line = section_line;
            fail(*context.document, line,
                 "missing required key '" + context.prefix + keys_[i].path + "'");
        }
    }

    // YAML lines for every key, each indented by `indent`, grouped into their sections.
    std::string write(const Target& target, int indent) const {
        std::string out;
        std::vector<std::string> open_sections;
        for (const Key<Target>& key : keys_) {
            std::vector<std::string> parts = splitPath(key.path);
            std::string leaf = parts.back();
            parts.pop_back();
            const int depth_indent = indent + 2 * static_cast<int>(parts.size());
            std::optional<std::string> text = key.write(target, depth_indent + 2);
            if (!text)
                continue;
            std::size_t common = 0;
            while (common < open_sections.size() && common < parts.size() &&
                   open_sections[common] == parts[common])
                ++common;
            open_sections.resize(common);
            for (std::size_t d = common; d < parts.size(); ++d) {
                out +=
                    std::string(static_cast<std::size_t>(indent) + 2 * d, ' ') + parts[d] + ":\n";
                open_sections.push_back(parts[d]);
            }
            out += std::string(static_cast<std::size_t>(depth_indent), ' ') + leaf + ":";
            if (text->starts_with('\n')) {
                out += *text;
            } else {
                out += " " + *text;
                if (!key.unit.empty() && key.unit != "-")
                    out += "  # " + key.unit;
                out += "\n";
            }
        }
        return out;
    }

    // One Markdown table row per key, named prefix + path.
    std::string markdownTable(std::string_view prefix) const {
        std::string out = "| key | type | default | allowed | unit | description |\n"
                          "|---|---|---|---|---|---|\n";
        for (const Key<Target>& key : keys_) {
            out += "| `" + std::string(prefix) + key.path + "` | " + markdownCell(key.type) +
                   " | " +
                   (key.required ? std::string("**required**") : markdownCell(key.default_text)) +
                   " | " + markdownCell(key.allowed) + " | " + markdownCell(key.unit) + " | " +
                   markdownCell(key.description) + " |\n";
        }
        return out;
    }

private:
    template <typename T>
    static Key<Target> basics(const std::string& path, std::string type,
                              const Fallback<T>& fallback, std::string allowed, std::string unit,
                              std::string description) {
        Key<Target> key;
        key.path = path;
        key.type = std::move(type);
        key.required = !fallback.value;
        if (fallback.value) {
            if constexpr (std::is_same_v<T, bool>)
                key.default_text = *fallback.value ? "true" : "false";
            else if constexpr (std::is_same_v<T, Real>)
                key.default_text = formatReal(*fallback.value);
            else if constexpr (std::is_same_v<T, int>)
                key.default_text = std::to_string(*fallback.value);
            else if constexpr (std::is_same_v<T, Vec3>)
                key.default_text = formatVector3(*fallback.value);
            else
                key.default_text = fallback.value->empty() ? "\"\"" : formatString(*fallback.value);
        }
        key.allowed = std::move(allowed);
        key.unit = std::move(unit);
        key.description = std::move(description);
        return key;
    }

    static std::vector<std::string> splitPath(const std::string& path) {
        std::vector<std::string> parts;
        std::string::size_type start = 0;
        for (std::string::size_type dot; (dot = path.find('.', start)) != std::string::npos;
             start = dot + 1)
            parts.push_back(path.substr(start, dot - start));
        parts.push_back(path.substr(start));
        return parts;
    }

    std::vector<std::string> knownPaths() const {
        std::vector<std::string> known(sections_.begin(), sections_.end());
        for (const Key<Target>& key : keys_)
            known.push_back(key.path);
        return known;
    }

    void readSection(Target& target, const YAML::Node& map, const std::string& section,
                     int map_line, const ParseContext& context, std::vector<bool>& seen,
                     std::map<std::string, int>& section_lines) const {
        const Document& document = *context.document;
        std::map<std::string, int> lines_here; // for duplicate keys
        for (auto it = map.begin(); it != map.end(); ++it) {
            // Copies: the iterator's pair is a temporary proxy.
            const YAML::Node key_node = it->first;
            const YAML::Node value = it->second;
            const int file_line = lineOf(key_node, map_line);
            if (!key_node.IsScalar())
                fail(document, file_line,
                     "a key must be a plain name, not " + describeNode(key_node) +
                         (section.empty() ? std::string()
                                          : " (in '" + context.prefix + section + "')"));
            const std::string name = key_node.Scalar();
            if (name.find('.') != std::string::npos)
                fail(document, file_line,
                     "key '" + name + "' contains a '.'; nest it as a section instead");
            const std::string path = section.empty() ? name : section + "." + name;
            const std::string full = context.prefix + path;
            if (auto [first, inserted] = lines_here.emplace(name, file_line); !inserted)
                fail(document, file_line,
                     "duplicate key '" + full + "' (first given on line " +
                         std::to_string(first->second) + ")");
            const bool from_override = context.overridden && context.overridden->count(full);
            const int line = from_override ? from_command_line : file_line;
            if (context.key_lines)
                (*context.key_lines)[full] = line;

            auto known = std::find_if(keys_.begin(), keys_.end(),
                                      [&](const Key<Target>& k) { return k.path == path; });
            if (known != keys_.end()) {
                seen[static_cast<std::size_t>(known - keys_.begin())] = true;
                if (!value.IsDefined() || value.IsNull())
                    fail(document, line, "key '" + full + "' has no value");
                known->read(target, value, line, context);
            } else if (sections_.count(path)) {
                section_lines[path] = line;
                if (value.IsNull())
                    continue; // an empty section: all its defaults
                if (!value.IsMap())
                    fail(document, line,
                         "'" + full + "' must be a section of keys, not " + describeNode(value));
                readSection(target, value, path, line, context, seen, section_lines);
            } else {
                std::string message = "unknown key '" + full + "'";
                std::string guess = closestPath(path, knownPaths());
                if (!guess.empty())
                    message += " (did you mean '" + context.prefix + guess + "'?)";
                fail(document, line, message);
            }
        }
    }

    std::vector<Key<Target>> keys_;
    std::set<std::string> sections_;
};

} // namespace tubebed::config::schema
