"""Command line of orelift: ``run`` (one case), ``animate`` and ``export`` (a run's swarm as a
GIF, or as VTK files for ParaView), ``paper`` (the paper's studies), ``sweep``
(parameter maps into a Zarr store), ``riser`` (the whole riser, 1-D transient), ``atlas`` (a sweep
that classifies every motion, and its regime
map), ``bifurcation`` (Poincaré sections against one group), ``drop`` (a sphere bouncing on a wall in a
liquid), ``validate`` (verification and validation checks) and ``config show`` (the full
configuration); ``orelift --version``.

Bad input ends with one clear message on stderr and exit status 2 (``--debug`` shows the
traceback); a numerical failure is a status in the output, with exit status 1.
"""

from __future__ import annotations

import contextlib
import gc
import json
import math
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from orelift.config import ConfigError, load_case, parse_sets, to_toml

app = typer.Typer(add_completion=False, no_args_is_help=True, help=__doc__, pretty_exceptions_enable=False)
config_app = typer.Typer(no_args_is_help=True, help="Inspect configurations.")
app.add_typer(config_app, name="config")
err = Console(stderr=True, soft_wrap=True)

ConfigArg = Annotated[Path | None, typer.Argument(help="case TOML (default: the paper's reference case)")]
SetOpt = Annotated[
    list[str] | None, typer.Option("--set", help="override a key: --set riser.motion.frequency=1.5")
]
DebugOpt = Annotated[bool, typer.Option("--debug", help="show tracebacks")]


def _version(value: bool) -> None:
    if value:
        from orelift import __version__

        sys.stdout.write(f"orelift {__version__}\n")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="print the version and exit")
    ] = False,
) -> None:
    """Options before the command."""


def _fail(message: str, debug: bool, code: int = 2):
    if debug:
        raise
    err.print("[bold red]error:[/]", end=" ")
    err.print(message, markup=False, highlight=False)
    raise typer.Exit(code)


def _refuse_earlier_results(marker: Path, force: bool, debug: bool) -> None:
    """Stop (exit 2) when --out (``marker``'s folder) is not a folder, or when ``marker``, a file an
    earlier run wrote into it, exists and --force is not given."""
    for folder in (marker.parent, *marker.parent.parents):
        if folder.exists() and not folder.is_dir():
            _fail(
                f"--out {marker.parent}: {folder} is an existing file, not a folder; choose a folder", debug
            )
    if marker.exists() and not force:
        _fail(
            f"--out {marker.parent}: results of an earlier run are there; choose another folder or pass --force",
            debug,
        )


def _case(config, sets, debug):
    try:
        return load_case(config, parse_sets(sets or []))
    except ConfigError as exc:
        _fail(str(exc), debug)


METRIC_LABELS = {
    "xr_am_over_D": "x_r,Am / D          relative displacement amplitude (30)",
    "phase": "phi                 phase lag of v_px behind the riser (31) [period]",
    "vpxre_am_over_U": "v_pxre,Am / U       relative lateral velocity amplitude (32)",
    "vpz_ave_over_U": "v_pz,ave / U        mean lifting velocity (33)",
    "vpz_am_over_U": "v_pz,Am / U         vertical velocity fluctuation (34)",
    "collisions_per_period": "collisions / period",
    "collision_phases": "collision phases    [fraction of the riser period]",
}


def _reduced_frequency(case) -> str:
    """f*D/U, or 'still fluid' where U = 0 leaves it undefined."""
    return f"f*D/U = {case.f_star:.4g}" if case.riser.axial_velocity > 0 else "still fluid (U = 0)"


def _print_table(result, out_dir: Path | None) -> None:
    console = Console()
    c = result.case
    console.print(
        f"case: {_reduced_frequency(c)}, A/D = {c.a_star:.4g}, beta = {c.beta:.4g}, "
        f"lambda = {c.lam:.4g}, {c.duration / c.period:g} periods; status [bold]{result.status}[/] "
        f"({result.explanation})"
    )
    table = Table(title=f"metrics over the last {c.run.averaging_periods} periods")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, label in METRIC_LABELS.items():
        v = (result.metrics or {}).get(key)
        if isinstance(v, list):
            text = ", ".join(f"{x:.4f}" for x in v) or "-"
        elif v is None:
            text = "-"
        elif math.isnan(v):
            text = "undefined (U = 0)"
        else:
            text = f"{v:.5g}"
        table.add_row(label, text)
    console.print(table)
    if result.settling_velocity is not None:
        console.print(
            f"settling velocity in still fluid: {result.settling_velocity:.5g} m/s (the fall per second "
            f"over the last {c.run.averaging_periods} periods)"
        )
    if result.regime:
        g = result.regime
        shape = {"none": "no wall contact", "one": "one wall", "both": "both walls"}[g.walls]
        console.print(
            f"regime: {g.regime} (period {g.period or '-'}, {g.impacts_per_period:g} impacts per period, "
            f"{shape}{', mirror images' if g.symmetric else ''})"
        )
    if result.wear and result.wear["impacts_per_metre_per_second"] > 0:
        _print_wear(console, result.wear, result.case.wear.solids_flow)
    if c.forces.rotation and len(result.events):
        spin = result.events["rebound_spin"].to_numpy()
        console.print(
            f"spin after the wall contacts: {spin.mean():.3g} rad/s on average, up to {spin.max():.3g} rad/s"
        )
    tm = result.timing
    console.print(
        f"{tm['steps']} steps ({tm['contact_steps']} near contact), {len(result.events)} contacts, "
        f"integration {tm['integrate_s']:.3f} s"
    )
    for w in result.warnings:
        err.print(f"warning: {w}", markup=False)
    if result.failure:
        f = result.failure
        err.print(
            f"stopped at t = {f['time_s']:.6g} s: position {f['position_m']} m, velocity "
            f"{f['velocity_m_s']} m/s, wall overlap {f['wall_overlap_m']:.3g} m",
            markup=False,
        )
    if out_dir is not None:
        console.print(f"results in {out_dir}/: result.nc, summary.json, time_histories.png")


@app.command()
def run(
    config: ConfigArg = None,
    set_: SetOpt = None,
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("orelift-out"),
    json_out: Annotated[bool, typer.Option("--json", help="print the summary as one JSON object")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite results already in --out")] = False,
    realisations: Annotated[
        int | None,
        typer.Option(
            "--realisations",
            help="with forces.turbulent_dispersion: run this many seeds (from forces.dispersion_seed) "
            "and report the ensemble's mean and spread",
        ),
    ] = None,
    checkpoint_every: Annotated[
        str | None,
        typer.Option(
            "--checkpoint-every",
            help="a swarm run: write its state to --out every this many seconds of wall time (600, "
            "600s) or periods of simulated time (5p), its samples so far into swarm.zarr",
        ),
    ] = None,
    resume: Annotated[
        Path | None,
        typer.Option("--resume", help="continue the swarm run whose checkpoint is in this folder"),
    ] = None,
    debug: DebugOpt = False,
):
    """Run one case: metrics table, result.nc, summary.json and a time-history figure in --out; a
    swarm (swarm.count or swarm.concentration above one particle): swarm.zarr, summary.json and
    its figures, with a progress bar and, with --checkpoint-every, checkpoints that --resume goes
    on from; with --realisations, ensemble.csv (one row per seed) and summary.json."""
    from orelift.plotting import time_histories
    from orelift.result import write_atomic
    from orelift.simulate import simulate

    if resume is not None:  # the checkpoint has the case; one given must be it
        given = _case(config, set_, debug) if config is not None or set_ else None
        return _run_swarm(given, resume, json_out, force, debug, checkpoint_every, resuming=True)
    case = _case(config, set_, debug)
    if checkpoint_every is not None and not case.is_swarm:
        _fail(
            "--checkpoint-every: checkpoints are for swarm runs (swarm.count or swarm.concentration)", debug
        )
    if realisations is not None:
        return _run_ensemble(case, realisations, out, json_out, force, debug)
    if case.is_swarm:
        return _run_swarm(case, out, json_out, force, debug, checkpoint_every)
    target = out / "result.nc"
    _refuse_earlier_results(target, force, debug)
    result = simulate(case)
    summary = result.summary()
    result.to_netcdf(target)
    write_atomic(out / "summary.json", lambda tmp: Path(tmp).write_text(json.dumps(summary, indent=2)))
    fig, _ = time_histories(result)
    write_atomic(out / "time_histories.png", lambda tmp: fig.savefig(tmp, dpi=100, format="png"))
    if json_out:
        keys = (
            "status",
            "metrics",
            "settling_velocity",
            "regime",
            "wear",
            "config",
            "timing",
            "explanation",
            "failure",
        )
        sys.stdout.write(json.dumps({k: summary[k] for k in keys}) + "\n")
    else:
        _print_table(result, out)
    if not result.ok and result.status != "not_settled":
        raise typer.Exit(1)


def _run_ensemble(case, n: int, out: Path, json_out: bool, force: bool, debug: bool) -> None:
    from orelift.ensemble import ENSEMBLE_METRICS, run_ensemble
    from orelift.result import write_atomic

    _refuse_earlier_results(out / "ensemble.csv", force, debug)
    try:
        ensemble = run_ensemble(case, n)
    except ConfigError as exc:
        _fail(str(exc), debug)
    summary = ensemble.summary()
    write_atomic(out / "ensemble.csv", lambda tmp: ensemble.table.to_csv(tmp, index=False))
    write_atomic(out / "summary.json", lambda tmp: Path(tmp).write_text(json.dumps(summary, indent=2)))
    if json_out:
        sys.stdout.write(json.dumps({k: v for k, v in summary.items() if k != "config"}) + "\n")
    else:
        console = Console()
        console.print(
            f"case: {_reduced_frequency(case)}, A/D = {case.a_star:.4g}, turbulent dispersion "
            f"'{case.forces.turbulent_dispersion}': {n} realisations, statuses {summary['statuses']}"
        )
        table = Table(title=f"ensemble over the last {case.run.averaging_periods} periods")
        for col, justify in (
            ("metric", "left"),
            ("mean", "right"),
            ("std", "right"),
            ("min", "right"),
            ("max", "right"),
        ):
            table.add_column(col, justify=justify)  # type: ignore[arg-type]
        for key in ENSEMBLE_METRICS:
            s = summary["statistics"][key]
            table.add_row(
                METRIC_LABELS[key],
                *("-" if s[c] is None else f"{s[c]:.5g}" for c in ("mean", "std", "min", "max")),
            )
        console.print(table)
        console.print(
            f"realisations with wall contact: {summary['with_contact']:.0%}; results in {out}/: ensemble.csv, summary.json"
        )
    if summary["statuses"].get("ok", 0) < n:
        raise typer.Exit(1)


def _run_swarm(
    case, out: Path, json_out: bool, force: bool, debug: bool, every: str | None, resuming: bool = False
) -> None:
    from orelift.result import write_atomic
    from orelift.swarm import checkpoint, figures, stream
    from orelift.swarm.simulate import SwarmRun

    try:
        period = checkpoint.parse_every(every) if every is not None else None
        if resuming:  # checkpointed as often as before unless told otherwise
            run, case, before = checkpoint.resume_run(out, case)
            period = period or before
        else:
            if (out / checkpoint.CHECKPOINT).exists() and not force:
                _fail(
                    f"--out {out}: an interrupted run is there: --resume {out} goes on with it, --force starts again",
                    debug,
                )
            _refuse_earlier_results(out / "swarm.zarr", force, debug)
            run = SwarmRun.start(case, window=stream.WINDOW)
    except ConfigError as exc:
        _fail(str(exc), debug)
    with _swarm_progress(run, json_out) as progress:
        checkpoint.run_checkpointed(out, run, case, period, progress)
    result = run.finish()  # the finished store in place of the streamed one
    summary = result.summary()
    checkpoint.forget_checkpoint(out)
    write_atomic(out / "summary.json", lambda tmp: Path(tmp).write_text(json.dumps(summary, indent=2)))
    pictures = [
        ("swarm_snapshot.png", figures.snapshot(result.dataset, case.riser.diameter / 2, case.swarm.length)),
        ("swarm_impacts.png", figures.impact_statistics(result.wall_contacts, result.pair_contacts)),
    ]
    if result.profile is not None:
        pictures.append(("swarm_concentration.png", figures.concentration_profile(result.profile)))
    for name, fig in pictures:
        write_atomic(out / name, lambda tmp, fig=fig: fig.savefig(tmp, dpi=100, format="png"))
    if json_out:
        sys.stdout.write(
            json.dumps(
                {k: summary[k] for k in ("status", "particles", "metrics", "config", "timing", "explanation")}
            )
            + "\n"
        )
    else:
        _print_swarm(result, out)
    if not result.ok:
        raise typer.Exit(1)


@contextlib.contextmanager
def _swarm_progress(run, json_out: bool):
    """A progress bar on stderr (simulated time, periods, contacts, time left) for a swarm run,
    yielding its update; none with --json or when stderr is not a terminal."""
    if json_out or not err.is_terminal:
        yield None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (TextColumn("swarm"), BarColumn(), TextColumn("{task.fields[done]}"), TimeRemainingColumn())
    with Progress(*columns, console=err, transient=True) as bar:
        task = bar.add_task("swarm", total=run.case.duration, completed=run.t, done="")

        def update(r) -> None:
            done = f"t = {r.t:.4g} s, {r.t / r.case.period:.1f} periods, {r.contacts} contacts"
            bar.update(task, completed=r.t, done=done)

        yield update


SWARM_LABELS = {
    "solids_fraction": "solids fraction of the section [-]",
    "transport_velocity_over_U": "mean solids velocity / U (transport velocity)",
    "solids_flux": "solids flux [kg/(m2 s)]",
    "wall_collisions_per_particle_per_period": "wall collisions per particle per period",
    "pair_collisions_per_particle_per_period": "pair collisions per particle per period",
}


def _print_wear(console, w: dict, solids_flow: float) -> None:
    console.print(
        f"wall load at {solids_flow:.4g} t/h of solids: {w['impacts_per_metre_per_second']:.4g} impacts "
        f"per metre per second at {w['mean_impact_speed']:.3g} m/s, {w['mean_impact_angle']:.3g} deg to the wall; "
        f"thinning up to {w['max_thinning_mm_per_year']:.3g} mm/year, "
        f"{w['mean_thinning_mm_per_year']:.3g} mm/year around the circumference "
        f"(model {w['model']}; {w['validity']})",
        markup=False,
    )


SECTION_LABELS = {
    "mixture_flux": "mixture flux j_m [m/s]",
    "in_situ_concentration": "in-situ concentration [-]",
    "delivered_concentration": "delivered concentration [-]",
    "solids_velocity": "solids velocity [m/s]",
    "fluid_velocity": "fluid velocity [m/s]",
    "slip_velocity": "slip velocity [m/s]",
    "distribution_parameter": "distribution parameter C0 [-]",
    "pressure_gradient": "-dp/dz [Pa/m]",
    "pump_head_m_water": "pump head above the water column [m]",
    "hydraulic_power_W": "hydraulic power [W]",
    "specific_energy_kWh_per_t": "specific energy [kWh/t]",
}


def _print_section(console: Console, s: dict) -> None:
    """The two-way coupled section's report (``orelift.swarm.section.section_report``)."""
    table = Table(title=f"two-way coupled section ({s['control']}), riser of {s['riser_length']:g} m")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key, label in SECTION_LABELS.items():
        table.add_row(escape(label), f"{s[key]:.5g}")  # the units' brackets are not markup
    for key, v in s["pressure_gradient_parts"].items():
        table.add_row(escape(f"  of which {key.replace('_', ' ')} [Pa/m]"), f"{v:.5g}")
    console.print(table)


def _print_swarm(result, out_dir: Path) -> None:
    console = Console()
    c, m = result.case, result.metrics or {}
    console.print(
        f"swarm: {result.dataset.sizes['particle']} particles in a {c.swarm.length:g} m section, "
        f"{_reduced_frequency(c)}, A/D = {c.a_star:.4g}; status [bold]{result.status}[/] ({result.explanation})"
    )
    table = Table(title=f"ensemble over the last {c.run.averaging_periods} periods")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, label in SWARM_LABELS.items():
        v = m.get(key)
        table.add_row(label, "-" if v is None else f"{v:.5g}")
    for key, label in (
        ("wall_impact_speed", "wall impact speed [m/s]"),
        ("pair_impact_speed", "pair impact speed [m/s]"),
    ):
        v = m.get(key)
        table.add_row(
            escape(label + " mean (p5-p95)"),
            "-" if not v else f"{v['mean']:.4g} ({v['p5']:.3g}-{v['p95']:.3g})",
        )
    for key, v in (m.get("per_particle") or {}).items():
        table.add_row(
            METRIC_LABELS[key].split("  ")[0] + " mean (p5-p95)",
            f"{v['mean']:.4g} ({v['p5']:.3g}-{v['p95']:.3g})",
        )
    console.print(table)
    if "section" in m:
        _print_section(console, m["section"])
    if result.wear and result.wear["impacts_per_metre_per_second"] > 0:
        _print_wear(console, result.wear, result.wear["solids_flow_t_per_h"])
    tm = result.timing
    console.print(
        f"{tm['particle_steps']} particle-steps, {tm['wall_contacts']} wall and {tm['pair_contacts']} pair "
        f"contacts, {tm['macro_steps']} macro steps, integration {tm['integrate_s']:.3f} s"
    )
    for w in result.warnings:
        err.print(f"warning: {w}", markup=False)
    console.print(f"results in {out_dir}/: swarm.zarr, summary.json, swarm_*.png")


@app.command("closure-table")
def closure_table(
    sweep: Annotated[Path, typer.Argument(help="a finished sweep store of flux-mode swarm sections")],
    out: Annotated[Path, typer.Option("--out", help="the table to write (NetCDF)")] = Path("closure.nc"),
    force: Annotated[bool, typer.Option("--force", help="overwrite the table")] = False,
    debug: DebugOpt = False,
):
    """The 1-D riser's closure (b) from the two-way coupled section: a sweep over
    swarm.concentration and flow.flux (and riser.motion.amplitude) made into the slip and -dp/dz
    table that `orelift riser --set closure.kind=table --set closure.table=...` reads."""
    import xarray as xr

    from orelift.result import write_atomic
    from orelift.riser.section_table import section_table

    if out.exists() and not force:
        _fail(f"--out {out}: exists; choose another name or pass --force", debug)
    try:
        ds = xr.open_zarr(sweep, consolidated=False)
    except Exception as exc:
        _fail(f"{sweep}: not a readable sweep store ({exc})", debug)
    try:
        table = section_table(ds.load(), str(sweep))
    except ConfigError as exc:
        _fail(str(exc), debug)
    write_atomic(out, lambda tmp: table.to_netcdf(tmp, engine="h5netcdf"))
    c, j = table["concentration"].values, table["mixture_flux"].values
    Console().print(
        f"closure table {out}: c = {', '.join(f'{v:.4g}' for v in c)}; j_m = {', '.join(f'{v:g}' for v in j)} m/s"
        + (
            f"; vibration amplitudes {table['vibration_amplitude'].values.tolist()} m"
            if "vibration_amplitude" in table.dims
            else ""
        )
    )


@app.command()
def riser(
    spec: Annotated[
        Path | None, typer.Argument(help="riser spec TOML (default: a 2 km riser of the paper's pipe)")
    ] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="override a key: --set pump.flux=2.5")
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("orelift-riser"),
    json_out: Annotated[bool, typer.Option("--json", help="print the summary as one JSON object")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite results already in --out")] = False,
    debug: DebugOpt = False,
):
    """The whole riser, 1-D and transient (drift flux, Richardson-Zaki or tabulated slip): riser.nc
    (c(z, t), v_s(z, t), delivered flow, pump pressure, packing events), summary.json and figures
    in --out; exit status 1 if the state left the closure's table."""
    from orelift.result import write_atomic
    from orelift.riser import figures
    from orelift.riser.simulate import simulate_riser
    from orelift.riser.spec import load_spec

    try:
        spec_obj = load_spec(spec, parse_sets(set_ or []))
    except ConfigError as exc:
        _fail(str(exc), debug)
    _refuse_earlier_results(out / "riser.nc", force, debug)
    try:
        result = simulate_riser(spec_obj)
    except ConfigError as exc:
        _fail(str(exc), debug)
    summary = result.summary()
    result.to_netcdf(out / "riser.nc")
    write_atomic(out / "summary.json", lambda tmp: Path(tmp).write_text(json.dumps(summary, indent=2)))
    for name, fig in (
        ("riser_concentration.png", figures.concentration_map(result.dataset)),
        ("riser_delivery.png", figures.delivery(result.dataset)),
    ):
        write_atomic(out / name, lambda tmp, fig=fig: fig.savefig(tmp, dpi=100, format="png"))
    if json_out:
        keys = ("status", "explanation", "mass_balance", "plug", "stop", "delivered_flow_t_per_h", "timing")
        sys.stdout.write(json.dumps({k: summary[k] for k in keys}) + "\n")
    else:
        mb, flow = summary["mass_balance"], summary["delivered_flow_t_per_h"]
        console = Console()
        console.print(f"riser: status [bold]{result.status}[/] ({result.explanation})")
        console.print(
            f"delivered {mb['delivered_kg']:.6g} kg of {mb['fed_kg']:.6g} kg fed (now {flow['final']:.4g} t/h, "
            f"{flow['min']:.4g} to {flow['max']:.4g}); solids mass balance {mb['relative_error']:.2e} relative; "
            f"{result.timing['steps']} steps in {result.timing['integrate_s']:.2f} s"
        )
        for w in result.warnings:
            err.print(f"warning: {w}", markup=False)
        console.print(
            f"results in {out}/: riser.nc, summary.json, riser_concentration.png, riser_delivery.png"
        )
    if not result.ok:
        raise typer.Exit(1)


@app.command()
def animate(
    result: Annotated[Path, typer.Argument(help="a swarm.zarr written by orelift run")],
    out: Annotated[
        Path | None, typer.Option("--out", help="GIF or .mp4 file (default: beside the store)")
    ] = None,
    fps: Annotated[int, typer.Option("--fps", min=1, help="frames per second")] = 20,
    seconds: Annotated[float, typer.Option("--seconds", min=0.1, help="length of the animation [s]")] = 10.0,
    force: Annotated[bool, typer.Option("--force", help="overwrite the file")] = False,
    debug: DebugOpt = False,
):
    """Animate a swarm in the riser frame (side view and cross-section, particles to scale)."""
    from rich.progress import Progress

    from orelift.result import write_atomic
    from orelift.stores import StoreError, open_swarm_result, resolve, unreadable
    from orelift.swarm import figures

    result = resolve(result)
    try:
        ds, summary = open_swarm_result(result)
    except StoreError as exc:
        _fail(str(exc), debug)
    target = out or result.with_suffix(".gif")
    if target.suffix not in (".gif", ".mp4"):
        _fail(f"--out {target}: the animation is a .gif or an .mp4 file", debug)
    if target.exists() and not force:
        _fail(f"--out {target}: exists; pass --force to overwrite", debug)
    cfg = summary["config"]
    try:
        ds = ds.isel(time=figures.frames_for(ds, seconds, fps)).load()
    except Exception as exc:  # what a corrupt chunk raises depends on the codec
        _fail(str(unreadable(result, exc)), debug)
    with Progress(console=err, transient=True) as bar:
        task = bar.add_task("frames", total=ds.sizes["time"])

        def write(tmp):  # the writers pick the format from the file name's suffix
            staged = Path(tmp).with_suffix(target.suffix)
            try:
                figures.animate(
                    ds,
                    cfg["riser"]["diameter"] / 2,
                    cfg["swarm"]["length"],
                    staged,
                    fps,
                    lambda i, n: bar.update(task, completed=i),
                )
                staged.replace(tmp)
            finally:
                staged.unlink(missing_ok=True)

        write_atomic(target, write)
    Console().print(f"animation in {target}")


@app.command()
def export(
    result: Annotated[
        Path, typer.Argument(help="a swarm.zarr or result.nc written by orelift run (or its --out folder)")
    ],
    vtk: Annotated[bool, typer.Option("--vtk", help="VTK files for ParaView (same as --format vtk)")] = False,
    fmt: Annotated[str | None, typer.Option("--format", help="the format: vtk")] = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="folder to write (default: beside the result, <name>_vtk)")
    ] = None,
    every: Annotated[int, typer.Option("--every", help="write every N-th sample")] = 1,
    force: Annotated[bool, typer.Option("--force", help="overwrite the folder")] = False,
    debug: DebugOpt = False,
):
    """Export a run for ParaView: the particles as a time series of point clouds (diameter,
    velocity, spin, contact counts; particles.pvd indexing one .vtu a step) and the pipe as a
    surface (pipe.vtu), in the riser frame."""
    from orelift.export import INDEX, export_vtk
    from orelift.stores import StoreError, open_result, resolve

    chosen = "vtk" if vtk else fmt
    if chosen is None:
        _fail("give the format: --vtk (or --format vtk)", debug)
    if chosen != "vtk" or (vtk and fmt not in (None, "vtk")):
        _fail(f"--format {fmt}: the export formats are: vtk", debug)
    if every < 1:
        _fail(f"--every {every}: must be at least 1", debug)
    store = resolve(result)
    try:
        open_result(store)[1].close()  # the result is checked before --out
        target = out or store.with_name(store.stem + "_vtk")
        if target.exists() and not target.is_dir():
            _fail(f"--out {target}: an existing file, not a folder; choose a folder", debug)
        if target.exists() and not force:
            _fail(f"--out {target}: exists; pass --force to overwrite", debug)
        n = export_vtk(store, target, every)
    except StoreError as exc:
        _fail(str(exc), debug)
    pipe = " and pipe.vtu" if (target / "pipe.vtu").exists() else ""
    Console().print(f"{n} steps in {target}/: open {INDEX}{pipe} in ParaView")


@app.command()
def paper(
    study: Annotated[str, typer.Option("--study", help="S1, S2, S3 or all")] = "all",
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("orelift-paper"),
    json_out: Annotated[bool, typer.Option("--json", help="print the summary as one JSON object")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite results already in --out")] = False,
    debug: DebugOpt = False,
):
    """Reproduce the paper's studies: metrics table, figures 6-21, statement checks, HTML report."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    from orelift.paper.reproduce import reproduce
    from orelift.studies import STUDIES

    which = STUDIES if study.lower() == "all" else tuple(s.strip().upper() for s in study.split(","))
    bad = [s for s in which if s not in STUDIES]
    if bad:
        _fail(f"--study {study}: unknown study {bad[0]!r}; choose from S1, S2, S3 or all", debug)
    _refuse_earlier_results(out / "report.html", force, debug)
    with Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=err,
        disable=json_out,
    ) as bar:

        def progress(total):
            task = bar.add_task("cases", total=total)
            return lambda n: bar.advance(task, n)

        summary = reproduce(out, which, progress=progress)
    if json_out:
        sys.stdout.write(json.dumps({k: summary[k] for k in ("studies", "statements", "cases")}) + "\n")
        return
    console = Console()
    table = Table(title="published statements (docs/paper.md)")
    for col in ("#", "check", "evidence"):
        table.add_column(col)
    for s in summary["statements"]:
        verdict = "-" if s["passed"] is None else ("[green]PASS[/]" if s["passed"] else "[red]FAIL[/]")
        table.add_row(str(s["id"]), verdict, s["evidence"])
    console.print(table)
    walls = ", ".join(f"{k} {v:.1f} s" for k, v in summary["studies"].items())
    console.print(f"{summary['cases']} cases ({walls}); report, figures and tables in {out}/")


SchedulerOpt = Annotated[
    str | None, typer.Option("--scheduler", help="'local' (dask LocalCluster) or a dask scheduler address")
]
WorkersOpt = Annotated[int | None, typer.Option("--workers", help="processes (default: all cores)")]
ResumeOpt = Annotated[bool, typer.Option("--resume", help="complete an interrupted sweep in --out")]


def _run_sweep(spec: Path, out: Path, workers, scheduler, resume, debug, **spec_changes):
    """Load the spec (with ``spec_changes``), run it into ``out`` with a progress bar; the store."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from orelift import sweep as sw

    if workers is not None and workers < 1:
        _fail(f"--workers {workers}: must be at least 1", debug)
    try:
        spec_obj = sw.load_spec(spec).model_copy(update=spec_changes)
        with Progress(
            "[progress.description]{task.description}",
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[failed]} failed"),
            TimeRemainingColumn(),
            console=err,
        ) as bar:

            def progress(total, done):
                task = bar.add_task("cases", total=total, completed=done, failed=0)

                def advance(n, failed):
                    bar.update(task, advance=n, failed=bar.tasks[task].fields["failed"] + failed)

                return advance

            ds = sw.run(spec_obj, out, workers=workers, scheduler=scheduler, resume=resume, progress=progress)
    except ConfigError as exc:
        _fail(str(exc), debug)
    n_ok = int((ds["status"] == "ok").sum())
    Console().print(f"{ds.sizes['case']} cases in {out} ({n_ok} ok); open with orelift.sweep.open('{out}')")
    return ds


@app.command()
def sweep(
    spec: Annotated[Path, typer.Argument(help="sweep specification (TOML)")],
    out: Annotated[Path, typer.Option("--out", help="Zarr store to write")],
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    resume: ResumeOpt = False,
    debug: DebugOpt = False,
):
    """Run a parameter sweep into a resumable Zarr store (local processes or Dask)."""
    _run_sweep(spec, out, workers, scheduler, resume, debug)


@app.command()
def atlas(
    spec: Annotated[Path, typer.Argument(help="sweep specification (TOML) with axes f_star and a_star")],
    out: Annotated[Path, typer.Option("--out", help="Zarr store to write")],
    panel: Annotated[
        str | None, typer.Option("--panel", help="a third axis drawn as one panel per value, e.g. beta")
    ] = None,
    workers: WorkersOpt = None,
    scheduler: SchedulerOpt = None,
    resume: ResumeOpt = False,
    debug: DebugOpt = False,
):
    """Regime atlas: a sweep that classifies every case's settled motion (with the Lyapunov
    exponent of the motions that do not repeat) and a regime map beside the store."""
    from orelift import sweep as sw
    from orelift.plotting import atlas as atlas_figure
    from orelift.result import write_atomic
    from orelift.studies import S1_AMPLITUDES

    try:
        axes = sw.load_spec(spec).axes
    except ConfigError as exc:
        _fail(str(exc), debug)
    missing = [a for a in ("f_star", "a_star", *([panel] if panel else [])) if a not in axes]
    if missing:
        _fail(f"{spec}: the atlas needs the sweep axis '{missing[0]}'", debug)
    ds = _run_sweep(spec, out, workers, scheduler, resume, debug, lyapunov=True)
    fig, _ = atlas_figure(ds, panel=panel, table1=S1_AMPLITUDES)
    figure = out.with_name(out.stem + "_regimes.png")
    write_atomic(figure, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    counts = ds["regime"].to_series().value_counts()
    Console().print("regimes: " + ", ".join(f"{k} {v}" for k, v in counts.items()) + f"; map in {figure}")


@app.command()
def bifurcation(
    over: Annotated[
        str, typer.Option("--over", help="the group varied: f_star, a_star, beta or lambda")
    ] = "a_star",
    start: Annotated[float, typer.Option("--from", help="first value")] = 0.5,
    stop: Annotated[float, typer.Option("--to", help="last value")] = 4.0,
    num: Annotated[int, typer.Option("--num", help="number of values")] = 400,
    f_star: Annotated[float | None, typer.Option("--f-star", help="f D/U held fixed")] = None,
    a_star: Annotated[float | None, typer.Option("--a-star", help="A/D held fixed")] = None,
    beta: Annotated[float | None, typer.Option("--beta", help="rho_p/rho_f held fixed")] = None,
    lam: Annotated[float | None, typer.Option("--lambda", help="d/D held fixed")] = None,
    config: Annotated[Path | None, typer.Option("--config", help="base case TOML")] = None,
    set_: SetOpt = None,
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("orelift-bifurcation"),
    force: Annotated[bool, typer.Option("--force", help="overwrite results already in --out")] = False,
    debug: DebugOpt = False,
):
    """Bifurcation diagram: the Poincaré-section values of x_r/D and v_pz/U at riser phase 0 over
    the window, against one dimensionless group (bifurcation.csv and bifurcation.png in --out)."""
    import numpy as np

    from orelift.atlas import bifurcation as diagram
    from orelift.plotting import bifurcation as figure
    from orelift.result import write_atomic

    groups = {"f_star": "f_star", "a_star": "a_star", "beta": "beta", "lambda": "lam"}
    if over not in groups:
        _fail(f"--over {over}: choose from {', '.join(groups)}", debug)
    if num < 2:
        _fail(f"--num {num}: must be at least 2", debug)
    _refuse_earlier_results(out / "bifurcation.csv", force, debug)
    fixed = {
        k: v
        for k, v in {"f_star": f_star, "a_star": a_star, "beta": beta, "lam": lam}.items()
        if v is not None and k != groups[over]
    }
    base = _case(config, set_, debug)
    try:
        df = diagram(base, groups[over], np.linspace(start, stop, num), **fixed)
    except ConfigError as exc:
        _fail(str(exc), debug)
    write_atomic(out / "bifurcation.csv", lambda tmp: df.to_csv(tmp, index=False))
    fig, _ = figure(df, groups[over])
    write_atomic(out / "bifurcation.png", lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    counts = df.drop_duplicates(groups[over])["regime"].value_counts()
    Console().print(
        f"{num} cases: "
        + ", ".join(f"{k} {v}" for k, v in counts.items())
        + f"; bifurcation.csv and bifurcation.png in {out}/"
    )


@app.command()
def drop(
    diameter: Annotated[float, typer.Option("--diameter", help="sphere diameter [m]")],
    density: Annotated[float, typer.Option("--density", help="sphere density [kg/m3]")],
    fluid_density: Annotated[float, typer.Option("--fluid-density", help="liquid density [kg/m3]")],
    viscosity: Annotated[float, typer.Option("--viscosity", help="liquid dynamic viscosity [Pa s]")],
    impact_speed: Annotated[float, typer.Option("--impact-speed", help="approach speed [m/s]")],
    set_: SetOpt = None,
    json_out: Annotated[bool, typer.Option("--json", help="print the result as one JSON object")] = False,
    debug: DebugOpt = False,
):
    """A sphere dropped onto a plane wall in a liquid (the Gondret validation's model, for any
    sphere and liquid): Stokes number, impact and rebound speed, the restitution used, first apex."""
    from orelift.drop import drop as run_drop
    from orelift.result import json_ready

    if not impact_speed > 0:
        _fail(f"--impact-speed {impact_speed:g}: must be > 0 (towards the wall)", debug)
    try:
        out = run_drop(diameter, density, fluid_density, viscosity, impact_speed, parse_sets(set_ or []))
    except ConfigError as exc:
        _fail(str(exc), debug)
    if json_out:
        sys.stdout.write(json.dumps(json_ready(out)) + "\n")
        return
    table = Table(
        title=f"drop: d = {diameter:g} m, rho_p = {density:g}, rho_f = {fluid_density:g}, mu = {viscosity:g} Pa s"
    )
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [
        ("status", out["status"]),
        ("Stokes number rho_p d v/(9 mu)", f"{out['stokes_number']:.4g}"),
        ("impact speed (m/s)", f"{out['impact_speed']:.4g}"),
        ("rebound speed (m/s)", f"{out['rebound_speed']:.4g}"),
        ("restitution used (wet law)", f"{out['restitution_used']:.4g}"),
        ("first apex height (mm)", f"{out['apex_height'] * 1e3:.4g}"),
        ("first apex time after impact (ms)", f"{out['apex_time'] * 1e3:.4g}"),
    ]
    for row in rows:
        table.add_row(*row)
    Console().print(table)


@app.command()
def validate(
    only: Annotated[
        list[str] | None, typer.Option("--only", help="run only this check group (repeatable)")
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("orelift-validation"),
    json_out: Annotated[bool, typer.Option("--json", help="print the checks as one JSON list")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite results already in --out")] = False,
    debug: DebugOpt = False,
):
    """Verification and validation checks; exit status 1 if any check fails."""
    from orelift.validation.run import validate as run_checks

    _refuse_earlier_results(out / "validation.json", force, debug)
    try:
        checks, tables = run_checks(only, out)
    except ConfigError as exc:
        _fail(str(exc), debug)
    except FileNotFoundError as exc:  # a broken installation, not bad input
        _fail(f"{exc}; reinstall orelift", debug, code=1)
    if json_out:
        keys = ("name", "case", "quantity", "expected", "obtained", "error", "tolerance", "passed")
        sys.stdout.write(json.dumps([{k: c.to_dict()[k] for k in keys} for c in checks]) + "\n")
    else:
        console = Console()
        for name in dict.fromkeys(c.name for c in checks):
            table = Table(title=name)
            for col in ("case", "quantity", "expected", "obtained", "error", "tolerance", ""):
                table.add_column(col)
            for c in (c for c in checks if c.name == name):
                table.add_row(
                    c.case,
                    c.quantity,
                    f"{c.expected:.6g}",
                    f"{c.obtained:.6g}",
                    f"{c.error:.2e}",
                    f"{c.tolerance:.2g} {c.mode}",
                    "[green]PASS[/]" if c.passed else "[red]FAIL[/]",
                )
            console.print(table)
        for name, rows in tables.items():
            console.print(_record_table(name, rows))
        n_fail = sum(not c.passed for c in checks)
        console.print(
            f"{len(checks) - n_fail} of {len(checks)} checks passed; validation.json and figures in {out}/"
        )
    if any(not c.passed for c in checks):
        raise typer.Exit(1)


def _record_table(title: str, rows: list[dict]) -> Table:
    """Records as a table: one row each, or one row per field when the records have more fields
    than a terminal has room for."""

    def fmt(v):
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    table = Table(title=title)
    if len(rows[0]) <= 6:
        for col in rows[0]:
            table.add_column(col)
        for row in rows:
            table.add_row(*(fmt(v) for v in row.values()))
        return table
    first, *fields = rows[0]
    table.add_column(first)
    for row in rows:
        table.add_column(fmt(row[first]), justify="right")
    for field in fields:
        table.add_row(field, *(fmt(row[field]) for row in rows))
    return table


@config_app.command("show")
def config_show(config: ConfigArg = None, set_: SetOpt = None, debug: DebugOpt = False):
    """Print the full configuration (defaults, or CONFIG with --set applied) as TOML."""
    sys.stdout.write(to_toml(_case(config, set_, debug)))


def main() -> None:
    """The console script. Start-up creates about a million long-lived objects (numba, pandas,
    matplotlib): the collector runs less often, and at exit it leaves them to the process teardown
    (``gc.freeze``) instead of a final full collection; together 0.5 s of a 3 s ``orelift run``."""
    gc.set_threshold(50_000, 20, 20)
    try:
        app()
    finally:
        gc.freeze()


if __name__ == "__main__":
    main()
