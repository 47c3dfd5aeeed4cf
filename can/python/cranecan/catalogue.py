"""The crane CAN catalogue (can/crane.dbc) with E2E, for Python nodes and tests.

    cat = Catalogue()                       # loads can/crane.dbc
    arb_id, data = cat.encode("TrolleyFeedback", {"Position": 1.5, "Velocity": 0.2})
    msg = cat.decode(arb_id, data)          # Decoded(name, values, status, reason)

encode() fills in the alive counter and CRC of protected messages (one counter
per message, per Catalogue instance) and raises ValueError, naming the signal,
for a value outside its DBC range: values are never clamped. decode() never
raises for bad frames: it returns reason "ok" or the rejection reason, the same
reasons the C codec counts ("unknown_id", "wrong_dlc", "wrong_crc", "repeated",
"wrong_sequence", "out_of_range").
"""
from __future__ import annotations

import math

import cantools

from .e2e import Checker, Sender, Status, freshness_counter
from .layout import DBC_PATH, E2E_SIGNALS, Decoded, round_half_away


class Catalogue:
    def __init__(self, dbc_path: str = DBC_PATH, max_delta: int = 2, max_no_new_data: int = 10) -> None:
        self.db = cantools.database.load_file(dbc_path, strict=True)
        self._senders: dict[str, Sender] = {}
        self._checkers: dict[str, Checker] = {}
        self._max_delta, self._max_no_new_data = max_delta, max_no_new_data

    # -- catalogue facts ---------------------------------------------------------
    def message(self, name_or_id):
        if isinstance(name_or_id, str):
            return self.db.get_message_by_name(name_or_id)
        return self.db.get_message_by_frame_id(name_or_id)

    def data_id(self, name_or_id) -> int | None:
        """E2E data ID of a protected message, None for unprotected ones."""
        m = self.message(name_or_id)
        attrs = m.dbc.attributes
        if "E2EProtected" not in attrs or attrs["E2EProtected"].value not in (1, "Yes"):
            return None
        return int(attrs["E2EDataID"].value)

    def freshness_messages(self) -> tuple[str, ...]:
        """The messages whose alive counter echoes the SYNC they answer (DBC E2EFreshness)."""
        return tuple(m.name for m in self.db.messages
                     if "E2EFreshness" in m.dbc.attributes and m.dbc.attributes["E2EFreshness"].value in (1, "Yes"))

    def answer_sync(self, sync_counter: int) -> None:
        """Freshness (docs/CAN.md): the next frame of every E2EFreshness message answers this SYNC,
        its alive counter is sync_counter mod 15 (ValueError outside 1..240)."""
        c = freshness_counter(sync_counter)
        for name in self.freshness_messages():
            self._senders.setdefault(name, Sender()).counter = c

    # -- encode ------------------------------------------------------------------
    def encode(self, name: str, values: dict) -> tuple[int, bytes]:
        """Physical values in, (CAN id, payload) out, E2E applied when protected."""
        m = self.message(name)
        did = self.data_id(name)
        full = dict(values)
        for s in m.signals:
            if s.name in E2E_SIGNALS:
                full[s.name] = 0
                continue
            if s.name not in full:
                raise ValueError(f"{name}.{s.name}: missing")
            v = full[s.name]
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"{name}.{s.name}: {v} is not finite")
            if (s.minimum is not None and v < s.minimum) or (s.maximum is not None and v > s.maximum):
                raise ValueError(f"{name}.{s.name}: {v} outside [{s.minimum}, {s.maximum}] {s.unit or ''}")
        # cantools truncates towards zero; round to the nearest step like the C side
        # (cantools --use-round), so both produce the same bytes for the same value.
        raw = {}
        for s in m.signals:
            v = full[s.name]
            raw[s.name] = round_half_away((v - s.offset) / s.scale) if s.name not in E2E_SIGNALS else 0
        data = m.encode(raw, scaling=False, strict=True)
        if did is not None:
            data = self._senders.setdefault(name, Sender()).protect(did, data)
        return m.frame_id, bytes(data)

    # -- decode ------------------------------------------------------------------
    def checker(self, name: str) -> Checker:
        return self._checkers.setdefault(name, Checker(self._max_delta, self._max_no_new_data))

    def no_new_data(self, name: str) -> Status:
        """Reports a cycle without a frame of `name` (E2E NO_NEW_DATA path)."""
        if self.data_id(name) is None:
            raise ValueError(f"{name} is not E2E protected")
        return self.checker(name).check(0, None)

    def decode(self, arb_id: int, data: bytes) -> Decoded:
        """Frame in, checked physical values out (see the module docstring)."""
        try:
            m = self.message(arb_id)
        except KeyError:
            return Decoded(None, reason="unknown_id")
        if len(data) != m.length:
            return Decoded(m.name, reason="wrong_dlc")
        status = None
        did = self.data_id(m.name)
        if did is not None:
            status = self.checker(m.name).check(did, bytes(data))
            if status != Status.OK:
                return Decoded(m.name, status=status, reason=status.name.lower())
        raw = m.decode(bytes(data), decode_choices=False, scaling=False)
        values = {}
        for s in m.signals:
            if s.name in E2E_SIGNALS:
                continue
            v = raw[s.name] * s.scale + s.offset
            if (s.minimum is not None and v < s.minimum - 1e-9 * abs(s.scale)) or \
               (s.maximum is not None and v > s.maximum + 1e-9 * abs(s.scale)):
                return Decoded(m.name, status=status, reason="out_of_range", values={"bad_signal": s.name})
            values[s.name] = v
        return Decoded(m.name, values, status, "ok")
