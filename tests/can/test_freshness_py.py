"""The freshness value on the plant's side (docs/CAN.md "Freshness"): the feedback frames that
sim_plant sends carry the SYNC counter they answer, modulo 15, as their Profile 11 alive counter;
the frames stay Profile 11 frames for the `autosar-e2e` package; the runtime's rule (age against
the last SYNC sent, within the window) rejects a replayed run of them.
"""
from __future__ import annotations

import pytest
from e2e import p11

from cranecan import e2e
from cranecan.catalogue import Catalogue
from cranecan.layout import Codec
from sim_plant import Plant
from sim_plant.can_io import CanAdapter
from sim_plant.params import FrictionParams, SensorParams, default_params

FRESH = ("TrolleyFeedback", "SlewFeedback", "LuffFeedback", "HoistFeedback", "RopeAngle", "RopeLoad")


def _params(machine):
    p = default_params(machine)
    p.friction = FrictionParams(coulomb_coeff=0.0, viscous=0.0)
    p.sensors = {k: SensorParams() for k in p.sensors}
    return p


class _Wire:
    """FrameIO stand-in: what the adapter sends, in order."""

    def __init__(self):
        self.sent = []

    def send(self, arb, data):
        self.sent.append((arb, data))


def _adapter(machine="bridge"):
    ad = CanAdapter(Plant(_params(machine)), bus=None)
    ad.io = _Wire()
    return ad


def _sync(ad, counter):
    assert ad._handle(0x080, bytes([counter])) is True


def _frames(ad, cat, names):
    out = []
    for arb, data in ad.io.sent:
        name = cat.message(arb).name
        if name in names:
            out.append((name, data))
    ad.io.sent.clear()
    return out


def test_the_dbc_marks_the_feedback_sent_on_sync():
    assert Codec().freshness_messages() == Catalogue().freshness_messages()
    assert set(Codec().freshness_messages()) == set(FRESH)


@pytest.mark.parametrize("machine", ["bridge", "harbour"])
def test_lockstep_feedback_echoes_each_sync_through_the_wrap(machine):
    ad = _adapter(machine)
    cat = Codec()
    checkers = {}
    seen = set()
    for k in range(260):                      # SYNC 1..240, 1..20: the wrap 240 -> 1 included
        s = k % e2e.SYNC_COUNTER_MAX + 1
        _sync(ad, s)
        ad.cycle()
        for name, data in _frames(ad, cat, FRESH):
            seen.add(name)
            did = cat.data_id(name)
            assert data[1] & 0x0F == s % 15, (name, s)
            assert e2e.freshness_age(data[1] & 0x0F, s) == 0
            # a standard Profile 11 checker: CRC over the echo, counter in sequence
            assert p11.e2e_p11_check(bytearray(data), did, data_id_mode=p11.E2E_P11_DATAID_BOTH)
            # +1 per SYNC (strict max_delta 1), after the first answer (counter 1 after the
            # check's initial reference 14: one frame "lost", accepted with the runtime's window 2)
            st = checkers.setdefault(name, e2e.Checker(max_delta=1)).check(did, data)
            assert st == e2e.Status.OK or k == 0, (name, s, st)
    assert seen >= {"HoistFeedback", "RopeAngle"}


def test_freerun_answers_the_latest_sync_seen():
    ad = _adapter()
    cat = Codec()
    ad.cycle()                                 # before any SYNC: the plain counter, 0
    assert {d[1] & 0x0F for _, d in _frames(ad, cat, FRESH)} == {0}
    _sync(ad, 7)
    ad.cycle()
    ad.cycle()                                 # the plant's clock ran a cycle without a new SYNC
    fr = [d[1] & 0x0F for n, d in _frames(ad, cat, ("HoistFeedback",))]
    assert fr == [7, 7]
    _sync(ad, 8)
    _sync(ad, 9)                               # two SYNCs within one plant cycle
    ad.cycle()
    assert [d[1] & 0x0F for n, d in _frames(ad, cat, ("HoistFeedback",))] == [9]
    _sync(ad, 0)                               # not a valid SYNC counter: ignored
    ad.cycle()
    assert [d[1] & 0x0F for n, d in _frames(ad, cat, ("HoistFeedback",))] == [9]


def test_status_frames_keep_their_own_counter():
    ad = _adapter()
    cat = Codec()
    counters = []
    for s in (5, 6, 7):
        _sync(ad, s)
        ad.cycle()
        counters += [d[1] & 0x0F for _, d in _frames(ad, cat, ("TrolleyStatus",))]
    assert counters == [0, 1, 2]


def test_a_replayed_run_is_stale_by_the_runtime_rule():
    """Frames recorded in SYNCs 20..29, replayed in place of 25..34 (the fault matrix's replay row):
    Profile 11 alone accepts all but the first; every one is older than the window."""
    ad = _adapter()
    cat = Codec()
    rec = {}
    for s in range(1, 40):
        _sync(ad, s)
        ad.cycle()
        rec[s] = dict(_frames(ad, cat, ("TrolleyFeedback",)))["TrolleyFeedback"]
    did = cat.data_id("TrolleyFeedback")
    chk = e2e.Checker()
    chk.check(did, rec[24])                    # the receiver in step with the real run
    in_sequence = 0
    for i in range(25, 35):
        frame = rec[i - 5]
        if chk.check(did, frame) == e2e.Status.OK:
            in_sequence += 1
        age = e2e.freshness_age(frame[1] & 0x0F, i)
        assert age == 5 and age > e2e.FRESHNESS_WINDOW
    assert in_sequence == 9                    # what the E2E check alone let through
    for i in range(25, 35):                    # the real frames are fresh
        assert e2e.freshness_age(rec[i][1] & 0x0F, i) == 0
        for late in range(1, e2e.FRESHNESS_WINDOW + 1):
            assert e2e.freshness_age(rec[i - late][1] & 0x0F, i) == late


def test_freshness_helpers_name_the_limit():
    with pytest.raises(ValueError, match="SyncCounter 0 outside 1..240"):
        e2e.freshness_counter(0)
    with pytest.raises(ValueError, match="SyncCounter 241"):
        Codec().answer_sync(241)
