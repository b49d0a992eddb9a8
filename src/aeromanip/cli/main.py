"""``aeromanip`` command-line entry point."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False)


@app.callback()
def _root() -> None:
    """Trajectory control of multirotor aerial manipulators (backstepping on CasADi)."""


def _fail(msg: str, code: int = 2):
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


def _print_summary(summary: dict) -> None:
    for k, v in summary.items():
        typer.echo(f"  {k:24s} {v:.6g}" if isinstance(v, float) else f"  {k:24s} {v}")


@app.command()
def track(
    scenario: Path = typer.Argument(..., help="scenario TOML file"),
    out: Path = typer.Option(Path("aeromanip-out/track"), "--out", help="output folder"),
):
    """Track a scenario's reference: writes trajectory.csv, summary.json and history.png to OUT."""
    from aeromanip.model import ModelError
    from aeromanip.scenario import ScenarioError, load_scenario, simulate
    from aeromanip.sim.closed_loop import SimulationError
    from aeromanip.viz.history import write_history

    try:
        sc = load_scenario(scenario)
    except (ScenarioError, ModelError) as e:
        _fail(str(e))
    typer.echo(f"{sc.kind} controller{f' ({sc.retraction})' if sc.retraction else ''} on {sc.model!r}: "
               f"{sc.duration:g} s at dt = {sc.dt:g} s", err=True)
    try:
        result = simulate(sc)
    except SimulationError as e:
        _fail(str(e), 1)
    out.mkdir(parents=True, exist_ok=True)
    result.to_csv(out / "trajectory.csv")
    result.write_summary(out / "summary.json")
    write_history(result, sc.model.joint_names, out / "history.png", title=f"{scenario.name}: {sc.kind}")
    _print_summary(result.summary)
    typer.echo(f"wrote {out}/trajectory.csv, summary.json, history.png")


@app.command()
def hover(duration: float = typer.Option(2.0, help="simulated time, s"), dt: float = typer.Option(1e-3, help="step, s")):
    """Open-loop hover of the hexrotor preset: lift m g, arm hanging, one compiled loop."""
    from aeromanip.model.presets import hexrotor_arm
    from aeromanip.sim.plant import StateLayout, simulate_plant

    if duration <= 0 or dt <= 0:
        raise typer.BadParameter("duration and dt must be positive")
    t0 = time.perf_counter()
    model = hexrotor_arm()
    L = StateLayout(model.n)
    steps = int(round(duration / dt))
    w = np.r_[model.total_mass * model.gravity, np.zeros(3 + model.n)]
    xs = simulate_plant(model, L.join(np.zeros(3), np.eye(3), np.zeros(model.n), np.zeros(model.nv)), np.tile(w, (steps, 1)), dt)
    p, R, r, _ = L.split(xs[-1])
    typer.echo(f"{model!r}")
    typer.echo(f"hover for {steps * dt:.3f} s at u = {w[0]:.4f} N: final base position {np.array2string(p, precision=3)} m, "
               f"attitude error {np.linalg.norm(R - np.eye(3)):.2e}, joints {np.array2string(r, precision=3)} rad "
               f"({time.perf_counter() - t0:.2f} s wall)")
