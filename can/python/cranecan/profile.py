"""The frame set of a bus profile (runtime.ini ``[can] profile``): one rule, used by the EDS
generator (can/gen/gen_eds.py), the bus-load budget (bench/busload.py) and the plant.

``native``: can/crane.dbc as it is.
``cia402``: can/crane.dbc with the drive frames replaced by can/crane_cia402.dbc's CiA 402 PDOs:
a crane.dbc frame goes when crane_cia402.dbc has a frame with its identifier, or when it is named in
crane_cia402.dbc's database attribute ``Cia402Replaces`` (the broadcast Command frame, whose
enable / fault reset / brake bits are the controlword's in this profile). Everything else (SYNC,
EMCY, heartbeats, the rope sensor's E2E-protected frames, the operator panel) stays.
"""
from __future__ import annotations

import os

import cantools

from .layout import DBC_PATH

PROFILES = ("native", "cia402")
CIA402_DBC_PATH = os.path.join(os.path.dirname(DBC_PATH), "crane_cia402.dbc")


def replaced(native_db, cia_db) -> list[str]:
    """Names of the crane.dbc frames the cia402 profile does not send."""
    ids = {m.frame_id for m in cia_db.messages}
    a = cia_db.dbc.attributes.get("Cia402Replaces") if cia_db.dbc is not None else None
    names = set(a.value.split()) if a is not None else set()
    unknown = names - {m.name for m in native_db.messages}
    if unknown:
        raise ValueError(f"crane_cia402.dbc: Cia402Replaces names {sorted(unknown)}, not frames of crane.dbc")
    return [m.name for m in native_db.messages if m.frame_id in ids or m.name in names]


def load(profile: str = "native", dbc_path: str = DBC_PATH, cia402_path: str = CIA402_DBC_PATH):
    """The cantools database of the profile's frame set (sorted by identifier)."""
    if profile not in PROFILES:
        raise ValueError(f"profile {profile!r}: allowed {', '.join(PROFILES)}")
    db = cantools.database.load_file(dbc_path, strict=True)
    if profile == "native":
        return db
    cia = cantools.database.load_file(cia402_path, strict=True)
    gone = set(replaced(db, cia))
    msgs = [m for m in db.messages if m.name not in gone] + list(cia.messages)
    db._messages = sorted(msgs, key=lambda m: m.frame_id)   # cantools has no public setter
    db.refresh()
    return db
