// Value readers, formatting and messages shared by every schema scope (see schema.hpp).

#include "config/schema.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace tubebed::config::schema {

namespace {

std::string unitSuffix(std::string_view unit) {
    if (unit.empty() || unit == "-")
        return "";
    return " (" + std::string(unit) + ")";
}

std::string lowercase(std::string text) {
    for (char& c : text)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

// A message is one line: yaml-cpp's own messages and user text must not break it.
std::string oneLine(std::string text) {
    for (char& c : text)
        if (c == '\n' || c == '\r')
            c = ' ';
    return text;
}

// Byte offset of the first NUL or invalid UTF-8 sequence, or npos for clean text.
std::size_t firstBinaryByte(const std::string& text) {
    std::size_t i = 0;
    while (i < text.size()) {
        const auto byte = static_cast<unsigned char>(text[i]);
        if (byte == 0)
            return i;
        std::size_t length = byte < 0x80           ? 1
                             : (byte >> 5) == 0x6  ? 2
                             : (byte >> 4) == 0xe  ? 3
                             : (byte >> 3) == 0x1e ? 4
                                                   : 0;
        if (length == 0 || i + length > text.size())
            return i;
        for (std::size_t k = 1; k < length; ++k)
            if ((static_cast<unsigned char>(text[i + k]) >> 6) != 0x2)
                return i;
        i += length;
    }
    return std::string::npos;
}

// The scalar text of a value that must be a number; rejects lists, maps and quoted strings.
std::string numberText(const Value& value, std::string_view what, std::string_view unit) {
    if (!value.node.IsScalar())
        fail(value.document, value.line,
             value.key + " must be " + std::string(what) + unitSuffix(unit) + ", not " +
                 describeNode(value.node));
    const std::string& text = value.node.Scalar();
    if (value.node.Tag() == "!")
        fail(value.document, value.line,
             value.key + " = \"" + oneLine(text) + "\" is a quoted string; " + std::string(what) +
                 " is expected (write it without quotes)");
    return text;
}

// Parses the whole text as a double: fails with the reason when it is not a finite number.
Real parseFinite(const Value& value, const std::string& text, std::string_view unit) {
    static const std::set<std::string> non_finite = {
        ".nan", "nan",  "+nan", "-nan",     ".inf",      "+.inf",    "-.inf",
        "inf",  "+inf", "-inf", "infinity", "+infinity", "-infinity"};
    if (non_finite.count(lowercase(text)))
        fail(value.document, value.line,
             value.key + " = " + text + " is not a finite number" + unitSuffix(unit));
    const char* begin = text.data();
    const char* end = begin + text.size();
    if (begin != end && *begin == '+')
        ++begin; // from_chars does not take an explicit '+'
    Real result = 0.0;
    auto [stop, error] = std::from_chars(begin, end, result);
    if (error == std::errc::result_out_of_range)
        fail(value.document, value.line,
             value.key + " = " + text +
                 " is beyond the range of a double-precision number (about 1e-308 to 1e308)");
    if (error != std::errc() || stop != end || begin == end)
        fail(value.document, value.line,
             value.key + " = " + oneLine(text) + " is not a number" + unitSuffix(unit));
    if (!std::isfinite(result))
        fail(value.document, value.line,
             value.key + " = " + text + " is not a finite number" + unitSuffix(unit));
    return result;
}

// "must be > 0", "must be in [0, 0.5)"
std::string requirement(const Range& range) {
    return "must be " + std::string(range.lower && range.upper ? "in " : "") + range.text();
}

void checkRange(const Value& value, const std::string& text, Real number, const Range& range,
                std::string_view unit) {
    if (!range.contains(number))
        fail(value.document, value.line,
             value.key + " = " + text + " is out of range: " + requirement(range) +
                 unitSuffix(unit));
}

} // namespace

void fail(const Document& document, int line, const std::string& message) {
    std::string where = document.name;
    if (line == from_command_line)
        where += " (--set)";
    else if (line > 0 && !document.merged)
        where += ":" + std::to_string(line);
    throw InputError(where + ": " + oneLine(message));
}

int lineOf(const YAML::Node& node, int fallback) {
    if (fallback == from_command_line)
        return fallback; // inside a value given on the command line: its own lines mean nothing
    const int line = node.Mark().line;
    return line >= 0 ? line + 1 : fallback;
}

YAML::Node parseTopLevelMap(const std::string& text, const Document& document) {
    if (std::size_t bad = firstBinaryByte(text); bad != std::string::npos)
        fail(document, 0,
             "not a YAML text file (binary or non-UTF-8 data at byte " + std::to_string(bad) + ")");
    std::vector<YAML::Node> documents;
    try {
        documents = YAML::LoadAll(text);
    } catch (const YAML::Exception& error) {
        std::string where = document.name;
        if (error.mark.line >= 0)
            where += ":" + std::to_string(error.mark.line + 1) + ":" +
                     std::to_string(error.mark.column + 1);
        throw InputError(where + ": malformed YAML: " + oneLine(error.msg));
    }
    if (documents.empty() || (documents.size() == 1 && documents[0].IsNull()))
        fail(document, 0, "the file is empty (no keys)");
    if (documents.size() > 1)
        fail(document, lineOf(documents[1], 0),
             "the file holds " + std::to_string(documents.size()) +
                 " YAML documents (separated by '---'); it must hold one");
    const YAML::Node& root = documents[0];
    if (!root.IsMap())
        fail(document, lineOf(root, 1),
             "the top level must be a map of keys (key: value), not " + describeNode(root));
    return root;
}

bool Range::contains(Real value) const {
    if (lower && (lower_open ? !(value > *lower) : !(value >= *lower)))
        return false;
    if (upper && (upper_open ? !(value < *upper) : !(value <= *upper)))
        return false;
    return true;
}

std::string Range::text() const {
    if (lower && upper)
        return std::string(lower_open ? "(" : "[") + formatReal(*lower) + ", " +
               formatReal(*upper) + (upper_open ? ")" : "]");
    if (lower)
        return std::string(lower_open ? "> " : "≥ ") + formatReal(*lower);
    if (upper)
        return std::string(upper_open ? "< " : "≤ ") + formatReal(*upper);
    return "";
}

Range greaterThan(Real bound) {
    Range range;
    range.lower = bound;
    range.lower_open = true;
    return range;
}

Range atLeast(Real bound) {
    Range range;
    range.lower = bound;
    return range;
}

Range closed(Real lower, Real upper) {
    Range range;
    range.lower = lower;
    range.upper = upper;
    return range;
}

Range openBelow(Real lower, Real upper) {
    Range range = closed(lower, upper);
    range.lower_open = true;
    return range;
}

Range openAbove(Real lower, Real upper) {
    Range range = closed(lower, upper);
    range.upper_open = true;
    return range;
}

Real readReal(const Value& value, const Range& range, std::string_view unit) {
    const std::string text = numberText(value, "a real number", unit);
    const Real number = parseFinite(value, text, unit);
    checkRange(value, text, number, range, unit);
    return number;
}

int readInteger(const Value& value, const Range& range, std::string_view unit) {
    const std::string text = numberText(value, "an integer", unit);
    const char* begin = text.data();
    const char* end = begin + text.size();
    if (begin != end && *begin == '+')
        ++begin;
    long long number = 0;
    auto [stop, error] = std::from_chars(begin, end, number);
    if (error != std::errc() || stop != end || begin == end) {
        // Say "not an integer" for 8.5 or 1e3, "not a number" for words.
        parseFinite(value, text, unit);
        fail(value.document, value.line,
             value.key + " = " + text + " is not an integer" +
                 (range.text().empty() ? "" : " (" + requirement(range) + ")"));
    }
    if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max())
        fail(value.document, value.line,
             value.key + " = " + text + " is too large for an integer" +
                 (range.text().empty() ? "" : " (" + requirement(range) + ")"));
    checkRange(value, text, static_cast<Real>(number), range, unit);
    return static_cast<int>(number);
}

std::string readString(const Value& value) {
    if (!value.node.IsScalar())
        fail(value.document, value.line,
             value.key + " must be a string, not " + describeNode(value.node));
    return value.node.Scalar();
}

bool readBoolean(const Value& value) {
    // Only the two YAML 1.2 words: yes/no/on/off are YAML 1.1 and too easy to misread.
    if (value.node.IsScalar() && (value.node.Scalar() == "true" || value.node.Scalar() == "false"))
        return value.node.Scalar() == "true";
    fail(value.document, value.line,
         value.key + " must be true or false, not " + describeNode(value.node));
}

Vec3 readVector3(const Value& value, std::string_view unit) {
    if (!value.node.IsSequence() || value.node.size() != 3)
        fail(value.document, value.line,
             value.key + " must be a list of 3 numbers [x, y, z]" + unitSuffix(unit) + ", not " +
                 describeNode(value.node));
    Vec3 result;
    static const char* const axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        const YAML::Node component = value.node[static_cast<std::size_t>(i)];
        result[i] = readReal(
            {component, value.key + "." + axes[i], lineOf(component, value.line), value.document},
            unbounded, unit);
    }
    return result;
}

std::string readName(const Value& value, const std::vector<std::string>& names,
                     std::string_view family) {
    if (!value.node.IsScalar())
        fail(value.document, value.line,
             value.key + " must be a " + std::string(family) + " name, not " +
                 describeNode(value.node));
    const std::string& name = value.node.Scalar();
    if (std::find(names.begin(), names.end(), name) != names.end())
        return name;
    std::string valid;
    for (const std::string& known : names)
        valid += (valid.empty() ? "" : ", ") + known;
    std::string message = value.key + " = '" + oneLine(name) + "' is not a known " +
                          std::string(family) + " (valid: " + valid + ")";
    if (std::string guess = closestPath(name, names); !guess.empty())
        message += "; did you mean '" + guess + "'?";
    fail(value.document, value.line, message);
}

std::string formatReal(Real value) {
    // Plain decimals where they stay short (0.0005, 100000), exponents elsewhere; both are the
    // shortest text that reads back to the same double.
    const Real magnitude = std::abs(value);
    const bool plain = magnitude == 0.0 || (magnitude >= 1e-4 && magnitude < 1e7);
    char buffer[64];
    auto [end, error] =
        plain ? std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed)
              : std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::scientific);
    TUBEBED_ASSERT(error == std::errc());
    std::string text(buffer, end);
    // "1e-06" → "1.0e-06": YAML 1.1 readers (PyYAML) take an exponent only after a point.
    if (auto e = text.find('e'); e != std::string::npos && text.find('.') == std::string::npos)
        text.insert(e, ".0");
    return text;
}

std::string formatString(const std::string& text) {
    std::string out = "\"";
    for (char c : text) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (byte < 0x20 || byte == 0x7f) {
            static const char* const hex = "0123456789abcdef";
            out += "\\x";
            out += hex[byte >> 4];
            out += hex[byte & 0xf];
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string formatVector3(const Vec3& value) {
    std::string text = "[";
    text += formatReal(value.x());
    text += ", ";
    text += formatReal(value.y());
    text += ", ";
    text += formatReal(value.z());
    return text + "]";
}

std::string describeNode(const YAML::Node& node) {
    switch (node.Type()) {
    case YAML::NodeType::Sequence:
        return "a list";
    case YAML::NodeType::Map:
        return "a map";
    case YAML::NodeType::Scalar: {
        std::string text = oneLine(node.Scalar());
        if (text.size() > 40)
            text = text.substr(0, 40) + "...";
        return "the value '" + text + "'";
    }
    default:
        return "nothing";
    }
}

std::size_t editDistance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t substitute = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitute});
        }
        std::swap(previous, current);
    }
    return previous[b.size()];
}

std::string closestPath(const std::string& wrong, const std::vector<std::string>& known) {
    const auto leafOf = [](const std::string& path) {
        const auto dot = path.rfind('.');
        return dot == std::string::npos ? path : path.substr(dot + 1);
    };
    // A near miss of the whole path: a typo in one of its names.
    std::string best;
    std::size_t best_distance = std::numeric_limits<std::size_t>::max();
    for (const std::string& candidate : known) {
        const std::size_t distance = editDistance(wrong, candidate);
        if (distance < best_distance) {
            best_distance = distance;
            best = candidate;
        }
    }
    const std::size_t allowed = std::max<std::size_t>(2, leafOf(wrong).size() / 3);
    if (best_distance <= allowed)
        return best;
    // The right name in the wrong section ("fluid.end" for "time.end").
    for (const std::string& candidate : known)
        if (leafOf(candidate) == leafOf(wrong))
            return candidate;
    return "";
}

std::string markdownCell(std::string_view text) {
    std::string out;
    for (char c : text) {
        if (c == '|')
            out += '\\';
        out += c;
    }
    return out;
}

} // namespace tubebed::config::schema
