"""bench-control --real-cycle's row plumbing: the harbour rows' scenario and the SAFE_STOP listing
that keeps a stopped run from being read as a measurement (docs/CONTROL.md "The harbour real cycle")."""
from __future__ import annotations

import numpy as np

from cranebench import bench_control, closed_loop
from cranebench import scenario as runner


def test_harbour_rows_are_the_harbour_scenario_with_the_row_fill():
    doc = bench_control.real_cycle_scenario("fill0.7", machine="harbour")
    assert doc["machine"] == "harbour"
    assert doc["plant"]["grab"]["dig"]["fill_min"] == doc["plant"]["grab"]["dig"]["fill_max"] == 0.7
    assert doc["name"] != bench_control.real_cycle_scenario("fill0.7")["name"]   # own output files
    runner.validate(doc, "harbour row", doc["name"])                               # a valid scenario
    cell = bench_control.real_cycle_scenario("cell+5%", {"control": {"sway_bandwidth": 0.7}}, "harbour")
    assert cell["plant"]["sensors"]["load_cell"]["gain"] == 1.05
    assert cell["runtime_ini"]["control"]["sway_bandwidth"] == 0.7
    assert cell["runtime_ini"]["control"]["harbour_sway"] == "cascade"            # the scenario's kept


def test_safe_stops_lists_each_entry_once_with_its_cause():
    P = closed_loop.PHASES
    ph = [P.index(n) for n in ("WAIT_HANDOVER", "TRANSFER_TO_HOPPER", "SAFE_STOP", "SAFE_STOP", "WAIT_HANDOVER",
                               "SAFE_STOP", "HANDBACK")]
    cause = [0, 0, closed_loop.CAUSES.index("setpoint_limit"), 0, 0, closed_loop.CAUSES.index("setpoint_rate"), 0]
    tel = {"phase": np.array(ph, float), "cause": np.array(cause, float)}
    assert bench_control.safe_stops(tel) == [(2, "setpoint_limit"), (5, "setpoint_rate")]
    assert bench_control.safe_stops({"phase": np.zeros(3), "cause": np.zeros(3)}) == []
    assert bench_control.safe_stops(None) is None
