"""The ``gearrotor`` command line: a thin layer over the Python API.

Commands: ``paper`` (the paper's study, :func:`gearrotor.studies.run_paper_study`),
``simulate`` (one TOML configuration), ``config`` (a preset as commented TOML) and ``info``
(the metrics of a saved result), ``sweep`` (a study described in TOML, on local cores or a Dask
cluster, :func:`gearrotor.studies.run_study`). Errors of the input end with one line ``error: <message>``
on stderr: exit code 2 for bad input (:class:`~gearrotor.ConfigError` and usage errors), 1
when a simulation fails (:class:`~gearrotor.SimulationError`) or a file cannot be written.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import click

from . import __version__
from ._cli_guard import Terminated, load_result, one_line, run_limits, show_warnings, strict_plausibility
from ._cli_guard import terminate_as_interrupt
from .errors import ConfigError, GearRotorError, SimulationError
from .model.elements import KINEMATICS
from .model.presets import PAPER_CASES, PAPER_SAMPLE_DT, PRESETS
from .options import SimulationOptions
from ._cli_util import (
    TIME, _echo_summaries, _limit_options, _load_config, _out_option, _progress_option, _read, _ready_out,
    _strict_option, _time_options,
)  # fmt: skip

_DEFAULT = SimulationOptions()

_KINEMATICS_HELP = "Mesh kinematics: involute (exact, the default), paper (the seed's equations as printed) or linear."


class _Failure(click.ClickException):
    """An error of gearrotor reported as one line."""

    def __init__(self, message: str, exit_code: int):
        super().__init__(" ".join(message.split()))
        self.exit_code = exit_code


class _Group(click.Group):
    """A group that turns gearrotor's errors, and click's usage errors, into one ``error:`` line."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except ConfigError as exc:
            raise _Failure(str(exc), 2) from None
        except SimulationError as exc:
            raise _Failure(str(exc), 1) from None
        except BrokenPipeError:  # output piped into e.g. head, which closed early
            sys.stderr.close()
            sys.exit(0)
        except OSError as exc:
            where = f"{exc.filename}: " if exc.filename else ""
            raise _Failure(f"{where}{exc.strerror or exc}", 1) from None
        except GearRotorError as exc:  # e.g. a Dask cluster without workers
            raise _Failure(str(exc), 1) from None
        except (click.ClickException, click.exceptions.Exit, click.Abort):
            raise
        except Exception as exc:  # noqa: BLE001 - the last resort: one line, not a traceback
            handled = one_line(exc)
            if handled is None:
                raise
            raise _Failure(*handled) from None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            with terminate_as_interrupt(), show_warnings():
                rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.NoArgsIsHelpError as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            message = " ".join(exc.format_message().split())
            ctx = getattr(exc, "ctx", None)
            if isinstance(exc, click.UsageError) and ctx is not None:
                message += f" (see '{ctx.command_path} --help')"
            click.echo(f"error: {message}", err=True)
            sys.exit(exc.exit_code)
        except click.Abort as exc:
            if isinstance(exc.__cause__, Terminated):
                click.echo("error: terminated (SIGTERM): the unfinished run wrote nothing; earlier results are kept",
                           err=True)  # fmt: skip
                sys.exit(143)
            click.echo("error: interrupted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


def _kinematics_option(f):
    return click.option("--kinematics", type=click.Choice(KINEMATICS), default="involute", show_default=True,
                        help=_KINEMATICS_HELP)(f)  # fmt: skip


def _describe(result, path: Path | None = None) -> str:
    ds = result.ds
    t = result.time
    head = f"{path}: " if path else ""
    return (f"{head}{ds.attrs.get('title', 'gearrotor result')}; {len(t)} samples, t = {t[0]:.6g} .. {t[-1]:.6g} s; "
            f"kinematics {ds.attrs.get('kinematics', '?')}; solver {ds.attrs.get('solver', '?')}; "
            f"gearrotor {ds.attrs.get('gearrotor_version', '?')}")  # fmt: skip


# ---------------------------------------------------------------------- commands
@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", "-V", prog_name="gearrotor", message="%(prog)s %(version)s")
def main():
    """Nonlinear dynamics of a spur-gear rotor system with shaft bow.

    Numbers are SI (m, s, N, rad); times may also carry a unit ('5 us'). Lengths are printed
    in µm. Errors end with one line 'error: ...' (exit code 2 for bad input, 1 for a failed run).
    """


@main.command(short_help="Run the paper's study: five bow cases, summary.csv and figures.")
@_out_option("Folder for the results, summary.csv and the figures (created if missing).")
@_kinematics_option
@_time_options(_DEFAULT.duration, _DEFAULT.transient, PAPER_SAMPLE_DT)
@click.option("--case", "cases", multiple=True, type=click.Choice(list(PAPER_CASES)),
              help="Run only this case (repeatable; default all five). A figure needs all its cases.")  # fmt: skip
@_progress_option
@_limit_options
def paper(out, kinematics, duration, transient, sample_dt, cases, no_progress, force, max_time):
    """Run the paper's five bow cases and write their results, summary.csv and figures.

    Writes <case>.nc for healthy, pinion-0.01mm, pinion-0.03mm, pinion-0.05mm and
    both-0.01mm, summary.csv (one row per case, SI units in the column names) and the PNG
    figures fig3-fig5 with their spectra, each file as soon as its cases are done.
    """
    import matplotlib

    from .studies.paper import run_paper_study
    from .studies.tables import format_table

    matplotlib.use("Agg")
    run_limits(force, max_time)
    _estimate_paper(kinematics, SimulationOptions(transient=transient, duration=duration, sample_dt=sample_dt),
                    len(cases) or len(PAPER_CASES), force)  # fmt: skip

    def done(case, result, seconds):
        click.echo(f"{case}: done in {seconds:.1f} s", err=True)

    t0 = time.perf_counter()  # run_paper_study checks all its input before it simulates anything
    table = run_paper_study(out, kinematics=kinematics, duration=duration, transient=transient, sample_dt=sample_dt,
                            progress=not no_progress, cases=list(cases) or None, on_case=done)  # fmt: skip
    wall = time.perf_counter() - t0
    click.echo(f"paper study ({kinematics} kinematics), cases: {len(table)}, "
               f"recorded {duration:g} s after {transient:g} s")  # fmt: skip
    click.echo(format_table(table))
    click.echo(f"wrote {out}/ in {wall:.1f} s wall time")


def _estimate_paper(kinematics: str, options: SimulationOptions, n_cases: int, force: bool) -> None:
    """Print the estimate of the paper study and refuse it above the time limit (before any case runs)."""
    from .estimate import check
    from .model.presets import paper as paper_preset
    from .simulation import Simulation

    sim = Simulation(paper_preset(kinematics=kinematics), options)
    est = check(sim, store="result.nc", force=True, echo=_echo_estimate("per case "))
    _total_limit(est.wall_s * n_cases, n_cases, force)


def _echo_estimate(head: str = ""):
    """Print an estimate (one line on stderr) if the run is long enough for it to matter."""
    from .estimate import ECHO_ABOVE

    def echo(est):
        if not est.wall_s < ECHO_ABOVE:
            click.echo(f"{head}{est}", err=True)

    return echo


def _total_limit(total_s: float, n_cases: int, force: bool) -> None:
    from .estimate import ECHO_ABOVE, _seconds, max_run_time

    limit = max_run_time()
    if not total_s < ECHO_ABOVE:
        click.echo(f"estimate: {n_cases} case(s), about {_seconds(total_s)} in all", err=True)
    if not total_s <= limit and not force:
        raise ConfigError("simulation.duration", f"the study is estimated at {_seconds(total_s)}, above the limit of "
                                                 f"{_seconds(limit)}: expected shorter runs, --force, or a higher "
                                                 "--max-time")  # fmt: skip


@main.command()
@click.argument("config_file", metavar="CONFIG.toml", type=click.Path(path_type=Path))
@_out_option("Folder for result.nc (created if missing; an existing result.nc is replaced only on success).")
@_time_options(note=" Default: the configuration's.")
@_progress_option
@_strict_option
@_limit_options
def simulate(config_file, out, duration, transient, sample_dt, no_progress, strict, force, max_time):
    """Simulate the system of CONFIG.toml and write DIR/result.nc.

    CONFIG.toml is a configuration as written by 'gearrotor config'. The options override its
    [simulation] table. With [[sensor]] tables it also writes the sensor signals,
    DIR/sensors.nc and DIR/sensors.csv (and DIR/wav/NAME.wav with [acquisition] wav = true). The samples are streamed to the file as they are computed, so memory
    does not grow with the duration. Prints the run's estimate first (steps, memory, wall
    time; a run above --max-time is refused without --force) and the summary metrics (lengths
    in µm). A run whose mean speed left the nominal one (e.g. unbalanced torques) ends with an
    error (exit code 1), its result kept with the warning in its attributes.
    """
    from .simulation import simulate as run

    system, options = _load_config(config_file)
    times = {"duration": duration, "transient": transient, "sample_dt": sample_dt}
    overrides = {k: v for k, v in times.items() if v is not None}
    options = replace(options, **overrides)  # validated here, before anything runs
    if options.instrumentation is not None:
        from .analysis.sensing import check_acquisition

        check_acquisition(options.instrumentation, options.sample_dt)
    strict_plausibility(system, strict)
    run_limits(force, max_time)
    _ready_out(out)
    t0 = time.perf_counter()
    path = out / "result.nc"
    # streamed to a temporary file and renamed at the end: flat memory for long records, and
    # an interrupted run never replaces an earlier result.nc
    result = run(system, options, progress=not no_progress, store=path, echo=_echo_estimate())
    wall = time.perf_counter() - t0
    click.echo(_describe(result, path))
    _echo_summaries(result)
    click.echo(f"wrote {path} in {wall:.1f} s wall time")
    if options.instrumentation is not None and options.instrumentation.sensors:
        from .analysis.sensing import write_sensors

        for written in write_sensors(result, options.instrumentation, out):
            click.echo(f"wrote {written}")
    drift = result.ds.attrs.get("speed_drift_warning", "")
    if drift:
        raise SimulationError(f"{path}: {drift} (the result was written, with this warning in its attributes)")


@main.command(short_help="Print a preset as commented TOML.")
@click.argument("preset", metavar="PRESET")
@_kinematics_option
@click.option("--case", type=click.Choice(list(PAPER_CASES)), default=None,
              help="One of the paper study's bow cases (preset paper); default healthy.")  # fmt: skip
@_time_options(_DEFAULT.duration, _DEFAULT.transient, _DEFAULT.sample_dt)
def config(preset, kinematics, case, duration, transient, sample_dt):
    """Print the preset PRESET as commented TOML (e.g. 'gearrotor config paper > my.toml').

    The output is accepted unchanged by 'gearrotor simulate'. The time options set its
    [simulation] table.
    """
    from .config import dumps
    from .model.presets import preset as make_preset

    if preset not in PRESETS:
        make_preset(preset)  # raises the ConfigError naming the known presets
    kwargs = {"kinematics": kinematics}
    if case is not None:
        if preset not in ("paper", "paper-fe"):
            raise ConfigError("--case", "is defined for the presets 'paper' and 'paper-fe' only")
        kwargs["bow"] = PAPER_CASES[case]
    system = make_preset(preset, **kwargs).validate()
    options = SimulationOptions(transient=transient, duration=duration, sample_dt=sample_dt)
    command = f"gearrotor config {preset} --kinematics {kinematics}" + (f" --case {case}" if case else "")
    header = f"preset '{preset}', written by gearrotor {__version__}: {command}"
    click.echo(dumps(system, options, header=header), nl=False)


@main.command()
@click.argument("result_file", metavar="RESULT.nc", type=click.Path(path_type=Path))
def info(result_file):
    """Print the summary metrics of a saved result (lengths in µm)."""
    result, summary = load_result(result_file)
    click.echo(_describe(result, result_file))
    _echo_summaries(result, summary)


@main.command(short_help="Run the benchmark suite (speed, accuracy, sweep throughput, memory, start-up).")
@click.option("--quick", is_flag=True, help="Short spans (seconds instead of minutes), same structure.")
@click.option("--json", "json_file", type=click.Path(path_type=Path), default=None,
              help="Write every figure, with the machine, the versions and the commit, to this JSON file.")
@click.option("--only", type=click.Choice(["single_case", "single_case_fe", "baseline", "sweep", "memory", "startup",
                                           "paper_study", "study_grid", "roofline", "reduced", "periodic_response"]),
              default=None, help="Run one benchmark only (periodic_response: continuation against the sweep).")
def bench(quick, json_file, only):
    """Measure gearrotor against a plain NumPy/SciPy baseline in the same run and print the ratios.

    See docs/performance.md for what each figure means and the targets.
    """
    from .benchmarks.suite import report, run, write_json

    res = run(quick=quick, log=lambda msg: click.echo(msg, err=True), only=only)
    click.echo(report(res))
    if json_file is not None:
        write_json(res, json_file)
        click.echo(f"wrote {json_file}")


# ---------------------------------------------------------------------- studies (gearrotor sweep)
def _load_study(path: Path):
    from .studies.spec import load_study

    return _read(load_study, path)


def _study_table(df, max_rows: int = 40) -> str:
    """A result table for people: lengths in µm (the unit in the column name), at most ``max_rows`` rows."""
    shown = df.copy()
    for col in list(shown.columns):
        if isinstance(col, str) and col.endswith(" [m]"):
            shown[col] = shown[col] * 1e6
            shown = shown.rename(columns={col: col[:-4] + " [µm]"})
    shown = shown.drop(columns=[c for c in ("error",) if c in shown and not shown[c].astype(bool).any()])
    text = shown.head(max_rows).to_string(index=False, float_format=lambda v: f"{v:.5g}")
    return text + (f"\n... ({len(df) - max_rows} more rows)" if len(df) > max_rows else "")


@main.command(short_help="Run a study described in TOML: a grid, a frequency sweep or a bifurcation.")
@click.argument("study_file", metavar="STUDY.toml", type=click.Path(path_type=Path))
@_out_option("Folder of the study: its store (records/, data/, index.csv, resumable) and results (created if missing).")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="Run the cases on the Dask cluster of this scheduler (e.g. tcp://host:8786) instead of local processes.")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Local worker processes (default: all cores; 1 runs the cases in this process).")
@click.option("--scheduler-timeout", "scheduler_timeout", type=TIME, default=None,
              help="With --scheduler: give up connecting, or waiting on a cluster without workers, after this long "
                   "(s; default 30 s, or $GEARROTOR_DASK_TIMEOUT).")  # fmt: skip
@click.option("--allow-failures", "allow_failures", is_flag=True,
              help="Exit with code 0 even if some cases failed (default: exit code 1, failures listed).")
@_progress_option
@_strict_option
@_limit_options
def sweep(study_file, out, scheduler, workers, scheduler_timeout, allow_failures, no_progress, strict, force,
          max_time):  # fmt: skip
    """Run the study of STUDY.toml into DIR.

    STUDY.toml names a base system (a preset or a configuration file), the varied parameters
    (config paths such as mesh[0].backlash with values, ranges or distributions) and the
    metrics; see gearrotor.studies.spec. Everything is checked before anything runs. Each case
    is written to DIR as it finishes: rerunning the same command after an interruption runs
    only the missing cases. A failing case is recorded with its error and the study goes on.
    Writes DIR/index.csv, DIR/<result>.nc and .csv and a figure (a frequency sweep: RMS and
    peak-to-peak of the DTE against speed, both directions).
    """
    from .studies.spec import RESULT_FILES, run_study

    spec = _load_study(study_file)
    if scheduler_timeout is not None:
        if not scheduler_timeout > 0:
            raise ConfigError("--scheduler-timeout", f"expected a positive time, got {scheduler_timeout!r}")
        from .studies.backends import DASK_TIMEOUT_ENV

        os.environ[DASK_TIMEOUT_ENV] = repr(float(scheduler_timeout))
    run_limits(force, max_time)
    _estimate_study(spec, strict, force, workers)
    _ready_out(out)
    t0 = time.perf_counter()
    result = run_study(spec, out, workers=workers, scheduler=scheduler, progress=not no_progress)
    wall = time.perf_counter() - t0
    df = result.to_dataframe()
    failed = int((df["status"] == "failed").sum()) if "status" in df else 0
    click.echo(f"{spec.kind} study {spec.name or study_file.stem!r}: {len(df)} cases, {failed} failed")
    if spec.kind == "frequency-sweep":
        cols = [c for c in df.columns if c.split(" [")[0] in ("direction", "speed_rpm", "mesh_frequency", "dte_rms",
                                                              "dte_p2p", "separated_fraction", "poincare_period")]
        click.echo(_study_table(df[cols], max_rows=200))
        jumps = result.jumps()
        for _, j in jumps.iterrows():
            click.echo(f"jump sweeping {j['direction']}: between {j['from'] * 30 / 3.141592653589793:.6g} and "
                       f"{j['to'] * 30 / 3.141592653589793:.6g} rpm, DTE p2p {j.iloc[3] * 1e6:.4g} -> {j.iloc[4] * 1e6:.4g} µm")
    else:
        click.echo(_study_table(df.drop(columns=[c for c in df.columns if c.startswith("poincare")], errors="ignore")))
    click.echo(f"wrote {out}/ ({RESULT_FILES[spec.kind]}.nc, .csv, index.csv) in {wall:.1f} s wall time")
    if failed and not allow_failures:
        bad = df[df["status"] == "failed"]
        from .results.metrics import METRICS

        keys = [c for c in df.columns if c not in ("status", "error", "wall_s")
                and c.split(" [")[0].split(".")[-1] not in METRICS]  # not the metrics, nor "<mesh>.<metric>"
        for _, row in bad.head(20).iterrows():
            which = row["id"] if "id" in row else ", ".join(f"{k} = {row[k]}" for k in keys)
            click.echo(f"failed: {which}: {row.get('error', '')}", err=True)
        more = f" (and {len(bad) - 20} more)" if len(bad) > 20 else ""
        raise _Failure(f"{failed} of {len(df)} case(s) failed{more}, listed above and in {out}/index.csv; rerun with "
                       "--allow-failures to exit 0 anyway", 1)  # fmt: skip


def _estimate_study(spec, strict: bool, force: bool, workers: int | None) -> None:
    """The plausibility of a study's base system and, for a grid, the estimate of all its cases."""
    from .estimate import check
    from .simulation import Simulation
    from .studies.spec import build, study_cases

    system, options = build(spec.base)
    strict_plausibility(system, strict)
    if spec.kind != "grid":
        return
    n_cases = len(study_cases(spec))
    est = check(Simulation(system, options), store="case.nc", force=True,
                echo=_echo_estimate("base case "))  # fmt: skip
    _total_limit(est.wall_s * n_cases / max(1, workers or os.cpu_count() or 1), n_cases, force)


@main.command("continue", short_help="Continue periodic orbits in a parameter: folds, period doublings, stability.")
@click.argument("study_file", metavar="STUDY.toml", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), required=True,
              help="Output folder (resumed if it holds a branch).")
@_progress_option
def continue_(study_file, out, no_progress):
    """Continue the periodic orbits of STUDY.toml into DIR (gearrotor.studies.periodic_spec).

    STUDY.toml names a base system (a preset or a configuration file), the parameter (a config
    path such as drive.input_speed or mesh[0].backlash), its start and stop, the metrics and
    the [continuation] options. Writes DIR/branch.nc, DIR/branch.csv (parameter, norm, metrics,
    stability, spectral radius) and DIR/branch.png (stable solid, unstable dashed, bifurcations
    marked), and prints the bifurcations. DIR/branch.nc is rewritten after every point: a
    rerun after an interruption resumes from the last one. With both_ends = true in STUDY.toml,
    where the branch turns back short of stop (or stops inside the range), the branch from stop
    towards start goes to DIR/branch_from_end.nc and .csv, drawn in the same figure.
    """
    from .studies.periodic_spec import load_continuation, run_continuation_study

    spec = _read(load_continuation, study_file)
    t0 = time.perf_counter()
    branches = run_continuation_study(spec, out, progress=not no_progress)
    wall = time.perf_counter() - t0
    both = len(branches) > 1
    for i, branch in enumerate(branches):
        # with a second branch, the first's end is a fact, not a gap: the second covers it
        note = branch.ds.attrs["end_reason"] if both and i == 0 else branch.end_note()
        ended = f"; {note}" if note else ""
        which = (f" from {spec.start:.6g}", f" from {spec.stop:.6g}")[i] if both else ""
        click.echo(f"continuation {spec.name or study_file.stem!r} in {spec.parameter}{which}: "
                   f"{branch.ds.sizes['point']} points, {int(branch.stable.sum())} stable{ended}")  # fmt: skip
        for b in branch.bifurcations():
            click.echo(f"{b['label']} at {spec.parameter} = {b['parameter']:.6g}")
    files = ["branch.nc", "branch.csv"] + (["branch_from_end.nc", "branch_from_end.csv"] if both else [])
    click.echo(f"wrote {out}/ ({', '.join(files + ['branch.png'])}) in {wall:.1f} s wall time")


def _register_analyses() -> None:
    from .cli_analysis import COMMANDS
    from .cli_identify import COMMANDS as IDENTIFY_COMMANDS
    from .cli_report import COMMANDS as REPORT

    for command in COMMANDS + IDENTIFY_COMMANDS + REPORT:
        main.add_command(command)


_register_analyses()

def console() -> None:
    """The ``gearrotor`` command (the console-script entry point): :func:`main`, then the
    process ends without the interpreter's last garbage collections.

    Everything still alive is frozen (:func:`gc.freeze`) once the command has finished, so that
    the teardown of the interpreter does not traverse the objects of numba, xarray, matplotlib
    and the results, all exiting anyway: 0.5-0.6 s of the 5.5 s of ``gearrotor paper`` on 2
    cores (docs/performance.md, "End to end"). Files are closed and the pools stopped by then;
    the exit handlers (``atexit``) still run. :func:`main` itself, which the tests call in their
    own process, leaves the collector alone.
    """
    import gc

    try:
        main()
    finally:
        gc.freeze()


if __name__ == "__main__":  # pragma: no cover
    console()
