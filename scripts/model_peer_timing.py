#!/usr/bin/env python3
"""Times OpenSim 4.6's own muscle analysis of a trial, the peer of `impulso run` and of
`cargo bench -p impulso-benches --bench model`: an AnalyzeTool with a MuscleAnalysis of the 34
gait2392 right-leg MTUs (lengths, fibre lengths and velocities, forces from OpenSim's muscle
equilibrium, moment arms and moments about the 6 right-leg DOFs) along
fixtures/ceinmsrt-lowerlimb/walk36/ik.sto, with the generic gait2392 model, as the GUI and the
command-line tool run it (from a setup file).

Run with the reference venv (opensim 4.6 from PyPI):
    python scripts/model_peer_timing.py [SECONDS]

SECONDS of the trial, from t = 0 (default 10; the whole trial is 60.96 s). Prints the wall and
CPU time of the run and per frame. No number printed here is used by any test.
"""

import shutil
import sys
import tempfile
import time
from pathlib import Path

import opensim as osim

sys.path.insert(0, str(Path(__file__).resolve().parent / "peers"))
from record import record  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "fixtures/models/gait2392_thelen2003muscle.osim"
IK = ROOT / "fixtures/ceinmsrt-lowerlimb/walk36/ik.sto"
DOFS = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r", "subtalar_angle_r"]
MTUS = [
    "add_brev_r", "add_long_r", "add_mag1_r", "add_mag2_r", "add_mag3_r", "bifemlh_r", "bifemsh_r",
    "lat_gas_r", "med_gas_r", "glut_max1_r", "glut_max2_r", "glut_max3_r", "glut_med1_r",
    "glut_med2_r", "glut_med3_r", "glut_min1_r", "glut_min2_r", "glut_min3_r", "grac_r",
    "per_brev_r", "per_long_r", "per_tert_r", "rect_fem_r", "sar_r", "semimem_r", "semiten_r",
    "soleus_r", "tfl_r", "tib_ant_r", "vas_int_r", "vas_lat_r", "vas_med_r", "iliacus_r", "psoas_r",
]


def strings(values):
    array = osim.ArrayStr()
    for v in values:
        array.append(v)
    return array


def main():
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("warn")
    work = Path(tempfile.mkdtemp())
    model = osim.Model(str(MODEL))
    tool = osim.AnalyzeTool()
    tool.setModelFilename(str(MODEL))
    tool.setName("walk36")
    tool.setCoordinatesFileName(str(IK))
    tool.setLowpassCutoffFrequency(-1)
    tool.setInitialTime(0.0)
    tool.setFinalTime(seconds)
    tool.setResultsDir(str(work))
    analysis = osim.MuscleAnalysis()
    analysis.setModel(model)
    analysis.setMuscles(strings(MTUS))
    analysis.setCoordinates(strings(DOFS))
    analysis.setComputeMoments(True)
    analysis.setStartTime(0.0)
    analysis.setEndTime(seconds)
    tool.getAnalysisSet().cloneAndAppend(analysis)
    setup = work / "setup_analyze.xml"
    tool.printToXML(str(setup))
    run = osim.AnalyzeTool(str(setup), True)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    run.run()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    lengths = work / "walk36_MuscleAnalysis_Length.sto"
    with open(lengths) as f:
        lines = f.read().splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 2
    frames = len([l for l in lines[start:] if l.strip()])
    written = sorted(p.name for p in work.glob("walk36_MuscleAnalysis_*.sto"))
    shutil.rmtree(work)
    print(f"OpenSim {osim.__version__} AnalyzeTool + MuscleAnalysis, 34 MTUs x 6 DOFs, walk36 0-{seconds} s:")
    print(f"{frames} frames in {wall:.2f} s wall, {cpu:.2f} s CPU; {wall / frames * 1e3:.3f} ms/frame wall, "
          f"{cpu / frames * 1e3:.3f} ms/frame CPU; {len(written)} files")
    record("opensim/muscle analysis per frame", wall / frames, f"OpenSim {osim.__version__}",
           f"AnalyzeTool + MuscleAnalysis, walk36 0-{seconds:g} s ({frames} frames), wall; "
           f"CPU {cpu / frames * 1e3:.3f} ms/frame")


if __name__ == "__main__":
    main()
