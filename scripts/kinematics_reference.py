#!/usr/bin/env python3
"""OpenSim 4.6 reference numbers for impulso-kinematics (nothing here is computed by Impulso).

1. `fixtures/kinematics/ceinmsrt_nodes_gait2392.csv`: the generic gait2392 MTU lengths at the
   grid nodes of the four CEINMS-RT coefficient files (`fixtures/ceinmsrt-lowerlimb/SplineCoeff`),
   i.e. a + j·(b − a)/n for the bounds a, b and interval counts n written in each file, every
   other coordinate at 0. Fitting these with CEINMS-RT's end conditions must give back the
   coefficients the files hold (the test `ceinms_rt_fit_reproduces_the_shipped_coefficients`).
2. `fixtures/kinematics/walk36_MuscleAnalysis_{Length,MomentArm_<coord>}.sto`: a real
   OpenSim MuscleAnalysis (AnalyzeTool) of the first 0.2 s of walk36 with the generic model,
   34 right-leg MTUs and the 6 right-leg coordinates: the file layout `impulso kinematics` reads
   and writes.

Run from the repository root with the reference venv (opensim 4.6 from PyPI):

    python scripts/kinematics_reference.py ../shared/data
"""
import math
import shutil
import sys
import tempfile
from pathlib import Path

import opensim as osim

ROOT = Path(__file__).resolve().parent.parent
FIX = ROOT / "fixtures"
OUT = FIX / "kinematics"
DOFS = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r",
        "knee_angle_r", "ankle_angle_r", "subtalar_angle_r"]
MTUS = ["add_brev_r", "add_long_r", "add_mag1_r", "add_mag2_r", "add_mag3_r", "bifemlh_r",
        "bifemsh_r", "lat_gas_r", "med_gas_r", "glut_max1_r", "glut_max2_r", "glut_max3_r",
        "glut_med1_r", "glut_med2_r", "glut_med3_r", "glut_min1_r", "glut_min2_r", "glut_min3_r",
        "grac_r", "per_brev_r", "per_long_r", "per_tert_r", "rect_fem_r", "sar_r", "semimem_r",
        "semiten_r", "soleus_r", "tfl_r", "tib_ant_r", "vas_int_r", "vas_lat_r", "vas_med_r",
        "iliacus_r", "psoas_r"]


def read_ceinms_rt(path):
    lines = path.read_text().splitlines()
    n_dof = int(lines[1].split()[1])
    axes = []
    for i in range(n_dof):
        name, lower, upper, n = lines[3 + i].split()
        axes.append((name, float(lower), float(upper), int(n)))
    muscles = lines[4 + n_dof].split()
    return axes, muscles


def node_lengths(model_path):
    model = osim.Model(str(model_path))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = model.getMuscles()
    files = sorted((FIX / "ceinmsrt-lowerlimb" / "SplineCoeff").glob("*.bin"))
    all_muscles = []
    tasks = []
    for f in files:
        axes, names = read_ceinms_rt(f)
        tasks.append((f.name, axes))
        all_muscles += [m for m in names if m not in all_muscles]
    rows = []
    for fname, axes in tasks:
        grids = [[lo + j * (hi - lo) / n for j in range(n + 1)] for (_, lo, hi, n) in axes]
        # The first axis varies fastest, as CEINMS-RT orders its coefficients.
        def rec(d, acc):
            if d < 0:
                yield dict(acc)
                return
            for v in grids[d]:
                acc[axes[d][0]] = v
                yield from rec(d - 1, acc)
        for pose in rec(len(axes) - 1, {}):
            for c in range(coords.getSize()):
                coords.get(c).setValue(state, 0.0, False)
            for name, value in pose.items():
                coords.get(name).setValue(state, value, False)
            model.realizePosition(state)
            lengths = [muscles.get(m).getLength(state) for m in all_muscles]
            rows.append([fname] + [pose.get(d, 0.0) for d in DOFS] + lengths)
    header = ["file"] + [f"q_{d}_rad" for d in DOFS] + [f"L_{m}" for m in all_muscles]
    text = ",".join(header) + "\n" + "".join(
        ",".join([r[0]] + [repr(float(v)) for v in r[1:]]) + "\n" for r in rows)
    (OUT / "ceinmsrt_nodes_gait2392.csv").write_text(text)
    print(f"{len(rows)} node poses, {len(all_muscles)} muscles")


def muscle_analysis(model_path, ik_path):
    work = Path(tempfile.mkdtemp())
    model = osim.Model(str(model_path))
    tool = osim.AnalyzeTool()
    tool.setModelFilename(str(model_path))
    tool.setName("walk36")
    tool.setCoordinatesFileName(str(ik_path))
    tool.setLowpassCutoffFrequency(-1)
    tool.setInitialTime(0.0)
    tool.setFinalTime(0.2)
    tool.setResultsDir(str(work))
    analysis = osim.MuscleAnalysis()
    analysis.setModel(model)
    muscles = osim.ArrayStr()
    for m in MTUS:
        muscles.append(m)
    analysis.setMuscles(muscles)
    coordinates = osim.ArrayStr()
    for c in DOFS:
        coordinates.append(c)
    analysis.setCoordinates(coordinates)
    analysis.setComputeMoments(True)
    analysis.setStartTime(0.0)
    analysis.setEndTime(0.2)
    tool.getAnalysisSet().cloneAndAppend(analysis)
    # Written as a setup file and run from it, as the GUI and the command line tool do.
    setup = work / "setup_analyze.xml"
    tool.printToXML(str(setup))
    osim.AnalyzeTool(str(setup), True).run()
    wanted = ["Length"] + [f"MomentArm_{c}" for c in DOFS]
    for w in wanted:
        src = work / f"walk36_MuscleAnalysis_{w}.sto"
        shutil.copy(src, OUT / src.name)
    print("MuscleAnalysis files:", len(wanted))


def main(data):
    OUT.mkdir(parents=True, exist_ok=True)
    model = data / "opensim-models" / "Models" / "Gait2392_Simbody" / "gait2392_thelen2003muscle.osim"
    node_lengths(model)
    muscle_analysis(model, FIX / "ceinmsrt-lowerlimb" / "walk36" / "ik.sto")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/data"))
