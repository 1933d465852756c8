"""Derive the embedded default case from the shared data and write it into models/.

    uv run python models/derive_defaults.py [--shared ../shared] [--check]

Writes `models/default.toml` (rider, bike, motion) and `models/park2022_pedal_forces.toml`
(the Fourier series of the pedal forces). Reads `../shared/data/` only here, when rerun;
`--check` writes nothing and exits 1 if the committed files differ from what it derives.

Rider: the de Leva (1996) mean adult male (73.0 kg, 1.741 m). Thigh HJC-KJC and shank KJC-AJC
rows as tabulated (male columns). Foot: this model's foot runs from the ankle joint centre (AJC)
to the pedal spindle, which de Leva's HEEL-TTIP foot does not; it is built in the sole's frame
(x heel to toe, y up, heel at the origin) from these points:
  - the ball of the foot (metatarsal heads) at BALL_FRACTION of the foot length, on the sole;
    the cleat puts the spindle under it, SPINDLE_DEPTH below the sole (shoe sole, cleat and
    half the pedal body);
  - the ankle joint centre at ANKLE_HEIGHT_FRACTION of stature above the sole (Drillis and
    Contini 1966, as drawn in Winter 2009, fig. 4.1), and as far forward of the heel as makes
    the centre of mass lie half way from the ankle to the ball, Dempster's foot (LMAL-MT2, CM at
    0.5, Winter's table) placed at de Leva's 44.15 % of the heel-toe length;
  - mass and sagittal radius of gyration from de Leva's foot row (radius about the centre of
    mass, 25.7 % of the heel-toe length); the centre of mass, half way from ankle to ball on
    the sole's x axis, is put on the ankle-spindle line at the same fraction (0.5 of L_foot).
Hip height: the D1 at which the least knee flexion over the 1° cycle is 30°, found by Brent's
method on the closed-form assembly of the leg (the flexion falls as the saddle rises).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

HERE = Path(__file__).resolve().parent
BODY_MASS, STATURE = 73.0, 1.741  # [kg], [m] de Leva (1996) mean adult male
THIGH_LENGTH, SHANK_LENGTH, FOOT_LENGTH = 0.4222, 0.4403, 0.2581  # [m] de Leva (1996)
BALL_FRACTION = 0.72  # ball of the foot, fraction of heel-toe length from the heel (assumed)
SPINDLE_DEPTH = 0.020  # [m] spindle below the sole (assumed: sole, cleat, half the pedal)
ANKLE_HEIGHT_FRACTION = 0.039  # of stature (Drillis and Contini 1966, in Winter 2009 fig. 4.1)
CRANK_LENGTH, HIP_SETBACK = 0.170, 0.15  # [m] (issue 2)
LEAST_KNEE_FLEXION_DEG = 30.0
HARMONICS = 8


def read_tsv(path: Path) -> list[dict[str, str]]:
    lines = [l for l in path.read_text().splitlines() if l and not l.startswith("#")]
    header = lines[0].split("\t")
    return [dict(zip(header, l.split("\t"))) for l in lines[1:]]


def rider(shared: Path) -> dict:
    rows = {r["Segment"]: r for r in read_tsv(shared / "data/anthropometry/BSP_ZdeLeva_legrows.tsv")}
    dempster = {r["Segment"]: r for r in read_tsv(shared / "data/anthropometry/BSP_DempsterWinter_legrows.tsv")}
    seg = {}
    for name, row, length in (("thigh", rows["Thigh"], THIGH_LENGTH), ("shank", rows["Shank"], SHANK_LENGTH)):
        mass = float(row["Mass_M"]) / 100 * BODY_MASS
        seg[name] = dict(length=length, mass=mass, com=float(row["CMLong_M"]) / 100 * length,
                         inertia=mass * (float(row["RgSag_M"]) / 100 * length) ** 2)
    foot = rows["Foot"]
    com_heel = float(foot["CMLong_M"]) / 100 * FOOT_LENGTH  # de Leva: CM from the heel
    com_between = float(dempster["Foot"]["CM_prox"])  # Dempster: CM from LMAL towards MT2
    ball_x = BALL_FRACTION * FOOT_LENGTH
    ankle_x = (com_heel - com_between * ball_x) / (1.0 - com_between)
    ankle = np.array([ankle_x, ANKLE_HEIGHT_FRACTION * STATURE])
    spindle = np.array([ball_x, -SPINDLE_DEPTH])
    length = float(np.linalg.norm(spindle - ankle))
    mass = float(foot["Mass_M"]) / 100 * BODY_MASS
    seg["foot"] = dict(length=length, mass=mass, com=com_between * length,
                       inertia=mass * (float(foot["RgSag_M"]) / 100 * FOOT_LENGTH) ** 2)
    sole_offset = math.degrees(math.atan2(ankle[1] - spindle[1], spindle[0] - ankle[0]))
    return {"segments": seg, "ankle_x": ankle_x, "sole_offset_deg": sole_offset}


def least_knee_flexion_deg(segments: dict, hip_height: float) -> float:
    from pedaling.closure import assemble_leg, knee_flexion
    from pedaling.config import config_from_dict
    from pedaling.linkage import Linkage
    from pedaling.motion import constant_cadence

    raw = {"bike": {"crank_length": CRANK_LENGTH, "hip_height": hip_height, "hip_setback": HIP_SETBACK},
           **{k: dict(v) for k, v in segments.items()}}
    config = config_from_dict(raw)
    motion = constant_cadence(config)
    shank, thigh = assemble_leg(Linkage.from_config(config), "right", motion.q[:, 0], motion.q[:, 1])
    return float(np.degrees(knee_flexion(shank, thigh)).min())


def hip_height(segments: dict) -> float:
    from pedaling.errors import GeometryError

    def excess(d1):
        try:
            return least_knee_flexion_deg(segments, d1) - LEAST_KNEE_FLEXION_DEG
        except GeometryError:  # saddle so high the leg cannot reach: flexion "below zero"
            return -LEAST_KNEE_FLEXION_DEG

    return round(brentq(excess, 0.50, 0.90, xtol=1e-12), 6)


def fourier_fit(shared: Path) -> dict:
    path = shared / "data/park2022/left_pedal_mean_sd.csv"
    data = np.genfromtxt(path, delimiter=",", names=True)
    angle = np.radians(data["crank_angle_deg"][:-1])  # row 360 repeats row 0
    basis = [np.ones_like(angle)]
    for k in range(1, HARMONICS + 1):
        basis += [np.cos(k * angle), np.sin(k * angle)]
    basis = np.column_stack(basis)
    out = {}
    for name, column in (("Fx", "APF_mean_N"), ("Fy", "VF_mean_N")):
        values = data[column][:-1]
        coef, *_ = np.linalg.lstsq(basis, values, rcond=None)
        rms = float(np.sqrt(np.mean((basis @ coef - values) ** 2)))
        out[name] = dict(a0=coef[0], a=coef[1::2], b=coef[2::2], rms=rms,
                         peak=float(np.abs(values).max()))
    return out


def _numbers(values) -> str:
    return "[" + ", ".join(f"{v:.10g}" for v in values) + "]"


def forces_toml(fit: dict) -> str:
    lines = [
        "# Mean pedal force of fifteen recreational cyclists, seated pedalling, as a Fourier series",
        f"# of {HARMONICS} harmonics per component: F(θ) = a0 + Σ_k (a_k cos kθ + b_k sin kθ), θ [rad] the",
        "# pedal's own crank angle (0 = that pedal at top dead centre, increasing forwards), F [N],",
        "# the force of the foot on the pedal: Fx forward (+), Fy up (+; pushing down is negative).",
        "# Source: Park, S., Caldwell, G. E., Umberger, B. R. (2022), A direct collocation framework",
        "# for optimal control simulation of pedaling using OpenSim, PLoS ONE 17(2): e0264346; their",
        "# left-pedal mean (APF -> Fx, VF -> Fy) at 1.914 s per revolution. Fitted by least squares on",
        "# 360 samples (0..359°) by models/derive_defaults.py.",
    ]
    for name, f in fit.items():
        lines += ["", f"[{name}]", f"# RMS residual of the fit: {f['rms']:.4f} N (peak |{name}| of the data {f['peak']:.1f} N)",
                  f"rms_residual_N = {f['rms']:.6g}", f"a0 = {f['a0']:.10g}",
                  f"a = {_numbers(f['a'])}", f"b = {_numbers(f['b'])}"]
    return "\n".join(lines) + "\n"


def default_toml(r: dict, d1: float) -> str:
    s = r["segments"]

    def seg(name, source):
        v = s[name]
        return "\n".join([f"[{name}]  # both legs; {source}", f"length  = {v['length']:.6f}",
                          f"mass    = {v['mass']:.6f}", f"com     = {v['com']:.6f}",
                          f"inertia = {v['inertia']:.8f}"])

    return f"""# The embedded default case of pedaling (written by models/derive_defaults.py: edit that, not this).
# Rider: de Leva (1996), J. Biomech. 29(9):1223-1230, mean adult male, 73.0 kg, 1.741 m; male
# columns of the table in ../shared/data/anthropometry/. com: from the proximal joint;
# inertia = mass * (sagittal radius of gyration)^2 about the centre of mass.

[bike]
crank_length  = {CRANK_LENGTH:.3f}   # m (issue 2)
hip_height    = {d1:.6f} # m, D1: least knee flexion over the 1° cycle is {LEAST_KNEE_FLEXION_DEG:g}° (Brent's method)
hip_setback   = {HIP_SETBACK:.2f}    # m, D2 (issue 2)
crank_inertia = 0.0     # kg·m²
crank_mass    = 0.0     # kg

{seg("thigh", "de Leva thigh HJC-KJC 0.4222 m: mass 14.16 %, CM 40.95 %, r_sag 32.9 %")}

{seg("shank", "de Leva shank KJC-AJC 0.4403 m: mass 4.33 %, CM 43.95 %, r_sag 25.1 %")}

# Ankle joint centre to pedal spindle (see models/derive_defaults.py): ankle {r['ankle_x'] * 1000:.1f} mm in front of
# the heel and {ANKLE_HEIGHT_FRACTION * STATURE * 1000:.1f} mm above the sole, spindle {SPINDLE_DEPTH * 1000:.0f} mm under the ball of the foot ({BALL_FRACTION:.0%} of the
# 258.1 mm heel-toe length); the ankle-spindle line runs {r['sole_offset_deg']:.2f}° below the sole line. Mass
# 1.37 % (de Leva), CM half way ankle-ball (Dempster), r_sag 25.7 % of 258.1 mm (de Leva).
{seg("foot", "derived from de Leva's HEEL-TTIP foot, see above")}

[motion]
cadence_rpm = 60.0      # the paper's cadence
step_deg    = 1.0       # grid 0, 1, ..., 360°
foot_angle  = [{-7 * math.pi / 45:.10f}, {-math.pi / 45:.10f}, {11 * math.pi / 18:.10f}]  # eq. 7: -7π/45, -π/45, 11π/18 rad

# [pedal_forces] is absent: the embedded Park et al. (2022) mean, models/park2022_pedal_forces.toml

[environment]
gravity = 9.81

[trial]
cutoff_hz = 10.0        # Hz, zero-lag Butterworth for measured angles and forces (README: Measured trials)
pedal_offset_deg = {r['sole_offset_deg']:.3f} # deg, pedal (sole) line down to the ankle-spindle line of this foot
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shared", type=Path, default=HERE.parent.parent / "shared")
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args(argv)
    r = rider(args.shared)
    d1 = hip_height(r["segments"])
    outputs = {HERE / "default.toml": default_toml(r, d1),
               HERE / "park2022_pedal_forces.toml": forces_toml(fourier_fit(args.shared))}
    stale = [p for p, text in outputs.items() if not p.is_file() or p.read_text() != text]
    if args.check:
        for p in stale:
            print(f"{p.name} differs from what derive_defaults.py makes")
        return 1 if stale else 0
    for p, text in outputs.items():
        p.write_text(text)
    print(f"hip_height D1 = {d1:.6f} m (least knee flexion {least_knee_flexion_deg(r['segments'], d1):.6f}°)")
    print(f"foot: {r['segments']['foot']}, sole offset {r['sole_offset_deg']:.3f}°")
    return 0


if __name__ == "__main__":
    sys.exit(main())
