"""Figures of a solved cycle (matplotlib, PNG and PDF): the paper's kinematics and net joint
torques, anatomical moments shaded extensor/flexor, joint powers stacked up to the crank power,
the pedal-force clock, and overlays of several results (before/after) with mean ± SD bands."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no backend switched, none needed

from pedaling.result import Result
from pedaling.topology import ANATOMICAL as _ANATOMICAL
from pedaling.topology import LEG_JOINTS as JOINTS
from pedaling.topology import SIDE_WORDS, SIDES, segment_angle

SEGMENTS = {s: tuple((segment_angle(s, name), name) for name in ("foot", "shank", "thigh")) for s in SIDES}
ANATOMICAL = tuple((name, name.replace("_", " ")) for name in _ANATOMICAL)
COLOURS = ("#d95319", "#0072bd", "#77ac30", "#7e2f8e")
EXTENSOR, FLEXOR = "#2ca02c", "#9467bd"
SIDE_COLOURS = {"R": ("#d95319", "#7f2704"), "L": ("#0072bd", "#08306b")}  # as in the scene


class Series:
    """One result to draw: its label, the mean columns and (for trials) the SD columns."""

    def __init__(self, label: str, result: Result, sd: dict | None = None):
        self.label, self.result, self.sd = label, result, sd or {}

    def band(self, ax, name, colour, scale=1.0, **kw):
        x, y = self.result["crank_angle_deg"], scale * self.result[name]
        line = ax.plot(x, y, color=colour, label=kw.pop("label", self.label), **kw)
        if name in self.sd:
            s = scale * self.sd[name]
            ax.fill_between(x, y - s, y + s, color=colour, alpha=0.2, linewidth=0)
        return line


def _subplots(*args, figsize, **kw):
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*args, **kw)


def crank_axis(ax, ylabel: str) -> None:
    """Crank angle 0-360° with top and bottom dead centre marked; the unit on the y label."""
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 45))
    for angle, name in ((0, "TDC"), (180, "BDC"), (360, "TDC")):
        ax.axvline(angle, color="0.6", linewidth=0.8, linestyle=":")
        ax.text(angle, 1.0, name, transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize=7, color="0.4")
    ax.axhline(0, color="0.8", linewidth=0.6)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.25)


def _finish(fig, axes, out: Path, name: str, xlabel: str = "crank angle [deg]") -> list[Path]:
    for ax in np.ravel(axes):
        if ax.get_subplotspec().is_last_row():
            ax.set_xlabel(xlabel)
    fig.tight_layout()
    paths = [out / f"{name}.{ext}" for ext in ("png", "pdf")]
    for path in paths:
        fig.savefig(path, dpi=150)
    return paths


def kinematics_figure(series: list[Series], side: str, out: Path) -> list[Path]:
    """Segment angles, rates and accelerations of one leg (the paper's figures 4 and 5)."""
    fig, axes = _subplots(3, 1, figsize=(7, 8), sharex=True)
    for (name, segment), colour in zip(SEGMENTS[side], COLOURS):
        for s, style in zip(series, ("-", "--", ":")):
            label = f"{segment} ({name})" + (f", {s.label}" if len(series) > 1 else "")
            for ax, prefix, scale in zip(axes, ("", "d", "dd"), (180 / np.pi,) * 3):
                s.band(ax, prefix + name, colour, scale, linestyle=style, label=label)
    for ax, unit in zip(axes, ("angle [deg]", "angular velocity [deg/s]", "angular acceleration [deg/s²]")):
        crank_axis(ax, unit)
    axes[0].set_title(f"{SIDE_WORDS[side].capitalize()} leg kinematics (absolute angles, clockwise from vertical)")
    axes[0].legend(fontsize=7, ncol=2)
    return _finish(fig, axes, out, f"kinematics_{side}")


def torques_figure(series: list[Series], out: Path) -> list[Path]:
    """Net joint torques M (proximal on distal, counter-clockwise +) and the crank torque (fig. 6)."""
    fig, axes = _subplots(2, 2, figsize=(10, 7), sharex=True)
    panels = [("M_crank", "crank")] + [(f"M_{j}", j) for j in JOINTS]
    for ax, (name, title) in zip(axes.ravel(), panels):
        for s, colour in zip(series, COLOURS):
            if name == "M_crank":
                s.band(ax, name, colour)
            else:
                for side, style in (("R", "-"), ("L", "--")):
                    s.band(ax, f"{name}_{side}", colour, linestyle=style, label=f"{s.label} {side}")
        crank_axis(ax, "moment [N·m]")
        ax.set_title(f"{title} (counter-clockwise +)" if title != "crank" else "crank torque M_crank")
        ax.legend(fontsize=7)
    return _finish(fig, axes, out, "joint_torques")


def anatomical_figure(series: list[Series], out: Path, side: str = "R") -> list[Path]:
    """Anatomical moments, extensor positive, the area shaded green (extensor) or purple (flexor)."""
    fig, axes = _subplots(3, 1, figsize=(7, 8), sharex=True)
    for ax, (name, title) in zip(axes, ANATOMICAL):
        for i, (s, colour) in enumerate(zip(series, ("black",) + COLOURS)):
            x, y = s.result["crank_angle_deg"], s.result[f"{name}_{side}"]
            if i == 0:
                ax.fill_between(x, y, 0, where=y >= 0, color=EXTENSOR, alpha=0.3, label="extensor", interpolate=True)
                ax.fill_between(x, y, 0, where=y < 0, color=FLEXOR, alpha=0.3, label="flexor", interpolate=True)
            s.band(ax, f"{name}_{side}", colour, linestyle="-" if i == 0 else "--")
        crank_axis(ax, f"{title} [N·m]")
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_title(f"{SIDE_WORDS[side].capitalize()} leg: anatomical moments (extensor +)")
    return _finish(fig, axes, out, f"anatomical_moments_{side}")


def powers_figure(series: list[Series], out: Path) -> list[Path]:
    """Hip, knee and ankle power of both legs stacked, against the crank power."""
    s = series[0].result
    x = s["crank_angle_deg"]
    fig, ax = _subplots(figsize=(8, 4.5))
    parts = [sum(s[f"P_{j}_{side}"] for side in ("R", "L")) for j in JOINTS]
    for sign in (1, -1):
        base = np.zeros_like(x)
        for part, colour, joint in zip(parts, COLOURS, JOINTS):
            piece = np.maximum(sign * part, 0.0) * sign
            ax.fill_between(x, base, base + piece, color=colour, alpha=0.6, linewidth=0,
                            label=f"{joint} (both legs)" if sign == 1 else None)
            base = base + piece
    for other, style in zip(series, ("-", "--", ":")):
        ax.plot(x, other.result["crank_power"], color="black", linestyle=style,
                label=f"crank power{', ' + other.label if len(series) > 1 else ''}")
    ax.plot(x, sum(parts), color="0.3", linewidth=0.8, label="sum of leg joints")
    crank_axis(ax, "power [W]")
    ax.set_title("Joint powers stacked (+ above, − below) and the crank power")
    ax.legend(fontsize=7, ncol=2)
    return _finish(fig, np.array([ax]), out, "joint_powers")


def pedal_clock(series: list[Series], crank_length: float, out: Path, every_deg: float = 15.0,
                metres_per_newton: float = 0.0005) -> list[Path]:
    """The pedal force of each foot drawn at its pedal every 15° around the crank circle."""
    fig, ax = _subplots(figsize=(6.5, 6.5))
    circle = np.linspace(0, 2 * np.pi, 200)
    ax.plot(crank_length * np.sin(circle), crank_length * np.cos(circle), color="0.6")
    reach = crank_length
    for i, s in enumerate(series):
        r = s.result
        angle = r["crank_angle_deg"]
        pick = np.flatnonzero(np.isclose(np.mod(angle, every_deg), 0) & (angle < 360))
        for side, sign, width in (("R", 1.0, 0.007), ("L", -1.0, 0.003)):  # left thinner, on top
            colour = SIDE_COLOURS[side][i % 2]
            px = sign * crank_length * np.sin(r["q1"][pick])
            py = sign * crank_length * np.cos(r["q1"][pick])
            fx, fy = r[f"Fx_{side}"][pick], r[f"Fy_{side}"][pick]
            ax.quiver(px, py, fx, fy, angles="xy", scale_units="xy", scale=1 / metres_per_newton,
                      color=colour, width=width, label=f"{s.label}, {SIDE_WORDS[side]} foot")
            reach = max(reach, np.abs(px + metres_per_newton * fx).max(), np.abs(py + metres_per_newton * fy).max())
    ax.set_xlim(-1.05 * reach, 1.05 * reach)
    ax.set_ylim(-1.05 * reach, 1.05 * reach)
    ax.set_aspect("equal")
    ax.set_ylabel("y, up [m]")
    ax.set_title(f"Pedal forces every {every_deg:g}° (foot on pedal; {1000 * metres_per_newton:g} mm per N)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.25)
    return _finish(fig, np.array([ax]), out, "pedal_clock", xlabel="x, forward [m]")


def all_figures(series: list[Series], crank_length: float, out: str | Path) -> list[Path]:
    """Every figure of `series` (one result, or several to compare) into the folder `out`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for side in ("R", "L"):
        paths += kinematics_figure(series, side, out)
        paths += anatomical_figure(series, out, side)
    paths += torques_figure(series, out)
    paths += powers_figure(series, out)
    paths += pedal_clock(series, crank_length, out)
    return paths
