"""`racesim simulate` result files: whatever write is cut off (Ctrl-C that got through, a crash, a full
disk), a ``trajectory.csv`` never stands without a ``summary.json`` that says it is incomplete, and
``"complete": true`` appears only once the trajectory is on disk."""

from __future__ import annotations

import json
import types

import numpy as np
import pytest

from racesim.sim import output


class _Surface:
    def position(self, s, n):
        return np.column_stack([s, n, np.zeros_like(s)])


def _result(complete: bool):
    data = np.column_stack([np.linspace(0, 1, 5), np.linspace(0, 50, 5), np.zeros(5)])
    return types.SimpleNamespace(
        columns=["time", "s", "n"],
        data=data,
        complete=complete,
        stop_reason="finished" if complete else "interrupted",
        lap_times=[1.0] if complete else [],
        events=[],
        sim_time=1.0,
        wall_s=0.1,
        real_time_factor=10.0,
    )


def _state(out):
    traj = (out / "trajectory.csv").exists()
    summ = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else None
    return traj, summ


@pytest.mark.parametrize("complete", [True, False])
def test_every_cut_leaves_a_consistent_folder(tmp_path, monkeypatch, complete):
    real = output.atomic_write_text
    writes = 0
    for cut in range(4):  # the cut falls before write 0, 1, 2, ... (atomic writes: a file is all or nothing)
        out = tmp_path / f"cut{cut}"
        out.mkdir()
        count = {"n": 0}

        def failing(path, text, _count=count, _cut=cut):
            if _count["n"] == _cut:
                raise KeyboardInterrupt
            _count["n"] += 1
            return real(path, text)

        monkeypatch.setattr(output, "atomic_write_text", failing)
        try:
            output.write_run(out, _result(complete), _Surface())
            finished = True
        except KeyboardInterrupt:
            finished = False
        traj, summ = _state(out)
        if traj:
            assert summ is not None, f"cut {cut}: trajectory.csv without summary.json"
            assert summ["complete"] is False or finished, f"cut {cut}: 'complete' before the run was written"
        if summ is not None and summ["complete"]:
            assert traj and finished
        if finished:
            writes = count["n"]
            assert traj and summ["complete"] is complete
            assert summ["stop_reason"] == ("finished" if complete else "interrupted")
            break
    assert writes == (3 if complete else 2)
