"""The harbour crane's sway cascade and joint integral action (issue 14 items 1 and 2) on the offline
path: bench-control's harbour rows run the runtime's program against sim_plant."""
from __future__ import annotations

import json

from cranebench import bench_control
from cranebench import scenario as runner


def test_harbour_bench_scenarios_validate():
    for m in bench_control.H_METHODS:
        for c in bench_control.H_CASES:
            doc = bench_control.scenario(m, c, machine="harbour")
            assert doc["machine"] == "harbour"
            runner.validate(doc, "bench", doc["name"])


def test_heavier_grab_ends_on_target_with_the_integral(tmp_path, build):
    """A 20 % heavier grab than planned: the joint servo alone leaves a steady droop; with the integral
    on, the payload ends within 2 cm of the hopper at the transfer's end and 5 s later, and the droop
    at the dwell's end is less than half of the servo's alone."""
    rc = bench_control.main(["--offline", "--build", str(build), "--out", str(tmp_path), "--machine", "harbour",
                             "--methods", "servo,servo+i", "--cases", "mass1.2",
                             # a mass the plan does not know: without the load cell (with it, the shipped
                             # default, a 1.2x grab is refused at the start as an overload)
                             "--ini", "cycle.mass_source=configured", "--ini", "can.load_cell=off"])
    assert rc == 0
    rows = {r["method"]: r for r in json.loads((tmp_path / "bench_control.json").read_text())["rows"]}
    on, off = rows["servo+i"], rows["servo"]
    for k in ("position_error_x_m", "position_error_z_m", "position_error_x_m_5s", "position_error_z_m_5s"):
        assert abs(on[k]) < 0.02, (k, on[k])
    droop = (off["position_error_x_m_5s"] ** 2 + off["position_error_z_m_5s"] ** 2) ** 0.5
    assert on["position_error_m_5s"] < 0.5 * droop, (on["position_error_m_5s"], droop)
    assert on["residual_sway_deg"] < 0.1 and on["residual_sway_deg_5s"] < 0.1
