#!/usr/bin/env python3
"""OpenSim 4.6's Millard2012EquilibriumMuscle static equilibrium on the scaled Rajagopal subject,
the reference of impulso-hill's `Millard2012` curve set.

    /tmp/osim-venv/bin/python scripts/millard_equilibrium_reference.py

Reads `fixtures/osim/wrap/subject_scaled_walk.osim` (the 40 right-leg muscles of the scaled
walking subject, `rajagopal-walk/subject_scaled_walk.osim` trimmed) and writes, in
`fixtures/hill/`:

* `millard2012_params_subject_scaled_walk.csv`: each muscle's parameters as OpenSim holds them
  after `initSystem` (the curve properties in use: OpenSim's damped-model adjustments applied,
  the fitted defaults of the passive and tendon curves filled in);
* `millard2012_equilibrium_subject_scaled_walk.csv`: 18 right-leg poses (10 frames of
  `ik_walk.mot` and 8 extreme poses) x 8 activations x 40 muscles: `setActivation` on every
  muscle, every speed 0, `Model.equilibrateMuscles`, then the MTU length, fibre length,
  pennation angle and tendon force, to 13 significant digits. A muscle with `ignore_tendon_compliance` is solved by OpenSim as rigid.

The fibre damping is the model file's (0.1 in every muscle): with all speeds 0 the damping force
is 0, but the damping switches OpenSim to its damped model, which sets the active force-length
curve's minimum value and the force-velocity curve's end slopes to 0.
"""

import math
from pathlib import Path

import opensim as osim

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "fixtures/osim/wrap/subject_scaled_walk.osim"
IK = ROOT / "fixtures/osim/wrap/subject_scaled_walk_walk.csv"
OUT = ROOT / "fixtures/hill"
ACTIVATIONS = [0.01, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
LEG = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r",
       "subtalar_angle_r", "mtp_angle_r"]
# Extreme poses (degrees): deep flexions and extensions, where fibres reach their passive range
# or their minimum length and tendons go slack.
EXTREMES = [
    {"hip_flexion_r": 100, "knee_angle_r": 10},
    {"hip_flexion_r": -25, "knee_angle_r": 0, "ankle_angle_r": 25},
    {"hip_flexion_r": 0, "knee_angle_r": 120, "ankle_angle_r": -45},
    {"hip_flexion_r": 90, "knee_angle_r": 120, "ankle_angle_r": 20},
    {"hip_adduction_r": -40, "hip_rotation_r": 35},
    {"hip_adduction_r": 20, "hip_rotation_r": -35, "ankle_angle_r": -40},
    {"knee_angle_r": 60, "ankle_angle_r": 30, "subtalar_angle_r": 20},
    {"hip_flexion_r": 45, "knee_angle_r": 90, "subtalar_angle_r": -20, "mtp_angle_r": 30},
]


def walk_poses(every):
    """Right-leg poses (radians) of the walking trial, from the wrap fixture's IK columns."""
    lines = IK.read_text().splitlines()
    labels = lines[0].split(",")
    poses = []
    for line in lines[1::every]:
        values = dict(zip(labels, line.split(",")))
        poses.append({c: float(values["q_" + c]) for c in LEG if "q_" + c in values})
    return poses


def coupled(model, pose):
    """Adds the coupled coordinates (knee_angle_r_beta) from the model's couplers."""
    out = dict(pose)
    constraints = model.getConstraintSet()
    for i in range(constraints.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(constraints.get(i))
        if c is None:
            continue
        independent = c.getIndependentCoordinateNames().get(0)
        if independent in out:
            scale = float(c.getPropertyByName("scale_factor").toString())
            out[c.getDependentCoordinateName()] = scale * c.getFunction().calcValue(
                osim.Vector(1, out[independent]))
    return out


def params_row(m):
    fal = m.getActiveForceLengthCurve()
    fv = m.getForceVelocityCurve()
    fpe = m.getFiberForceLengthCurve()
    fse = m.getTendonForceLengthCurve()
    return {
        "name": m.getName(),
        "max_isometric_force": m.getMaxIsometricForce(),
        "optimal_fiber_length": m.getOptimalFiberLength(),
        "tendon_slack_length": m.getTendonSlackLength(),
        "pennation_angle_at_optimal": m.getPennationAngleAtOptimalFiberLength(),
        "max_contraction_velocity": m.getMaxContractionVelocity(),
        "fiber_damping": m.getFiberDamping(),
        "ignore_tendon_compliance": int(m.get_ignore_tendon_compliance()),
        "maximum_pennation_angle": m.get_maximum_pennation_angle(),
        "minimum_fiber_length": m.getMinimumFiberLength(),
        "min_norm_active_fiber_length": fal.getMinActiveFiberLength(),
        "transition_norm_fiber_length": fal.getTransitionFiberLength(),
        "max_norm_active_fiber_length": fal.getMaxActiveFiberLength(),
        "shallow_ascending_slope": fal.getShallowAscendingSlope(),
        "minimum_value": fal.getMinValue(),
        "concentric_slope_at_vmax": fv.getConcentricSlopeAtVmax(),
        "concentric_slope_near_vmax": fv.getConcentricSlopeNearVmax(),
        "isometric_slope": fv.getIsometricSlope(),
        "eccentric_slope_at_vmax": fv.getEccentricSlopeAtVmax(),
        "eccentric_slope_near_vmax": fv.getEccentricSlopeNearVmax(),
        "max_eccentric_velocity_force_multiplier": fv.getMaxEccentricVelocityForceMultiplier(),
        "concentric_curviness": fv.getConcentricCurviness(),
        "eccentric_curviness": fv.getEccentricCurviness(),
        "passive_strain_at_zero_force": fpe.getStrainAtZeroForce(),
        "passive_strain_at_one_norm_force": fpe.getStrainAtOneNormForce(),
        "passive_stiffness_at_low_force": fpe.getStiffnessAtLowForceInUse(),
        "passive_stiffness_at_one_norm_force": fpe.getStiffnessAtOneNormForceInUse(),
        "passive_curviness": fpe.getCurvinessInUse(),
        "tendon_strain_at_one_norm_force": fse.getStrainAtOneNormForce(),
        "tendon_stiffness_at_one_norm_force": fse.getStiffnessAtOneNormForceInUse(),
        "tendon_norm_force_at_toe_end": fse.getNormForceAtToeEndInUse(),
        "tendon_curviness": fse.getCurvinessInUse(),
    }


def fmt(v):
    """Text as is, integers exact, reals to 13 significant digits (far below the 1e-6 tested)."""
    if isinstance(v, str):
        return v
    if isinstance(v, int):
        return str(v)
    return f"{v:.13g}"


def write_csv(path, header_comment, rows):
    keys = list(rows[0].keys())
    with open(path, "w") as f:
        f.write(f"# {header_comment}\n")
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join(fmt(v) for v in r.values()) + "\n")


def main():
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    model = osim.Model(str(MODEL))
    state = model.initSystem()
    ms = model.getMuscles()
    muscles = [osim.Millard2012EquilibriumMuscle.safeDownCast(ms.get(i)) for i in range(ms.getSize())]
    assert all(m is not None for m in muscles) and len(muscles) == 40
    write_csv(OUT / "millard2012_params_subject_scaled_walk.csv",
              f"OpenSim {osim.__version__}: Millard2012EquilibriumMuscle parameters in use after "
              f"initSystem, fixtures/osim/wrap/subject_scaled_walk.osim (scripts/millard_equilibrium_reference.py)",
              [params_row(m) for m in muscles])
    poses = walk_poses(12)
    poses += [{c: math.radians(v) for c, v in p.items()} for p in EXTREMES]
    cs = model.getCoordinateSet()
    rows = []
    for p, pose in enumerate(poses):
        full = {c: 0.0 for c in LEG}
        full.update(pose)
        full = coupled(model, full)
        for a in ACTIVATIONS:
            for name, value in full.items():
                cs.get(name).setValue(state, value, False)
                cs.get(name).setSpeedValue(state, 0.0)
            for m in muscles:
                m.setActivation(state, a)
            model.equilibrateMuscles(state)
            model.realizeDynamics(state)
            for m in muscles:
                rows.append({
                    "pose": p,
                    "name": m.getName(),
                    "activation": a,
                    "mtu_length_m": m.getLength(state),
                    "fiber_length_m": m.getFiberLength(state),
                    "pennation_angle_rad": m.getPennationAngle(state),
                    "tendon_force_N": m.getTendonForce(state),
                })
    write_csv(OUT / "millard2012_equilibrium_subject_scaled_walk.csv",
              f"OpenSim {osim.__version__}: equilibrateMuscles, all speeds 0, {len(poses)} poses x "
              f"{len(ACTIVATIONS)} activations x 40 muscles of fixtures/osim/wrap/subject_scaled_walk.osim "
              f"(scripts/millard_equilibrium_reference.py)", rows)
    print(f"{len(rows)} rows")


if __name__ == "__main__":
    main()
