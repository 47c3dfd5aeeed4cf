"""crane-runtime on real vcan against a scripted python-can peer (tests/vm/peer.py), lock-step.

Asserted: a full automatic cycle with every phase change at its exact cycle; the SYNC and
setpoint stream (SYNC counter 1..240, Command.Tick = cycle, every runtime frame passes the
peer's E2E and range checks); the E2E counters (a corrupted frame counted, no stop below N; the counter jump after a gap);
feedback timeout -> SAFE_STOP at its cycle bound, the ramp to the holding action, restart by an
explicit reset; telemetry without sequence gaps, every message captured by lcm-logger.
NMT master ([can] nmt_master = on, against sim_plant's CiA 301 nodes, python canopen as monitor):
the boot sequence on the bus, the refusal without nodes, and three fault-matrix rows (NMT stop of
a drive, a drive EMCY, a node reboot mid-cycle) with their bounded reaction and the runtime's EMCY.
Timing never decides a verdict: lock-step makes the cycle numbers exact.
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time

import pytest

from conftest import LCM_URL, ROOT

HERE = os.path.dirname(os.path.abspath(__file__))
PY = sys.executable
N_FB, R, B = 3, 50, 20
HANDBACK = 10                  # handback = 0.1 s at 10 ms
# HANDBACK lasts handback, at least the brake-in (brake delay, then ramp: docs/CONTROL.md)
HB_CYCLES = max(HANDBACK, R + B)

RUNTIME_INI = """
[machine]
kind = bridge
crane = {root}/config/crane.ini
[runtime]
period = 0.010
timebase = lockstep
lockstep_timeout = 2.0
[cycle]
hopper_x = 1.5
hopper_z = 1.0
end_x0 = 0.0
end_z0 = 0.0
transfer_tc = 8.0
return_tc = 8.0
dwell = 0.2
handback = 0.1
empty_grab_mass = 5000.0
; the scripted peer has no load cell and these rows assert every phase change at its exact scan:
; the configured masses, no load cell (the start's wait for the weighing: tests/runtime, tests/cli)
mass_source = configured
[safety]
feedback_timeout_cycles = {n_fb}
ramp_cycles = {r}
brake_delay_cycles = {b}
[can]
interface = vcan0
load_cell = off
"""


class Subscriber:
    """In-process LCM subscriber of telemetry and events."""

    def __init__(self):
        import lcm
        from craneruntime import event_t, telemetry_t
        self.lc = lcm.LCM(LCM_URL)
        self.tel, self.ev = [], []
        self.lc.subscribe("CRANE_TELEMETRY", lambda c, d: self.tel.append(telemetry_t.decode(d)))
        self.lc.subscribe("CRANE_EVENTS", lambda c, d: self.ev.append(event_t.decode(d)))
        self.stop = False
        self.th = threading.Thread(target=self._run, daemon=True)
        self.th.start()

    def _run(self):
        while not self.stop:
            self.lc.handle_timeout(50)

    def close(self):
        time.sleep(0.5)
        self.stop = True
        self.th.join(5)


def run(tmp_path, build, env, name, script, cycles, peer_args=()):
    import lcm
    ini = tmp_path / f"{name}.ini"
    ini.write_text(RUNTIME_INI.format(root=ROOT, n_fb=N_FB, r=R, b=B))
    cmds = tmp_path / f"{name}.cmd"
    cmds.write_text(script)
    stats, peer_log, lcm_log = (tmp_path / f"{name}.{s}" for s in ("json", "peer.json", "lcmlog"))
    site = os.path.dirname(os.path.dirname(lcm.__file__))
    logger = subprocess.Popen([os.path.join(site, "bin", "lcm-logger"), f"--lcm-url={LCM_URL}", "-f",
                               str(lcm_log)], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    sub = Subscriber()
    peer = subprocess.Popen([PY, os.path.join(HERE, "peer.py"), "--log", str(peer_log), "--idle", "5",
                             *peer_args], env=env, stdout=subprocess.PIPE, text=True)
    assert peer.stdout.readline().strip() == "ready"
    time.sleep(0.3)  # the logger subscribes
    rt = subprocess.run([os.path.join(build, "bin", "crane-runtime"), "--config", str(ini), "--commands",
                         str(cmds), "--cycles", str(cycles), "--stats-json", str(stats)],
                        env=env, capture_output=True, text=True, timeout=150)
    peer.wait(timeout=30)
    sub.close()
    logger.send_signal(signal.SIGINT)
    logger.wait(timeout=10)
    assert rt.returncode == 0, rt.stderr
    log = lcm.EventLog(str(lcm_log), "r")
    logged = [craneruntime_seq(e) for e in log if e.channel == "CRANE_TELEMETRY"]
    return (json.loads(stats.read_text()), json.loads(peer_log.read_text()), sub, logged, rt.stderr)


def craneruntime_seq(e):
    from craneruntime import telemetry_t
    return telemetry_t.decode(e.data).seq


def check_stream(recs, cycles):
    assert len(recs) == cycles
    for i, r in enumerate(recs):
        assert r["i"] == i
        assert r["sync"] == (i % 240) + 1, f"SYNC counter at cycle {i}"
        assert r["tick"] == i, f"Command.Tick at cycle {i}"
        assert r["bad"] == 0, f"runtime frame failed the peer's E2E/range check at cycle {i}"
        assert r["frames"] == (5 if i % 10 == 0 else 4), f"frames before SYNC {i}"  # cmd, trolley, hoist, [hb], sync


def check_telemetry(sub, logged, cycles):
    seqs = [m.seq for m in sub.tel]
    assert seqs == list(range(cycles)), "telemetry sequence gaps"
    assert [m.cycle for m in sub.tel] == list(range(cycles))
    assert logged == list(range(cycles)), "lcm-logger missed telemetry"


def test_full_automatic_cycle(tmp_path, build, lcm_env):
    cycles = 1660 + HB_CYCLES
    st, recs, sub, logged, err = run(tmp_path, build, lcm_env, "full", "20 start 0 0 0\n", cycles)
    assert st["cycles"] == cycles and st["lockstep_timeouts"] == 0 and st["e2e_errors"] == 0
    assert st["final_phase"] == "WAIT_HANDOVER"
    check_stream(recs, cycles)
    changes = [(e.cycle, e.phase_name) for e in sub.ev if not e.rejected]
    # tc = 8 s at 10 ms: 800 cycles per transfer; dwell 20, handback 10
    assert changes == [(20, "TRANSFER_TO_HOPPER"), (820, "DISCHARGE"), (840, "RETURN_TO_VESSEL"),
                       (1640, "HANDBACK"), (1640 + HB_CYCLES, "WAIT_HANDOVER")], err
    assert all(r["mode"] == 2 for r in recs[20:1640]) and recs[10]["mode"] == 1
    assert max(abs(r["force"]) for r in recs) < 60000.0
    tel = sub.tel
    assert abs(tel[819].ref_x - 1.5) < 1e-3 and abs(tel[819].ref_z - 1.0) < 1e-3
    assert abs(tel[1639].meas_x) < 0.1 and abs(tel[1639].meas_z) < 1e-3   # back at end point 0
    check_telemetry(sub, logged, cycles)


def test_e2e_timeout_safe_stop_restart(tmp_path, build, lcm_env):
    cycles = 260 + HB_CYCLES
    st, recs, sub, logged, err = run(
        tmp_path, build, lcm_env, "faults", "20 start 0 0 0\n240 reset\n", cycles,
        ["--corrupt", "HoistFeedback:100:101", "--drop", "TrolleyFeedback:150:154"])
    check_stream(recs, cycles)
    # one corrupted frame: counted (CRC), below N, no reaction (the next counter jump of 2 is within
    # max_delta); 4 dropped: 4 lock-step timeouts, missing. The feedback's alive counter echoes the
    # SYNC it answers (freshness), so the first trolley frame after the gap jumps by 5 > max_delta = 2:
    # one E2E sequence error (Profile 11's WRONGSEQUENCE), 2 in all; the runtime is in SAFE_STOP then
    assert st["lockstep_timeouts"] == 4
    assert st["e2e_errors"] == 2
    tel = {m.cycle: m for m in sub.tel}
    assert tel[102].e2e_errors == 1 and tel[102].phase == 1
    changes = [(e.cycle, e.phase_name, e.cause_name) for e in sub.ev if not e.rejected]
    # the answer to SYNC 150 is read in cycle 151: missing at 151, 152, 153 -> SAFE_STOP at 153
    stop = 150 + N_FB
    assert changes[0] == (20, "TRANSFER_TO_HOPPER", "none")
    assert changes[1] == (stop, "SAFE_STOP", "feedback_missing"), err
    # the ramp to the holding action from the last value sent before the trigger
    f0 = recs[stop - 1]["force"]
    for k in range(R):
        assert abs(recs[stop + k]["force"]) <= abs(f0) + 0.1
        assert recs[stop + k]["hmode"] == 2 and recs[stop + k]["brake"]
    assert recs[stop + R - 1]["force"] == 0.0
    assert recs[stop + R]["hmode"] == 0 and not recs[stop + R]["brake"]
    assert recs[stop + R + B - 1]["enable"] and not recs[stop + R + B]["enable"]
    # stays stopped without a command; reset at 240 pulses FaultReset, HANDBACK at 241, WAIT after it
    assert all(r["phase"] == 5 for r in recs[stop:240])
    assert recs[240]["reset"]
    assert changes[2:] == [(241, "HANDBACK", "none"), (241 + HB_CYCLES, "WAIT_HANDOVER", "none")]
    check_telemetry(sub, logged, cycles)


# --------------------------------------------------------------------------------------------------
# NMT master, heartbeat consumer and EMCY (issue 16): crane-runtime against the simulated plant's
# CiA 301 nodes (sim_plant, python canopen), python canopen as an independent monitor on vcan0, and
# candump for the bus order. Lock-step: cycle numbers are exact; the injections come from the
# monitor, a third party on the bus, so their cycle is read from the candump log (the first SYNC
# after the injected frame), never from timing.

NMT_INI = """
[machine]
kind = bridge
crane = {root}/config/crane.ini
[runtime]
period = 0.010
timebase = lockstep
lockstep_timeout = {lt}
[cycle]
hopper_x = 1.5
hopper_z = 1.0
end_x0 = 0.0
end_z0 = 0.0
transfer_tc = 8.0
return_tc = 8.0
dwell = 0.2
handback = 0.1
empty_grab_mass = 5000.0
; the NMT rows inject their fault at a fixed scan of the transfer: a start at its command's scan,
; without the load cell's weighing (the configured masses, no load cell)
mass_source = configured
[safety]
feedback_timeout_cycles = {n_fb}
ramp_cycles = {r}
brake_delay_cycles = {b}
hoist_accel = 20.0
[can]
interface = vcan0
load_cell = off
nmt_master = on
nmt_boot_timeout = {boot}
emcy_producer = on
"""
NMT_R, NMT_B = 10, 5             # short holding sequence (the fault matrix's R, B; hoist_accel 20)
NMT_LT = 0.5                     # lock-step timeout: a stopped drive costs it once per cycle
NMT_START = 10                   # start command cycle
NMT_FAULT = 40                   # the monitor injects on the SYNC of this cycle (mid-transfer)
NMT_EVENT = re.compile(r"crane-runtime: cycle (\d+): NMT: (.*)")
PHASE_EVENT = re.compile(r"crane-runtime: cycle (\d+): (\[rejected\] )?(\w+) -> (\w+) \((\w+), detail (-?\d+)\)")
from cranebench.closed_loop import CAUSES  # noqa: E402  (the runtime's cause names, in enum order)

NODES = {1: "node1_ctrl", 2: "node2_trolley", 5: "node5_hoist", 6: "node6_ropesens"}
# The monitor's end-of-run marker: an identifier no node of the bus uses (CiA 301 leaves 0x6E0..0x6FF
# unassigned), sent by the test after candump has stopped, so no bus assertion ever sees it.
MONITOR_MARKER = 0x6E0


class CanopenMonitor:
    """python canopen on vcan0: RemoteNodes from the EDS files (heartbeat state, EMCY log), every NMT
    command and heartbeat in bus order, and an optional injection on the SYNC of one cycle."""

    def __init__(self, inject_at=None, inject=None, eds_dir=os.path.join(ROOT, "can", "eds")):
        import canopen
        self.net = canopen.Network()
        self.net.connect(interface="socketcan", channel="vcan0")
        self.nodes = {n: self.net.add_node(n, os.path.join(eds_dir, f"{f}.eds")) for n, f in NODES.items()}
        self.seq: list[tuple] = []      # ("nmt", command, node) | ("hb", node, state) | ("sync",)
        self.syncs = 0
        self.inject_at, self.inject = inject_at, inject
        self.sdo: list[tuple] = []      # (node, "rq" | "rs", bytes) in bus order: 0x600+n / 0x580+n
        self.net.subscribe(0x000, lambda i, d, t: self.seq.append(("nmt", d[0], d[1])))
        for n in NODES:
            if n != 1:
                self.net.subscribe(0x600 + n, lambda i, d, t: self.sdo.append((i - 0x600, "rq", bytes(d))))
                self.net.subscribe(0x580 + n, lambda i, d, t: self.sdo.append((i - 0x580, "rs", bytes(d))))
        self.net.subscribe(0x080, self._sync)
        for n in NODES:
            self.net.subscribe(0x700 + n, lambda i, d, t: self.seq.append(("hb", i - 0x700, d[0])))
        # The SDO boot is a burst of ~600 frames: a receive buffer that holds it, so the monitor's
        # python thread loses none of them while it is slower than the bus (root in the VM may force it).
        import socket
        sock = self.net.bus.socket
        try:   # SO_RCVBUFFORCE, Linux's 33 (Python names only SO_RCVBUF)
            sock.setsockopt(socket.SOL_SOCKET, getattr(socket, "SO_RCVBUFFORCE", 33), 1 << 22)
        except OSError:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self.drained = threading.Event()
        self.net.subscribe(MONITOR_MARKER, lambda i, d, t: self.drained.set())

    def drain(self, timeout=60.0):
        """Wait until the monitor has handled every frame of the run: a marker sent from another
        socket comes after them in the monitor's queue (one socket delivers in bus order)."""
        import can
        with can.Bus(interface="socketcan", channel="vcan0") as bus:
            bus.send(can.Message(arbitration_id=MONITOR_MARKER, data=b"", is_extended_id=False))
        assert self.drained.wait(timeout), f"the CANopen monitor did not reach the end of the run in {timeout} s"

    def _sync(self, can_id, data, t):
        self.seq.append(("sync",))
        self.syncs += 1
        if self.inject is not None and self.syncs == self.inject_at + 1:   # SYNC of cycle inject_at
            arb, payload = self.inject
            self.net.send_message(arb, payload)

    def close(self):
        self.net.disconnect()


def start_plant(tmp_path, name, extra=()):
    import sim_plant.cli
    from test_fault_matrix import Proc
    plant = Proc(sim_plant.cli.main, ["--machine", "bridge", "--channel", "vcan0", "--mode", "lockstep", *extra],
                 tmp_path / f"{name}.plant.log", ready=None)
    deadline = time.monotonic() + 600.0
    while "sim_plant: ready" not in open(plant.log_path).read():
        assert plant.poll() is None and time.monotonic() < deadline, open(plant.log_path).read()
        time.sleep(0.1)
    return plant


def parse_candump(path):
    """[(id, bytes)] in bus order from candump -L."""
    out = []
    for line in open(path):
        parts = line.split()
        if len(parts) >= 3 and "#" in parts[2]:
            ident, data = parts[2].split("#", 1)
            out.append((int(ident, 16), bytes.fromhex(data)))
    return out


def run_nmt(tmp_path, build, name, *, cycles, inject=None, boot=10.0, plant=True, plant_args=(), can_extra="",
            eds_dir=os.path.join(ROOT, "can", "eds")):
    """crane-runtime with nmt_master = on against the plant; returns rc, stderr, stats, monitor, frames.
    can_extra: more [can] lines; eds_dir: the monitor's EDS files (the profile's)."""
    ini = tmp_path / f"{name}.ini"
    ini.write_text(NMT_INI.format(root=ROOT, lt=NMT_LT, n_fb=N_FB, r=NMT_R, b=NMT_B, boot=boot) + can_extra)
    cmds = tmp_path / f"{name}.cmd"
    cmds.write_text(f"{NMT_START} start 0 0 0\n")
    stats, cap = tmp_path / f"{name}.json", tmp_path / f"{name}.candump"
    p = start_plant(tmp_path, name, plant_args) if plant else None
    dump = subprocess.Popen(["candump", "-L", "vcan0"], stdout=open(cap, "w"), stderr=subprocess.DEVNULL)
    mon = CanopenMonitor(NMT_FAULT, inject, eds_dir)
    time.sleep(0.3)    # candump and the monitor bound before the runtime's first frame
    try:
        rt = subprocess.run([os.path.join(build, "bin", "crane-runtime"), "--config", str(ini), "--commands",
                             str(cmds), "--cycles", str(cycles), "--stats-json", str(stats), "--no-lcm"],
                            capture_output=True, text=True, timeout=300)
        time.sleep(0.3)
        dump.send_signal(signal.SIGTERM)
        dump.wait(timeout=10)
        mon.drain()
    finally:
        mon.close()
        if dump.poll() is None:
            dump.send_signal(signal.SIGTERM)
            dump.wait(timeout=10)
        if p is not None:
            p.stop(timeout=120)
    st = json.loads(stats.read_text()) if stats.exists() else None
    return rt, st, mon, parse_candump(cap)


def phase_events(stderr):
    return [(int(m[1]), m[4], m[5], int(m[6])) for m in map(PHASE_EVENT.match, stderr.splitlines())
            if m and not m[2]]


def test_nmt_boot_sequence_seen_by_canopen(tmp_path, build):
    """Boot: our boot-up, reset communication to all, every node's boot-up, start, then SYNC; python
    canopen sees the nodes operational; a full clean window with no NMT event and no EMCY."""
    cycles = 60
    rt, st, mon, frames = run_nmt(tmp_path, build, "nmtboot", cycles=cycles)
    assert rt.returncode == 0, rt.stderr
    assert st["cycles"] == cycles and st["lockstep_timeouts"] == 0 and st["nmt_events"] == 0, st
    assert st["emcy_sent"] == 0 and st["nmt_event"] == "none"
    ids = [i for i, _ in frames]
    first_sync = ids.index(0x080)
    i_own, i_reset = frames.index((0x701, b"\x00")), frames.index((0x000, b"\x82\x00"))
    i_start = frames.index((0x000, b"\x01\x00"))
    assert i_own < i_reset < i_start < first_sync
    for n in (2, 5, 6):
        assert (0x700 + n, b"\x00") in frames[i_reset:i_start], f"no boot-up of node {n} after the reset"
    assert [f for f in frames if f[0] == 0x000] == [(0x000, b"\x82\x00"), (0x000, b"\x01\x00")]
    # the monitor's view: the same two NMT commands in order, each node operational at the end
    assert [s for s in mon.seq if s[0] == "nmt"] == [("nmt", 0x82, 0), ("nmt", 0x01, 0)]
    for n in (2, 5, 6):
        assert mon.nodes[n].nmt.state == "OPERATIONAL", (n, mon.nodes[n].nmt.state)
        after_start = [s for s in mon.seq[[k for k, s in enumerate(mon.seq) if s == ("nmt", 1, 0)][0]:]
                       if s[0] == "hb" and s[1] == n]
        assert after_start and all(s[2] == 5 for s in after_start), (n, after_start)
    assert mon.nodes[1].emcy.log == []
    assert [e[:2] for e in phase_events(rt.stderr)] == [(NMT_START, "TRANSFER_TO_HOPPER")], rt.stderr[-1500:]


def test_nmt_boot_refused_without_nodes(tmp_path, build):
    """No plant: reset communication goes out, no boot-up comes, the runtime refuses within the bound,
    naming the first missing node, and sends no start and no SYNC."""
    rt, st, mon, frames = run_nmt(tmp_path, build, "nmtnone", cycles=10, boot=0.5, plant=False)
    assert rt.returncode == 1
    assert "NMT: node 2 (trolley) sent no boot-up after reset communication within nmt_boot_timeout = 0.5 s" \
        in rt.stderr, rt.stderr
    assert [f for f in frames if f[0] == 0x000] == [(0x000, b"\x82\x00")]
    assert 0x080 not in [i for i, _ in frames]


def first_sync_after(frames, injected):
    """The cycle whose SYNC is the first after the injected frame: the SYNCs before it count cycles."""
    k = frames.index(injected)
    return sum(1 for i, _ in frames[:k] if i == 0x080)


def holding_after(frames, after):
    """The first cycle >= after whose Command has Enable 0 and the brakes closed (Catalogue decode)."""
    from cranecan.catalogue import Catalogue
    cat = Catalogue()
    for i, d in frames:
        if i == 0x181:
            v = cat.decode(i, d)
            if v.ok and int(v.values["Tick"]) >= after and not int(v.values["Enable"]) and \
                    not int(v.values["BrakeRelease"]):
                return int(v.values["Tick"])
    return None


def nmt_row(tmp_path, build, matrix_row, name, inject, causes, detect_bound, nmt_text):
    cycles = NMT_FAULT + 1 + N_FB + NMT_R + NMT_B + 12
    rt, st, mon, frames = run_nmt(tmp_path, build, name, cycles=cycles, inject=inject)
    assert rt.returncode == 0, rt.stderr
    fault = first_sync_after(frames, inject)
    stop = next(((c, cause, d) for c, to, cause, d in phase_events(rt.stderr) if to == "SAFE_STOP"), None)
    matrix_row.update(detect_bound=detect_bound, safe_bound=detect_bound + NMT_R + NMT_B)
    assert stop is not None, rt.stderr[-2000:]
    hold = holding_after(frames, stop[0])
    matrix_row.update(detect=stop[0] - fault, cause=stop[1], safe=None if hold is None else hold - fault)
    assert stop[1] in causes, rt.stderr[-2000:]
    assert 0 <= matrix_row["detect"] <= detect_bound, (matrix_row, rt.stderr[-2000:])
    assert matrix_row["safe"] is not None and matrix_row["safe"] <= matrix_row["safe_bound"], matrix_row
    # the consumer names the node and what happened; the runtime's EMCY carries the cause and the node
    assert any(nmt_text in m[2] for m in map(NMT_EVENT.match, rt.stderr.splitlines()) if m), rt.stderr[-2000:]
    emcy = mon.nodes[1].emcy.log
    assert emcy, "no EmcyCtrl"
    e = emcy[0]
    assert e.data[0] | (e.data[1] << 8) == CAUSES.index(stop[1])    # CraneFault: the cause's index
    assert e.register & 0x01
    matrix_row["note"] = f"EmcyCtrl 0x{e.code:04X}, manufacturer bytes {e.data.hex()}"
    return stop, e, st


def test_nmt_stop_of_a_drive_mid_cycle(tmp_path, build, matrix_row):
    """A third party stops the trolley drive (NMT stop 0x02 to node 2) mid-transfer: no more PDOs
    from it, heartbeat 04. SAFE_STOP within N (feedback_missing) or earlier (heartbeat_lost)."""
    matrix_row.update(id="nmt_stop_drive", fault="NMT stop of the trolley drive mid-transfer (third party)",
                      injection=f"monitor sends 000#0202 on the SYNC of cycle {NMT_FAULT}",
                      reaction="SAFE_STOP (feedback_missing, or heartbeat_lost on its 04 heartbeat), "
                               "EmcyCtrl naming node 2; the consumer reports 'NMT state stopped'")
    stop, e, _ = nmt_row(tmp_path, build, matrix_row, "nmtstop", (0x000, bytes([0x02, 2])),
                         ("feedback_missing", "heartbeat_lost"), N_FB, "node 2 (trolley): NMT state stopped (0x04)")
    assert stop[2] == 0                          # detail: the trolley axis
    assert e.code in (0x8250, 0x8130) and e.data[2] == 2


def test_nmt_drive_emcy_mid_cycle(tmp_path, build, matrix_row):
    """An EMCY 0x5000 (device hardware) from the trolley drive's identifier mid-transfer: a drive
    fault, SAFE_STOP on the scan that reads it."""
    matrix_row.update(id="drive_emcy", fault="an EMCY from the trolley drive mid-transfer (0x5000, device hardware)",
                      injection=f"monitor sends 082#0050010000000000 on the SYNC of cycle {NMT_FAULT}",
                      reaction="SAFE_STOP (drive_fault), EmcyCtrl 0x1000 naming node 2")
    stop, e, _ = nmt_row(tmp_path, build, matrix_row, "nmtemcy", (0x082, bytes([0x00, 0x50, 0x01, 0, 0, 0, 0, 0])),
                         ("drive_fault",), 1, "node 2 (trolley): EMCY 0x5000")
    assert stop[2] == 0 and e.code == 0x1000 and e.data[2] == 2 and e.data[3] == 4   # kind 4: EMCY


def test_nmt_ropesens_emcy_mid_cycle(tmp_path, build, matrix_row):
    """An EMCY 0x5000 from the rope sensor (node 6, no drive, no status frame) mid-transfer: handled
    as a drive's, SAFE_STOP (drive_fault naming its axis) on the scan that reads it."""
    matrix_row.update(id="ropesens_emcy", fault="an EMCY from the rope sensor mid-transfer (0x5000, device hardware)",
                      injection=f"monitor sends 086#0050010000000000 on the SYNC of cycle {NMT_FAULT}",
                      reaction="SAFE_STOP (drive_fault, detail the ropesens axis), EmcyCtrl 0x1000 naming node 6")
    stop, e, _ = nmt_row(tmp_path, build, matrix_row, "nmtemcy6", (0x086, bytes([0x00, 0x50, 0x01, 0, 0, 0, 0, 0])),
                         ("drive_fault",), 1, "node 6 (ropesens): EMCY 0x5000")
    assert stop[2] == 4 and e.code == 0x1000 and e.data[2] == 6 and e.data[3] == 4   # axis 4, node 6, kind EMCY
    print(f"\nropesens_emcy: {matrix_row}")


def test_nmt_node_reboot_mid_cycle(tmp_path, build, matrix_row):
    """The hoist drive reboots mid-transfer (NMT reset node 0x81 to node 5: boot-up, then operational
    again at once with autostart): an unexpected boot-up, SAFE_STOP on the scan that reads it."""
    matrix_row.update(id="node_reboot", fault="the hoist drive reboots mid-transfer (unexpected boot-up)",
                      injection=f"monitor sends 000#8105 on the SYNC of cycle {NMT_FAULT}; the node boots, autostarts",
                      reaction="SAFE_STOP (heartbeat_lost), EmcyCtrl 0x8130 naming node 5 and the boot-up")
    stop, e, _ = nmt_row(tmp_path, build, matrix_row, "nmtboot5", (0x000, bytes([0x81, 5])),
                         ("heartbeat_lost",), 1, "node 5 (hoist): boot-up mid-cycle (reboot)")
    assert stop[2] == 3 and e.code == 0x8130 and e.data[2] == 5 and e.data[3] == 3   # kind 3: boot-up


# ---- SDO configuration at boot ([can] sdo_config = on, the default with nmt_master = on) ----------
def sdo_transfers(mon, node):
    """The monitor's SDO traffic of one node as [(kind, index, sub, value)], kind "dl" / "ul" request,
    "dl_ok" / "ul_ok" / "abort" response; CiA 301 expedited framing, decoded here."""
    out = []
    for n, way, d in mon.sdo:
        if n != node:
            continue
        cmd, index, sub = d[0], d[1] | (d[2] << 8), d[3]
        size = 4 - ((cmd >> 2) & 3) if cmd & 1 else 4
        value = int.from_bytes(d[4:4 + size], "little")
        if way == "rq":
            kind = {0x20: "dl", 0x40: "ul", 0x80: "client_abort"}.get(cmd & 0xE0, f"rq{cmd:02X}")
        else:
            kind = {0x60: "dl_ok", 0x40: "ul_ok", 0x80: "abort"}.get(cmd & 0xE0, f"rs{cmd:02X}")
        out.append((kind, index, sub, int.from_bytes(d[4:8], "little") if kind in ("abort", "client_abort") else value))
    return out


def expected_config(od):
    """{(index, sub): value} the master must leave in a node: its EDS's PDO parameters and 0x1017
    (python canopen's import of the EDS, not the runtime's tables)."""
    want = {(0x1017, 0): od[0x1017].default}
    for index in od:                   # python canopen: the indices, sorted
        if 0x1400 <= index < 0x1600 or 0x1800 <= index < 0x1A00:
            want[(index, 1)] = od[index][1].default
            want[(index, 2)] = od[index][2].default
            m = od[index + 0x200]
            for k in range(0, m[0].default + 1):
                want[(index + 0x200, k)] = m[k].default
    return want


def test_sdo_boot_configures_every_node_seen_by_canopen(tmp_path, build):
    """Between the nodes' boot-up and NMT start the runtime writes each node's PDO communication and
    mapping parameters and heartbeat time by SDO (CiA 301 order: disable, map, enable), reads them
    back, and only then starts; python canopen sees every request answered, no abort, and each node
    left with exactly its EDS's values; the cycle then runs on the PDOs so configured."""
    cycles = 30
    rt, st, mon, frames = run_nmt(tmp_path, build, "sdoboot", cycles=cycles)
    assert rt.returncode == 0, rt.stderr
    assert st["cycles"] == cycles and st["lockstep_timeouts"] == 0 and st["nmt_events"] == 0, st
    i_reset, i_start = frames.index((0x000, b"\x82\x00")), frames.index((0x000, b"\x01\x00"))
    sdo_at = [k for k, (i, _) in enumerate(frames) if 0x580 < i < 0x588 or 0x600 < i < 0x608]
    assert sdo_at and i_reset < min(sdo_at) and max(sdo_at) < i_start       # all of it before the start
    for n in (2, 5, 6):
        od = mon.nodes[n].object_dictionary
        tr = sdo_transfers(mon, n)
        rq = [t for t in tr if t[0] in ("dl", "ul")]
        rs = [t for t in tr if t[0] in ("dl_ok", "ul_ok", "abort")]
        assert rq and len(rs) == len(rq), (n, len(rq), len(rs))
        assert not [t for t in rs if t[0] == "abort"], (n, [t for t in rs if t[0] == "abort"])
        final = {}
        for kind, index, sub, value in rq:
            if kind == "dl":
                final[(index, sub)] = value
        assert final == expected_config(od), n
        for index in {i for i, s in final if 0x1400 <= i < 0x1600 or 0x1800 <= i < 0x1A00}:
            first_cob = next(v for k, i, s, v in rq if k == "dl" and i == index and s == 1)
            assert first_cob & 0x80000000, (n, hex(index))        # disabled before its map is written
        # every final value read back, and the node answered it
        for q, a in zip(rq, rs):
            if q[0] == "ul":
                assert a[0] == "ul_ok" and a[1:3] == q[1:3], (n, q, a)
                assert a[3] == final[q[1:3]], (n, q, a)
        assert {q[1:3] for q in rq if q[0] == "ul"} == set(final)
    after = {i for i, _ in frames[i_start:]}
    assert {0x182, 0x185, 0x186} <= after                           # TPDOs flow after the start
    # what the configuration costs at boot (printed for docs/CAN.md, not asserted: wall clock)
    stamps = [(float(l.split()[0].strip("()")), l.split()[2]) for l in open(tmp_path / "sdoboot.candump")
              if len(l.split()) >= 3]
    t_reset = next(t for t, f in stamps if f.upper() == "000#8200")
    t_start = next(t for t, f in stamps if f.upper() == "000#0100")
    print(f"\nSDO boot: {len(sdo_at)} SDO frames, reset communication -> NMT start {t_start - t_reset:.3f} s")


def test_sdo_boot_cia402_writes_the_cia402_maps(tmp_path, build):
    """profile = cia402 with nmt_master and sdo_config on: each node is left with the PDO parameters of
    its can/eds/cia402/ EDS (python canopen's import, not the runtime's tables), the drives' maps on
    CiA 402 objects (or dummies), never a native 0x2000+ record; the simulated CiA 402 drives answer
    every request without an abort and the cycle runs on the PDOs so configured."""
    cycles = 30
    cia_dir = os.path.join(ROOT, "can", "eds", "cia402")
    rt, st, mon, frames = run_nmt(tmp_path, build, "sdo402", cycles=cycles, plant_args=("--profile", "cia402"),
                                  can_extra="profile = cia402\n", eds_dir=cia_dir)
    assert rt.returncode == 0, rt.stderr
    assert st["cycles"] == cycles and st["lockstep_timeouts"] == 0, st
    for n in (2, 5, 6):
        od = mon.nodes[n].object_dictionary
        tr = sdo_transfers(mon, n)
        assert tr and not [t for t in tr if t[0] == "abort"], (n, [t for t in tr if t[0] == "abort"])
        final = {(i, s): v for k, i, s, v in tr if k == "dl"}
        assert final == expected_config(od), n
        entries = [v >> 16 for (i, s), v in final.items() if (0x1600 <= i < 0x1800 or 0x1A00 <= i < 0x1C00) and s]
        if n in (2, 5):
            assert entries and all(e < 0x0008 or 0x6000 <= e < 0x6800 for e in entries), (n, entries)
            assert 0x6040 in entries and 0x6041 in entries, n
        else:
            assert entries and not [e for e in entries if e >= 0x6000], (n, entries)
    i_start = frames.index((0x000, b"\x01\x00"))
    assert {0x182, 0x185, 0x186} <= {i for i, _ in frames[i_start:]}  # TPDOs flow after the start


def test_sdo_config_failing_at_boot_refuses_the_start(tmp_path, build, matrix_row):
    """Fault-matrix row: the hoist's object 0x1A01:03 (a TPDO2 mapping entry) is read-only in the plant
    (--sdo-read-only): its download is aborted with 0x06010002. The runtime refuses to start naming
    node, object and abort code, sends its EMCY with the cause, and nothing but NMT, SDO, heartbeats
    and that EMCY is on the bus: no NMT start, no SYNC, no setpoint PDO."""
    matrix_row.update(id="sdo_config_refused", fault="SDO configuration failing at boot (a node aborts a write)",
                      injection="sim_plant --sdo-read-only 5:0x1A01:3 (abort 0x06010002)",
                      reaction="start refused (exit 1) naming node 5, 0x1A01:03 and the abort code; EmcyCtrl "
                               "0x8100; only NMT / SDO / heartbeat / EMCY on the bus")
    rt, st, mon, frames = run_nmt(tmp_path, build, "sdofail", cycles=30,
                                  plant_args=("--sdo-read-only", "5:0x1A01:3"))
    value = mon.nodes[5].object_dictionary[0x1A01][3].default
    assert rt.returncode == 1, rt.stderr
    assert (f"SDO: node 5 (hoist) configuration failed: download 0x1A01:03 = 0x{value:08X}: aborted by the "
            f"node, 0x06010002 (attempt to write a read only object); not starting") in rt.stderr, rt.stderr
    ids = [i for i, _ in frames]
    allowed = lambda i: i == 0x000 or 0x580 < i < 0x588 or 0x600 < i < 0x608 or 0x700 < i < 0x708 or i == 0x081
    assert all(allowed(i) for i in ids), sorted({hex(i) for i in ids if not allowed(i)})
    assert [f for f in frames if f[0] == 0x000] == [(0x000, b"\x82\x00")]        # reset, never start
    assert ("abort", 0x1A01, 3, 0x06010002) in sdo_transfers(mon, 5)
    emcy = mon.nodes[1].emcy.log
    assert len(emcy) == 1, emcy
    e = emcy[0]
    assert e.code == 0x8100 and e.register == 0x11
    assert e.data[0] | (e.data[1] << 8) == 0x1A01 and list(e.data[2:5]) == [5, 3, 1]   # node, sub, abort
    matrix_row.update(detect="boot", safe="-", note=f"EmcyCtrl 0x{e.code:04X}, manufacturer bytes {e.data.hex()}")
    print(f"\nsdo_config_refused: {matrix_row}; frames on the bus: {sorted({hex(i) for i in ids})}")
