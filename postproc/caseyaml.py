"""A reader for the subset of YAML that case files use (tubebed writes the resolved case as
run_dir/case.yaml and as the `case_yaml` attribute of its HDF5 files).

Only Debian's numpy, h5py and matplotlib may be assumed, so there is no YAML library: this
reads block maps and lists by indentation, `- key: value` list entries, flow lists and maps
(`[0, 0, -9.81]`, `{}`), quoted and plain scalars, numbers, booleans and comments. That is
everything `tubebed` writes and everything cases/*.yaml use.
"""

import math
import re

_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class CaseYamlError(ValueError):
    pass


def _strip_comment(line):
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i].rstrip()
    return line.rstrip()


def _split_flow(text):
    """Splits the inside of [...] or {...} at top-level commas."""
    parts, depth, quote, current = [], 0, None, ""
    for ch in text:
        if quote:
            current += ch
            if ch == quote:
                quote = None
            continue
        if ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(current.strip())
            current = ""
            continue
        current += ch
    if current.strip():
        parts.append(current.strip())
    return parts


def scalar(text):
    text = text.strip()
    if text == "" or text in ("~", "null", "Null", "NULL"):
        return None
    if text[0] == "[" and text[-1] == "]":
        return [scalar(p) for p in _split_flow(text[1:-1])]
    if text[0] == "{" and text[-1] == "}":
        out = {}
        for part in _split_flow(text[1:-1]):
            key, _, value = part.partition(":")
            out[key.strip()] = scalar(value)
        return out
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'":
        body = text[1:-1]
        if text[0] == '"':
            body = body.replace('\\"', '"').replace("\\\\", "\\")
        return body
    if text in ("true", "True", "TRUE"):
        return True
    if text in ("false", "False", "FALSE"):
        return False
    if _NUMBER.match(text):
        if re.match(r"^[-+]?\d+$", text):
            return int(text)
        return float(text)
    if text in (".inf", "+.inf"):
        return math.inf
    if text == "-.inf":
        return -math.inf
    if text == ".nan":
        return math.nan
    return text


def _lines(text):
    out = []
    for number, raw in enumerate(text.splitlines(), start=1):
        if raw.strip() in ("---", "..."):
            continue
        line = _strip_comment(raw)
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip(" "))
        out.append([indent, line.strip(), number])
    return out


def _parse_block(lines, i, indent):
    if lines[i][1].startswith("- ") or lines[i][1] == "-":
        return _parse_list(lines, i, indent)
    return _parse_map(lines, i, indent)


def _parse_value_after_key(lines, i, indent, rest):
    """rest: what follows 'key:' on line i-1; nested block on the next lines if empty."""
    if rest != "":
        return scalar(rest), i
    if i < len(lines) and (lines[i][0] > indent or
                           (lines[i][0] == indent and lines[i][1].startswith("-"))):
        return _parse_block(lines, i, lines[i][0])
    return None, i


def _parse_map(lines, i, indent):
    out = {}
    while i < len(lines) and lines[i][0] == indent and not lines[i][1].startswith("- "):
        content, number = lines[i][1], lines[i][2]
        match = re.match(r'^("[^"]*"|\'[^\']*\'|[^:]+?)\s*:(\s+(.*)|)$', content)
        if not match:
            raise CaseYamlError(f"line {number}: expected 'key: value', got '{content}'")
        key = scalar(match.group(1))
        if key in out:
            raise CaseYamlError(f"line {number}: duplicate key '{key}'")
        value, i = _parse_value_after_key(lines, i + 1, indent, (match.group(3) or "").strip())
        out[key] = value
    if i < len(lines) and lines[i][0] > indent:
        raise CaseYamlError(f"line {lines[i][2]}: unexpected indentation")
    return out, i


def _parse_list(lines, i, indent):
    out = []
    while i < len(lines) and lines[i][0] == indent and (lines[i][1].startswith("- ") or
                                                        lines[i][1] == "-"):
        rest = lines[i][1][1:].strip()
        if rest == "":
            value, i = _parse_block(lines, i + 1, lines[i + 1][0])
        elif re.match(r'^("[^"]*"|\'[^\']*\'|[^:\[\{"\']+?)\s*:(\s|$)', rest):
            # "- key: value": a map whose keys are indented by two more
            lines[i] = [indent + 2, rest, lines[i][2]]
            value, i = _parse_map(lines, i, indent + 2)
        else:
            value, i = scalar(rest), i + 1
        out.append(value)
    return out, i


def loads(text):
    """The document as nested dicts and lists; raises CaseYamlError on what it cannot read."""
    lines = _lines(text)
    if not lines:
        return {}
    value, i = _parse_block(lines, 0, lines[0][0])
    if i != len(lines):
        raise CaseYamlError(f"line {lines[i][2]}: unexpected content '{lines[i][1]}'")
    return value


def load(path):
    with open(path, encoding="utf-8") as handle:
        return loads(handle.read())
