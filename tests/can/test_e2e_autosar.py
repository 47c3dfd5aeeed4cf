"""Our E2E against a third-party AUTOSAR implementation, the `autosar-e2e` package.

For every E2E-protected message of can/crane.dbc (data IDs read from the DBC): frames
protected by us pass its Profile 11 check (and its Profile 1 check, DATAID_BOTH, which
has the same layout), frames protected by it pass our checker in sequence, for every
counter value and across the wrap 14 -> 0; both reject counter 15 and a corrupted CRC.
The same holds for the frames the catalogue encodes (the path of sim_plant/can_io.py).
"""
import os
import random

import cantools
import pytest
from e2e import p01, p11

from cranecan import e2e
from cranecan.catalogue import Catalogue

DBC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "can", "crane.dbc")


def protected_messages():
    out = []
    for m in cantools.database.load_file(DBC, strict=True).messages:
        attrs = m.dbc.attributes
        if "E2EProtected" in attrs and attrs["E2EProtected"].value in (1, "Yes"):
            out.append((m.name, int(attrs["E2EDataID"].value)))
    return out


MESSAGES = protected_messages()


def test_the_dbc_has_protected_messages_with_distinct_ids():
    assert len(MESSAGES) >= 14
    assert len({did for _, did in MESSAGES}) == len(MESSAGES)


def theirs_accept(frame: bytes, did: int) -> bool:
    p11_ok = p11.e2e_p11_check(bytearray(frame), did, data_id_mode=p11.E2E_P11_DATAID_BOTH)
    p01_ok = p01.e2e_p01_check(bytearray(frame), did, data_id_mode=p01.E2E_P01_DATAID_BOTH)
    assert p11_ok == p01_ok, frame.hex()       # same bytes in both profiles with this layout
    return p11_ok


@pytest.mark.parametrize("name,did", MESSAGES)
def test_ours_protect_theirs_check_every_counter(name, did):
    rng = random.Random(did)
    s = e2e.Sender()
    counters = []
    for _ in range(2 * 15 + 1):                        # twice through 0..14, wrapping 14 -> 0
        payload = bytes(rng.randrange(256) for _ in range(8))
        frame = s.protect(did, payload)
        counters.append(frame[1] & 0x0F)
        assert frame[1] & 0xF0 == payload[1] & 0xF0   # the signal nibble is kept
        assert frame[2:] == payload[2:]
        assert theirs_accept(frame, did), (name, frame.hex())
        # their protect without increment over our counter recomputes our CRC
        again = bytearray(frame)
        again[0] ^= 0xFF
        p11.e2e_p11_protect(again, did, increment_counter=False)
        assert bytes(again) == frame
    assert counters == [i % 15 for i in range(31)]
    assert 15 not in counters


@pytest.mark.parametrize("name,did", MESSAGES)
def test_theirs_protect_ours_check_in_sequence(name, did):
    rng = random.Random(~did)
    c = e2e.Checker(max_delta=1)                      # no loss tolerated
    buf = bytearray(8)
    buf[1] = 0x0E                                     # their increment starts the run at 0
    seen = []
    for _ in range(2 * 15 + 1):
        buf[1:] = bytes([(rng.randrange(256) & 0xF0) | (buf[1] & 0x0F)]) + bytes(
            rng.randrange(256) for _ in range(6))
        p11.e2e_p11_protect(buf, did)                 # increments the counter, then the CRC
        seen.append(buf[1] & 0x0F)
        assert c.check(did, bytes(buf)) == e2e.Status.OK, (name, bytes(buf).hex())
        assert c.lost == 0
    assert seen == [i % 15 for i in range(31)]         # their wrap 14 -> 0 is in sequence for us


@pytest.mark.parametrize("name,did", MESSAGES)
def test_counter_15_rejected_by_both(name, did):
    frame = bytearray(8)
    frame[1] = 0xAF                                   # counter 15, signal nibble 0xA
    p11.e2e_p11_protect(frame, did, increment_counter=False)   # their CRC over counter 15
    assert not theirs_accept(bytes(frame), did)
    for last in range(15):
        assert e2e.Checker(max_delta=14, last_counter=last).check(did, bytes(frame)) == e2e.Status.WRONG_CRC
    ours = bytearray(frame)
    ours[0] = e2e.e2e_crc(did, bytes(frame))          # our CRC over it: the same byte
    assert ours == frame
    s = e2e.Sender()
    s.counter = 15
    with pytest.raises(ValueError):
        s.protect(did, bytes(8))


@pytest.mark.parametrize("name,did", MESSAGES)
def test_corrupted_crc_rejected_by_both(name, did):
    s = e2e.Sender()
    s.counter = did % 15
    good = s.protect(did, bytes(range(8)))
    for bit in range(8):
        bad = bytes([good[0] ^ (1 << bit)]) + good[1:]
        assert not theirs_accept(bad, did)
        assert e2e.Checker(max_delta=14).check(did, bad) == e2e.Status.WRONG_CRC
    for other_name, other in MESSAGES:                # masquerade: another message's data ID
        if other != did:
            assert not theirs_accept(good, other), other_name
            assert e2e.Checker(max_delta=14).check(other, good) == e2e.Status.WRONG_CRC


def test_catalogue_frames_pass_theirs():
    """What the plant and the Python nodes put on the bus (cranecan.catalogue) is accepted."""
    cat = Catalogue()
    for name, did in MESSAGES:
        m = cat.message(name)
        values = {}
        for sig in m.signals:
            if not sig.name.startswith("E2e"):
                v = (sig.minimum or 0.0) * 0.5 + (sig.maximum or 0.0) * 0.25
                values[sig.name] = round(v) if sig.scale == 1 else v
        for k in range(16):
            ident, data = cat.encode(name, values)
            assert ident == m.frame_id
            assert data[1] & 0x0F == k % 15
            assert theirs_accept(data, did), (name, data.hex())
