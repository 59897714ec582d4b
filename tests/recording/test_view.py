"""``racesim view FILE``: spawn the viewer only where one can run, else print the command."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from racesim.cli import main
from racesim.commands import view
from racesim.io.recording import Recording


def small_rrd(tmp_path: Path) -> Path:
    path = tmp_path / "v.rrd"
    with Recording(path, blueprint=False) as rec:
        t = np.linspace(0, 1, 11)
        rec.log_series("a", t=t, s=10 * t, series={"speed": np.full(11, 10.0)})
    return path


def test_missing_and_non_rrd_files_exit_2(tmp_path, capsys):
    assert main(["view", str(tmp_path / "nope.rrd")]) == 2
    assert "file not found" in capsys.readouterr().err
    text = tmp_path / "x.rrd"
    text.write_text("hello")
    assert main(["view", str(text)]) == 2
    assert "not a rerun recording" in capsys.readouterr().err


def test_no_display_prints_command(tmp_path, capsys, monkeypatch):
    path = small_rrd(tmp_path)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(view.sys, "platform", "linux")
    spawned = []
    monkeypatch.setattr(view.subprocess, "Popen", lambda *a, **k: spawned.append(a))
    assert main(["view", str(path)]) == 0
    out = capsys.readouterr().out
    assert "no display" in out or "no 'rerun'" in out
    assert f"rerun {path.resolve()}" in out
    assert spawned == []


def test_display_spawns_viewer(tmp_path, capsys, monkeypatch):
    path = small_rrd(tmp_path)
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(view, "rerun_executable", lambda: "/opt/bin/rerun")
    spawned = []
    monkeypatch.setattr(view.subprocess, "Popen", lambda argv, **k: spawned.append(argv))
    assert main(["view", str(path)]) == 0
    assert spawned == [["/opt/bin/rerun", str(path)]]
    assert main(["view", str(path), "--print-only"]) == 0
    assert len(spawned) == 1 and "requested" in capsys.readouterr().out
