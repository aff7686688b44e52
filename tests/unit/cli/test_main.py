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
