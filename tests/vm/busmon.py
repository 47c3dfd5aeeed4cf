"""Bus monitor of the fault matrix: every frame the runtime put on its interface, decoded with the DBC.

The capture is candump's log format (`candump -L vcan1`), taken by a process of its own, so the check
does not depend on anything the runtime, the peer or the gateway report about themselves. Checked
for every frame from the runtime (SYNC, Command, setpoints, heartbeat):
  * it decodes with the DBC, every signal finite and inside its DBC range;
  * E2E: CRC right, and the alive counter advanced by exactly the number of cycles since the
    message's previous frame (Command.Tick): +1 per cycle, never a repeat, and after a silent gap on
    the wire (bus-off: the runtime keeps counting, the receivers report NO_NEW_DATA) the jump equals
    the gap; SYNC counter 1..240 likewise;
  * setpoints inside the crane's limits (config/crane.ini) and their rate limits (config/runtime.ini),
    the rate taken over the cycles between two frames (Command.Tick), so a gap on the wire (bus-off)
    does not hide a step; the first automatic tick after the manual handover is exempt from the
    force rate check, as the runtime documents (bumpless transfer of the static force is the drive's);
  * every cycle is Command, one of each setpoint, then SYNC last.
Frames from the plant side (forwarded by the gateway, some of them broken on purpose) are counted.
"""
from __future__ import annotations

import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
from cranecan.catalogue import Catalogue  # noqa: E402  (installed: pyproject.toml)
from cranecan.e2e import COUNTER_MODULO  # noqa: E402

RUNTIME_IDS = {0x080: "Sync", 0x181: "Command", 0x202: "TrolleySetpoint", 0x203: "SlewSetpoint",
               0x204: "LuffSetpoint", 0x205: "HoistSetpoint", 0x701: "HeartbeatCtrl"}
MODE_AUTOMATIC = 2


_CAT: list = []


def _catalogue() -> Catalogue:
    """One per process: parsing the DBC costs seconds under TCG; every frame is checked on its own."""
    if not _CAT:
        _CAT.append(Catalogue())
    return _CAT[0]


def parse_candump(path: str) -> list[tuple[float, int, bytes]]:
    """(time, id, data) of each data frame in a `candump -L` log; error frames are left out."""
    out = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or "#" not in parts[2]:
                continue
            ident, _, data = parts[2].partition("#")
            if len(ident) > 3 or data.startswith("R"):
                continue  # extended (error frames carry the error flag in a 29-bit id) or remote
            out.append((float(parts[0].strip("()")), int(ident, 16), bytes.fromhex(data)))
    return out


def check(frames, *, max_force: float, max_hoist_speed: float, force_rate: float, hoist_accel: float,
          period: float) -> dict:
    """Returns counts, the decoded cycles and every violation (an empty list is a clean run)."""
    cat = _catalogue()
    alive: dict[str, tuple[int, int]] = {}   # message -> (counter, tick) of its previous frame
    bad: list[str] = []
    cycles: list[dict] = []        # one per SYNC: what the runtime sent before it
    cur: dict = {}
    last_sync = None
    tick = None                    # this cycle's Command.Tick
    prev = None                    # the last completed automatic cycle: (tick, force, hoist speed)
    prev_mode = None
    n_rt = n_other = 0
    for t, ident, data in frames:
        name = RUNTIME_IDS.get(ident)
        if name is None:
            n_other += 1
            continue
        n_rt += 1
        if name == "Sync":
            if len(data) != 1 or not 1 <= data[0] <= 240:
                bad.append(f"SYNC {data.hex()}: counter outside 1..240")
            elif last_sync is not None and tick is not None and \
                    (data[0] - 1) != (last_sync[0] - 1 + tick - last_sync[1]) % 240:
                bad.append(f"SYNC counter {last_sync[0]} -> {data[0]} over {tick - last_sync[1]} cycles")
            if len(data) == 1 and tick is not None:
                last_sync = (data[0], tick)
            missing = {"Command", "TrolleySetpoint", "HoistSetpoint"} - cur.keys()
            if missing:
                bad.append(f"cycle before SYNC {len(cycles)}: {sorted(missing)} not sent")
            cycles.append(cur)
            if "Command" in cur and "TrolleySetpoint" in cur and "HoistSetpoint" in cur:
                mode = int(cur["Command"]["Mode"])
                force = cur["TrolleySetpoint"]["Force"]
                speed = cur["HoistSetpoint"]["Speed"]
                if prev is not None:
                    dn = (tick - prev[0]) % 65536
                    if dn == 0:
                        bad.append(f"tick {tick} repeated")
                    q = 0.1                        # one force step of the DBC (0.1 N): rounding of both ends
                    first_auto = mode == MODE_AUTOMATIC and prev_mode != MODE_AUTOMATIC
                    if not first_auto and abs(force - prev[1]) > force_rate * period * dn + q:
                        bad.append(f"tick {tick}: force step {force - prev[1]:.1f} N over {dn} cycles")
                    if abs(speed - prev[2]) > hoist_accel * period * dn + 2e-6:
                        bad.append(f"tick {tick}: hoist speed step {speed - prev[2]:.4f} m/s over {dn} cycles")
                prev, prev_mode = (tick, force, speed), mode
            cur = {}
            continue
        # every frame is checked on its own (CRC, range); the counter against the cycles elapsed
        if len(data) > 1:                  # the frame's own counter is taken as in sequence
            cat.checker(name).last_counter = ((data[1] & 0x0F) - 1) % COUNTER_MODULO
        d = cat.decode(ident, data)
        if d.ok and name == "Command":
            tick = int(d.values["Tick"])
        if d.ok and cat.data_id(name) is not None and tick is not None:
            ctr = data[1] & 0x0F
            if name in alive:
                want = (alive[name][0] + tick - alive[name][1]) % COUNTER_MODULO
                if ctr != want or tick == alive[name][1]:
                    bad.append(f"{name} tick {tick}: alive counter {ctr}, expected {want}")
            alive[name] = (ctr, tick)
        if not d.ok:
            bad.append(f"{name} {data.hex()}: {d.reason}")
            continue
        if name in cur:
            bad.append(f"{name} twice in one cycle")
        if any(isinstance(v, float) and not math.isfinite(v) for v in d.values.values()):
            bad.append(f"{name}: non-finite value {d.values}")
        if name == "TrolleySetpoint" and abs(d.values["Force"]) > max_force:
            bad.append(f"TrolleySetpoint {d.values['Force']} N beyond the drive limit {max_force} N")
        if name == "HoistSetpoint" and abs(d.values["Speed"]) > max_hoist_speed:
            bad.append(f"HoistSetpoint {d.values['Speed']} m/s beyond the hoist limit {max_hoist_speed} m/s")
        cur[name] = d.values
    return {"runtime_frames": n_rt, "other_frames": n_other, "cycles": cycles, "violations": bad}
