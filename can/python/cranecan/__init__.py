"""cranecan: the crane CAN catalogue in Python (E2E + DBC codec).

    from cranecan import e2e, catalogue, layout      # installed by tools/setup.sh (pyproject.toml)

- cranecan.e2e: CRC-8 SAE J1850 (bitwise definition, independent of the C table) and the
  E2E protect/check of docs/CAN.md.
- cranecan.catalogue: crane.dbc through cantools, encode/decode with E2E (the reference).
- cranecan.layout: the same encode/decode over layouts parsed once from the DBC and cached, without
  cantools at run time (the simulated plant's fast path).

Submodules load on first use, so a node that only needs ``layout`` never imports cantools.
"""
import importlib

__all__ = ["e2e", "catalogue", "layout"]


def __getattr__(name):
    if name in __all__:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
