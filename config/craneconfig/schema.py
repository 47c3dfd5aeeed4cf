"""The configuration schema (config/schema.toml) as Python objects, read once at import time."""
from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

#: config/schema.toml, next to this package (override with $CRANECONFIG_SCHEMA).
SCHEMA_PATH = Path(os.environ.get("CRANECONFIG_SCHEMA") or Path(__file__).resolve().parent.parent / "schema.toml")

TYPES = ("number", "unsigned", "string", "choice", "number_or_auto")
#: the word a number_or_auto key takes instead of a number (the runtime then chooses the value)
AUTO = "auto"
DEFAULT_KINDS = ("required", "derived", "dbc")


class SchemaError(ValueError):
    """config/schema.toml itself is inconsistent (a build error, not a user's)."""


@dataclass(frozen=True)
class Key:
    file: str                  # "runtime" | "crane"
    section: str
    name: str
    type: str                  # number | unsigned | string | choice | number_or_auto
    unit: str
    min: float | None
    max: float | None
    choices: tuple[str, ...]
    default: object            # a value, or "required" / "derived" / "dbc" (see default_kind)
    default_kind: str          # "value" | "required" | "derived" | "dbc"
    derived: str               # what a derived default comes from
    max_length: int | None
    machine: str | None        # crane.ini: the machine whose section this is
    doc: str
    wire: str = ""             # the CRANE_WIRE_* maximum of can/crane.dbc that `max` may not exceed

    @property
    def qualname(self) -> str:
        return f"{self.section}.{self.name}"

    @property
    def numeric(self) -> bool:
        return self.type in ("number", "unsigned", "number_or_auto")


@dataclass(frozen=True)
class Section:
    file: str
    name: str
    machine: str | None
    doc: str


@dataclass(frozen=True)
class Derived:
    section: str
    name: str
    unit: str
    sum: tuple[str, ...]
    doc: str


@dataclass(frozen=True)
class Schema:
    files: dict[str, dict]
    sections: tuple[Section, ...]
    keys: tuple[Key, ...]
    derived: tuple[Derived, ...]

    def file_name(self, file: str) -> str:
        return self.files[file]["name"]

    def keys_of(self, file: str, section: str | None = None) -> tuple[Key, ...]:
        return tuple(k for k in self.keys if k.file == file and (section is None or k.section == section))

    def sections_of(self, file: str) -> tuple[Section, ...]:
        return tuple(s for s in self.sections if s.file == file)

    def key(self, file: str, section: str, name: str) -> Key | None:
        for k in self.keys:
            if k.file == file and k.section == section and k.name == name:
                return k
        return None

    def machines(self) -> tuple[str, ...]:
        return self.key("runtime", "machine", "kind").choices


def _num(v, where):
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SchemaError(f"{where}: not a finite number: {v!r}")
    return float(v)


def load_schema(path: str | os.PathLike = SCHEMA_PATH) -> Schema:
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    files = raw["files"]
    sections = tuple(Section(s["file"], s["name"], s.get("machine"), s["doc"]) for s in raw["section"])
    sec_of = {(s.file, s.name): s for s in sections}
    keys = []
    seen = set()
    for i, k in enumerate(raw["key"]):
        where = f"{path}: key #{i + 1} ({k.get('section')}.{k.get('name')})"
        for req in ("file", "section", "name", "type", "default", "doc"):
            if req not in k:
                raise SchemaError(f"{where}: missing {req}")
        if k["file"] not in files:
            raise SchemaError(f"{where}: unknown file {k['file']!r}")
        sec = sec_of.get((k["file"], k["section"]))
        if sec is None:
            raise SchemaError(f"{where}: section [{k['section']}] is not declared")
        if k["type"] not in TYPES:
            raise SchemaError(f"{where}: type {k['type']!r} not one of {TYPES}")
        ident = (k["file"], k["section"], k["name"])
        if ident in seen:
            raise SchemaError(f"{where}: declared twice")
        seen.add(ident)
        d = k["default"]
        # a choice whose own value is such a word ([can] load_cell = required) takes it as its value
        kind = d if isinstance(d, str) and d in DEFAULT_KINDS and d not in k.get("choices", ()) else "value"
        lo, hi = _num(k.get("min"), where), _num(k.get("max"), where)
        choices = tuple(k.get("choices", ()))
        if k["type"] in ("number", "unsigned", "number_or_auto"):
            if lo is None or hi is None or lo > hi:
                raise SchemaError(f"{where}: a {k['type']} needs min <= max")
            if kind == "value" and not (k["type"] == "number_or_auto" and d == AUTO):
                d = _num(d, where)
                if not lo <= d <= hi:
                    raise SchemaError(f"{where}: default {d} outside [{lo}, {hi}]")
        elif kind == "value" and not isinstance(d, str):
            raise SchemaError(f"{where}: a {k['type']} default must be a string")
        if k["type"] == "choice" and (not choices or (kind == "value" and d not in choices)):
            raise SchemaError(f"{where}: a choice needs choices containing its default")
        if kind == "derived" and not k.get("derived"):
            raise SchemaError(f"{where}: a derived default says from what (derived = ...)")
        if kind == "dbc" and not (k["type"] == "unsigned" and k["name"].startswith("node_")):
            raise SchemaError(f"{where}: only node_* unsigned keys take the DBC's value")
        if k.get("wire") and not (k["type"] == "number" and str(k["wire"]).startswith("CRANE_WIRE_")):
            raise SchemaError(f"{where}: wire names the CRANE_WIRE_* maximum of a number key")
        keys.append(Key(k["file"], k["section"], k["name"], k["type"], k.get("unit", ""), lo, hi, choices, d,
                        kind, k.get("derived", ""), k.get("max_length"), sec.machine, k["doc"], k.get("wire", "")))
    derived = []
    for d in raw.get("derived", ()):
        for term in d["sum"]:
            if not any(k.file == "crane" and k.section == d["section"] and k.name == term for k in keys):
                raise SchemaError(f"{path}: derived {d['name']}: no key [{d['section']}] {term}")
        derived.append(Derived(d["section"], d["name"], d.get("unit", ""), tuple(d["sum"]), d["doc"]))
    schema = Schema(files, sections, tuple(keys), tuple(derived))
    machines = schema.machines()
    for s in sections:
        if s.machine is not None and s.machine not in machines:
            raise SchemaError(f"{path}: section [{s.name}]: machine {s.machine!r} not one of {machines}")
    return schema


SCHEMA = load_schema()
