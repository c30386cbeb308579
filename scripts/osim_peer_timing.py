#!/usr/bin/env python3
"""Times OpenSim 4.6 on the work `cargo bench -p impulso-benches --bench osim` times Impulso on:
one frame of the 34 gait2392 right-leg MTU lengths and their 96 spanned moment arms, on the
walk36 poses of fixtures/ceinmsrt-lowerlimb/walk36/ik.sto.

Run with the reference venv (opensim 4.6 from PyPI):
    python scripts/osim_peer_timing.py [FRAMES]

Prints wall and CPU time per frame for
  (a) set the 6 DOFs + realizePosition + 34 lengths,
  (b) (a) + the 96 spanned moment arms by Muscle.computeMomentArm,
  (c) (a) + all 34 x 6 moment arms by central differences of the lengths (12 more
      realisations, h = 1e-6 rad).
No number printed here is used by any test; it is the peer of the benchmark.
"""

import math
import os
import sys
import time

import opensim as osim

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers"))
from record import record  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
MODEL = os.path.join(ROOT, "fixtures/models/gait2392_thelen2003muscle.osim")
IK = os.path.join(ROOT, "fixtures/ceinmsrt-lowerlimb/walk36/ik.sto")
DOFS = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r", "subtalar_angle_r"]
MTUS = [
    "add_brev_r", "add_long_r", "add_mag1_r", "add_mag2_r", "add_mag3_r", "bifemlh_r", "bifemsh_r",
    "lat_gas_r", "med_gas_r", "glut_max1_r", "glut_max2_r", "glut_max3_r", "glut_med1_r",
    "glut_med2_r", "glut_med3_r", "glut_min1_r", "glut_min2_r", "glut_min3_r", "grac_r",
    "per_brev_r", "per_long_r", "per_tert_r", "rect_fem_r", "sar_r", "semimem_r", "semiten_r",
    "soleus_r", "tfl_r", "tib_ant_r", "vas_int_r", "vas_lat_r", "vas_med_r", "iliacus_r", "psoas_r",
]


def read_poses(path, frames):
    with open(path) as f:
        lines = f.read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 1
    labels = lines[start].split()
    rows = [list(map(float, l.split())) for l in lines[start + 1 : start + 1 + frames]]
    cols = [labels.index(d) for d in DOFS]
    return [[math.radians(r[c]) for c in cols] for r in rows]


def main():
    frames = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    osim.Logger.removeFileSink()  # no opensim.log beside the fixtures
    model = osim.Model(MODEL)
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(d) for d in DOFS]
    muscles = [model.getMuscles().get(m) for m in MTUS]
    poses = read_poses(IK, frames)

    # The 96 spanned pairs: nonzero moment arm somewhere on a few poses.
    spanned = []
    for mi, m in enumerate(muscles):
        for ci, c in enumerate(coords):
            worst = 0.0
            for pose in poses[:: max(1, len(poses) // 10)]:
                for cc, v in zip(coords, pose):
                    cc.setValue(state, v, False)
                model.realizePosition(state)
                worst = max(worst, abs(m.computeMomentArm(state, c)))
            if worst > 1e-12:
                spanned.append((mi, ci))
    print(f"spanned pairs: {len(spanned)}")

    def set_pose(pose):
        for c, v in zip(coords, pose):
            c.setValue(state, v, False)
        model.realizePosition(state)

    def lengths():
        return [m.getLength(state) for m in muscles]

    def case_a(pose):
        set_pose(pose)
        lengths()

    def case_b(pose):
        set_pose(pose)
        lengths()
        for mi, ci in spanned:
            muscles[mi].computeMomentArm(state, coords[ci])

    def case_c(pose):
        set_pose(pose)
        lengths()
        h = 1e-6
        for ci, c in enumerate(coords):
            q = pose[ci]
            c.setValue(state, q + h, False)
            model.realizePosition(state)
            plus = lengths()
            c.setValue(state, q - h, False)
            model.realizePosition(state)
            minus = lengths()
            c.setValue(state, q, False)
            _ = [-(p - m) / (2 * h) for p, m in zip(plus, minus)]
        model.realizePosition(state)

    for name, key, case, n in [
        ("(a) 6 DOFs + realizePosition + 34 lengths", "34 lengths", case_a, frames),
        ("(b) (a) + 96 computeMomentArm", "34 lengths + 96 computeMomentArm", case_b,
         max(20, frames // 10)),
        ("(c) (a) + 34x6 moment arms by central differences",
         "34 lengths + moment arms by central differences", case_c, frames),
    ]:
        wall0, cpu0 = time.perf_counter(), time.process_time()
        for pose in poses[:n]:
            case(pose)
        wall = (time.perf_counter() - wall0) / n * 1e6
        cpu = (time.process_time() - cpu0) / n * 1e6
        print(f"{name}: {wall:.1f} us/frame wall, {cpu:.1f} us/frame CPU ({n} frames)")
        record(f"opensim/{key} per frame", wall * 1e-6, f"OpenSim {osim.__version__}",
               f"mean wall time over {n} walk36 frames; CPU {cpu:.1f} us")


if __name__ == "__main__":
    main()
