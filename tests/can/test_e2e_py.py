"""Python E2E (Profile 11): published CRC values, the third-party vector file, checker rules.
The cross-check against the autosar-e2e package itself is tests/can/test_e2e_autosar.py."""
import os

import pytest

from cranecan import e2e

HERE = os.path.dirname(os.path.abspath(__file__))


def test_autosar_check_value():
    # AUTOSAR SWS CRC Library: CRC-8 SAE J1850, check over "123456789".
    assert e2e.crc8_sae_j1850(b"123456789") == 0x4B


@pytest.mark.parametrize("data,crc", [
    ("00000000", 0x59), ("F20183", 0x37), ("0FAA0055", 0x79), ("00FF5511", 0xB8),
    ("332255AABBCCDDEEFF", 0xCB), ("926B55", 0x8C), ("FFFFFFFF", 0x74),
])
def test_autosar_example_table(data, crc):
    assert e2e.crc8_sae_j1850(bytes.fromhex(data)) == crc


def test_vector_file_is_current():
    """The checked-in vectors are exactly what the autosar-e2e package gives today."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("make_vectors", os.path.join(HERE, "vectors", "make_vectors.py"))
    make_vectors = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_vectors)
    with open(os.path.join(HERE, "vectors", "e2e_vectors.txt")) as f:
        assert f.read() == make_vectors.render()


def test_vectors_check_ok_and_any_byte_change_fails():
    with open(os.path.join(HERE, "vectors", "e2e_vectors.txt")) as f:
        lines = [ln.split() for ln in f if ln.startswith("e2e ")]
    assert len(lines) >= 100
    for _, did, counter, inp, out in lines:
        frame = bytes.fromhex(out)
        assert frame[1] & 0x0F == int(counter)
        s = e2e.Sender()
        s.counter = int(counter)
        assert s.protect(int(did, 16), bytes.fromhex(inp)) == frame
        c = e2e.Checker(max_delta=1, last_counter=(int(counter) - 1) % 15)
        assert c.check(int(did, 16), frame) == e2e.Status.OK
        for i in range(8):
            bad = bytearray(frame)
            bad[i] ^= 0x01
            assert e2e.Checker(max_delta=14).check(int(did, 16), bytes(bad)) == e2e.Status.WRONG_CRC


def test_vector_rejections():
    with open(os.path.join(HERE, "vectors", "e2e_vectors.txt")) as f:
        lines = [ln.split() for ln in f if ln.startswith("bad ")]
    assert len(lines) >= 14 * 9
    for _, did, frame in lines:
        for last in range(15):
            c = e2e.Checker(max_delta=14, last_counter=last)
            assert c.check(int(did, 16), bytes.fromhex(frame)) == e2e.Status.WRONG_CRC
            assert c.last_counter == last


def test_checker_rules_match_the_c_contract():
    s, c, did = e2e.Sender(), e2e.Checker(max_delta=2, max_no_new_data=2), 0x1202
    f0 = s.protect(did, bytes(8))
    assert c.check(did, f0) == e2e.Status.OK
    assert c.check(did, f0) == e2e.Status.REPEATED
    s.protect(did, bytes(8))                      # lost
    assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.OK and c.lost == 1
    for _ in range(3):
        s.protect(did, bytes(8))                  # three lost: delta 4 > 2
    assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.WRONG_SEQUENCE
    assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.OK
    assert c.check(did, None) == e2e.Status.NO_NEW_DATA
    assert c.check(did, None) == e2e.Status.NO_NEW_DATA
    assert c.last_counter == 7
    assert c.check(did, None) == e2e.Status.NO_NEW_DATA
    assert c.last_counter == 14                   # re-initialised (E2E_P11CheckInit)
    s.counter = 0                                 # a restarted sender is in sequence at once
    assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.OK
    s.counter = 11                                # one that kept counting costs one frame
    assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.WRONG_SEQUENCE
    assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.OK
    for _ in range(3):                            # counters 13, 14, 0: the wrap is in sequence
        assert c.check(did, s.protect(did, bytes(8))) == e2e.Status.OK and c.lost == 0
    s.counter = 15
    with pytest.raises(ValueError):
        s.protect(did, bytes(8))
    with pytest.raises(ValueError):
        e2e.Checker(max_delta=0)
    with pytest.raises(ValueError):
        e2e.Checker(max_delta=15)
    with pytest.raises(ValueError):
        e2e.Sender().protect(did, b"\x00")
