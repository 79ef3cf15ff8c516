"""`racelab race` records by default; `recordings` lists; `replay` refuses an unknown race with one line;
an interrupted race leaves a valid recording marked incomplete and exits 130."""

import pytest

from racelab.cli import main
from racelab.record import list_races, read_race
from racelab.sim.race import RaceCrew


def test_race_records_and_lists(tmp_path, capsys):
    assert main(["race", "table1", "--out", str(tmp_path), "--run-id", "q"]) == 0
    out = capsys.readouterr().out
    assert "recorded (complete)" in out
    assert (tmp_path / "q.rrd").stat().st_size > 0
    t = read_race(tmp_path / "q")
    assert bool(t["meta"]["complete"].iloc[0]) and len(t["states"]) > 1000
    assert main(["recordings", "--recordings", str(tmp_path)]) == 0
    assert "q" in capsys.readouterr().out
    assert main(["replay", "nosuch", "--recordings", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nosuch" in err


@pytest.mark.parametrize("engine", ["fleet", "reference"])
def test_ctrl_c_mid_race_leaves_an_incomplete_recording(tmp_path, capsys, monkeypatch, engine):
    from racelab.sim import fleet_loop

    n = {"k": 0}
    if engine == "reference":          # Ctrl-C in the 500th crew step
        real = RaceCrew.step

        def step(self, *a, **kw):
            n["k"] += 1
            if n["k"] == 500:
                raise KeyboardInterrupt
            return real(self, *a, **kw)

        monkeypatch.setattr(RaceCrew, "step", step)
    else:                              # Ctrl-C between two segments of the compiled loop
        real_segment = fleet_loop.run_segment

        def segment(*a):
            n["k"] += 1
            if n["k"] == 10:
                raise KeyboardInterrupt
            return real_segment(*a)

        monkeypatch.setattr(fleet_loop, "run_segment", segment)
    assert main(["race", "table1", "--out", str(tmp_path), "--run-id", "cut", "--engine", engine]) == 130
    assert "INCOMPLETE" in capsys.readouterr().out
    t = read_race(tmp_path / "cut")
    assert not bool(t["meta"]["complete"].iloc[0])
    if engine == "reference":
        assert len(t["states"]) == 499
    else:
        assert 1 < len(t["states"]) < 1693 and t["states"]["x"].notna().all()
    assert (tmp_path / "cut.rrd").stat().st_size > 0
    assert list_races(tmp_path)["complete"].tolist() == [False]


def test_replay_opens_the_chosen_viewpoint(tmp_path, capsys, monkeypatch):
    """`replay --view helm --focus A` hands the viewer the recording plus a blueprint with that tab open;
    an unknown boat is one line naming --focus."""
    import subprocess

    assert main(["race", "table1", "--out", str(tmp_path), "--run-id", "v"]) == 0
    calls = []
    monkeypatch.setattr(subprocess, "call", lambda cmd: calls.append(cmd) or 0)
    assert main(["replay", "v", "--recordings", str(tmp_path), "--view", "helm", "--focus", "A"]) == 0
    (cmd,) = calls
    assert cmd[1].endswith("v.rrd") and cmd[2].endswith(".rbl")
    from pathlib import Path
    assert Path(cmd[2]).stat().st_size > 0
    capsys.readouterr()
    assert main(["replay", "v", "--recordings", str(tmp_path), "--focus", "Z"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--focus" in err and "'Z'" in err
