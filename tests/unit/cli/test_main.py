"""The `mfisph` command's own behaviour (the subcommands are tested with their modules)."""

import subprocess
import sys

from conftest import ROOT, SCENES


def test_a_reader_that_goes_away_is_not_reported_as_an_error():
    """`mfisph info ... | head` closes the pipe before mfisph writes: no error line."""
    proc = subprocess.Popen([sys.executable, "-m", "mfisph.cli", "info",
                             str(SCENES / "lock_exchange.yaml"), "--dx", "0.02"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # before the interpreter has even imported mfisph
    err = proc.stderr.read()
    proc.wait(timeout=120)
    assert "error" not in err.lower(), err
    assert "Traceback" not in err


def test_the_safety_net_line_names_only_the_counters_that_fired():
    from types import SimpleNamespace

    from mfisph.cli.main import _safety_nets

    guard_only = _safety_nets(SimpleNamespace(wall_corrections=3, deep_clamp_steps=0, n_steps=9))
    assert guard_only == "the wall guard put back 3 particle(s) (n_wall_corrections in the output)"
    both = _safety_nets(SimpleNamespace(wall_corrections=1, deep_clamp_steps=2, n_steps=9))
    assert both.endswith("in 2 of 9 steps (n_wall_corrections, n_deep_clamp_steps in the output)")
    assert _safety_nets(SimpleNamespace(wall_corrections=0, deep_clamp_steps=0, n_steps=9)) == ""
