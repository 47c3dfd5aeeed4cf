"""craneconfig: config/crane.ini and config/runtime.ini through their one schema (config/schema.toml).

Standard library only. The schema is read at import time; from it come the validation (the same
rules and messages as the runtime's config.c), one frozen dataclass per section, the derived values
(pivot A of the harbour crane) and a writer of runtime.ini files.

    crane = load_crane("config/crane.ini")               # every machine's sections
    bridge = load_crane(path, machine="bridge").bridge   # only what that machine needs
    rt = load_runtime("config/runtime.ini")              # + the crane file it names
    text = render_runtime_ini({"machine.kind": "bridge", "machine.crane": "/abs/crane.ini",
                               "runtime.period": 0.01})
    write_runtime_ini(path, {"cycle": {"dwell": 5.0}}, base="config/runtime.ini")

Errors are ConfigError (a ValueError) naming the file, the line when there is one, the section,
the key, the value and the allowed range or choices.
"""
from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .ini import Entry, IniSyntaxError, read_entries
from .schema import AUTO, SCHEMA, SCHEMA_PATH, Derived, Key, Schema, SchemaError, Section

__all__ = [
    "SCHEMA", "SCHEMA_PATH", "Schema", "Key", "Section", "Derived", "SchemaError", "ConfigError",
    "CraneConfig", "RuntimeConfig", "section_class", "parse_value", "validate", "derive", "pivot_a",
    "dbc_node_ids", "load_crane", "load_runtime", "render_runtime_ini", "write_runtime_ini",
]

#: The runtime's string buffer (config.c STR_LEN): a longer value is an error.
STR_LEN = 256


class ConfigError(ValueError):
    """A configuration value, key or file is wrong; the message names file, section, key, value, range."""

    def __init__(self, message: str, *, file: str | None = None, section: str | None = None,
                 key: str | None = None, value: Any = None, allowed: str | None = None, line: int | None = None):
        super().__init__(message)
        self.file, self.section, self.key, self.value, self.allowed, self.line = file, section, key, value, allowed, line


# ------------------------------------------------------------------------------------ dataclasses
def _attr(section: str) -> str:
    return section.replace(".", "_")


def _pytype(k: Key):
    return {"number": float, "unsigned": int, "number_or_auto": float | str}.get(k.type, str)


def _make_class(file: str, sec: Section) -> type:
    fields_ = []
    for k in SCHEMA.keys_of(file, sec.name):
        default = k.default if k.default_kind == "value" else None
        if k.type == "unsigned" and default is not None:
            default = int(default)
        fields_.append((k.name, _pytype(k) | None, field(default=default, metadata={"key": k})))
    name = "".join(p.capitalize() for p in re.split(r"[._]", f"{file}_{sec.name}")) + "Section"
    cls = dataclasses.make_dataclass(name, fields_, frozen=True)
    cls.__doc__ = f"[{sec.name}] of {SCHEMA.file_name(file)}: {sec.doc}"
    return cls


_CLASSES = {(s.file, s.name): _make_class(s.file, s) for s in SCHEMA.sections}


def section_class(file: str, section: str) -> type:
    """The frozen dataclass of one section ('runtime' or 'crane', e.g. 'bridge.limits')."""
    return _CLASSES[(file, section)]


# ------------------------------------------------------------------------------------- validation
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")


def _allowed(k: Key) -> str:
    if k.type == "choice":
        return "|".join(k.choices)
    if k.type == "number_or_auto":
        return f"[{k.min:g}, {k.max:g}] {k.unit} or {AUTO}".rstrip()
    return f"[{k.min:g}, {k.max:g}] {k.unit}".rstrip()


def _where(file: str, line: int | None) -> str:
    return f"{file}:{line}" if line is not None else file


def _err(k: Key, file: str, line: int | None, value, text: str) -> ConfigError:
    return ConfigError(f"{_where(file, line)}: [{k.section}] {k.name} {text}", file=file, section=k.section,
                       key=k.name, value=value, allowed=_allowed(k), line=line)


def parse_value(k: Key, raw: str, file: str | None = None, line: int | None = None):
    """One value as written in an INI file (a number may carry the key's unit; 's' also takes 'ms')."""
    file = file or SCHEMA.file_name(k.file)
    if k.type in ("string", "choice"):
        if len(raw.encode("utf-8")) >= STR_LEN:
            raise _err(k, file, line, raw, f": value longer than {STR_LEN - 1} characters")
        if k.type == "choice" and raw not in k.choices:
            raise _err(k, file, line, raw, f"= '{raw}': allowed {_allowed(k)}")
        if k.max_length is not None and len(raw.encode("utf-8")) > k.max_length:
            raise _err(k, file, line, raw, f": longer than {k.max_length} characters")
        return raw
    if k.type == "number_or_auto" and raw == AUTO:
        return AUTO
    m = _NUMBER.match(raw)
    why = ""
    x = math.nan
    if m is None:
        why = "not a finite number"
    else:
        x = float(m.group(0))
        rest = raw[m.end():].lstrip(" ")
        if not math.isfinite(x):
            why = "not a finite number"
        elif rest:
            if k.unit == "s" and rest == "ms":
                x *= 1e-3
            elif not (k.unit and rest == k.unit):
                why = "wrong unit"
        if not why and k.type == "unsigned" and math.floor(x) != x:
            why = "not an integer"
    if why:
        raise _err(k, file, line, raw, f"= '{raw}': {why}; allowed {_allowed(k)}")
    return _check_range(k, x, file, line)


def _check_range(k: Key, x: float, file: str, line: int | None):
    if not (k.min <= x <= k.max):
        raise _err(k, file, line, x, f"= {x:g} outside the allowed range {_allowed(k)}")
    return int(x) if k.type == "unsigned" else x


def _key_or_error(file: str, section: str, name: str, line: int | None = None) -> Key:
    k = SCHEMA.key(file, section, name)
    if k is None:
        fname = SCHEMA.file_name(file)
        if not SCHEMA.keys_of(file, section):
            raise ConfigError(f"{_where(fname, line)}: unknown section [{section}] (key {name})", file=fname,
                              section=section, key=name, line=line)
        raise ConfigError(f"{_where(fname, line)}: unknown key {name} in [{section}]", file=fname,
                          section=section, key=name, line=line)
    return k


def validate(section: str, name: str, value, file: str = "runtime"):
    """Checks one value (a string as in the file, or a number / string) against the schema.

    Returns the value converted to the key's type; raises ConfigError naming file, section, key,
    value and the allowed range or choices. Node IDs are also checked against can/crane.dbc when
    cantools can load it (dbc_node_ids)."""
    k = _key_or_error(file, section, name)
    fname = SCHEMA.file_name(file)
    if isinstance(value, str):
        v = parse_value(k, value, fname)
    elif isinstance(value, bool) or k.type in ("string", "choice") or not isinstance(value, (int, float)):
        if k.type in ("number", "unsigned", "number_or_auto"):
            raise _err(k, fname, None, value, f"= {value!r}: not a number; allowed {_allowed(k)}")
        v = parse_value(k, str(value), fname)
    else:
        x = float(value)
        if not math.isfinite(x):
            raise _err(k, fname, None, value, f"= {value!r}: not a finite number; allowed {_allowed(k)}")
        if k.type == "unsigned" and math.floor(x) != x:
            raise _err(k, fname, None, value, f"= {value!r}: not an integer; allowed {_allowed(k)}")
        v = _check_range(k, x, fname, None)
    if k.default_kind == "dbc":
        _check_dbc(k, v, fname, None)
    return v


# ------------------------------------------------------------------------------ derived, DBC
def derive(section: str, values: Mapping[str, float]) -> dict[str, float]:
    """The derived values of one crane.ini section (config/schema.toml [[derived]]), summed in order."""
    out = {}
    for d in SCHEMA.derived:
        if d.section == section:
            total = values[d.sum[0]]
            for term in d.sum[1:]:
                total = total + values[term]
            out[d.name] = total
    return out


def pivot_a(harbour) -> tuple[float, float]:
    """Jib pivot A (x_A, z_A) of a harbour section (dataclass or mapping with xk, zk, a, b)."""
    vals = harbour if isinstance(harbour, Mapping) else {n: getattr(harbour, n) for n in ("xk", "zk", "a", "b")}
    d = derive("harbour", vals)
    return (d["x_A"], d["z_A"])


_DBC_PATH = Path(__file__).resolve().parent.parent.parent / "can" / "crane.dbc"
_dbc_cache: dict[str, int] | None = None


def dbc_node_ids(dbc: str | os.PathLike | None = None) -> dict[str, int] | None:
    """{'node_ctrl': 1, ...} from can/crane.dbc's NodeId attributes, or None without cantools.

    The schema does not restate the node IDs: the DBC fixes them (as CRANE_NODE_* in C)."""
    global _dbc_cache
    if dbc is None and _dbc_cache is not None:
        return _dbc_cache
    try:
        import cantools  # noqa: PLC0415 - lazy: only the node-ID check needs it
    except ImportError:
        return None
    db = cantools.database.load_file(str(dbc or _DBC_PATH), strict=False)
    ids = {f"node_{n.name.lower()}": int(n.dbc.attributes["NodeId"].value) for n in db.nodes}
    if dbc is None:
        _dbc_cache = ids
    return ids


def _check_dbc(k: Key, v: int, file: str, line: int | None) -> None:
    ids = dbc_node_ids()
    if ids is not None and k.name in ids and v != ids[k.name]:
        raise ConfigError(f"{_where(file, line)}: [{k.section}] {k.name} = {v}: the catalogue (can/crane.dbc) "
                          f"fixes it to {ids[k.name]}", file=file, section=k.section, key=k.name, value=v,
                          allowed=str(ids[k.name]), line=line)


# -------------------------------------------------------------------------------------- reading
def _read_text(path: Path, what: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as e:
        raise ConfigError(f"{path}: cannot open ({e.strerror or e}): {what}", file=str(path)) from None


def _parse_file(file: str, text: str, name: str) -> tuple[dict[tuple[str, str], Any], dict[tuple[str, str], int]]:
    """Values and lines of every key of one file; the first error raises (as the runtime reports it)."""
    try:
        entries = read_entries(text, name)
    except IniSyntaxError as e:
        raise ConfigError(str(e), file=name, line=e.line) from None
    values: dict[tuple[str, str], Any] = {}
    lines: dict[tuple[str, str], int] = {}
    for e in entries:
        k = _key_or_error_named(file, e, name)
        ident = (e.section, e.name)
        if ident in lines:
            raise ConfigError(f"{name}:{e.line}: duplicate key [{e.section}] {e.name} (first set on line "
                              f"{lines[ident]})", file=name, section=e.section, key=e.name, line=e.line)
        values[ident] = parse_value(k, e.value, name, e.line)
        lines[ident] = e.line
        if k.default_kind == "dbc":
            _check_dbc(k, values[ident], name, e.line)
    return values, lines


def _key_or_error_named(file: str, e: Entry, name: str) -> Key:
    try:
        return _key_or_error(file, e.section, e.name, e.line)
    except ConfigError as err:
        msg = str(err).replace(SCHEMA.file_name(file), name, 1)
        raise ConfigError(msg, file=name, section=e.section, key=e.name, line=e.line) from None


def _instance(file: str, section: str, values: Mapping[tuple[str, str], Any]):
    cls = section_class(file, section)
    return cls(**{k.name: values[(section, k.name)] for k in SCHEMA.keys_of(file, section)
                  if (section, k.name) in values})


def _missing(file: str, keys, values, label: str) -> None:
    for k in keys:
        if k.default_kind == "required" and (k.section, k.name) not in values:
            raise ConfigError(f"{label}: missing key [{k.section}] {k.name} (required)", file=label,
                              section=k.section, key=k.name)


@dataclass(frozen=True)
class CraneConfig:
    """crane.ini: one dataclass per section (None: not read for the machine asked for)."""
    path: str
    machine: str | None
    bridge: Any = None
    bridge_limits: Any = None
    harbour: Any = None
    harbour_limits: Any = None
    bridge_obstacles: Any = None
    harbour_obstacles: Any = None
    bridge_trolley_drive: Any = None
    harbour_jib_drive: Any = None
    harbour_lever_drive: Any = None
    #: derived values per section, e.g. derived["harbour"]["x_A"]
    derived: dict = field(default_factory=dict)
    lines: dict = field(default_factory=dict)


def load_crane(path: str | os.PathLike, machine: str | None = None) -> CraneConfig:
    """Reads and validates crane.ini: every section, or only those of `machine` ('bridge', 'harbour')."""
    path = Path(path)
    machines = SCHEMA.machines()
    if machine is not None and machine not in machines:
        raise ConfigError(f"unknown machine {machine!r} (allowed: {', '.join(machines)})", key="machine",
                          value=machine, allowed="|".join(machines))
    text = _read_text(path, "the crane description (config/crane.ini is the shipped one)")
    values, lines = _parse_file("crane", text, str(path))
    wanted = [s for s in SCHEMA.sections_of("crane") if machine is None or s.machine == machine]
    _missing("crane", [k for s in wanted for k in SCHEMA.keys_of("crane", s.name)], values, f"{path}")
    kw = {_attr(s.name): _instance("crane", s.name, values) for s in wanted}
    derived = {}
    for s in wanted:
        d = derive(s.name, {n: v for (sec, n), v in values.items() if sec == s.name})
        if d:
            derived[s.name] = d
    h = kw.get("harbour")
    if h is not None and not h.phi_min < h.phi_max:
        raise ConfigError(f"{path}:{lines[('harbour', 'phi_min')]}: [harbour] phi_min = {h.phi_min:g} rad: allowed "
                          f"below phi_max = {h.phi_max:g} rad", file=str(path), section="harbour", key="phi_min",
                          value=h.phi_min, line=lines[("harbour", "phi_min")])
    return CraneConfig(path=str(path), machine=machine, derived=derived,
                       lines={f"{s}.{n}": ln for (s, n), ln in lines.items()}, **kw)


@dataclass(frozen=True)
class RuntimeConfig:
    """runtime.ini: one dataclass per section, derived defaults resolved, plus the crane it names."""
    path: str
    machine: Any
    runtime: Any
    cycle: Any
    safety: Any
    control: Any
    can: Any
    lcm: Any
    crane: CraneConfig
    #: the keys the file sets ("section.name" -> line); the others are the schema's defaults
    lines: dict = field(default_factory=dict)


def _crane_path(runtime_path: Path, crane: str) -> Path:
    p = Path(crane)
    return p if p.is_absolute() else runtime_path.parent / p


def load_runtime(path: str | os.PathLike) -> RuntimeConfig:
    """Reads and validates runtime.ini and the crane file its [machine] crane names."""
    path = Path(path)
    text = _read_text(path, "pass an existing runtime configuration (config/runtime.ini is the shipped one)")
    values, lines = _parse_file("runtime", text, str(path))
    _missing("runtime", SCHEMA.keys_of("runtime"), values, f"{path}")
    kind = values[("machine", "kind")]
    cpath = _crane_path(path, values[("machine", "crane")])
    if not cpath.is_file():
        raise ConfigError(f"{cpath}: cannot open: fix [machine] crane in {path} (relative to its directory, "
                          "or absolute)", file=str(cpath))
    crane = load_crane(cpath, machine=kind)
    mach = getattr(crane, kind)
    full = dict(values)
    # the derived defaults of [cycle], as config.c's build() resolves them
    for name, src in (("hopper_x", "xk"), ("hopper_z", "zk"), ("transfer_tc", "tc")):
        full.setdefault(("cycle", name), getattr(mach, src))
    full.setdefault(("cycle", "return_tc"), full[("cycle", "transfer_tc")])
    egm = values.get(("cycle", "empty_grab_mass"))
    if egm is not None and egm > mach.m:
        ln = lines[("cycle", "empty_grab_mass")]
        raise ConfigError(f"{path}:{ln}: [cycle] empty_grab_mass = {egm:g} kg: allowed [1, {mach.m:g}] kg (the full "
                          "grab's mass m)", file=str(path), section="cycle", key="empty_grab_mass", value=egm,
                          allowed=f"[1, {mach.m:g}] kg", line=ln)
    full.setdefault(("cycle", "empty_grab_mass"), mach.m)
    ids = dbc_node_ids()
    if ids is not None:
        for k in SCHEMA.keys_of("runtime", "can"):
            if k.default_kind == "dbc":
                full.setdefault(("can", k.name), ids[k.name])
    period = full.get(("runtime", "period"), SCHEMA.key("runtime", "runtime", "period").default)
    ls = full.get(("runtime", "lockstep_timeout"), SCHEMA.key("runtime", "runtime", "lockstep_timeout").default)
    if ls < period:
        ln = lines.get(("runtime", "lockstep_timeout"))
        raise ConfigError(f"{_where(str(path), ln)}: [runtime] lockstep_timeout = {ls:g} s: allowed [{period:g}, 60] s "
                          "(at least one period)", file=str(path), section="runtime", key="lockstep_timeout",
                          value=ls, allowed=f"[{period:g}, 60] s", line=ln)
    kw = {_attr(s.name): _instance("runtime", s.name, full) for s in SCHEMA.sections_of("runtime")}
    return RuntimeConfig(path=str(path), crane=crane, lines={f"{s}.{n}": ln for (s, n), ln in lines.items()}, **kw)


# -------------------------------------------------------------------------------------- writing
def _flatten(values: Mapping) -> dict[tuple[str, str], Any]:
    """{'section.key': v} or {'section': {'key': v}} -> {(section, key): v}."""
    out: dict[tuple[str, str], Any] = {}
    for name, v in values.items():
        if isinstance(v, Mapping):
            for key, vv in v.items():
                out[(name, key)] = vv
        else:
            sec, dot, key = name.rpartition(".")
            if not dot:
                raise ConfigError(f"runtime.ini: override {name!r}: write 'section.key' (or {{section: {{key: v}}}})",
                                  key=name, value=v)
            out[(sec, key)] = v
    return out


def _format(k: Key, v) -> str:
    if k.type in ("string", "choice"):
        s = str(v)
        if "\n" in s or "\r" in s or re.search(r"\s;", s) or s != s.strip():
            raise _err(k, "runtime.ini", None, v, f"= {s!r}: not writable as one INI value")
        return s
    if k.type == "unsigned":
        return str(int(v))
    if k.type == "number_or_auto" and v == AUTO:
        return AUTO
    return repr(float(v))


def render_runtime_ini(values: Mapping, *, base: str | os.PathLike | None = None, header: str | None = None) -> str:
    """A runtime.ini: the base plus `values`, each key exactly once (an override replaces it).

    base None: the schema's defaults (every key with a fixed default is written; derived and DBC
    keys only when given); base a path: that runtime.ini's keys (its [machine] crane made absolute).
    `values`: {'section.key': v} or {'section': {'key': v}}; an unknown key, a wrong type or an
    out-of-range value raises ConfigError naming it. [machine] kind and crane are required."""
    current: dict[tuple[str, str], Any] = {}
    if base is None:
        for k in SCHEMA.keys_of("runtime"):
            if k.default_kind == "value":
                current[(k.section, k.name)] = int(k.default) if k.type == "unsigned" else k.default
    else:
        bpath = Path(base)
        current, _ = _parse_file("runtime", _read_text(bpath, "the base runtime.ini"), str(bpath))
        if ("machine", "crane") in current:
            current[("machine", "crane")] = str(_crane_path(bpath.resolve(), current[("machine", "crane")]))
    for (sec, name), v in _flatten(values).items():
        current[(sec, name)] = validate(sec, name, v, "runtime")
    _missing("runtime", SCHEMA.keys_of("runtime"), current, "runtime.ini")
    ls = current.get(("runtime", "lockstep_timeout"), SCHEMA.key("runtime", "runtime", "lockstep_timeout").default)
    period = current.get(("runtime", "period"), SCHEMA.key("runtime", "runtime", "period").default)
    if ls < period:
        raise ConfigError(f"runtime.ini: [runtime] lockstep_timeout = {ls:g} s: allowed [{period:g}, 60] s (at least "
                          "one period)", file="runtime.ini", section="runtime", key="lockstep_timeout", value=ls)
    out = [f"; {line}" if line else ";" for line in (header or "").splitlines()]
    out.append(f"; written by craneconfig from {SCHEMA_PATH.name} (docs/CONFIG.md lists every key)")
    for s in SCHEMA.sections_of("runtime"):
        keys = [k for k in SCHEMA.keys_of("runtime", s.name) if (s.name, k.name) in current]
        if not keys:
            continue
        out.append(f"\n[{s.name}]")
        for k in keys:
            out.append(f"{k.name} = {_format(k, current[(s.name, k.name)])}")
    return "\n".join(out) + "\n"


def write_runtime_ini(path: str | os.PathLike, overrides: Mapping, *, base: str | os.PathLike | None = None,
                      header: str | None = None) -> Path:
    """Writes render_runtime_ini(overrides, base=base, header=header) to path; returns the path."""
    path = Path(path)
    path.write_text(render_runtime_ini(overrides, base=base, header=header), encoding="utf-8")
    return path
