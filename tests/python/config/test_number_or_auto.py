"""The schema type number_or_auto ([cycle] transfer_tc, return_tc, time_unit): a number in range or the word
auto, in craneconfig as in the runtime's parser (tests/runtime/test_runtime_plan.c)."""
from __future__ import annotations

import pytest

import craneconfig as cc
from craneconfig import SCHEMA, ConfigError

AUTO_KEYS = [k for k in SCHEMA.keys if k.type == "number_or_auto"]


def test_the_phase_times_take_auto():
    assert {(k.section, k.name) for k in AUTO_KEYS} == {("cycle", "transfer_tc"), ("cycle", "return_tc"),
                                                         ("cycle", "time_unit")}
    for k in AUTO_KEYS:
        assert k.min > 0.0  # 0 is the parser's CRANE_CFG_AUTO: outside every such key's range
        assert cc.validate(k.section, k.name, "auto") == "auto"
        assert cc.validate(k.section, k.name, f"{k.max} s") == k.max
        assert cc.validate(k.section, k.name, k.max) == k.max


@pytest.mark.parametrize("value, named", [("automatic", "not a finite number"), (0.5, "outside the allowed range"),
                                          ("Auto", "not a finite number")])
def test_anything_else_is_refused_naming_auto(value, named):
    with pytest.raises(ConfigError) as e:
        cc.validate("cycle", "transfer_tc", value)
    assert named in str(e.value) and "or auto" in str(e.value) and "transfer_tc" in str(e.value)


def test_auto_is_written_back():
    text = cc.render_runtime_ini({"machine.kind": "bridge", "machine.crane": "/x/crane.ini",
                                  "cycle.transfer_tc": "auto", "cycle.programme": "smooth"})
    assert "transfer_tc = auto" in text.splitlines() and "programme = smooth" in text.splitlines()


def test_programme_and_margin_keys():
    k = SCHEMA.key("runtime", "cycle", "programme")
    assert k.type == "choice" and k.choices == ("paper", "smooth") and k.default == "paper"
    m = SCHEMA.key("runtime", "cycle", "utilisation_margin")
    assert m.min > 0.0 and m.max == 1.0 and m.min <= m.default <= m.max
