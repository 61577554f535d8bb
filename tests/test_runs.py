"""Runs that never lose work: results written after every analysis (atomically, locked), a late
failure or an interrupt keeps what finished, --only merges, unchanged analyses are skipped on a
rerun, and every failure ends with one line and its exit status."""
import copy
import json
import signal
import subprocess
import sys
import time
import tomllib
from dataclasses import replace
from pathlib import Path

import pytest

from mbs_wing.analyses import ANALYSIS_TYPES, AnalysisOutput, AnalysisType
from mbs_wing.cli import main
from mbs_wing.pipeline import run_case, validate_case
from mbs_wing.report import results as results_module
from mbs_wing.schema import Field, Table

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"


def su_case(tmp_path, analyses):
    """cases/su_cantilever.toml with the given analyses, written to tmp_path/su.toml."""
    text = (CASES / "su_cantilever.toml").read_text()
    head = text.split("[analyses.", 1)[0]
    path = tmp_path / "su.toml"
    path.write_text(head + analyses)
    return path


STATIC = '[analyses.static]\ntype = "static"\nloads = { tip = 1.0 }\n'
FAILING = '[analyses.too_much]\ntype = "static"\nloads = { tip = 1.0e5 }\nn_steps = 1\n'
DYNAMIC = ('[analyses.long]\ntype = "dynamic"\nloads = { tip = "30*sin(20*t)" }\nt_end = 200.0\nstep_size = 1e-3\n'
           'linearised = false\n')


def read(out, name="su_cantilever"):
    return json.loads((Path(out) / f"{name}.json").read_text())


def test_a_late_failure_keeps_the_finished_analyses(tmp_path, capsys):
    path = su_case(tmp_path, STATIC + FAILING)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 3
    out = read(tmp_path / "out")
    assert out["runs"]["static"]["status"] == "ok" and "tip_displacement" in out["static"]
    assert out["runs"]["too_much"]["status"].startswith("failed: ") and "too_much" not in out
    err = capsys.readouterr().err
    assert "too_much" in err and "Traceback" not in err


def test_only_merges_into_the_existing_results(tmp_path):
    path = su_case(tmp_path, STATIC + STATIC.replace("static]", "second]"))
    out_dir = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out_dir), "--only", "static", "--quiet"]) == 0
    assert main(["run", str(path), "--out", str(out_dir), "--only", "second", "--quiet"]) == 0
    out = read(out_dir)
    assert "static" in out and "second" in out
    assert out["runs"]["static"]["status"] == out["runs"]["second"]["status"] == "ok"


def counting_type(calls):
    """An analysis type that counts its runs (name 'count', setting 'factor')."""
    def run(case, name, settings, progress):
        calls.append(name)
        return AnalysisOutput({"value": settings["factor"]})

    schema = Table("counts its runs", (Field("factor", "number", 1.0, "-", "a setting"),))
    return {**ANALYSIS_TYPES, "count": AnalysisType("count", schema, run)}


def test_a_rerun_skips_unchanged_analyses_and_reruns_changed_ones(tmp_path):
    raw = tomllib.loads((CASES / "su_cantilever.toml").read_text())
    raw["analyses"] = {"a": {"type": "count"}, "b": {"type": "count", "factor": 2.0}}
    raw["references"] = []
    calls = []
    types = counting_type(calls)
    run_case(validate_case(copy.deepcopy(raw), name="c", analysis_types=types), tmp_path)
    assert calls == ["a", "b"]
    run_case(validate_case(copy.deepcopy(raw), name="c", analysis_types=types), tmp_path)
    assert calls == ["a", "b"]                                   # nothing changed: nothing rerun
    raw["analyses"]["b"]["factor"] = 3.0
    results, _ = run_case(validate_case(copy.deepcopy(raw), name="c", analysis_types=types), tmp_path)
    assert calls == ["a", "b", "b"] and results["b"]["value"] == 3.0   # only the changed one
    raw["sections"]["beam"]["EI_flat"] *= 2                       # a model change reruns everything
    run_case(validate_case(copy.deepcopy(raw), name="c", analysis_types=types), tmp_path)
    assert calls == ["a", "b", "b", "a", "b"]
    run_case(validate_case(copy.deepcopy(raw), name="c", analysis_types=types), tmp_path, force=True)
    assert calls[-2:] == ["a", "b"]


def test_a_failed_write_leaves_the_previous_file_intact(tmp_path, monkeypatch):
    path = tmp_path / "r.json"
    results_module.write_results({"case": "r", "value": 1}, path)
    before = path.read_text()

    def broken_dump(obj, fh, **kwargs):
        fh.write('{"case": "r", "val')     # half a file, then the disk is full
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(results_module.json, "dump", broken_dump)
    with pytest.raises(OSError):
        results_module.write_results({"case": "r", "value": 2}, path)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]      # no temporary file left behind


def test_a_second_run_on_the_same_output_refuses(tmp_path, capsys):
    path = su_case(tmp_path, STATIC)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    import fcntl
    with open(out_dir / ".su_cantilever.lock", "w") as fh:           # another run holds the lock
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        assert main(["run", str(path), "--out", str(out_dir), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "another mbs-wing run" in err[0]
    assert not (out_dir / "su_cantilever.json").exists()


def test_concurrent_runs_leave_valid_json(tmp_path):
    path = su_case(tmp_path, STATIC)
    out_dir = tmp_path / "out"
    cmd = [sys.executable, "-m", "mbs_wing.cli", "run", str(path), "--out", str(out_dir), "--quiet"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(3)]
    codes = [p.wait(timeout=300) for p in procs]
    assert set(codes) <= {0, 2} and 0 in codes                  # each run finished or refused
    out = read(out_dir)                                          # valid JSON
    assert out["runs"]["static"]["status"] == "ok"


def test_ctrl_c_keeps_finished_analyses_and_exits_130(tmp_path):
    path = su_case(tmp_path, STATIC + DYNAMIC)
    out_dir = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "mbs_wing.cli", "run", str(path), "--out", str(out_dir)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline and not (out_dir / "su_cantilever.json").exists():
        time.sleep(0.2)
    time.sleep(1.0)                                              # inside the long time integration
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr
    out = read(out_dir)
    assert out["runs"]["static"]["status"] == "ok"
    assert out["runs"]["long"]["status"] == "interrupted"


def test_an_internal_error_prints_one_line_and_a_log(tmp_path, capsys, monkeypatch):
    def boom(case, name, settings, progress):
        raise ZeroDivisionError("a bug")

    monkeypatch.setitem(ANALYSIS_TYPES, "static", replace(ANALYSIS_TYPES["static"], run=boom))
    path = su_case(tmp_path, STATIC)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "internal error" in err[0] and "mbs-wing-error.log" in err[0]
    assert "ZeroDivisionError" in (tmp_path / "out" / "mbs-wing-error.log").read_text()
    assert read(tmp_path / "out")["runs"]["static"]["status"].startswith("failed: internal error")


def test_out_that_is_a_file_is_an_input_error(tmp_path, capsys):
    path = su_case(tmp_path, STATIC)
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["run", str(path), "--out", str(target), "--quiet"]) == 2
    assert "--out" in capsys.readouterr().err


def test_version_and_list(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and "mbs-wing" in capsys.readouterr().out
    assert main(["list", str(CASES / "patil_hale_wing.toml")]) == 0
    out = capsys.readouterr().out
    assert "flutter (type flutter)" in out and "modes (type modes)" in out


def test_studies_run_only_when_asked(tmp_path):
    raw = tomllib.loads((CASES / "su_cantilever.toml").read_text())
    raw["analyses"] = {"static": {"type": "static", "loads": {"tip": 1.0}, "convergence_elements": [4]}}
    raw["references"] = []
    case = validate_case(raw, name="s")
    results, _ = run_case(case, tmp_path)
    assert "convergence" not in results["static"] and results["runs"]["static"]["studies_skipped"] == [
        "convergence_elements"]
    results, _ = run_case(case, tmp_path, studies=True)         # the settings changed: rerun
    assert set(results["static"]["convergence"]) == {"4", "8"}


def test_results_kept_from_an_earlier_run_are_marked_stale_when_the_case_changed(tmp_path, capsys):
    path = su_case(tmp_path, STATIC + STATIC.replace("static]", "second]"))
    out_dir = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out_dir), "--quiet"]) == 0
    import re
    changed = re.sub(r"EI_flat = ([0-9.e+]+)", lambda m: f"EI_flat = {2 * float(m.group(1))}",
                     (CASES / "su_cantilever.toml").read_text().split("[analyses.", 1)[0])
    path.write_text(changed + STATIC + STATIC.replace("static]", "second]"))
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(out_dir), "--quiet", "--only", "second"]) == 0
    out = read(out_dir)
    assert out["runs"]["static"]["stale"] is True and "stale" not in out["runs"]["second"]
    assert "static: kept from an earlier run whose inputs have changed" in capsys.readouterr().out


def test_arrays_of_an_analysis_go_to_an_npz_beside_the_json(tmp_path):
    import numpy as np
    raw = tomllib.loads((CASES / "su_cantilever.toml").read_text())
    raw["analyses"] = {"a": {"type": "arrays"}}
    raw["references"] = []

    def run(case, name, settings, progress):
        return AnalysisOutput({"n": 3}, arrays={"history": np.arange(12.0).reshape(3, 4)})

    types = {**ANALYSIS_TYPES, "arrays": AnalysisType("arrays", Table("writes arrays", ()), run)}
    results, _ = run_case(validate_case(raw, name="c", analysis_types=types), tmp_path)
    assert results["runs"]["a"]["arrays"] == "su_cantilever_a.npz"   # <case>_<analysis>.npz
    np.testing.assert_array_equal(np.load(tmp_path / "su_cantilever_a.npz")["history"], np.arange(12.0).reshape(3, 4))


def test_a_partial_result_counts_its_failed_parts_apart_from_its_warnings(tmp_path):
    raw = tomllib.loads((CASES / "su_cantilever.toml").read_text())
    raw["analyses"] = {"p": {"type": "partial"}}
    raw["references"] = []

    def run(case, name, settings, progress):
        return AnalysisOutput({"value": 1.0}, warnings=["outside a comparison tolerance", "another note"],
                              failures=["condition 2 did not trim"])

    types = {**ANALYSIS_TYPES, "partial": AnalysisType("partial", Table("partly fails", ()), run)}
    results, _ = run_case(validate_case(copy.deepcopy(raw), name="c", analysis_types=types), tmp_path)
    entry = results["runs"]["p"]
    assert entry["status"].startswith("partial") and entry["failures"] == ["condition 2 did not trim"]
    assert len(entry["warnings"]) == 3 and results["p"]["value"] == 1.0
