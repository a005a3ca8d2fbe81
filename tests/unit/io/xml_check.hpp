#pragma once
// A small XML reader for the tests of the XDMF sidecars: checks well-formedness (balanced,
// properly nested tags, quoted attributes, one root) and returns the elements with their
// attributes and text, enough to follow every DataItem into the HDF5 file.

#include <cctype>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace tubebed::testing {

struct XmlElement {
    std::string name;
    std::map<std::string, std::string> attributes;
    std::string text;              // character data directly inside (trimmed)
    std::vector<std::string> path; // names of the enclosing elements, outermost first
};

// Throws std::runtime_error naming the offset of the first problem.
inline std::vector<XmlElement> parseXml(const std::string& xml) {
    std::vector<XmlElement> elements;
    std::vector<std::size_t> open; // indices into elements
    std::size_t pos = 0;
    int roots = 0;
    auto fail = [&](const std::string& what) {
        throw std::runtime_error("XML: " + what + " at offset " + std::to_string(pos));
    };
    while (pos < xml.size()) {
        const std::size_t lt = xml.find('<', pos);
        const std::string text = xml.substr(pos, lt == std::string::npos ? lt : lt - pos);
        const bool blank = text.find_first_not_of(" \t\r\n") == std::string::npos;
        if (!blank) {
            if (open.empty())
                fail("text outside the root element");
            std::string trimmed = text.substr(text.find_first_not_of(" \t\r\n"));
            trimmed.erase(trimmed.find_last_not_of(" \t\r\n") + 1);
            elements[open.back()].text += trimmed;
        }
        if (lt == std::string::npos)
            break;
        pos = lt;
        const std::size_t gt = xml.find('>', pos);
        if (gt == std::string::npos)
            fail("unterminated tag");
        std::string tag = xml.substr(pos + 1, gt - pos - 1);
        if (tag.starts_with("?")) {
            if (!tag.ends_with("?"))
                fail("bad processing instruction");
        } else if (tag.starts_with("/")) {
            const std::string name = tag.substr(1);
            if (open.empty() || elements[open.back()].name != name)
                fail("closing tag </" + name + "> does not match");
            open.pop_back();
        } else {
            const bool self_closing = tag.ends_with("/");
            if (self_closing)
                tag.pop_back();
            XmlElement element;
            std::size_t i = 0;
            while (i < tag.size() && !std::isspace(static_cast<unsigned char>(tag[i])))
                element.name += tag[i++];
            if (element.name.empty())
                fail("empty tag name");
            while (true) {
                while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i])))
                    ++i;
                if (i >= tag.size())
                    break;
                const std::size_t eq = tag.find('=', i);
                if (eq == std::string::npos || eq + 1 >= tag.size() || tag[eq + 1] != '"')
                    fail("attribute without a quoted value");
                const std::size_t close = tag.find('"', eq + 2);
                if (close == std::string::npos)
                    fail("unterminated attribute value");
                const std::string key = tag.substr(i, eq - i);
                if (element.attributes.count(key) != 0)
                    fail("duplicate attribute " + key);
                element.attributes[key] = tag.substr(eq + 2, close - eq - 2);
                i = close + 1;
            }
            for (std::size_t index : open)
                element.path.push_back(elements[index].name);
            if (open.empty() && ++roots > 1)
                fail("more than one root element");
            elements.push_back(element);
            if (!self_closing)
                open.push_back(elements.size() - 1);
        }
        pos = gt + 1;
    }
    if (!open.empty())
        fail("unclosed element <" + elements[open.back()].name + ">");
    if (roots != 1)
        fail("no root element");
    return elements;
}

} // namespace tubebed::testing
