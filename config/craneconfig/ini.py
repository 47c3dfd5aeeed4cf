"""An INI reader with inih's rules (the runtime's parser), so Python and C read a file alike.

inih as the runtime uses it: `[section]`; `name = value` (or `name: value`); whole-line comments
start with ';' or '#'; an inline comment starts at a ';' preceded by whitespace; names and values
are stripped; an indented line after a key continues it (inih hands it over as the same key again,
which the validation reports as a duplicate). A UTF-8 BOM is skipped.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Entry:
    section: str
    name: str
    value: str
    line: int


class IniSyntaxError(ValueError):
    def __init__(self, file: str, line: int, text: str):
        super().__init__(f"{file}:{line}: INI syntax error: {text!r}")
        self.file, self.line = file, line


def _strip_inline_comment(s: str) -> str:
    for i, ch in enumerate(s):
        if ch == ";" and i > 0 and s[i - 1].isspace():
            return s[:i]
    return s


def read_entries(text: str, file: str = "<string>") -> list[Entry]:
    """Every `name = value` of the text in order, with its section and line (1-based)."""
    entries: list[Entry] = []
    section = ""
    prev_name = ""
    if text.startswith("\ufeff"):
        text = text[1:]
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.rstrip()
        start = line.lstrip()
        if not start or start[0] in ";#":
            continue
        if prev_name and len(start) < len(line):
            entries.append(Entry(section, prev_name, _strip_inline_comment(start).strip(), lineno))
            continue
        if start[0] == "[":
            end = _strip_inline_comment(start).find("]")
            if end < 0:
                raise IniSyntaxError(file, lineno, raw)
            section = start[1:end]
            prev_name = ""
            continue
        body = _strip_inline_comment(start)
        seps = [i for i in (body.find("="), body.find(":")) if i >= 0]
        if not seps:
            raise IniSyntaxError(file, lineno, raw)
        sep = min(seps)
        name = body[:sep].strip()
        value = body[sep + 1:].strip()
        entries.append(Entry(section, name, value, lineno))
        prev_name = name
    return entries
