"""The ``gearrotor`` command line: a thin layer over the Python API.

Commands: ``paper`` (the paper's study, :func:`gearrotor.studies.run_paper_study`),
``simulate`` (one TOML configuration), ``config`` (a preset as commented TOML) and ``info``
(the metrics of a saved result), ``sweep`` (a study described in TOML, on local cores or a Dask
cluster, :func:`gearrotor.studies.run_study`). Errors of the input end with one line ``error: <message>``
on stderr: exit code 2 for bad input (:class:`~gearrotor.ConfigError` and usage errors), 1
when a simulation fails (:class:`~gearrotor.SimulationError`) or a file cannot be written.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import click

from . import __version__
from .errors import ConfigError, SimulationError
from .model.elements import KINEMATICS
from .model.presets import PAPER_CASES, PRESETS
from .simulation import SimulationOptions
from .studies.paper import PAPER_SAMPLE_DT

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

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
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
        except click.Abort:
            click.echo("error: interrupted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


class _Time(click.ParamType):
    """A time: a number in s, or a string with a unit such as ``"5 us"``."""

    name = "SECONDS"

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        try:
            return float(value)
        except ValueError:
            pass
        from .units import to_si

        try:
            return to_si(str(value), "time", f"--{param.name.replace('_', '-')}" if param else "time")
        except ConfigError as exc:
            self.fail(exc.message, param, ctx)


TIME = _Time()


def _time_options(duration=None, transient=None, sample_dt=None, note=""):
    """The options --duration, --transient and --sample-dt; a default ``None`` is left to the command."""

    def deco(f):
        for name, default, what in reversed((
            ("--duration", duration, "Recorded steady-state time"),
            ("--transient", transient, "Time simulated and discarded before recording"),
            ("--sample-dt", sample_dt, "Output interval"),
        )):  # fmt: skip
            f = click.option(name, type=TIME, default=default, show_default=default is not None,
                             help=f"{what} (s, or with a unit, e.g. '5 us').{note}")(f)  # fmt: skip
        return f

    return deco


def _kinematics_option(f):
    return click.option("--kinematics", type=click.Choice(KINEMATICS), default="involute", show_default=True,
                        help=_KINEMATICS_HELP)(f)  # fmt: skip


def _progress_option(f):
    return click.option("--no-progress", "no_progress", is_flag=True, help="Do not show progress bars.")(f)


def _out_option(help_text: str):
    return click.option("--out", "-o", "out", required=True, type=click.Path(file_okay=False, path_type=Path),
                        metavar="DIR", help=help_text)  # fmt: skip


def _ready_out(out: Path) -> Path:
    """Create the output folder (before anything runs), so that an unwritable place fails at once."""
    out.mkdir(parents=True, exist_ok=True)
    return out


def _read(loader, path: Path):
    """``loader(path)``, with the file's name in front of any field it names."""
    try:
        return loader(path)
    except ConfigError as exc:
        if exc.field == str(path):
            raise
        raise ConfigError(f"{path}: {exc.field}", exc.message) from None


def _load_config(path: Path):
    from .config import load

    return _read(load, path)


def _load_result(path: Path):
    from .results import Result

    if not path.is_file():
        raise ConfigError(str(path), "no such result file")
    try:
        result = Result.load(path)
        summary = result.summary()
    except (OSError, ValueError, KeyError) as exc:
        raise ConfigError(str(path), f"not a gearrotor result file ({exc})") from None
    return result, summary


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
def paper(out, kinematics, duration, transient, sample_dt, cases, no_progress):
    """Run the paper's five bow cases and write their results, summary.csv and figures.

    Writes <case>.nc for healthy, pinion-0.01mm, pinion-0.03mm, pinion-0.05mm and
    both-0.01mm, summary.csv (one row per case, SI units in the column names) and the PNG
    figures fig3-fig5 with their spectra, each file as soon as its cases are done.
    """
    import matplotlib

    from .studies.paper import run_paper_study
    from .studies.tables import format_table

    matplotlib.use("Agg")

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


@main.command()
@click.argument("config_file", metavar="CONFIG.toml", type=click.Path(path_type=Path))
@_out_option("Folder for result.nc (created if missing; an existing result.nc is replaced only on success).")
@_time_options(note=" Default: the configuration's.")
@_progress_option
def simulate(config_file, out, duration, transient, sample_dt, no_progress):
    """Simulate the system of CONFIG.toml and write DIR/result.nc.

    CONFIG.toml is a configuration as written by 'gearrotor config'. The options override its
    [simulation] table. The samples are streamed to the file as they are computed, so memory
    does not grow with the duration. Prints the summary metrics (lengths in µm).
    """
    from .simulation import simulate as run
    from .studies.tables import format_summary

    system, options = _load_config(config_file)
    times = {"duration": duration, "transient": transient, "sample_dt": sample_dt}
    overrides = {k: v for k, v in times.items() if v is not None}
    options = replace(options, **overrides)  # validated here, before anything runs
    _ready_out(out)
    t0 = time.perf_counter()
    path = out / "result.nc"
    # streamed to a temporary file and renamed at the end: flat memory for long records, and
    # an interrupted run never replaces an earlier result.nc
    result = run(system, options, progress=not no_progress, store=path)
    wall = time.perf_counter() - t0
    click.echo(_describe(result, path))
    click.echo(format_summary(result.summary()))
    click.echo(f"wrote {path} in {wall:.1f} s wall time")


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
    from .studies.tables import format_summary

    result, summary = _load_result(result_file)
    click.echo(_describe(result, result_file))
    click.echo(format_summary(summary))


@main.command(short_help="Run the benchmark suite (speed, accuracy, sweep throughput, memory, start-up).")
@click.option("--quick", is_flag=True, help="Short spans (seconds instead of minutes), same structure.")
@click.option("--json", "json_file", type=click.Path(path_type=Path), default=None,
              help="Write every figure, with the machine, the versions and the commit, to this JSON file.")
def bench(quick, json_file):
    """Measure gearrotor against a plain NumPy/SciPy baseline in the same run and print the ratios.

    See docs/performance.md for what each figure means and the targets.
    """
    from .benchmarks.suite import report, run, write_json

    res = run(quick=quick, log=lambda msg: click.echo(msg, err=True))
    click.echo(report(res))
    if json_file is not None:
        write_json(res, json_file)
        click.echo(f"wrote {json_file}")


# ---------------------------------------------------------------------- analyses (modes, campbell)
class _Speeds(click.ParamType):
    """Input speeds: ``START:STOP:COUNT`` or a comma list, each in rad/s or with a unit; a unit
    written once at the end applies to every plain number (``"500:6000:56 rpm"``)."""

    name = "SPEEDS"

    def convert(self, value, param, ctx):
        import numpy as np

        from .units import to_si

        if not isinstance(value, str):
            return value
        text = value.strip()
        head, _, tail = text.rpartition(" ")
        unit = ""
        if head and not _is_number(tail) and all(_is_number(p) for p in head.replace(":", ",").split(",")):
            text, unit = head, tail

        def speed(token: str) -> float:
            token = token.strip()
            if _is_number(token):
                if not unit:
                    return float(token)
                token = f"{token} {unit}"
            try:
                return to_si(token, "speed", "--speeds")
            except ConfigError as exc:
                self.fail(exc.message, param, ctx)

        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3 or not parts[2].strip().isdigit() or int(parts[2]) < 2:
                self.fail(f"expected START:STOP:COUNT with an integer COUNT >= 2, got {value!r}", param, ctx)
            return np.linspace(speed(parts[0]), speed(parts[1]), int(parts[2]))
        return np.array([speed(p) for p in text.split(",")])


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _analysis_system(source: str, kinematics: str | None):
    """The system of a preset name or of a TOML configuration file."""
    from .model.presets import preset

    path = Path(source)
    if source in PRESETS and not path.exists():
        return preset(source, **({"kinematics": kinematics} if kinematics else {})).validate()
    if kinematics is not None:
        raise ConfigError("--kinematics", "applies to a preset only; a configuration file sets mesh.kinematics itself")
    if not path.is_file():
        known = ", ".join(sorted(PRESETS))
        raise ConfigError(source, f"no such configuration file, and not a preset (presets: {known})")
    system, _ = _load_config(path)
    return system


def _save_axes_figure(draw, path: Path, size=(8.0, 5.0), dpi: int = 120) -> Path:
    """Draw with ``draw(ax)`` on a new figure (no pyplot) and write it as PNG atomically."""
    from matplotlib.figure import Figure

    from .plot.study import save_png

    fig = Figure(figsize=size, layout="constrained")
    draw(fig.subplots())
    return save_png(fig, path, dpi=dpi)


_SOURCE_HELP = "A configuration file (as written by 'gearrotor config') or a preset name (paper)."
_ANALYSIS_KINEMATICS_HELP = "Mesh kinematics of a preset (default involute); a configuration file sets its own."


@main.command(short_help="Modes of the linearised system: modes.csv, modes.nc, mode_shapes.png.")
@click.argument("source", metavar="CONFIG.toml|PRESET")
@_out_option("Folder for modes.csv, modes.nc and mode_shapes.png (created if missing).")
@click.option("--kinematics", type=click.Choice(KINEMATICS), default=None, help=_ANALYSIS_KINEMATICS_HELP)
@click.option("--figure-modes", "figure_modes", type=click.IntRange(1, 12), default=4, show_default=True,
              help="Number of elastic modes drawn in mode_shapes.png (the lowest ones).")  # fmt: skip
def modes(source, out, kinematics, figure_modes):
    """Natural frequencies, mode shapes and strain-energy shares of the linearised healthy system.

    SOURCE is a configuration file or a preset name. Writes modes.csv (one row per mode:
    mode, frequency_hz, mesh_energy_fraction, shaft_energy_fraction, bearing_energy_fraction,
    ...), modes.nc (shapes included) and mode_shapes.png, and prints the table.
    """
    from .analysis import modal_analysis

    system = _analysis_system(source, kinematics)
    _ready_out(out)
    res = modal_analysis(system)
    res.to_csv(out / "modes.csv")
    res.save(out / "modes.nc")
    elastic = [int(m) for m in res.ds["mode"].values[res.ds["rigid_body"].values == 0][:figure_modes]]
    from .plot.study import save_png

    save_png(res.plot(mode=elastic), out / "mode_shapes.png", dpi=110)
    df = res.to_dataframe()
    click.echo(f"modes of {system.name or source} ({res.ds.attrs['kinematics']} kinematics, linearised, healthy)")
    click.echo(f"{'mode':>4}  {'f [Hz]':>10}  {'mesh':>7}  {'shafts':>7}  {'bearings':>8}  {'torsional KE':>12}")
    for row in df.itertuples():
        if row.rigid_body:
            click.echo(f"{row.mode:>4}  {row.frequency_hz:>10.2f}  rigid-body mode")
            continue
        click.echo(f"{row.mode:>4}  {row.frequency_hz:>10.2f}  {row.mesh_energy_fraction:>7.1%}  "
                   f"{row.shaft_energy_fraction:>7.1%}  {row.bearing_energy_fraction:>8.1%}  "
                   f"{row.torsional_kinetic_fraction:>12.1%}")  # fmt: skip
    click.echo(f"wrote {out}/modes.csv, modes.nc, mode_shapes.png")


@main.command(short_help="Campbell diagram: frequencies against speed, orders, crossings.")
@click.argument("source", metavar="CONFIG.toml|PRESET")
@_out_option("Folder for campbell.csv, crossings.csv, campbell.nc and campbell.png (created if missing).")
@click.option("--kinematics", type=click.Choice(KINEMATICS), default=None, help=_ANALYSIS_KINEMATICS_HELP)
@click.option("--speeds", type=_Speeds(), default=None,
              help="Input speeds: START:STOP:COUNT or a comma list, in rad/s or with a unit ('500 rpm:6000 rpm:56', "
                   "or '500:6000:56 rpm'). Default: 100 speeds from 2 % to 300 % of the system's input "
                   "speed.")  # fmt: skip
@click.option("--harmonics", type=click.IntRange(0, 20), default=3, show_default=True,
              help="Mesh-frequency harmonics drawn and intersected.")  # fmt: skip
@click.option("--f-max", "f_max", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Top of the figure's frequency axis (Hz); default 1.1 x the highest excitation "
                   "frequency.")  # fmt: skip
def campbell(source, out, kinematics, speeds, harmonics, f_max):
    """Natural frequencies against the input speed, the mesh and shaft orders, and their crossings.

    SOURCE is a configuration file or a preset name. Gyroscopic terms of beam shafts are
    included and modes are tracked across speeds by MAC. Writes campbell.csv (speed_rad_s,
    speed_rpm, mode, frequency_hz, damping_ratio, whirl, damped_frequency_hz, log_decrement),
    crossings.csv (excitation, order, mode, speed, frequency),
    campbell.nc and campbell.png, and prints the crossings below the figure's top frequency.
    """
    import numpy as np

    from .analysis import campbell_diagram
    from .analysis.campbell import RPM

    system = _analysis_system(source, kinematics)
    if speeds is None:
        speeds = np.linspace(0.02, 3.0, 100) * system.drive.input_speed
    try:
        res = campbell_diagram(system, speeds, mesh_harmonics=harmonics)  # checks the speeds before writing
    except ConfigError as exc:
        if exc.field != "speeds":
            raise
        raise ConfigError("--speeds", exc.message) from None
    _ready_out(out)
    res.to_csv(out / "campbell.csv")
    res.crossings_to_csv(out / "crossings.csv")
    res.save(out / "campbell.nc")
    _save_axes_figure(lambda ax: res.plot(ax=ax, f_max=f_max), out / "campbell.png")
    top = f_max or 1.1 * float(np.max(res.ds["excitation_order"].values) * res.speeds[-1] / (2 * np.pi))
    cross = res.crossings
    cross = cross[cross.frequency_hz <= top]
    click.echo(f"Campbell diagram of {system.name or source}: {len(res.speeds)} speeds, "
               f"{res.speeds[0] * RPM:.5g}..{res.speeds[-1] * RPM:.5g} rpm; crossings up to {top:.5g} Hz:")  # fmt: skip
    click.echo(f"{'excitation':<24} {'mode':>4}  {'speed [rpm]':>11}  {'f [Hz]':>9}")
    for row in cross.itertuples():
        click.echo(f"{row.excitation:<24} {row.mode:>4}  {row.speed_rpm:>11.1f}  {row.frequency_hz:>9.1f}")
    click.echo(f"wrote {out}/campbell.csv, crossings.csv, campbell.nc, campbell.png")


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
@_progress_option
def sweep(study_file, out, scheduler, workers, no_progress):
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



# ---------------------------------------------------------------------- mesh stiffness
@main.command(short_help="Mesh stiffness over one mesh cycle: stiffness_<mesh>.csv and .png.")
@click.argument("source", metavar="CONFIG.toml|PRESET")
@_out_option("Folder for stiffness_<mesh>.csv and stiffness_<mesh>.png (created if missing).")
@click.option("--model", "model_name", type=click.Choice(["iso6336", "potential-energy"]), default=None,
              help="Use this stiffness model, with its defaults, for every mesh instead of the configured one.")
@click.option("--points", type=click.IntRange(16, 100000), default=512, show_default=True,
              help="Samples over the mesh cycle.")  # fmt: skip
def stiffness(source, out, model_name, points):
    """The mesh stiffness k(s) of every mesh of SOURCE over one mesh cycle.

    SOURCE is a configuration file or a preset name. For each mesh, writes
    stiffness_<mesh>.csv with the columns s (mesh position, -), k_single_pair and
    k_second_pair (N/m, the pair that entered at s = 0 and the leading pair, for the models
    that resolve the pairs) and k_mesh (N/m), and the figure stiffness_<mesh>.png; prints
    the range and the mean.
    """
    import re

    from .mesh.stiffness import ISO6336, PotentialEnergy
    from .plot.stiffness import stiffness_curve

    system = _analysis_system(source, None)
    if model_name is not None:
        model = ISO6336() if model_name == "iso6336" else PotentialEnergy()
        meshes = tuple(replace(m, k_single=None, k_double=None, stiffness=model, contact_ratio=None)
                       for m in system.meshes)  # fmt: skip
        system = replace(system, meshes=meshes).validate()
    _ready_out(out)
    for k, mesh in enumerate(system.meshes):
        name = mesh.name or f"mesh{k + 1}"
        stem = "stiffness_" + re.sub(r"[^A-Za-z0-9_.-]", "_", name)
        curve = system.mesh_stiffness(mesh, points)
        csv_path = out / f"{stem}.csv"
        tmp = csv_path.with_name(csv_path.name + ".tmp")
        curve.to_dataframe().to_csv(tmp, index=False, float_format="%.10g")
        tmp.replace(csv_path)
        _save_axes_figure(lambda ax: stiffness_curve(curve, ax=ax), out / f"{stem}.png", size=(7.0, 3.8))
        eps = f", contact ratio {curve.contact_ratio:.4f}" if curve.contact_ratio is not None else ""
        click.echo(f"{name}: {curve.model.name}{eps}; k = {curve.min():.4g} .. {curve.max():.4g} N/m, "
                   f"mean {curve.mean():.4g} N/m")  # fmt: skip
        click.echo(f"wrote {csv_path}, {out / (stem + '.png')}")


if __name__ == "__main__":  # pragma: no cover
    main()
