"""`pedaling plot` and `pedaling compare-trials`: the figures of one or more conditions."""

from __future__ import annotations

from pathlib import Path

from ..config import load_config
from ..errors import PedalingError
from ..sources import load_source
from .options import Once, check_out_folder, config_from_args

PLOT_HELP = "the figures of a cycle (PNG and PDF)"
COMPARE_HELP = "two or more conditions overlaid, and their metrics side by side"
PLOT_EXAMPLE = """examples:
  pedaling plot --out figures/
  pedaling plot --trial trial.csv --config rider.toml --out figures/"""
COMPARE_EXAMPLE = """examples:
  pedaling compare-trials before.toml after.toml --out cmp/
  pedaling compare-trials before.csv after.csv --config before.toml --config after.toml --labels before after --out cmp/"""


def add(sub, parents) -> None:
    p = sub.add_parser("plot", help=PLOT_HELP, description=f"{PLOT_HELP}.", epilog=PLOT_EXAMPLE,
                       parents=[parents["config"], parents["cycle"], parents["solver"], parents["trial"]],
                       formatter_class=parents["formatter"])
    p.add_argument("--out", required=True, metavar="DIR", action=Once, help="folder for the figures")
    p.set_defaults(run=run_plot)
    p = sub.add_parser("compare-trials", help=COMPARE_HELP, description=f"{COMPARE_HELP}.",
                       epilog=COMPARE_EXAMPLE, parents=[parents["solver"]], formatter_class=parents["formatter"])
    p.add_argument("conditions", nargs="+", type=Path, metavar="CONDITION",
                   help="a config TOML (its periodic solution, or the trial its [trial] file names) or a trial CSV")
    p.add_argument("--config", action="append", type=Path, default=[], metavar="TOML",
                   help="the rider's config: once for all conditions, or once per condition, in order")
    p.add_argument("--set", action="append", default=[], metavar="TABLE.KEY=VALUE", dest="sets",
                   help="change one config key in every condition (repeatable)")
    p.add_argument("--labels", nargs="+", metavar="LABEL", help="one label per condition (default: file names)")
    p.add_argument("--out", required=True, metavar="DIR", action=Once, help="folder for figures and metrics.csv")
    p.set_defaults(run=run_compare)


def run_plot(args) -> int:
    from ..viz.figures import Series, all_figures

    check_out_folder(args.out)
    config = config_from_args(args)
    source = load_source(config, args.trial, args.solver, args.forces)
    paths = all_figures([Series(source.label, source.result, source.sd)], config.bike.crank_length, args.out)
    print(f"wrote {len(paths)} files to {args.out}: " + ", ".join(sorted({p.stem for p in paths})))
    return 0


def conditions(args) -> list:
    """Each condition's Source, with its own config where one is given per condition."""
    n = len(args.conditions)
    if len(args.config) not in (0, 1, n):
        raise PedalingError(f"--config given {len(args.config)} times for {n} conditions: give it once for"
                            " all, or once per condition")
    if args.labels and len(args.labels) != n:
        raise PedalingError(f"--labels gives {len(args.labels)} labels for {n} conditions")
    if n < 2:
        raise PedalingError("compare-trials needs two or more conditions")
    out = []
    for k, item in enumerate(args.conditions):
        is_trial = item.suffix.lower() == ".csv"
        config_path = args.config[k if len(args.config) == n else 0] if args.config else None
        config = load_config(config_path if is_trial else item, args.sets)
        label = args.labels[k] if args.labels else item.stem
        out.append(load_source(config, item if is_trial else None, args.solver, label=label))
    return out


def run_compare(args) -> int:
    from ..metrics import compare
    from ..viz.figures import Series, all_figures
    from .tabulate import format_table

    check_out_folder(args.out)
    sources = conditions(args)
    labels = [s.label for s in sources]
    if len(set(labels)) < len(labels):
        labels = [f"{chr(65 + k)}: {label}" for k, label in enumerate(labels)]
        for s, label in zip(sources, labels):
            s.label = label
    Path(args.out).mkdir(parents=True, exist_ok=True)
    paths = all_figures([Series(s.label, s.result, s.sd) for s in sources], sources[0].config.bike.crank_length,
                        args.out)
    table = compare(sources)
    for s in sources:
        print(f"{s.label}: {s.config.describe()}" + (f", trial {s.trial} ({s.cycles} cycles)" if s.trial else ""))
    print(format_table(table))
    path = Path(args.out) / "metrics.csv"
    table.to_csv(path)
    print(f"wrote {path} and {len(paths)} figure files to {args.out}")
    return 0
