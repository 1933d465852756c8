"""The `pedaling` command: a thin layer over the library.

User mistakes (a PedalingError) print ``error: <message>`` on stderr and exit 2, no traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

from . import __version__
from .config import load_config
from .errors import PedalingError
from .result import Result
from .solve import DEFAULT_SOLVER, SOLVERS, solve
from .summary import format_metrics, format_summary


def _common(parser: argparse.ArgumentParser, solver=True) -> None:
    parser.add_argument("--config", type=Path, help="config TOML (default: the embedded default case)")
    parser.add_argument("--forces", type=Path, help="pedal-force CSV (overrides the config's)")
    parser.add_argument("--cadence", type=float, metavar="RPM", help="cadence [rpm] (overrides the config)")
    parser.add_argument("--step", type=float, metavar="DEG", help="crank-angle step [deg]")
    if solver:
        parser.add_argument("--solver", choices=SOLVERS, default=DEFAULT_SOLVER)


def _config(args, config=None):
    """The config of --config (or `config`), with --cadence and --step applied."""
    config = config if config is not None else load_config(args.config)
    changes = {}
    if getattr(args, "cadence", None) is not None:
        changes["cadence_rpm"] = args.cadence
    if getattr(args, "step", None) is not None:
        changes["step_deg"] = args.step
    return config.with_motion(**changes) if changes else config


def cmd_solve(args) -> int:
    config = _config(args)
    if args.trial:
        return _solve_trial(args, config)
    if args.cycles_out:
        raise PedalingError("--cycles-out goes with --trial")
    result = solve(config, args.solver, forces=args.forces)
    source = args.config or "the embedded default case"
    print(f"pedaling {__version__}: {args.solver} solver, {source}, {len(result)} frames,"
          f" {config.motion.cadence_rpm:g} rpm")
    _print_cycle(result)
    _write(result, args.out, f"{len(result)} rows, {len(result.names)} columns")
    return 0


def _print_cycle(result) -> None:
    print(format_summary(result))
    print(format_metrics(result))


def _write(table, path, what: str) -> None:
    """Write a result or cycle table to `path` (if given), atomically, and say so; a long
    result table shows a progress bar while its rows are formatted."""
    if path:
        if isinstance(table, Result) and len(table) > 50_000:
            from .progress import ProgressBar

            with ProgressBar(f"writing {path}") as bar:
                table.to_csv(path, progress=bar.update)
        else:
            table.to_csv(path)
        print(f"wrote {path} ({what})")


def cmd_compare(args) -> int:
    from .compare import differences, format_differences

    config = _config(args)
    a = solve(config, "pinocchio", forces=args.forces)
    b = solve(config, "reference", forces=args.forces)
    rows = differences(a, b)
    print(f"pinocchio vs reference, {args.config or 'the embedded default case'}, {len(a)} frames")
    print(format_differences(rows))
    failed = [name for name, diff, tol in rows if diff > tol]
    if failed:
        print(f"{len(failed)} column(s) exceed their tolerance: {', '.join(failed)}")
        return 1
    print(f"all {len(rows)} columns within tolerance")
    return 0


def cmd_urdf(args) -> int:
    from .pinocchio_solver.urdf import urdf_text
    from .tables import write_text_atomic

    text = urdf_text(load_config(args.config))
    if args.out:
        write_text_atomic(args.out, text)
        print(f"wrote {args.out}")
    else:
        sys.stdout.write(text)
    return 0


def cmd_view(args) -> int:
    config = _config(args)
    result = solve(config, args.solver, forces=args.forces)
    if args.html:
        from viz import standalone_html

        from .tables import write_text_atomic

        write_text_atomic(args.html, standalone_html(config, result))
        print(f"wrote {args.html}: open it in a browser (no server needed)")
        return 0
    from viz.server import serve

    open_browser = not args.no_browser and bool(os.environ.get("DISPLAY") or sys.platform == "darwin")
    serve(config, result, open_browser)
    return 0


def cmd_sweep(args) -> int:
    import numpy as np

    from .progress import ProgressBar
    from .sweep import SUMMARY_COLUMNS, sweep
    from .tables import write_csv_atomic

    rows, skipped, keys = [], [], None
    with ProgressBar("sweep") as bar:
        for point, row, reason in sweep(args.config, args.vary, args.solver, progress=bar.update):
            keys = list(point)
            if row is None:
                skipped.append((point, reason))
            else:
                rows.append([*point.values(), *(row[c] for c in SUMMARY_COLUMNS)])
    for point, reason in skipped:
        where = ", ".join(f"{k}={v:g}" for k, v in point.items())
        print(f"skipped {where}: {reason}", file=sys.stderr)
    print(f"{len(rows)} combination(s) solved, {len(skipped)} skipped")
    if args.out and rows:
        write_csv_atomic(args.out, [*keys, *SUMMARY_COLUMNS], np.array(rows))
        print(f"wrote {args.out}")
    return 0 if rows else 2


def _solve_trial(args, config) -> int:
    from .progress import ProgressBar
    from .solve import solve_trial

    if args.forces:
        raise PedalingError("--forces does not go with --trial: the trial holds its pedal forces")
    with ProgressBar("solving") as bar:
        trial = solve_trial(config, args.trial, args.solver, progress=bar.update)
    samples, cycles = trial.samples, trial.cycles
    duration = samples["time_s"][-1] - samples["time_s"][0]
    print(f"pedaling {__version__}: {args.solver} solver, trial {args.trial}: {len(samples)} samples"
          f" over {duration:.2f} s, {cycles.describe()}")
    print("cycle mean:")
    _print_cycle(cycles.mean_result())
    _write(samples, args.out, f"{len(samples)} rows, one per sample")
    _write(cycles, args.cycles_out, f"mean and SD over {cycles.count} cycles per crank angle")
    return 0


def cmd_export_opensim(args) -> int:
    from .opensim_export import export_opensim

    config = _config(args)
    if args.trial:
        from .solve import solve_trial

        result, periodic = solve_trial(config, args.trial, args.solver).samples, False
    else:
        result, periodic = solve(config, args.solver, forces=args.forces), True
    for path in export_opensim(config, result, args.out, periodic=periodic):
        print(f"wrote {path}")
    print(f"run OpenSim's Inverse Dynamics in {args.out}: opensim-cmd run-tool inverse_dynamics_setup.xml")
    return 0


def _load_source(config_path: Path | None, trial: Path | None, solver: str, forces=None, args=None):
    """(label, config, cycle Result, SD dict or None): a trial's cycle mean, else the config's
    periodic solution."""
    from .solve import solve_trial

    config = load_config(config_path)
    if args is not None:
        config = _config(args, config)
    if trial is not None:
        cycles = solve_trial(config, trial, solver).cycles
        return trial.stem, config, cycles.mean_result(), cycles.sd
    label = config_path.stem if config_path else "default"
    return label, config, solve(config, solver, forces=forces), None


def cmd_plot(args) -> int:
    from viz.figures import Series, all_figures

    label, config, result, sd = _load_source(args.config, args.trial, args.solver, args.forces, args)
    paths = all_figures([Series(label, result, sd)], config.bike.crank_length, args.out)
    print(f"wrote {len(paths)} files to {args.out}: " + ", ".join(sorted({p.stem for p in paths})))
    return 0


def cmd_compare_trials(args) -> int:
    from viz.figures import Series, all_figures

    from .metrics import summary
    from .tables import write_text_atomic

    loaded = []
    for item in (args.a, args.b):
        is_trial = item.suffix.lower() == ".csv"
        loaded.append(_load_source(args.config if is_trial else item, item if is_trial else None, args.solver))
    (la, ca, ra, sa), (lb, cb, rb, sb) = loaded
    if la == lb:
        la, lb = f"A: {la}", f"B: {lb}"
    paths = all_figures([Series(la, ra, sa), Series(lb, rb, sb)], ca.bike.crank_length, args.out)
    ma, mb = summary(ra), summary(rb)
    lines = ["metric,A,B,B_minus_A"] + [f"{k},{ma[k]:.10g},{mb[k]:.10g},{mb[k] - ma[k]:.10g}" for k in ma]
    table = Path(args.out) / "metrics.csv"
    write_text_atomic(table, "\n".join(lines) + "\n")
    print(f"{'metric':<36}{'A':>12}{'B':>12}{'B - A':>12}")
    for k in ma:
        print(f"{k:<36}{ma[k]:12.4g}{mb[k]:12.4g}{mb[k] - ma[k]:12.4g}")
    print(f"wrote {table} and {len(paths)} figure files to {args.out} (A: {args.a}, B: {args.b})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pedaling", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"pedaling {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("solve", help="joint torques over one crank cycle")
    _common(p)
    p.add_argument("--trial", type=Path, metavar="CSV", help="a measured trial (time series) to solve")
    p.add_argument("--out", type=Path, metavar="CSV", help="write the result table here (per sample for a trial)")
    p.add_argument("--cycles-out", type=Path, metavar="CSV", help="with --trial: mean and SD per crank angle")
    p.set_defaults(run=cmd_solve)
    p = sub.add_parser("compare", help="both solvers side by side, largest difference per column")
    _common(p, solver=False)
    p.set_defaults(run=cmd_compare)
    p = sub.add_parser("view", help="the linkage animated in a meshcat browser scene")
    _common(p)
    p.add_argument("--no-browser", action="store_true",
                   help="only print the URL (the default on a machine with no display)")
    p.add_argument("--html", type=Path, metavar="FILE", help="write a self-contained page and exit")
    p.set_defaults(run=cmd_view)
    p = sub.add_parser("sweep", help="solve every combination of some config values")
    p.add_argument("--config", type=Path, help="base config TOML (default: the embedded default case)")
    p.add_argument("--vary", action="append", default=[], metavar="TABLE.KEY=VALUES",
                   help="start:stop:count or v1,v2,... (repeatable)")
    p.add_argument("--solver", choices=SOLVERS, default=DEFAULT_SOLVER)
    p.add_argument("--out", type=Path, metavar="CSV", help="one row per solved combination")
    p.set_defaults(run=cmd_sweep)
    p = sub.add_parser("export-opensim", help="the model, motion and pedal loads as OpenSim files")
    _common(p)
    p.add_argument("--trial", type=Path, metavar="CSV", help="export a measured trial's samples")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.set_defaults(run=cmd_export_opensim)
    p = sub.add_parser("plot", help="the figures of a cycle (PNG and PDF)")
    _common(p)
    p.add_argument("--trial", type=Path, metavar="CSV", help="plot a trial's cycle mean ± SD")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.set_defaults(run=cmd_plot)
    p = sub.add_parser("compare-trials", help="two results overlaid, and their metrics side by side")
    p.add_argument("a", type=Path, help="a config TOML (periodic) or a trial CSV")
    p.add_argument("b", type=Path, help="a config TOML (periodic) or a trial CSV")
    p.add_argument("--config", type=Path, help="the rider's config for trial CSVs")
    p.add_argument("--solver", choices=SOLVERS, default=DEFAULT_SOLVER)
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.set_defaults(run=cmd_compare_trials)
    p = sub.add_parser("urdf", help="write the URDF of the open tree for a config")
    p.add_argument("--config", type=Path, help="config TOML (default: the embedded default case)")
    p.add_argument("--out", type=Path, help="output file (default: standard output)")
    p.set_defaults(run=cmd_urdf)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return args.run(args)
    except PedalingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader left (`pedaling solve | head`): not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
