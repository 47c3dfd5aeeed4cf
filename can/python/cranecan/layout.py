"""The DBC's frame layouts as plain data, and a codec over them that needs no cantools at run time.

    codec = Codec()                         # layouts of can/crane.dbc, E2E as in catalogue.Catalogue
    arb_id, data = codec.encode("TrolleyFeedback", {"Position": 1.5, "Velocity": 0.2})
    d = codec.decode(arb_id, data)          # Decoded(name, values, status, reason)

Why a second codec next to ``catalogue.Catalogue``: the simulated plant encodes and decodes ~13
frames per scan inside a TCG VM, where importing cantools, parsing the DBC and cantools' per-frame
checks cost seconds at start and milliseconds per scan.  ``Catalogue`` stays the independent
cantools reference; tests/python/plant/test_plant_codec.py checks this codec against it byte for
byte (every message, random in-range values, E2E counters) and the rejection reasons.

The layouts come from the DBC alone, parsed with cantools once per DBC content: the build generates
them (can/gen/gen_can.py -> ``build*/can/generated/python/crane_dbc_layout.json``, nothing committed),
and ``load_layout`` takes the first file whose recorded SHA-256 matches the DBC from: the file named
by ``$CRANECAN_LAYOUT``, the build trees of this checkout, a cache in this package's ``__pycache__``;
else it parses the DBC with cantools (the generator's own code) and writes that cache (best effort:
a read-only tree only costs the parse).  A stale file can therefore never be used.

Only little-endian (Intel) signals exist in crane.dbc; a big-endian one is rejected when the layout
is built, not mis-encoded.
"""
from __future__ import annotations

import glob
import hashlib
import importlib.util
import json
import math
import os
import sys
from dataclasses import dataclass, field

from .e2e import Checker, Sender, Status, freshness_counter

DBC_PATH = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "crane.dbc"))
ROOT = os.path.normpath(os.path.join(os.path.dirname(DBC_PATH), ".."))
# where the build writes the layout (can/CMakeLists.txt): every build tree of this checkout
GENERATED_GLOBS = [os.path.join(ROOT, "build*", "can", "generated", "python", "crane_dbc_layout.json")]
GENERATOR = os.path.join(ROOT, "can", "gen", "gen_can.py")
CACHE_DIR = os.path.join(os.path.dirname(__file__), "__pycache__")
E2E_SIGNALS = ("E2eCrc", "E2eCounter")
FORMAT = 2      # bump when the JSON layout's fields change


def round_half_away(x: float) -> int:
    """C's round(): ties away from zero (Python's round() goes to even)."""
    return int(math.copysign(math.floor(abs(x) + 0.5), x))


@dataclass
class Decoded:
    name: str | None
    values: dict = field(default_factory=dict)
    status: Status | None = None   # E2E status for protected messages
    reason: str = "ok"

    @property
    def ok(self) -> bool:
        return self.reason == "ok"


@dataclass(frozen=True)
class SignalLayout:
    name: str
    start: int          # LSB bit position, little-endian bit numbering
    length: int
    signed: bool
    scale: float
    offset: float
    minimum: float | None
    maximum: float | None
    unit: str | None


@dataclass(frozen=True)
class MessageLayout:
    name: str
    frame_id: int
    length: int
    data_id: int | None          # E2E data ID, None when not protected
    signals: tuple[SignalLayout, ...]
    freshness: bool = False      # DBC E2EFreshness: the alive counter echoes the SYNC answered


# -- building and caching the layout --------------------------------------------------------------
def dbc_sha256(dbc_path: str) -> str:
    with open(dbc_path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _generator():
    """can/gen/gen_can.py, the build's generator, so that the layout is built by one piece of code."""
    spec = importlib.util.spec_from_file_location("cranecan_gen_can", GENERATOR)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def layout_from_dbc(dbc_path: str = DBC_PATH) -> dict:
    """Parse the DBC with cantools (the slow path) into the JSON-able layout document."""
    gen = _generator()
    _db, msgs, _groups = gen.load(dbc_path)
    doc = gen.gen_layout(dbc_path, msgs)
    assert doc["format"] == FORMAT, "cranecan.layout.FORMAT and gen_can.LAYOUT_FORMAT differ"
    return doc


def generated_candidates() -> list[str]:
    """Layout files the build may have written, most specific first."""
    out = [os.environ["CRANECAN_LAYOUT"]] if os.environ.get("CRANECAN_LAYOUT") else []
    for pattern in GENERATED_GLOBS:
        out += sorted(glob.glob(pattern))
    return out


def _read(path: str, sha: str) -> dict | None:
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("dbc_sha256") != sha:
        return None
    return doc


def _write_atomic(path: str, doc: dict) -> None:
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)      # two plants starting together both write; each reader sees a whole file


def load_layout(dbc_path: str = DBC_PATH) -> dict:
    """The layout document of ``dbc_path``: a generated file, the cache, or a fresh cantools parse."""
    sha = dbc_sha256(dbc_path)
    cache = os.path.join(CACHE_DIR, f"crane_dbc_layout-{sha[:16]}.json")
    for path in generated_candidates() + [cache]:
        doc = _read(path, sha)
        if doc is not None:
            return doc
    doc = layout_from_dbc(dbc_path)
    try:
        os.makedirs(CACHE_DIR, exist_ok=True)
        _write_atomic(cache, doc)
    except OSError:
        pass
    return doc


# -- the codec -------------------------------------------------------------------------------------
class Codec:
    """encode/decode/data_id/message/checker/no_new_data with ``catalogue.Catalogue``'s semantics."""

    def __init__(self, dbc_path: str = DBC_PATH, max_delta: int = 2, max_no_new_data: int = 10,
                 layout: dict | None = None) -> None:
        doc = layout if layout is not None else load_layout(dbc_path)
        self._by_name: dict[str, MessageLayout] = {}
        self._by_id: dict[int, MessageLayout] = {}
        # per message: (frame_id, length, data_id, value signals as tuples) for the hot paths
        self._enc: dict[str, tuple] = {}
        self._dec: dict[int, tuple] = {}
        for md in doc["messages"]:
            sigs = tuple(SignalLayout(**s) for s in md["signals"])
            m = MessageLayout(md["name"], md["frame_id"], md["length"], md["data_id"], sigs, md["freshness"])
            self._by_name[m.name] = m
            self._by_id[m.frame_id] = m
            vals = tuple((s.name, s.start, (1 << s.length) - 1, s.signed, 1 << s.length, s.scale, s.offset,
                          s.minimum, s.maximum, s.unit) for s in sigs if s.name not in E2E_SIGNALS)
            self._enc[m.name] = (m.frame_id, m.length, m.data_id, vals)
            self._dec[m.frame_id] = (m.name, m.length, m.data_id, vals)
        self._senders: dict[str, Sender] = {}
        self._checkers: dict[str, Checker] = {}
        self._max_delta, self._max_no_new_data = max_delta, max_no_new_data

    # -- catalogue facts ---------------------------------------------------------
    def message(self, name_or_id) -> MessageLayout:
        if isinstance(name_or_id, str):
            return self._by_name[name_or_id]
        return self._by_id[name_or_id]

    def data_id(self, name_or_id) -> int | None:
        return self.message(name_or_id).data_id

    def freshness_messages(self) -> tuple[str, ...]:
        """The messages whose alive counter echoes the SYNC they answer (DBC E2EFreshness)."""
        return tuple(m.name for m in self._by_name.values() if m.freshness)

    def answer_sync(self, sync_counter: int) -> None:
        """Freshness (docs/CAN.md): the next frame of every E2EFreshness message answers this SYNC,
        its alive counter is sync_counter mod 15 (ValueError outside 1..240)."""
        c = freshness_counter(sync_counter)
        for name in self.freshness_messages():
            self._senders.setdefault(name, Sender()).counter = c

    # -- encode ------------------------------------------------------------------
    def encode(self, name: str, values: dict) -> tuple[int, bytes]:
        """Physical values in, (CAN id, payload) out, E2E applied when protected; raises
        ValueError naming the signal for a missing, non-finite or out-of-range value."""
        frame_id, length, did, sigs = self._enc[name]
        word = 0
        for sname, start, mask, _signed, _span, scale, offset, lo, hi, unit in sigs:
            try:
                v = values[sname]
            except KeyError:
                raise ValueError(f"{name}.{sname}: missing") from None
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{name}.{sname}: {v} is not finite")
            if (lo is not None and v < lo) or (hi is not None and v > hi):
                raise ValueError(f"{name}.{sname}: {v} outside [{lo}, {hi}] {unit or ''}")
            x = (v - offset) / scale      # round_half_away, inlined: the plant's hottest loop
            word |= (int(math.copysign(math.floor(abs(x) + 0.5), x)) & mask) << start
        data = word.to_bytes(length, "little")
        if did is not None:
            data = self._senders.setdefault(name, Sender()).protect(did, data)
        return frame_id, data

    # -- decode ------------------------------------------------------------------
    def checker(self, name: str) -> Checker:
        return self._checkers.setdefault(name, Checker(self._max_delta, self._max_no_new_data))

    def no_new_data(self, name: str) -> Status:
        """Reports a cycle without a frame of `name` (E2E NO_NEW_DATA path)."""
        if self.data_id(name) is None:
            raise ValueError(f"{name} is not E2E protected")
        return self.checker(name).check(0, None)

    def decode(self, arb_id: int, data: bytes) -> Decoded:
        """Frame in, checked physical values out; never raises for a bad frame."""
        entry = self._dec.get(arb_id)
        if entry is None:
            return Decoded(None, reason="unknown_id")
        name, length, did, sigs = entry
        if len(data) != length:
            return Decoded(name, reason="wrong_dlc")
        status = None
        if did is not None:
            status = self.checker(name).check(did, bytes(data))
            if status != Status.OK:
                return Decoded(name, status=status, reason=status.name.lower())
        word = int.from_bytes(data, "little")
        values = {}
        for sname, start, mask, signed, span, scale, offset, lo, hi, _unit in sigs:
            raw = (word >> start) & mask
            if signed and raw > mask >> 1:
                raw -= span
            v = raw * scale + offset
            if (lo is not None and v < lo - 1e-9 * abs(scale)) or (hi is not None and v > hi + 1e-9 * abs(scale)):
                return Decoded(name, status=status, reason="out_of_range", values={"bad_signal": sname})
            values[sname] = v
        return Decoded(name, values, status, "ok")


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m cranecan.layout",
                                 description="Print the layout JSON of can/crane.dbc and where it was found.")
    ap.add_argument("--dbc", default=DBC_PATH)
    a = ap.parse_args(argv)
    json.dump(layout_from_dbc(a.dbc), sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
