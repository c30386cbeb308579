#!/usr/bin/env python3
"""Copy the real data the project uses from ../shared/data into fixtures/, trimmed.

Standard library only. The trimming keeps every number exactly as its source file wrote it
(the same text token), drops the columns the project does not use (left leg, pelvis, lumbar)
and the padding whitespace. Run from the repository root:

    python3 scripts/trim_fixtures.py ../shared/data

It is the record of how fixtures/ was made; nothing in the build runs it.
"""
import shutil
import sys
from pathlib import Path

RIGHT_DOFS = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r",
              "knee_angle_r", "ankle_angle_r", "subtalar_angle_r"]
GRF_RIGHT = ["ground_force_vx", "ground_force_vy", "ground_force_vz",
             "ground_force_px", "ground_force_py", "ground_force_pz",
             "ground_torque_y"]  # torque_x and torque_z are identically zero


def trim_storage(src: Path, dst: Path, keep):
    """Keep `time` and the columns in `keep` (None: all), rewrite nColumns, strip padding."""
    lines = src.read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    labels_at = next(i for i in range(end + 1, len(lines)) if lines[i].strip())
    labels = lines[labels_at].split()
    wanted = labels[1:] if keep is None else keep
    missing = [c for c in wanted if c not in labels]
    if missing:
        raise SystemExit(f"{src}: missing columns {missing}")
    idx = [0] + [labels.index(c) for c in wanted]
    out = []
    for l in lines[:end + 1]:
        key = l.split("=")[0].strip()
        out.append(f"nColumns={len(idx)}" if key == "nColumns" else l.rstrip())
    out.append("\t".join(labels[i] for i in idx))
    for l in lines[labels_at + 1:]:
        fields = l.split()
        if fields:
            out.append("\t".join(fields[i] for i in idx))
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_text("\n".join(out) + "\n")


def main(data: Path):
    root = Path(__file__).resolve().parent.parent / "fixtures"
    rt = data / "ceinmsrt-lowerlimb"
    out = root / "ceinmsrt-lowerlimb"
    for trial in ["walk36", "walk45", "run81"]:
        d = rt / "data" / trial
        trim_storage(d / "ik.sto", out / trial / "ik.sto", RIGHT_DOFS)
        trim_storage(d / "id.sto", out / trial / "id.sto", [f"{q}_moment" for q in RIGHT_DOFS])
        trim_storage(d / "emgFilt.sto", out / trial / "emgFilt.sto", None)
        trim_storage(d / "XLD.mot", out / trial / "XLD.mot", GRF_RIGHT)
    for name in ["LICENSE"]:
        shutil.copy(rt / name, out / name)
    for name in ["subjectCalibrated.xml", "gait2392_simbody_marker_ankle_knee_hip_r.xml"]:
        shutil.copy(rt / "data" / name, out / name)
    shutil.copytree(rt / "SplineCoeff", out / "SplineCoeff", dirs_exist_ok=True)

    models = root / "models"
    models.mkdir(parents=True, exist_ok=True)
    shutil.copy(data / "opensim-models/Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim",
                models / "gait2392_thelen2003muscle.osim")

    ref = root / "opensim-reference"
    ref.mkdir(parents=True, exist_ok=True)
    for name in ["README.md", "meta.json", "muscle_params_gait2392.csv",
                 "mtu_spanning_gait2392.csv", "mtu_sweep1d_gait2392.csv",
                 "mtu_grid_kneeankle_gait2392.csv",
                 "mtu_walk36_first10s_gait2392generic.csv",
                 "equilibrium_thelen2003_gait2392.csv"]:
        shutil.copy(data / "opensim-reference" / name, ref / name)

    # The hip-knee grid, trimmed to hip rotation -30, 0 and +30 degrees (882 of 1470 poses).
    grid = (data / "opensim-reference/mtu_grid_hipknee_gait2392.csv").read_text().splitlines()
    col = grid[0].split(",").index("q_hiprot_deg")
    kept = [grid[0]] + [l for l in grid[1:] if float(l.split(",")[col]) in (-30.0, 0.0, 30.0)]
    (ref / "mtu_grid_hipknee_gait2392.csv").write_text("\n".join(kept) + "\n")

    ce = root / "ceinms-reference"
    for sub in ["inputs", "outputs-stiff"]:
        shutil.copytree(data / "ceinms-reference" / sub, ce / sub, dirs_exist_ok=True)
    shutil.copy(data / "ceinms-reference/README.md", ce / "README.md")
    # Normalised fibre velocities are fibre velocities over v_max * l_opt: not shipped.
    (ce / "outputs-stiff/NormFiberVelocities.sto").unlink()
    for p in root.rglob("*"):
        if p.is_file():
            p.chmod(0o644)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/data"))
