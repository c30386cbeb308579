#!/usr/bin/env python3
"""OpenSim 4.6's muscle equilibrium, the peer of the `Thelen2003 static equilibrium` group of
`cargo bench -p impulso-benches --bench hill`: `Model.equilibrateMuscles` for all 92 muscles of
fixtures/models/gait2392_thelen2003muscle.osim, every activation set to 0.5 and every speed 0
(a static equilibrium, as Impulso's `Mtu::static_equilibrium`), at the walk36 poses of the right
leg (fixtures/ceinmsrt-lowerlimb/walk36/ik.sto, one frame after the other; the other coordinates
at their defaults). Only `equilibrateMuscles` is timed, not setting the pose.

    python scripts/peers/opensim_equilibrium.py [REPEATS]

Prints the best and the median wall time over REPEATS poses (default 200); the CPU time too.
"""

import math
import statistics
import sys
import time
from pathlib import Path

import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parent))
from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent.parent
MODEL = ROOT / "fixtures/models/gait2392_thelen2003muscle.osim"
IK = ROOT / "fixtures/ceinmsrt-lowerlimb/walk36/ik.sto"
DOFS = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r",
        "subtalar_angle_r"]


def read_poses(frames):
    """The first `frames` right-leg poses of walk36, radians."""
    lines = IK.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "endheader") + 1
    labels = lines[start].split()
    columns = [labels.index(d) for d in DOFS]
    rows = [list(map(float, line.split())) for line in lines[start + 1:start + 1 + frames]]
    return [[math.radians(r[c]) for c in columns] for r in rows]


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("warn")
    model = osim.Model(str(MODEL))
    state = model.initSystem()
    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        muscles.get(i).setActivation(state, 0.5)
    coordinates = [model.getCoordinateSet().get(d) for d in DOFS]
    poses = read_poses(repeats)
    model.equilibrateMuscles(state)  # warm up
    times = []
    cpu = 0.0
    for pose in poses:
        for c, q in zip(coordinates, pose):
            c.setValue(state, q, False)
        model.realizePosition(state)
        cpu0 = time.process_time()
        start = time.perf_counter()
        model.equilibrateMuscles(state)
        times.append(time.perf_counter() - start)
        cpu += time.process_time() - cpu0
    cpu /= len(poses)
    best, median = min(times), statistics.median(times)
    print(f"OpenSim {osim.__version__}: equilibrateMuscles, {muscles.getSize()} muscles: "
          f"best {best * 1e3:.3f} ms, median {median * 1e3:.3f} ms, CPU {cpu * 1e3:.3f} ms "
          f"({repeats} walk36 poses)")
    record(f"opensim/equilibrateMuscles {muscles.getSize()}", median, f"OpenSim {osim.__version__}",
           f"median of {repeats} walk36 poses, best {best * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
