"""The configuration files of one run: its runtime.ini (written in ONE place, ``write_runtime_ini``)
and, when a scenario overrides crane.ini keys, a copy of config/crane.ini with those keys replaced.

An override REPLACES the key it names (a key the run already writes is not written twice: the
runtime refuses duplicate keys). Every override is checked against the one configuration schema
(config/schema.toml, through craneconfig): the section and key exist, and the value has the key's
type, unit, range or choices; a failure names the key, its value and what is allowed.
"""
from __future__ import annotations

import functools
import re
from pathlib import Path

import craneconfig

from .paths import CRANE_INI, RUNTIME_INI


class IniError(ValueError):
    """A bad override: names the key, its value and what is allowed."""


def _schema_file(reference: Path) -> str:
    return "crane" if Path(reference).name == CRANE_INI.name else "runtime"


def ini_keys(path: Path) -> dict[str, list[str]]:
    """Sections and keys of the file kind of ``path`` (runtime.ini or crane.ini), from the schema."""
    file = _schema_file(path)
    return {sec.name: [k.name for k in craneconfig.SCHEMA.keys_of(file, sec.name)]
            for sec in craneconfig.SCHEMA.sections_of(file)}


@functools.lru_cache(maxsize=None)
def _shipped_runtime():
    return craneconfig.load_runtime(RUNTIME_INI)


def reference_value(section: str, key: str, reference: Path = RUNTIME_INI) -> str:
    """A key's value in the shipped config/runtime.ini (the runtime's documented defaults)."""
    v = getattr(getattr(_shipped_runtime(), section), key)
    return _value(v)


def _value(v) -> str:
    if isinstance(v, bool):
        return "on" if v else "off"
    return str(v)


def check_overrides(overrides: dict, reference: Path, what: str) -> dict[str, dict[str, str]]:
    """``{section: {key: value}}`` checked against the keys of ``reference``; values as ini text."""
    known = ini_keys(reference)
    out: dict[str, dict[str, str]] = {}
    if not isinstance(overrides, dict):
        raise IniError(f"{what} = {overrides!r} must be a table of sections")
    for sect, keys in overrides.items():
        if sect not in known:
            raise IniError(f"{what}.{sect} = {keys!r}: unknown section (allowed: {', '.join(known)}; {reference})")
        if not isinstance(keys, dict):
            raise IniError(f"{what}.{sect} = {keys!r} must be a table of keys")
        for k, v in keys.items():
            if k not in known[sect]:
                raise IniError(f"{what}.{sect}.{k} = {v!r}: unknown key (allowed in [{sect}]: "
                               f"{', '.join(known[sect])}; {reference})")
            if isinstance(v, (dict, list)) or v is None:
                raise IniError(f"{what}.{sect}.{k} = {v!r} must be a number, a string or a boolean")
            try:
                craneconfig.validate(sect, k, _value(v) if isinstance(v, bool) else v, _schema_file(reference))
            except craneconfig.ConfigError as e:
                raise IniError(f"{what}.{sect}.{k}: {e}") from None
            out.setdefault(sect, {})[k] = _value(v)
    return out


def write_runtime_ini(path: Path, base: dict[str, dict], overrides: dict | None = None,
                      header: str = "") -> Path:
    """Write the run's runtime.ini: ``base`` (the sections and keys the run needs, in order) with
    ``overrides`` ({section: {key: value}}, checked against config/runtime.ini) replacing or adding
    keys. Every key appears once."""
    sections = {s: {k: _value(v) for k, v in keys.items()} for s, keys in base.items()}
    for sect, keys in check_overrides(overrides or {}, RUNTIME_INI, "runtime_ini").items():
        sections.setdefault(sect, {}).update(keys)
    lines = [f"; {h}" for h in header.splitlines()] if header else []
    for sect, keys in sections.items():
        lines.append(f"[{sect}]")
        lines += [f"{k} = {v}" for k, v in keys.items()]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def parse_key_values(items: list[str], default_section: str = "control") -> dict[str, dict[str, str]]:
    """``[SECTION.]KEY=VALUE`` items (tools' --ini options) as overrides."""
    out: dict[str, dict[str, str]] = {}
    for it in items:
        if "=" not in it:
            raise IniError(f"--ini {it!r}: expected [SECTION.]KEY=VALUE")
        k, v = (x.strip() for x in it.split("=", 1))
        sect, _, key = k.rpartition(".")
        out.setdefault(sect or default_section, {})[key] = v
    return out


def write_crane_ini(path: Path, overrides: dict, reference: Path = CRANE_INI) -> Path:
    """A copy of crane.ini with the keys of ``overrides`` ({section: {key: value}}) replaced in place
    (comments and units of the other lines kept)."""
    ov = check_overrides(overrides, reference, "crane_ini")
    left = {(s, k) for s, keys in ov.items() for k in keys}
    out, sect = [], None
    for line in reference.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\s*\[([^\]]+)\]", line)
        if m:
            sect = m.group(1).strip()
        else:
            m = re.match(r"(\s*)([A-Za-z_][\w.]*)(\s*=\s*)", line)
            if m and sect in ov and m.group(2) in ov[sect]:
                line = f"{m.group(1)}{m.group(2)}{m.group(3)}{ov[sect][m.group(2)]}"
                left.discard((sect, m.group(2)))
        out.append(line)
    assert not left, left   # check_overrides accepted only keys the file has
    path.write_text("\n".join(out) + "\n", encoding="utf-8")
    return path
