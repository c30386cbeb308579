#!/usr/bin/env python3
"""How far OpenSim 4.6's moment arm (`computeMomentArm`) of the scaled Rajagopal subject's
right-leg muscles is from the slope of OpenSim's own length, −∂l/∂q by central differences
(h = 1e-4 rad), about the knee, along the walking trial (every 2nd frame, the poses of
fixtures/osim/wrap/subject_scaled_walk_walk.csv). A spline of the length has the slope as its
moment arm, so this is the part of a spline fit's moment-arm error that no fit of the length
can remove. Prints the worst per muscle.

    python scripts/osim_wrap_slope_vs_moment_arm.py
"""

import csv
import os

import opensim as osim

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
DIR = os.path.join(ROOT, "fixtures", "osim", "wrap")
H = 1e-4


def main():
    osim.Logger.setLevelString("error")
    model = osim.Model(os.path.join(DIR, "subject_scaled_walk.osim"))
    state = model.initSystem()
    with open(os.path.join(DIR, "subject_scaled_walk_walk.csv")) as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    q_names = [h[2:] for h in header if h.startswith("q_")]
    names = [h[2:] for h in header if h.startswith("L_")]
    muscles = [model.getMuscles().get(n) for n in names]
    coords = model.getCoordinateSet()
    knee = coords.get("knee_angle_r")
    beta = coords.get("knee_angle_r_beta")
    # The patella follows the knee through its CoordinateCouplerConstraint.
    coupler = None
    for c in model.getConstraintSet():
        if c.getConcreteClassName() == "CoordinateCouplerConstraint":
            cc = osim.CoordinateCouplerConstraint.safeDownCast(c)
            if cc.getDependentCoordinateName() == "knee_angle_r_beta":
                coupler = cc.getFunction()
    worst = {n: (0.0, 0) for n in names}
    for line, row in enumerate(rows, start=2):
        pose = dict(zip(q_names, (float(x) for x in row[: len(q_names)])))

        def lengths(knee_value):
            for name, value in pose.items():
                if name not in ("knee_angle_r", "knee_angle_r_beta"):
                    coords.get(name).setValue(state, value, False)
            knee.setValue(state, knee_value, False)
            arg = osim.Vector(1, knee_value)
            beta.setValue(state, coupler.calcValue(arg), False)
            model.realizePosition(state)
            return [m.getLength(state) for m in muscles]

        q = pose["knee_angle_r"]
        plus, minus = lengths(q + H), lengths(q - H)
        lengths(q)
        for n, m, lp, lm in zip(names, muscles, plus, minus):
            arm = m.computeMomentArm(state, knee)
            if abs(arm) < 1e-9:
                continue
            slope = -(lp - lm) / (2 * H)
            d = abs(arm - slope)
            if d > worst[n][0]:
                worst[n] = (d, line)
    for n, (d, line) in sorted(worst.items(), key=lambda kv: -kv[1][0]):
        if d > 0:
            print(f"{n:<12} |computeMomentArm − (−∂l/∂q)| about the knee: worst {d:.2e} m (csv line {line})")


if __name__ == "__main__":
    main()
