"""E2E protection of CAN frames: AUTOSAR E2E Profile 11, Data ID mode BOTH (docs/CAN.md).

Frame layout: byte 0 = CRC-8 SAE J1850 (poly 0x1D, register start 0x00, no final
XOR, as Profile 11 chains the CRC library) over (data ID low byte, data ID high byte,
bytes 1..n-1); byte 1 bits 0..3 = alive counter 0..14 (+1 mod 15 per transmission,
15 is invalid). The receiver's check is E2E_P11Check: delta = (counter - last) mod
15, 0 repeated, 1..max_delta ok (delta - 1 lost), larger wrong sequence.

This is deliberately a second, independent implementation of what can/src/e2e.c
does: the CRC here is computed bit by bit from the polynomial, the C one from a
lookup table. Shared test vectors (tests/can/vectors/e2e_vectors.txt) keep the
two byte-compatible.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

POLY = 0x1D
INIT = 0xFF               # Crc_CalculateCRC8 (first call) of the AUTOSAR CRC library
XOROUT = 0xFF
E2E_CRC_START = 0x00      # Profile 11: start value 0xFF on a non-first call = register 0x00
E2E_CRC_XOROUT = 0x00     # and the profile's XOR cancels the library's final 0xFF
COUNTER_MODULO = 15
MAX_COUNTER = 14
SYNC_COUNTER_MAX = 240    # CiA 301 SYNC counter 1..240 (240 = 16 x 15: the echo wraps in step)
FRESHNESS_WINDOW = 2      # crane_freshness_age: SYNCs a fresh frame may be behind the last one sent


def freshness_counter(sync_counter: int) -> int:
    """The alive counter of a frame that answers ``sync_counter`` (docs/CAN.md "Freshness")."""
    if not 1 <= sync_counter <= SYNC_COUNTER_MAX:
        raise ValueError(f"SyncCounter {sync_counter} outside 1..{SYNC_COUNTER_MAX}")
    return sync_counter % COUNTER_MODULO


def freshness_age(counter: int, last_sync: int) -> int:
    """SYNCs between ``last_sync`` (the last one sent) and the one the frame's counter answers, mod 15;
    fresh when <= FRESHNESS_WINDOW."""
    return (freshness_counter(last_sync) - counter) % COUNTER_MODULO


def crc8_sae_j1850(data: bytes, init: int = INIT, xorout: int = XOROUT) -> int:
    """CRC-8 SAE J1850: poly 0x1D, MSB first, no reflection. check("123456789") = 0x4B
    with the library's init = xorout = 0xFF."""
    crc = init
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ POLY) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ xorout


# Byte-wise table derived from the bitwise definition above (not copied from the C side, so the two
# stay independent): the sim plant checks and protects ~10 frames per scan, and the bitwise loop was
# its largest single cost inside the TCG VM.  init = xorout = 0 gives the raw register transition.
_TABLE = tuple(crc8_sae_j1850(bytes([i]), init=0, xorout=0) for i in range(256))


def e2e_crc(data_id: int, frame: bytes) -> int:
    """The E2E CRC of a frame (byte 0 is ignored)."""
    if not 2 <= len(frame) <= 8:
        raise ValueError(f"E2E frame needs 2..8 bytes, got {len(frame)}")
    if not 0 <= data_id <= 0xFFFF:
        raise ValueError(f"data ID {data_id} outside 0..0xFFFF")
    crc = _TABLE[E2E_CRC_START ^ (data_id & 0xFF)]
    crc = _TABLE[crc ^ (data_id >> 8)]
    for byte in frame[1:]:
        crc = _TABLE[crc ^ byte]
    return crc ^ E2E_CRC_XOROUT


class Status(IntEnum):
    """Same numbering as crane_e2e_status_t in cranecan/e2e.h; Profile 11 status in brackets."""
    OK = 0              # OK (lost == 0) or OKSOMELOST (lost > 0)
    NO_NEW_DATA = 1     # NONEWDATA
    WRONG_CRC = 2       # ERROR: CRC mismatch or the invalid counter 15
    REPEATED = 3        # REPEATED
    WRONG_SEQUENCE = 4  # WRONGSEQUENCE


class Sender:
    """Alive counter of one message on the sending side."""

    def __init__(self) -> None:
        self.counter = 0        # E2E_P11ProtectInit

    def protect(self, data_id: int, frame: bytes) -> bytes:
        """Returns the frame with counter (byte 1 low nibble) and CRC (byte 0) set."""
        b = bytearray(frame)
        if not 2 <= len(b) <= 8:
            raise ValueError(f"E2E frame needs 2..8 bytes, got {len(b)}")
        if not 0 <= self.counter <= MAX_COUNTER:
            raise ValueError(f"alive counter {self.counter} outside 0..{MAX_COUNTER}")
        b[1] = (b[1] & 0xF0) | self.counter
        b[0] = e2e_crc(data_id, bytes(b))
        self.counter = (self.counter + 1) % COUNTER_MODULO
        return bytes(b)


@dataclass
class Checker:
    """Receiver state of one message; same rules as crane_e2e_check()."""
    max_delta: int = 2
    max_no_new_data: int = 10
    last_counter: int = MAX_COUNTER     # E2E_P11CheckInit
    no_new_data: int = 0
    lost: int = 0

    def __post_init__(self) -> None:
        if not 1 <= self.max_delta <= MAX_COUNTER:
            raise ValueError(f"max_delta {self.max_delta} outside 1..{MAX_COUNTER}")

    def reset(self) -> None:
        """Back to the initial state (E2E_P11CheckInit): a sender starting at counter 0 is in sequence."""
        self.last_counter, self.no_new_data, self.lost = MAX_COUNTER, 0, 0

    def _stale(self) -> None:
        self.no_new_data = min(self.no_new_data + 1, 255)
        if self.no_new_data > self.max_no_new_data:
            self.last_counter = MAX_COUNTER

    def check(self, data_id: int, frame: bytes | None) -> Status:
        """Checks a received frame, or the absence of one (frame=None)."""
        if frame is None:
            self._stale()
            return Status.NO_NEW_DATA
        counter = frame[1] & 0x0F
        if counter > MAX_COUNTER or e2e_crc(data_id, frame) != frame[0]:
            return Status.WRONG_CRC
        delta = (counter - self.last_counter) % COUNTER_MODULO
        self.last_counter = counter
        if delta == 0:
            self._stale()
            return Status.REPEATED
        self.no_new_data = 0
        if delta <= self.max_delta:
            self.lost = delta - 1
            return Status.OK
        self.lost = 0
        return Status.WRONG_SEQUENCE
