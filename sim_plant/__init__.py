"""Simulated drives + non-linear crane + sensors (issue 5).  Core: ``Plant.step``; CAN: ``can_io``."""
from .params import PlantParams, default_params, load_crane  # noqa: F401
from .drives import Setpoint  # noqa: F401
from .plant import Plant, Feedback, InitialState  # noqa: F401
