"""`pedaling sweep`: every combination of some config values, one summary row each."""

from __future__ import annotations

import sys

from ..sweep import parse_vary, sweep
from .options import Once, check_out, config_from_args
from .output import progress_bar, write
from .tabulate import format_table

SHOWN_WARNINGS = 3
TERMINAL_COLUMNS = ("min_knee_flexion_R_deg", "peak_extensor_hip_R", "peak_extensor_knee_R",
                    "peak_flexor_knee_R", "moment_cost", "mean_crank_power")
HELP = "solve every combination of some config values"
EXAMPLE = """examples:
  pedaling sweep --vary bike.hip_height=0.60:0.70:11 --vary bike.crank_length=0.165,0.170,0.175
  pedaling sweep --vary bike.hip_height=0.60:0.70/0.01 --set pedal_forces.power_w=150 --out sweep.csv"""


def add(sub, parents) -> None:
    p = sub.add_parser("sweep", help=HELP, description=f"{HELP}: a row per combination (skipped ones"
                       " too, with the reason).", epilog=EXAMPLE, parents=[parents["config"], parents["solver"]],
                       formatter_class=parents["formatter"])
    p.add_argument("--vary", action="append", default=[], metavar="TABLE.KEY=VALUES",
                   help="start:stop:count, start:stop/step or v1,v2,... (repeatable)")
    p.add_argument("--out", metavar="CSV", action=Once, help="write the table here (default: print it)")
    p.add_argument("--workers", type=int, default=None, action=Once,
                   help="worker processes (default: one per core; 1 runs in this process)")
    p.set_defaults(run=run)


def run(args) -> int:
    import os
    from concurrent.futures import ProcessPoolExecutor

    check_out(args.out)
    base = config_from_args(args)
    axes = [parse_vary(v) for v in args.vary]
    warned: list[str] = []
    workers = args.workers or os.cpu_count() or 1

    def on_warning(point, message):  # the first few in full, the rest counted
        where = ", ".join(f"{k}={v:g}" for k, v in point.items())
        warned.append(where)
        if len(warned) <= SHOWN_WARNINGS:
            print(f"warning: [{where}] {message}", file=sys.stderr)

    with progress_bar("sweep") as bar:
        if workers == 1:
            table = sweep(base, axes, args.solver, progress=bar, on_warning=on_warning)
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                table = sweep(base, axes, args.solver, executor=pool, progress=bar, on_warning=on_warning)
    ok = int((table["status"] == "ok").sum())
    power = base.pedal_forces.power_w
    at_power = f", all at {power:g} W mean crank power" if power else ""
    if args.out:
        write(table, args.out, f"{len(table)} rows")
    else:
        keys = [k for k, _ in axes]
        print(format_table(table, [*keys, "status", *TERMINAL_COLUMNS]))
        print("(every column, and the reasons of skipped rows: --out sweep.csv)")
    more = f" ({len(warned) - SHOWN_WARNINGS} more warnings not shown)" if len(warned) > SHOWN_WARNINGS else ""
    print(f"{ok} of {len(table)} combination(s) solved, {len(table) - ok} skipped (see status, reason)"
          f"{at_power}; {len(set(warned))} with warnings (see warnings){more}")
    return 0 if ok else 2
