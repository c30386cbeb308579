#!/usr/bin/env python3
"""OpenSim 4.6's time per pose for the 40 right-leg muscles of the scaled Rajagopal walking
subject: Muscle.getLength and Muscle.computeMomentArm for the pairs the reference spans (the
105 moment arms about hip flexion, adduction, rotation, knee and ankle), on the 1000 random
poses of fixtures/osim/wrap/subject_scaled_walk_random.csv. The peer of benches/osim_wrap.rs.

    python scripts/osim_wrap_peer_timing.py
"""

import csv
import os
import time

import opensim as osim

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
DIR = os.path.join(ROOT, "fixtures", "osim", "wrap")


def main():
    osim.Logger.setLevelString("error")
    model = osim.Model(os.path.join(DIR, "subject_scaled_walk.osim"))
    state = model.initSystem()
    with open(os.path.join(DIR, "subject_scaled_walk_random.csv")) as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    q_names = [h[2:] for h in header if h.startswith("q_")]
    muscles = [model.getMuscles().get(h[2:]) for h in header if h.startswith("L_")]
    coords = model.getCoordinateSet()
    pairs = [h[3:].split("__") for h in header if h.startswith("MA_")]
    pairs = [(model.getMuscles().get(m), coords.get(c)) for m, c in pairs]
    poses = [[float(x) for x in row[: len(q_names)]] for row in rows]
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for pose in poses:
            for name, value in zip(q_names, pose):
                coords.get(name).setValue(state, value, False)
            model.realizePosition(state)
            for m in muscles:
                m.getLength(state)
            for m, c in pairs:
                m.computeMomentArm(state, c)
        best = min(best, (time.perf_counter() - t0) / len(poses))
    print(f"OpenSim {osim.GetVersion()}: {1e3 * best:.2f} ms per pose "
          f"({len(muscles)} lengths + {len(pairs)} computeMomentArm), best of 3 passes over {len(poses)} poses")


if __name__ == "__main__":
    main()
