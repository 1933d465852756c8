"""Config loading: the CONVENTIONS keys, per-side overrides, and one clear error per mistake."""

import math
from pathlib import Path

import pytest

import pedaling
from pedaling.config import DEFAULT_CONFIG, PAPER_FOOT_ANGLE, load_config
from pedaling.errors import ConfigError

BASE = DEFAULT_CONFIG.read_text()


def _write(tmp_path, text, name="rider.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_default_config_loads_with_the_paper_foot_curve_and_60_rpm():
    config = load_config()
    assert config.motion.cadence_rpm == 60.0 and config.motion.step_deg == 1.0
    assert config.motion.foot_angle == pytest.approx(PAPER_FOOT_ANGLE, abs=1e-10)
    assert config.bike.crank_length == 0.170 and config.bike.hip_setback == 0.15
    assert config.right == config.left
    assert config.pedal_forces_file is None


def test_side_table_overrides_one_key_and_keeps_the_others(tmp_path):
    path = _write(tmp_path, BASE + "\n[left.shank]\nlength = 0.45\n")
    config = load_config(path)
    assert config.left.shank.length == 0.45
    assert config.left.shank.mass == config.right.shank.mass
    assert config.right.shank.length == pytest.approx(0.4403)


def test_relative_pedal_force_file_is_taken_from_the_config_folder(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "f.csv").write_text("crank_angle_deg,Fx_R,Fy_R,Fx_L,Fy_L\n")
    path = _write(tmp_path / "sub", BASE + '\n[pedal_forces]\nfile = "f.csv"\n')
    assert load_config(path).pedal_forces_file == tmp_path / "sub" / "f.csv"


def test_optional_tables_take_their_documented_defaults(tmp_path):
    text = "\n".join(l for l in BASE.splitlines() if not l.startswith(("cadence_rpm", "step_deg", "foot_angle", "gravity")))
    config = load_config(_write(tmp_path, text))
    assert config.motion.cadence_rpm == 60.0 and config.gravity == 9.81
    assert config.motion.foot_angle == PAPER_FOOT_ANGLE


BAD = [
    ("crank_length  = 0.170", "crank_lenght = 0.170", "unknown key 'crank_lenght' (did you mean 'crank_length'?)"),
    ("[bike]", "[bikes]", "unknown key 'bikes'"),
    ("mass    = 10.336800", "", "[thigh] missing key 'mass'"),
    ("mass    = 10.336800", 'mass = "ten"', "expected a number"),
    ("length  = 0.440300", "length = 0.0", "right shank length = 0.0: must be > 0"),
    ("mass    = 1.000100", "mass = -1.0", "right foot mass = -1.0: must be > 0"),
    ("inertia = 0.03860607", "inertia = 0", "right shank inertia = 0.0: must be > 0"),
    ("com     = 0.172891", "com = 0.5", "right thigh com = 0.5 m lies outside the segment"),
    ("step_deg    = 1.0", "step_deg = 7.0", "step_deg = 7.0: must divide 360"),
    ("step_deg    = 1.0", "step_deg = 60", "looks like a cadence in rpm"),
    ("crank_length  = 0.170", "crank_length = 170", "did you give millimetres? 170.0 mm = 0.17 m"),
    ("cadence_rpm = 60.0", "cadence_rpm = -10", "cadence_rpm = -10.0: must be >= 0"),
    ("gravity = 9.81", "gravity = 9.81\nwind = 3", "[environment] unknown key 'wind'"),
    ("[environment]", '[pedal_forces]\nfile = "nowhere.csv"\n[environment]', "nowhere.csv not found"),
    ("crank_mass    = 0.0", "crank_mass = -2.0", "crank_mass = -2.0: must not be negative"),
    ("foot_angle  = [", "foot_angle  = [1.0, ", "expected [A1, A2, A3]"),
]


@pytest.mark.parametrize("old,new,message", BAD, ids=[b[2][:30] for b in BAD])
def test_invalid_config_raises_one_line_error_naming_file_and_key(tmp_path, old, new, message):
    assert old in BASE
    path = _write(tmp_path, BASE.replace(old, new, 1))
    with pytest.raises(ConfigError) as info:
        load_config(path)
    text = str(info.value)
    assert message in text
    assert text.startswith(str(path)) and "\n" not in text


def test_unreadable_toml_names_its_line(tmp_path):
    path = _write(tmp_path, BASE.replace("[motion]", "[motion\n"))
    with pytest.raises(ConfigError, match=r"not valid TOML: .*line \d+"):
        load_config(path)


def test_missing_config_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="config file not found"):
        load_config(tmp_path / "nope.toml")


def test_python_face_of_conventions(tmp_path):
    config = pedaling.load_config(DEFAULT_CONFIG)
    result = pedaling.solve(config, solver="reference")
    assert result["M_knee_R"].shape == (361,)
    result.to_csv(tmp_path / "out.csv")
    header = (tmp_path / "out.csv").read_text().splitlines()[0].split(",")
    assert header[:len(pedaling.COLUMNS)] == list(pedaling.COLUMNS)
    assert header[len(pedaling.COLUMNS):] == [f"P_{j}" for j in ("crank", "hip_R", "knee_R", "ankle_R",
                                                                "hip_L", "knee_L", "ankle_L")] + ["crank_power"]
    assert math.isclose(result["crank_angle_deg"][-1], 360.0)
