"""OpenSim 4.6's StaticOptimization on Park et al.'s model and optimal cycle, for the muscle tests:
each frame's own moment arms, capacities, bounds, activations and the joint moments it met."""

from __future__ import annotations

from pathlib import Path

import numpy as np

COORDINATES = ("hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l", "crank_angle")
LEG = ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")


def _read_sto(path: Path) -> dict:
    lines = path.read_text().splitlines()
    top = lines.index("endheader")
    names = lines[top + 1].split("\t")
    data = np.array([[float(x) for x in line.split("\t")] for line in lines[top + 2:] if line.strip()])
    return {n: data[:, k] for k, n in enumerate(names)}


def run_static_optimization(opensim, park: Path, folder: Path) -> list[dict]:
    """[{A (3, 9) [N·m], b (3,) [N·m], a (9,), lower}] per frame of the right leg."""
    model = opensim.Model(str(park / "Pedaling_Model.osim"))
    for c in COORDINATES:  # reserves: 1 N·m on the legs (as pedaling's default), 1000 N·m on the crank
        reserve = opensim.CoordinateActuator(c)
        reserve.setName(f"reserve_{c}")
        reserve.setOptimalForce(1000.0 if c == "crank_angle" else 1.0)
        reserve.setMinControl(-1e6)
        reserve.setMaxControl(1e6)
        model.addForce(reserve)
    model.finalizeConnections()
    model.printToXML(str(folder / "model.osim"))
    states = _read_sto(park / "N31_Equal_Optimal_States.sto")
    rows = np.column_stack([states["time"]] + [states[c] for c in COORDINATES])
    with open(folder / "coordinates.sto", "w") as f:
        f.write(f"coordinates\nversion=1\nnRows={len(rows)}\nnColumns={rows.shape[1]}\ninDegrees=no\nendheader\n")
        f.write("\t".join(("time",) + COORDINATES) + "\n")
        for row in rows:
            f.write("\t".join(repr(float(v)) for v in row) + "\n")
    tool = opensim.AnalyzeTool()
    tool.setModelFilename(str(folder / "model.osim"))
    tool.setName("so")
    tool.setCoordinatesFileName(str(folder / "coordinates.sto"))
    tool.setLowpassCutoffFrequency(-1)
    tool.setInitialTime(float(rows[0, 0]))
    tool.setFinalTime(float(rows[-1, 0]))
    tool.setResultsDir(str(folder))
    so = opensim.StaticOptimization()
    so.setStartTime(float(rows[0, 0]))
    so.setEndTime(float(rows[-1, 0]))
    so.setUseModelForceSet(True)
    so.setActivationExponent(2)
    so.setUseMusclePhysiology(True)
    so.setConvergenceCriterion(1e-10)
    so.setMaxIterations(1000)
    tool.getAnalysisSet().cloneAndAppend(so)
    tool.printToXML(str(folder / "setup.xml"))
    opensim.AnalyzeTool(str(folder / "setup.xml")).run()
    activations = _read_sto(folder / "so_StaticOptimization_activation.sto")
    forces = _read_sto(folder / "so_StaticOptimization_force.sto")
    # the state it saw: the coordinates through the tool's own quintic GCV splines
    splines = opensim.GCVSplineSet(5, opensim.Storage(str(folder / "coordinates.sto")))
    model = opensim.Model(str(folder / "model.osim"))
    state = model.initSystem()
    coords, muscles = model.getCoordinateSet(), model.getMuscles()
    right = [muscles.get(i).getName() for i in range(muscles.getSize()) if "_r" in muscles.get(i).getName()]
    frames = []
    for k, t in enumerate(activations["time"]):
        for c in COORDINATES:
            spline = splines.get(c)
            coords.get(c).setValue(state, spline.calcValue(opensim.Vector(1, float(t))), False)
            # the spline's slope by a central difference (its calcDerivative takes a SWIG
            # std::vector<int>, which ezc3d's SWIG module, once loaded, shadows)
            h = 1e-6
            slope = (spline.calcValue(opensim.Vector(1, float(t) + h)) - spline.calcValue(opensim.Vector(1, float(t) - h))) / (2 * h)
            coords.get(c).setSpeedValue(state, slope)
        model.realizeVelocity(state)
        A = np.array([[muscles.get(m).computeMomentArm(state, coords.get(c)) * muscles.get(m).calcInextensibleTendonActiveFiberForce(state, 1.0)
                       for m in right] for c in LEG])
        a = np.array([activations[m][k] for m in right])
        tau = np.array([forces[f"reserve_{c}"][k] for c in LEG])
        frames.append({"A": A, "b": A @ a + tau, "a": a, "lower": muscles.get(right[0]).getMinControl()})
    return frames
