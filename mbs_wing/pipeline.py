"""The pipeline: case file -> validated `Case` (schema + build) -> analyses -> report (JSON,
figures, tables).

`load_case(path)` reads and validates a case file against the format and the registered
analysis types (`mbs_wing.analyses.ANALYSIS_TYPES`), then runs every analysis' own check, so
input errors surface before anything is computed. `run_case(case, out_dir)` runs the analyses,
draws their figures and writes `<out>/<case>.json` after each one (atomically), so nothing
finished is lost: a failure is recorded and the next analysis runs, an interrupt stops after
recording what finished. Each analysis' entry in `runs` carries its status and the fingerprint
of its inputs; a rerun skips analyses whose fingerprint is unchanged (unless `force`).
"""
import copy
import fcntl
import json
import os
import time
from contextlib import contextmanager
from pathlib import Path

from . import __version__
from .analyses import ANALYSIS_TYPES, analysis_tables
from .build import Case
from .errors import InputError, SolverError, interrupt_requested
from .progress import QUIET
from .report.figures import render
from .report.results import write_arrays, write_results
from .report.tables import comparison_rows
from .schema import validate_document
from .schema.document import read_document


def validate_case(raw, name=None, path=None, analysis_types=None) -> Case:
    """Validate a parsed TOML document (dict); returns a Case. analysis_types: name ->
    AnalysisType (default: the registered ones). Raises InputError naming the offending field."""
    types = analysis_types or ANALYSIS_TYPES
    case = Case.from_document(validate_document(raw, analysis_tables(types)), name, path, types)
    for aname, settings in case.analyses.items():
        check = types[settings["type"]].check
        if check is not None:
            check(case.for_analysis(settings), aname, settings)
    return case


def load_case(path, analysis_types=None) -> Case:
    """Read and validate a TOML case file. Raises InputError naming the offending field."""
    path = Path(path)
    return validate_case(read_document(path), name=path.stem, path=path, analysis_types=analysis_types)


def effective_settings(case, name, studies):
    """Settings of [analyses.<name>] as run: without `studies`, every study field is at its
    default (convergence tables, sensitivity variants, ...). Returns (settings, skipped study
    field names)."""
    settings = case.analyses[name]
    if studies:
        return settings, []
    table = case.analysis_types[settings["type"]].schema
    skipped, out = [], dict(settings)
    for f in table.fields:
        if f.study and settings.get(f.name) not in (None, f.default):
            out[f.name] = copy.deepcopy(f.default)
            skipped.append(f.name)
    return out, skipped


@contextmanager
def results_lock(out_dir, case_name):
    """Exclusive lock of <out_dir>/<case>.json for one run (InputError naming --out when another
    run holds it)."""
    path = Path(out_dir) / f".{case_name}.lock"
    with open(path, "w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError("--out", f"another mbs-wing run is writing {case_name} results in {out_dir} "
                             f"(lock {path.name}); wait for it to finish or use another --out") from None
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def prepare_out_dir(out_dir):
    """Create the output folder; InputError naming --out when it is a file or not writable."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("--out", f"{out_dir} is a file, not a folder")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError("--out", f"cannot create {out_dir}: {error.strerror or error}") from None
    if not os.access(out_dir, os.W_OK | os.X_OK):
        raise InputError("--out", f"{out_dir} is not writable")
    return out_dir


def previous_results(path, case_name, warn):
    """Results of an earlier run of the same case in path, or a new results dict."""
    fresh = {"case": case_name, "runs": {}}
    if not path.exists():
        return fresh
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        kept = path.with_name(path.name + ".unreadable")
        os.replace(path, kept)
        warn(f"the previous results file could not be read ({error}); kept as {kept.name}, starting anew")
        return fresh
    if not isinstance(old, dict) or old.get("case") != case_name:
        return fresh
    old.setdefault("runs", {})
    return old


def run_case(case, out_dir="results", only=None, force=False, studies=False, progress=QUIET, warn=None,
             figures=True):
    """Run the analyses of case (all, or the names in only), drawing figures into out_dir and
    writing <out_dir>/<case>.json after each analysis (merged into an earlier run's file).

    force: rerun analyses whose inputs are unchanged since they last succeeded (default: kept).
    studies: also run the study fields and analyses (convergence tables, variants). warn:
    f(message) for non-fatal warnings (also kept in the JSON). A failing analysis is recorded
    (`runs.<name>.status` = 'failed: ...') and the others still run; KeyboardInterrupt records
    the running one as 'interrupted' and propagates. figures=False draws no figures (campaign
    points). Returns (results dict, comparison rows)."""
    warn = warn or (lambda message: None)
    out_dir = prepare_out_dir(out_dir)
    path = out_dir / f"{case.name}.json"
    names = [n for n in case.analyses if only is None or n in only]
    with results_lock(out_dir, case.name):
        results = previous_results(path, case.name, warn)
        runs = results["runs"]
        for name in [n for n in runs if n not in case.analyses]:   # analyses no longer in the case
            runs.pop(name)
            results.pop(name, None)
        for name in case.analyses:
            if name not in names and name in runs:
                # kept from an earlier run: say whether the case has changed since
                kept, _ = effective_settings(case, name, runs[name].get("studies", False))
                runs[name]["stale"] = runs[name].get("fingerprint") != case.fingerprint(name, kept, __version__)

        def save():
            results["comparison"] = comparison_rows(case, results)
            results["figures"] = [f for n in case.analyses for f in runs.get(n, {}).get("figures", [])]
            results["warnings"] = {n: r["warnings"] for n, r in runs.items() if r.get("warnings")}
            write_results(results, path)

        for index, name in enumerate(names, 1):
            settings, skipped = effective_settings(case, name, studies)
            head = f"[{index}/{len(names)}] {name} ({settings['type']})"
            if settings.get("study") and not studies:
                progress.line(f"{head}: a study, skipped (run with --studies)")
                continue
            fingerprint = case.fingerprint(name, settings, __version__)
            last = runs.get(name, {})
            if not force and last.get("status") == "ok" and last.get("fingerprint") == fingerprint and name in results:
                progress.line(f"{head}: unchanged since {last.get('finished', 'the last run')}, kept (--force reruns it)")
                continue
            if skipped:
                progress.line(f"{head}: studies {', '.join(skipped)} skipped (run with --studies)")
            progress.line(f"{head} ...")
            start = time.perf_counter()
            entry = {"fingerprint": fingerprint, "version": __version__, "studies": bool(studies),
                     "started": time.strftime("%Y-%m-%d %H:%M:%S")}
            results.pop(name, None)
            try:
                output = case.analysis_types[settings["type"]].run(case.for_analysis(settings), name, settings,
                                                                   progress)
                drawn = output.figures if figures else []
                for figure in drawn:
                    render(figure, out_dir)
                arrays = f"{case.name}_{name}.npz" if output.arrays else None
                if arrays:
                    write_arrays(output.arrays, out_dir / arrays)
            except KeyboardInterrupt:
                runs[name] = dict(entry, status="interrupted", wall_time_s=time.perf_counter() - start)
                save()
                raise
            except (SolverError, InputError) as error:
                if interrupt_requested():   # Ctrl-C inside Exudyn surfaces as a failed solve
                    runs[name] = dict(entry, status="interrupted", wall_time_s=time.perf_counter() - start)
                    save()
                    raise KeyboardInterrupt from None
                kind = "input" if isinstance(error, InputError) else "solver"
                runs[name] = dict(entry, status=f"failed: {error}", error_kind=kind,
                                  wall_time_s=time.perf_counter() - start)
                progress.line(f"{head}: failed after {time.perf_counter() - start:.1f} s: {error}")
                save()
                continue
            except Exception as error:
                runs[name] = dict(entry, status=f"failed: internal error: {type(error).__name__}: {error}",
                                  error_kind="internal", wall_time_s=time.perf_counter() - start)
                save()
                raise
            results[name] = output.result
            status = "ok" if not output.failures else f"partial: {'; '.join(output.failures)}"
            runs[name] = dict(entry, status=status, wall_time_s=time.perf_counter() - start,
                              finished=time.strftime("%Y-%m-%d %H:%M:%S"),
                              figures=[f.filename for f in drawn], arrays=arrays,
                              warnings=list(output.warnings) + list(output.failures), failures=list(output.failures),
                              studies_skipped=skipped)
            if output.failures:
                runs[name]["error_kind"] = "solver"
            for message in list(output.warnings) + list(output.failures):
                warn(f"{name}: {message}")
            progress.line(f"{head}: {status.split(':')[0]} in {time.perf_counter() - start:.1f} s")
            save()
        save()
    return results, results["comparison"]


def failed_runs(results, names=None):
    """{name: (error kind, status)} of the analyses (all, or names) whose last run did not succeed."""
    out = {}
    for name, run in results.get("runs", {}).items():
        if names is not None and name not in names:
            continue
        if run.get("status", "ok") != "ok":
            out[name] = (run.get("error_kind", "solver"), run["status"])
    return out
