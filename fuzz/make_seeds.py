#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (fuzz/corpus/<target>/): good inputs and one input per
error kind, from the project's own config/*.ini and tests/cli/test_cli_errors.sh cases.
Run from anywhere: python3 fuzz/make_seeds.py (rewrites the seed-* files, keeps the merged ones)."""
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RT = open(os.path.join(ROOT, "config/runtime.ini")).read()
CRANE = open(os.path.join(ROOT, "config/crane.ini")).read()


def sub(text, pattern, repl):
    new, n = re.subn(pattern, repl, text, count=1, flags=re.M)
    assert n == 1, pattern
    return new


def config_seeds():
    h = sub(RT, r"^kind = bridge.*$", "kind = harbour")
    h = sub(h, r"^hopper_x = .*$", "hopper_x = 20.0")
    s = {
        "good-bridge": (RT, CRANE),
        "good-harbour": (h, CRANE),
        "good-minimal": ("[machine]\nkind = bridge\ncrane = crane.ini\n[cycle]\nempty_grab_mass = 5000\n", CRANE),
        "good-units": (sub(sub(RT, r"^period = .*$", "period = 10 ms"), r"^force_rate = .*$", "force_rate = 2e6 N/s"), CRANE),
        "lockstep": (sub(RT, r"^timebase = .*$", "timebase = lockstep"), CRANE),
        "unknown-section": (RT + "[extra]\nx = 1\n", CRANE),
        "unknown-key": (sub(RT, r"^dwell = .*$", "dwel = 3.0"), CRANE),
        "duplicate-key": (RT.replace("[cycle]\n", "[cycle]\ndwell = 1\n", 1), CRANE),
        "not-a-number": (sub(RT, r"^dwell = .*$", "dwell = three"), CRANE),
        "wrong-unit": (sub(RT, r"^dwell = .*$", "dwell = 3 m"), CRANE),
        "out-of-range": (sub(RT, r"^period = .*$", "period = 0.03"), CRANE),
        "not-integer": (sub(RT, r"^ramp_cycles = .*$", "ramp_cycles = 2.5"), CRANE),
        "bad-choice": (sub(RT, r"^trolley_hold = .*$", "trolley_hold = float"), CRANE),
        "too-long-string": (sub(RT, r"^interface = .*$", "interface = " + "c" * 20), CRANE),
        "missing-key": (sub(RT, r"^kind = .*$", ""), CRANE),
        "missing-crane-key": (RT, sub(CRANE, r"^zt = .*$", "")),
        "node-id": (sub(RT, r"^node_hoist = .*$", "node_hoist = 9"), CRANE),
        "empty-mass": (sub(RT, r"^empty_grab_mass = .*$", "empty_grab_mass = 20000"), CRANE),
        "phi-order": (h, sub(CRANE, r"^phi_min = .*$", "phi_min = 1.5")),
        "lockstep-timeout": (sub(RT, r"^lockstep_timeout = .*$", "lockstep_timeout = 0.01"), sub(CRANE, r"^zt = .*$", "zt = 17")) ,
        "syntax-error": (RT.replace("[cycle]\n", "[cycle\n", 1), CRANE),
        "no-crane-file": (sub(RT, r"^crane = .*$", "crane = missing.ini"), CRANE),
        "cross-check": (sub(RT, r"^ramp_cycles = .*$", "ramp_cycles = 1"), CRANE),
        "crane-out-of-range": (RT, sub(CRANE, r"^g = 9.81 .*$", "g = 12")),
    }
    s["lockstep-timeout"] = (sub(sub(RT, r"^period = .*$", "period = 0.02"), r"^lockstep_timeout = .*$",
                                 "lockstep_timeout = 0.015"), CRANE)
    return {k: (a.encode() + b"\0" + b.encode()) for k, (a, b) in s.items()}


def plan_seeds():
    cases = []
    for line in open(os.path.join(ROOT, "tests/cli/test_cli_errors.sh")):
        m = re.match(r'^expect_error "[^"]*"(.*)$', line.strip())
        if m:
            cases.append(m.group(1).split())
    cases += [
        ["bridge", "--xk", "9", "--zk", "8", "--tc", "20", "--zt", "17", "--m1", "15000", "--m", "12500", "--g", "9.81"],
        ["harbour", "--format", "json", "--direction", "return"],
        ["bridge", "--tc", "auto", "--tc-min", "5", "--tc-max", "60"],
        ["harbour", "--l1", "30", "--phi_min", "0.2", "--max-psi", "0.1"],
        ["--help"],
    ]
    out = {}
    for i, c in enumerate(cases):
        out["case%02d" % i] = b"\0".join(a.encode() for a in c)
    return out


for target, seeds in (("fuzz_runtime_config", config_seeds()), ("fuzz_crane_plan_args", plan_seeds())):
    d = os.path.join(ROOT, "fuzz/corpus", target)
    os.makedirs(d, exist_ok=True)
    for name in os.listdir(d):
        if name.startswith("seed-"):
            os.remove(os.path.join(d, name))
    for name, data in seeds.items():
        with open(os.path.join(d, "seed-" + name), "wb") as f:
            f.write(data)
    print("%s: %d seeds" % (target, len(seeds)))
