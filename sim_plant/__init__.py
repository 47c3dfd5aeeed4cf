"""Simulated drives + non-linear crane + sensors (issue 5).  Core: ``Plant.step``; CAN: ``can_io``.

The names below load on first use, so ``python -m sim_plant`` can set up the process (see
``__main__``) before numpy is imported."""
import importlib

_EXPORTS = {"PlantParams": ".params", "default_params": ".params", "load_crane": ".params",
            "Setpoint": ".drives", "Plant": ".plant", "Feedback": ".plant", "InitialState": ".plant"}
__all__ = list(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
