"""The simulated nodes as CiA 301 slaves, checked by python canopen as an independent master.

python-can's in-process ``virtual`` interface joins three parties on one channel: the plant (its
CanAdapter in lock-step or free-run, in a thread), python canopen's Network (the master: NMT,
heartbeat consumer, SDO client, EMCY consumer, over the same EDS files) and a raw monitor bus that
also sends the SYNCs.  Expected values come from the EDS (read by python canopen's own EDS import)
and from CiA 301, not from the plant's code.
"""
from __future__ import annotations

import itertools
import threading
import time

import can
import canopen
import pytest

from sim_plant import Plant
from sim_plant.can_io import CanAdapter, load_catalogue
from sim_plant.canopen_node import EDS_DIR, CanopenConfig, eds_path
from sim_plant.scenario import load_scenario_data

BOOTUP, STOPPED, OPERATIONAL, PRE_OP = 0x00, 0x04, 0x05, 0x7F
NODES = {"bridge": (2, 5, 6), "harbour": (3, 4, 5, 6)}
_chan = itertools.count()


class Rig:
    """Plant + python canopen master + raw monitor on one virtual channel."""

    def __init__(self, params, cfg=CanopenConfig(), scenario=None, mode="lockstep"):
        self.channel = f"canopen{next(_chan)}"
        self.mon = can.Bus(interface="virtual", channel=self.channel, receive_own_messages=False)
        self.master = canopen.Network()
        self.master.connect(interface="virtual", channel=self.channel, receive_own_messages=False)
        self.node_ids = NODES[params.machine]
        self.remote = {}
        self.states = {n: [] for n in self.node_ids}
        for n in self.node_ids:
            r = canopen.RemoteNode(n, str(eds_path(EDS_DIR, n)))
            self.master.add_node(r)
            r.nmt.add_heartbeat_callback(self.states[n].append)
            self.remote[n] = r
        scn = load_scenario_data(scenario or {}, params)
        self.plant = Plant(scn.params, scn.disturbances, scn.initial)
        self.bus = can.Bus(interface="virtual", channel=self.channel, receive_own_messages=False)
        self.ad = CanAdapter(self.plant, self.bus, scn.disturbances.can, canopen=cfg)
        self.cat = load_catalogue()          # the master's own codec instance (own E2E counters)
        self.stop = threading.Event()
        run = self.ad.run_lockstep if mode == "lockstep" else self.ad.run_freerun
        self.thread = threading.Thread(target=run, args=(self.stop,), daemon=True)
        self.thread.start()
        time.sleep(0.05)

    def sync(self, n=1, commands=None):
        """n SYNCs, each after the plant finished the previous cycle; commands(k) -> [(msg, values)]."""
        for k in range(n):
            target = self.plant.cycle + 1
            for name, values in (commands(k) if commands else ()):
                arb, data = self.cat.encode(name, values)
                self.mon.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
            self.mon.send(can.Message(arbitration_id=0x080, data=b"", is_extended_id=False))
            deadline = time.monotonic() + 2.0
            while self.plant.cycle < target and time.monotonic() < deadline:
                time.sleep(0.0005)
            assert self.plant.cycle == target
        time.sleep(0.02)

    def frames(self):
        """What the monitor has received: drained until 20 ms pass without a frame, and for at most
        1 s, since a free-running plant never falls silent for 20 ms (a feedback set every 10 ms)."""
        out = []
        end = time.monotonic() + 1.0
        while time.monotonic() < end and (m := self.mon.recv(timeout=0.02)) is not None:
            out.append((m.timestamp, m.arbitration_id, bytes(m.data)))
        return out

    def close(self):
        self.stop.set()
        self.thread.join(timeout=2)
        self.master.disconnect()
        self.mon.shutdown()
        self.bus.shutdown()


@pytest.fixture
def rigs():
    made = []

    def make(*a, **kw):
        made.append(Rig(*a, **kw))
        return made[-1]
    yield make
    for r in made:
        r.close()


def _pdo_nodes(frames):
    """Nodes that sent a TPDO (0x180 / 0x280 function codes)."""
    return {arb & 0x7F for _, arb, _ in frames if arb & 0x780 in (0x180, 0x280) and arb & 0x7F != 1}


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_every_node_boots_up_then_operational(rigs, machine, bridge, harbour):
    rig = rigs(bridge if machine == "bridge" else harbour)
    rig.sync(12)
    for n in rig.node_ids:
        assert rig.states[n][0] == BOOTUP, (n, rig.states[n])
        assert rig.states[n][1:] and set(rig.states[n][1:]) == {OPERATIONAL}
        assert rig.remote[n].nmt.state == "OPERATIONAL"
    assert set(rig.node_ids) <= set(rig.master.scanner.nodes)


def test_no_autostart_stays_pre_operational_until_start(rigs, bridge):
    rig = rigs(bridge, CanopenConfig(autostart=False))
    rig.sync(12)
    assert _pdo_nodes(rig.frames()) == set()
    for n in rig.node_ids:
        assert rig.states[n][0] == BOOTUP and set(rig.states[n][1:]) == {PRE_OP}
    rig.master.nmt.send_command(0x01)            # start, all nodes
    time.sleep(0.02)
    rig.sync(12)
    assert _pdo_nodes(rig.frames()) == set(rig.node_ids)
    assert all(r.nmt.state == "OPERATIONAL" for r in rig.remote.values())


def test_nmt_stop_preop_start_single_node(rigs, bridge):
    rig = rigs(bridge)
    rig.sync(11)
    rig.frames()
    trolley = rig.remote[2]
    trolley.nmt.send_command(0x02)               # stop: heartbeat only
    time.sleep(0.02)
    rig.sync(21)
    f = rig.frames()
    assert _pdo_nodes(f) == {5, 6}
    assert trolley.nmt.state == "STOPPED" and rig.states[2][-1] == STOPPED
    assert [d for _, a, d in f if a == 0x702] and all(d == bytes([STOPPED]) for _, a, d in f if a == 0x702)
    with pytest.raises(canopen.SdoCommunicationError):
        trolley.sdo.upload(0x1000, 0)            # a stopped node does not answer SDO
    trolley.nmt.send_command(0x80)               # pre-operational: SDO, no PDO
    time.sleep(0.02)
    rig.sync(11)
    assert _pdo_nodes(rig.frames()) == {5, 6} and rig.states[2][-1] == PRE_OP
    assert trolley.sdo[0x1017].raw == 100
    trolley.nmt.send_command(0x01)               # start: PDOs resume
    time.sleep(0.02)
    rig.sync(11)
    assert _pdo_nodes(rig.frames()) == {2, 5, 6} and rig.states[2][-1] == OPERATIONAL
    assert rig.states[5][-1] == OPERATIONAL      # the others never left operational


def test_nmt_all_nodes_stop_and_resets(rigs, bridge):
    rig = rigs(bridge)
    rig.sync(11)
    rig.frames()
    rig.master.nmt.send_command(0x02)            # stop, node 0 = all
    time.sleep(0.02)
    rig.sync(11)
    assert _pdo_nodes(rig.frames()) == set()
    assert all(rig.states[n][-1] == STOPPED for n in rig.node_ids)
    for code, name in ((0x81, "reset node"), (0x82, "reset communication")):
        for n in rig.node_ids:
            rig.states[n].clear()
        rig.frames()
        rig.master.nmt.send_command(code)
        time.sleep(0.05)
        for n in rig.node_ids:                   # boot-up at once, no SYNC needed
            assert rig.states[n][:1] == [BOOTUP], (name, n, rig.states[n])
        rig.sync(11)
        assert _pdo_nodes(rig.frames()) == set(rig.node_ids), name   # autostart: operational again
        assert all(rig.states[n][-1] == OPERATIONAL for n in rig.node_ids)


def test_reset_communication_restores_0x1017_and_single_node_reset(rigs, bridge):
    rig = rigs(bridge)
    hoist = rig.remote[5]
    hoist.sdo[0x1017].raw = 30
    assert hoist.sdo[0x1017].raw == 30
    rig.states[2].clear(); rig.states[5].clear()
    hoist.nmt.send_command(0x82)                 # reset communication of node 5 only
    time.sleep(0.05)
    assert rig.states[5][:1] == [BOOTUP] and rig.states[2] == []
    assert hoist.sdo[0x1017].raw == rig.remote[5].object_dictionary[0x1017].default == 100


def test_sdo_uploads_match_the_eds(rigs, harbour):
    rig = rigs(harbour)
    for n, r in rig.remote.items():
        od = r.object_dictionary                 # python canopen's own EDS import
        assert r.sdo[0x1000].raw == od[0x1000].default
        for sub in (1, 2, 3, 4):
            assert r.sdo[0x1018][sub].raw == od[0x1018][sub].default
        assert od[0x1018][2].default == n        # product code = node (gen_eds.py)
        assert r.sdo[0x1017].raw == od[0x1017].default > 0
        name = r.sdo.upload(0x1008, 0)           # > 4 bytes: segmented
        assert len(name) > 4 and name.decode() == od[0x1008].default
        assert r.sdo[0x1001].raw == 0
    with pytest.raises(canopen.SdoAbortedError) as e:
        rig.remote[3].sdo.upload(0x1234, 0)
    assert e.value.code == 0x06020000            # object does not exist
    with pytest.raises(canopen.SdoAbortedError):
        rig.remote[3].sdo.download(0x1000, 0, b"\0\0\0\0")   # read only


def test_sdo_download_0x1017_changes_heartbeat_period(rigs, bridge):
    rig = rigs(bridge)
    rig.sync(1)
    rig.remote[2].sdo[0x1017].raw = 50
    rig.frames()
    rig.sync(100)                                # 1 s of virtual time at 10 ms per SYNC
    f = rig.frames()
    n2 = sum(1 for _, a, _ in f if a == 0x702)
    n5 = sum(1 for _, a, _ in f if a == 0x705)
    assert n2 == pytest.approx(100 * bridge.cycle / 0.05, abs=1)    # 50 ms, in virtual time
    assert n5 == pytest.approx(100 * bridge.cycle / 0.10, abs=1)    # still the EDS's 100 ms


def test_heartbeats_keep_their_period_without_sync(rigs, bridge):
    rig = rigs(bridge)
    rig.frames()
    time.sleep(1.0)                              # lock-step, no SYNC at all
    f = rig.frames()
    for n in rig.node_ids:
        ts = [t for t, a, _ in f if a == 0x700 + n]
        assert len(ts) >= 7, (n, len(ts))
        gaps = [b - a for a, b in zip(ts, ts[1:])]
        assert sum(gaps) / len(gaps) == pytest.approx(0.1, abs=0.02)
    assert rig.plant.cycle == 0 and _pdo_nodes(f) == set()


def test_freerun_heartbeat_on_the_plant_clock(rigs, bridge):
    rig = rigs(bridge, mode="freerun")
    time.sleep(0.8)
    f = rig.frames()
    ts = [t for t, a, d in f if a == 0x705 and d == bytes([OPERATIONAL])]
    gaps = [b - a for a, b in zip(ts, ts[1:])]
    assert len(gaps) >= 4 and sum(gaps) / len(gaps) == pytest.approx(0.1, abs=0.02)


def test_drive_fault_emcy_and_reset(rigs, bridge):
    scn = {"drive_fault": [{"drive": "trolley", "at": 0.05, "duration": 0.05}]}
    rig = rigs(bridge, scenario=scn)
    trolley = rig.remote[2]

    def cmds(reset):
        return lambda k: [("Command", {"Mode": 2, "Enable": 1, "FaultReset": int(reset and k % 2),
                                       "BrakeRelease": 1, "Phase": 1, "Tick": k}),
                          ("TrolleySetpoint", {"Force": 0.0}),
                          ("HoistSetpoint", {"Mode": 1, "Length": 17.0, "Speed": 0.0})]
    rig.sync(20, cmds(False))                    # the fault at 0.05 s, its cause gone at 0.1 s
    assert [e.code for e in trolley.emcy.log] == [0x5000]        # CiA 301 device hardware
    assert trolley.emcy.active and trolley.emcy.log[0].register & 0x01
    assert trolley.sdo[0x1001].raw & 0x01        # error register, also by SDO
    rig.sync(4, cmds(True))                      # fault reset edge
    assert [e.code for e in trolley.emcy.log] == [0x5000, 0x0000]
    assert trolley.emcy.active == [] and trolley.sdo[0x1001].raw == 0
    assert rig.remote[5].emcy.log == []


def test_watchdog_trip_emcy_code(rigs, bridge):
    rig = rigs(bridge)
    rig.sync(5, lambda k: [("TrolleySetpoint", {"Force": 0.0}),
                           ("HoistSetpoint", {"Mode": 1, "Length": 17.0, "Speed": 0.0})])
    rig.sync(40)                                 # setpoints stop: the drives' watchdogs trip
    codes = {n: [e.code for e in rig.remote[n].emcy.log] for n in (2, 5)}
    assert codes == {2: [0x8250], 5: [0x8250]}   # CiA 301: RPDO timeout
    assert rig.remote[2].emcy.log[0].register == 0x11   # generic + communication


def test_bare_layer_when_disabled(rigs, bridge):
    rig = rigs(bridge, CanopenConfig(enabled=False))
    rig.sync(12)
    assert all(BOOTUP not in s for s in rig.states.values())
    with pytest.raises(canopen.SdoCommunicationError):
        rig.remote[2].sdo.upload(0x1000, 0)


def test_offline_order_bootup_first_then_identical_frames(bridge):
    """Without a run loop (the offline bench's path) the boot-ups lead the first cycle's burst and
    every later frame is what the bare layer sends, apart from EMCYs: the runtime's inputs
    (feedback, status, heartbeat state at the end of each burst) are the same."""
    class Out:
        def __init__(self):
            self.f = []

        def send(self, m):
            self.f.append((m.arbitration_id, bytes(m.data)))
    a, b = Out(), Out()
    on = CanAdapter(Plant(bridge), a, canopen=CanopenConfig())
    off = CanAdapter(Plant(bridge), b, canopen=CanopenConfig(enabled=False))
    for k in range(30):
        n_a, n_b = len(a.f), len(b.f)
        on.cycle(); off.cycle()
        burst_a, burst_b = a.f[n_a:], b.f[n_b:]
        if k == 0:
            assert burst_a[:3] == [(0x702, b"\0"), (0x705, b"\0"), (0x706, b"\0")]
            burst_a = burst_a[3:]
        assert burst_a == burst_b, k


def test_scenario_section_and_cli(tmp_path, bridge):
    from sim_plant.cli import main
    from sim_plant.scenario import ScenarioError
    assert load_scenario_data({}, bridge).canopen == CanopenConfig()
    assert load_scenario_data({"canopen": {"autostart": False}}, bridge).canopen.autostart is False
    with pytest.raises(ScenarioError, match=r"canopen\.autostart = 1 must be true or false"):
        load_scenario_data({"canopen": {"autostart": 1}}, bridge)
    with pytest.raises(ScenarioError, match=r"unknown field canopen\.boot \(allowed: enabled, autostart\)"):
        load_scenario_data({"canopen": {"boot": True}}, bridge)
    scn = tmp_path / "s.toml"
    scn.write_text("[canopen]\nautostart = false\n")
    import contextlib, io
    for argv, want in (([], "canopen on, autostart off"), (["--nmt-autostart", "on"], "canopen on, autostart on"),
                       (["--canopen", "off"], "canopen off, autostart off")):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["--machine", "bridge", "--scenario", str(scn), "--check", *argv]) == 0
        assert want in buf.getvalue()


def test_pdo_cob_id_bit31_disables_the_frame_and_mapping_rules(rigs, bridge):
    """CiA 301 PDO configuration as a master does it (python canopen's SDO client): bit 31 of a TPDO's
    COB-ID stops its frame, the mapping is writable only while the PDO is not valid and its entries
    only while the count is 0, the PDO is made valid again only over the mapping its frame has, and
    reset communication makes it valid again."""
    rig = rigs(bridge)
    trolley = rig.remote[2]
    od = trolley.object_dictionary
    cob = od[0x1800][1].default                  # TPDO1: TrolleyFeedback (the EDS, from the DBC)
    frame = cob & 0x7FF
    rig.sync(3)
    assert frame in {a for _, a, _ in rig.frames()}
    with pytest.raises(canopen.SdoAbortedError) as e:
        trolley.sdo[0x1A00][0].raw = 0           # mapping of a valid PDO
    assert e.value.code == 0x08000022
    trolley.sdo[0x1800][1].raw = cob | 0x80000000
    rig.frames()
    rig.sync(3)
    sent = {a for _, a, _ in rig.frames()}
    assert frame not in sent and (od[0x1801][1].default & 0x7FF) in sent     # only that PDO stops
    with pytest.raises(canopen.SdoAbortedError) as e:
        trolley.sdo[0x1A00][1].raw = od[0x1A00][1].default                   # entry while count != 0
    assert e.value.code == 0x08000022
    n = od[0x1A00][0].default
    trolley.sdo[0x1A00][0].raw = 0
    trolley.sdo[0x1A00][1].raw = od[0x1A00][2].default                       # another mapping
    trolley.sdo[0x1A00][0].raw = n
    with pytest.raises(canopen.SdoAbortedError) as e:
        trolley.sdo[0x1800][1].raw = cob         # enable over a mapping the frame does not have
    assert e.value.code == 0x06040043
    with pytest.raises(canopen.SdoAbortedError) as e:
        trolley.sdo[0x1800][1].raw = (cob + 1) | 0x80000000                 # another COB-ID
    assert e.value.code == 0x06090030
    trolley.sdo[0x1A00][0].raw = 0
    trolley.sdo[0x1A00][1].raw = od[0x1A00][1].default
    trolley.sdo[0x1A00][0].raw = n
    trolley.sdo[0x1800][1].raw = cob             # the EDS mapping: valid again
    rig.frames()
    rig.sync(3)
    assert frame in {a for _, a, _ in rig.frames()}
    trolley.sdo[0x1800][1].raw = cob | 0x80000000
    trolley.nmt.send_command(0x82)               # reset communication: the EDS's parameters again
    time.sleep(0.05)
    rig.frames()
    rig.sync(3)
    assert frame in {a for _, a, _ in rig.frames()}
    assert trolley.sdo[0x1800][1].raw == cob


def test_read_only_fault_injection_aborts_the_write(rigs, bridge):
    rig = rigs(bridge, CanopenConfig(read_only=((5, 0x1600, 1),)))
    with pytest.raises(canopen.SdoAbortedError) as e:
        rig.remote[5].sdo[0x1600][1].raw = rig.remote[5].object_dictionary[0x1600][1].default
    assert e.value.code == 0x06010002            # attempt to write a read only object
    rig.remote[2].sdo[0x1400][2].raw = 1         # another node's object: written
