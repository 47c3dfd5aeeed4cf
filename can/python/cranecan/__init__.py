"""cranecan: the crane CAN catalogue in Python (E2E + DBC codec).

    import sys; sys.path.insert(0, "<repo>/can/python")
    from cranecan import e2e, catalogue

- cranecan.e2e: CRC-8 SAE J1850 (bitwise, independent of the C table) and the
  E2E protect/check of docs/CAN.md.
- cranecan.catalogue: crane.dbc through cantools, encode/decode with E2E.
"""
from . import e2e  # noqa: F401
from . import catalogue  # noqa: F401

__all__ = ["e2e", "catalogue"]
