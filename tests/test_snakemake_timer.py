"""tvcaero.workarounds.snakemake_timer: its premise, checked on a real one-job Snakemake run.
Snakemake leaves its scheduler's timer pending when ``onsuccess`` runs; release_exit_timer cancels
that one, leaves any other timer alone, and afterwards no non-daemon timer thread holds the exit."""

import json
import subprocess
import sys

SNAKEFILE = """
import json
import threading

from tvcaero.workarounds.snakemake_timer import release_exit_timer, scheduler_timers


rule done:
    output:
        "done.txt",
    shell:
        "echo done > {output}"


def pending_timers():
    return sorted(
        t.name
        for t in threading.enumerate()
        if isinstance(t, threading.Timer) and t.is_alive() and not t.daemon
    )


onsuccess:
    unrelated = threading.Timer(3600.0, print, args=("fired",))  # not the scheduler's
    unrelated.name = "unrelated timer"
    unrelated.start()
    found = [t.name for t in scheduler_timers(workflow.scheduler)]
    before = pending_timers()
    released = release_exit_timer(workflow.scheduler)
    after = pending_timers()
    unrelated.cancel()
    with open("timers.json", "w") as out:
        json.dump({"found": found, "before": before, "released": released, "after": after}, out)
"""


def test_release_exit_timer_cancels_exactly_the_scheduler_timer_left_after_a_run(tmp_path):
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "1", "--directory", str(tmp_path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    timers = json.loads((tmp_path / "timers.json").read_text())
    # The premise: when onsuccess runs, the scheduler still has a timer pending (if this fails,
    # Snakemake changed: the workaround may no longer be needed, or must find the timer anew).
    assert len(timers["found"]) >= 1, timers
    assert timers["released"] == len(timers["found"])
    # Those were every non-daemon timer but the unrelated one, which is still pending ...
    assert timers["before"] == sorted([*timers["found"], "unrelated timer"]), timers
    # ... and is the only one left: nothing of Snakemake's holds the process at exit.
    assert timers["after"] == ["unrelated timer"], timers
