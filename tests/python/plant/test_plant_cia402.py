"""The simulated drives as CiA 402 drives (sim_plant/cia402.py, the adapter's profile cia402)."""
from __future__ import annotations

import threading
from pathlib import Path

import can
import craneconfig
import pytest

from cranecan import profile as bus_profile
from sim_plant import Plant
from sim_plant import cia402 as c4
from sim_plant.can_io import CanAdapter, ERR_RPDO_TIMEOUT, load_catalogue
from sim_plant.canopen_node import CanopenConfig

ROOT = Path(__file__).resolve().parents[3]
CRANE = craneconfig.load_crane(ROOT / "config" / "crane.ini")
DB = bus_profile.load("cia402")
# the CiA 402 state table of /work/shared/design/CANOPEN.md: (mask, value) per state
MASKS = {c4.NOT_READY: (0x4F, 0x00), c4.SWITCH_ON_DISABLED: (0x4F, 0x40), c4.READY: (0x6F, 0x21),
         c4.SWITCHED_ON: (0x6F, 0x23), c4.OPERATION_ENABLED: (0x6F, 0x27), c4.QUICK_STOP_ACTIVE: (0x6F, 0x07),
         c4.FAULT_REACTION: (0x4F, 0x0F), c4.FAULT: (0x4F, 0x08)}


def _drive(name="trolley"):
    scale = None if name == "hoist" else c4.torque_scales(CRANE)[name]
    return c4.Cia402Drive(name, scale)


def _cycle(d, cw, faulted=False, objs=None):
    d.receive({c4.OBJ_CONTROLWORD: cw, c4.OBJ_MODE: d.supported, **(objs or {})})
    return d.step(faulted, 0.0, 0.01)


@pytest.mark.parametrize("state", list(MASKS))
def test_statusword_of_every_state_decodes_to_it(state):
    d = _drive()
    d.state = state
    mask, value = MASKS[state]
    assert d.statusword & mask == value
    assert c4.decode_state(d.statusword) == state
    assert d.statusword & c4.SW_REMOTE


def test_enable_sequence_and_every_command():
    d = _drive()
    assert d.state == c4.NOT_READY
    _cycle(d, c4.CMD_SWITCH_ON)                # switch on from switch on disabled: not allowed
    assert d.state == c4.SWITCH_ON_DISABLED
    _cycle(d, c4.CMD_SHUTDOWN)
    assert d.state == c4.READY
    _cycle(d, c4.CMD_SWITCH_ON)
    assert d.state == c4.SWITCHED_ON
    sp = _cycle(d, c4.CMD_ENABLE_OPERATION, objs={c4.OBJ_TARGET_TORQUE: 1000})
    assert d.state == c4.OPERATION_ENABLED and sp.enable and sp.mode == 1
    _cycle(d, c4.CMD_SWITCH_ON)                # disable operation: back to switched on (5)
    assert d.state == c4.SWITCHED_ON
    _cycle(d, c4.CMD_ENABLE_OPERATION)
    sp = _cycle(d, c4.CMD_QUICK_STOP)
    assert d.state == c4.QUICK_STOP_ACTIVE and not sp.enable and sp.value == 0.0
    _cycle(d, c4.CMD_DISABLE_VOLTAGE)
    assert d.state == c4.SWITCH_ON_DISABLED
    _cycle(d, c4.CMD_SHUTDOWN)
    sp = _cycle(d, c4.CMD_ENABLE_OPERATION)    # switch on + enable operation from ready (3 + 4)
    assert d.state == c4.OPERATION_ENABLED and sp.enable
    _cycle(d, c4.CMD_SHUTDOWN)                 # 8
    assert d.state == c4.READY


def test_fault_needs_a_rising_reset_edge():
    d = _drive()
    _cycle(d, c4.CMD_SHUTDOWN)
    _cycle(d, c4.CMD_ENABLE_OPERATION, faulted=True)
    assert d.state == c4.FAULT and d.statusword & 0x4F == 0x08
    sp = _cycle(d, c4.CMD_ENABLE_OPERATION)    # no command leaves fault
    assert d.state == c4.FAULT and not sp.enable
    sp = _cycle(d, c4.CMD_FAULT_RESET)
    assert d.state == c4.SWITCH_ON_DISABLED and sp.fault_reset
    d.state = c4.FAULT
    _cycle(d, c4.CMD_FAULT_RESET)              # bit 7 still set: no edge, stays in fault
    assert d.state == c4.FAULT
    _cycle(d, 0)
    _cycle(d, c4.CMD_FAULT_RESET)
    assert d.state == c4.SWITCH_ON_DISABLED


def test_target_torque_is_per_mille_of_rated_through_the_gear():
    t = CRANE.bridge_trolley_drive
    d = _drive()
    _cycle(d, c4.CMD_SHUTDOWN)
    sp = _cycle(d, c4.CMD_ENABLE_OPERATION, objs={c4.OBJ_TARGET_TORQUE: -1234})
    assert sp.value == pytest.approx(-1.234 * t.rated_torque * t.gear_ratio / t.radius, rel=1e-12)
    # the drive limit of crane.ini converts inside max torque 0x6072 and INT16
    pm = d.scale.per_mille(CRANE.bridge_limits.drive_force)
    assert pm <= t.max_torque <= c4.INT16_MAX
    for name in ("jib", "lever"):
        s = c4.torque_scales(CRANE)[name]
        lim = getattr(CRANE.harbour_limits, f"{name}_torque")
        assert s.per_mille(lim) <= s.max_torque
        assert s.effort(s.per_mille(lim)) == pytest.approx(lim, rel=1e-12)


def test_wrong_mode_follows_nothing():
    d = _drive()
    d.receive({c4.OBJ_CONTROLWORD: c4.CMD_SHUTDOWN, c4.OBJ_MODE: c4.MODE_CSV})
    d.step(False, 0.0, 0.01)
    d.receive({c4.OBJ_CONTROLWORD: c4.CMD_ENABLE_OPERATION, c4.OBJ_MODE: c4.MODE_CSV, c4.OBJ_TARGET_TORQUE: 500})
    sp = d.step(False, 0.0, 0.01)
    assert d.state == c4.OPERATION_ENABLED and d.objects[c4.OBJ_MODE_DISPLAY] != c4.MODE_CSV
    assert not sp.enable and sp.value == 0.0


def test_hoist_quick_stop_ramps_the_rope_speed_then_holds():
    d = _drive("hoist")
    _cycle(d, c4.CMD_SHUTDOWN)
    sp = _cycle(d, c4.CMD_ENABLE_OPERATION, objs={c4.OBJ_TARGET_POSITION: 17_000_000, c4.OBJ_VELOCITY_OFFSET: -500_000})
    assert sp.mode == 1 and sp.value == pytest.approx(17.0) and sp.speed == pytest.approx(-0.5)
    d.receive({c4.OBJ_CONTROLWORD: c4.CMD_QUICK_STOP})
    speeds = []
    for _ in range(100):
        sp = d.step(False, -0.5, 0.01)
        speeds.append(sp.speed if sp.mode == 2 else 0.0)
        d.receive({})
        if sp.mode == 0:
            break
    assert sp.mode == 0 and d.state == c4.QUICK_STOP_ACTIVE and d.statusword & c4.SW_TARGET_REACHED
    steps = [abs(b - a) for a, b in zip([-0.5] + speeds, speeds)]
    assert max(steps) <= c4.QUICK_STOP_DECEL * 0.01 + 1e-12       # the quick stop deceleration


def _buses(name):
    return (can.Bus(interface="virtual", channel=name, receive_own_messages=False),
            can.Bus(interface="virtual", channel=name, receive_own_messages=False))


def _send(bus, name, raw):
    m = DB.get_message_by_name(name)
    bus.send(can.Message(arbitration_id=m.frame_id, data=m.encode(raw, scaling=False), is_extended_id=False))


def _drain(bus):
    out = []
    while (m := bus.recv(timeout=0.05)) is not None:
        out.append((m.arbitration_id, bytes(m.data)))
    return out


def _decode(frames, name):
    m = DB.get_message_by_name(name)
    return [m.decode(d, scaling=False, decode_choices=False) for arb, d in frames if arb == m.frame_id]


def test_adapter_enables_the_trolley_in_cst_and_reports_objects(bridge):
    ctrl, plant_bus = _buses("c4a")
    plant = Plant(bridge)
    ad = CanAdapter(plant, plant_bus, profile="cia402", crane=CRANE)
    cws = [c4.CMD_SHUTDOWN, c4.CMD_SWITCH_ON] + [c4.CMD_ENABLE_OPERATION] * 28
    pm = 400
    for k, cw in enumerate(cws):
        _send(ctrl, "Trolley402Control", {"Controlword": cw, "ModesOfOperation": 10, "TargetTorque": pm})
        _send(ctrl, "Hoist402Control", {"Controlword": cw, "ModesOfOperation": 8, "TargetPosition": 17_000_000})
        _send(ctrl, "Hoist402VelocityOffset", {"VelocityOffset": 0})
        ctrl.send(can.Message(arbitration_id=0x080, data=[k + 1], is_extended_id=False))
    assert ad.run_lockstep(threading.Event(), max_cycles=len(cws)) == len(cws)
    frames = _drain(ctrl)
    motion = _decode(frames, "Trolley402Motion")
    status = _decode(frames, "Trolley402Status")
    assert len(motion) == len(cws) and len(status) == len(cws) // ad_status_every()
    assert status[-1]["Statusword"] & 0x6F == 0x27 and status[-1]["ModesDisplay"] == 10
    assert motion[-1]["PositionActual"] == pytest.approx(plant.y[0] * 1e6, abs=1.0)
    assert motion[-1]["VelocityActual"] > 0
    # the actual torque converts back to the drive's force through the same scale
    assert plant.cycle % ad_status_every() == 0                # the last status is of the last cycle
    force = ad._last_fb.drives["trolley"].actual
    assert 0 < status[-1]["TorqueActual"] <= pm
    assert status[-1]["TorqueActual"] == round(ad.c402["trolley"].scale.per_mille(force))
    # the rope sensor keeps its E2E-protected native frames
    cat = load_catalogue()
    rope = [cat.decode(a, d) for a, d in frames if a == 0x186]
    assert rope and all(r.ok for r in rope)
    assert not [a for a, _ in frames if a in (0x282 + 0x100, 0x181)]
    ctrl.shutdown(); plant_bus.shutdown()


def ad_status_every():
    from sim_plant.can_io import STATUS_EVERY_SYNC
    return STATUS_EVERY_SYNC


def test_adapter_watchdog_faults_the_drive_and_sdo_reads_the_statusword(bridge):
    ctrl, plant_bus = _buses("c4b")
    plant = Plant(bridge)
    ad = CanAdapter(plant, plant_bus, profile="cia402", crane=CRANE, canopen=CanopenConfig())
    node = ad.nodes.by_name["trolley"]
    assert node.raw(0x1000) == 0x00020192                     # can/eds/cia402: a CiA 402 servo drive
    assert node.raw(0x6076) == round(CRANE.bridge_trolley_drive.rated_torque * 1000)   # mN m
    for k in range(3):
        _send(ctrl, "Trolley402Control", {"Controlword": [6, 7, 15][k], "ModesOfOperation": 10, "TargetTorque": 0})
        ctrl.send(can.Message(arbitration_id=0x080, data=[k + 1], is_extended_id=False))
    ad.run_lockstep(threading.Event(), max_cycles=3)
    assert c4.decode_state(node.raw(0x6041)) == c4.OPERATION_ENABLED
    for k in range(3, 15):                                    # no control RPDO any more
        ctrl.send(can.Message(arbitration_id=0x080, data=[k + 1], is_extended_id=False))
    ad.run_lockstep(threading.Event(), max_cycles=12)
    assert c4.decode_state(node.raw(0x6041)) == c4.FAULT
    assert node.raw(0x603F) == ERR_RPDO_TIMEOUT
    ctrl.shutdown(); plant_bus.shutdown()
