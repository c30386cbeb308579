#!/usr/bin/env python3
"""Copy the Rajagopal walking trial from ../shared/data/rajagopal-walk into
fixtures/rajagopal-walk/, trimmed to what the tests use.

Standard library only; every kept number is exactly as the source wrote it. Run from the
repository root:

    python3 scripts/trim_rajagopal_walk.py ../shared/data

* `ik_walk.mot`: every frame, the time and the right-leg coordinates (knee_angle_r_beta is in
  radians, as OpenSim writes coupled coordinates, though the header says inDegrees=yes);
* `id_walk.sto`: every frame, the time, the right-leg moments and knee_angle_r_beta_force;
* `grf_walk.mot`: every 10th sample (200 Hz), the time and both feet's force vectors;
* `grf_walk.xml`: the ExternalLoads setup, unchanged;
* `emg_walk_envelopes.csv`: every 20th sample (100 Hz) of the distribution's envelopes;
* `emg_walk_raw_2000Hz.csv`: the 10 raw EMG channels (2 kHz, A/D counts), unchanged (the
  envelope pipeline needs every sample; 240 kB).

`emg_mapping.json` beside them is written by hand: channel → MTUs as the data's README pairs them.

It is the record of how fixtures/rajagopal-walk/ was made; nothing in the build runs it.
"""
import sys
from pathlib import Path

LEG = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "knee_angle_r_beta",
       "ankle_angle_r", "subtalar_angle_r", "mtp_angle_r"]
MOMENTS = [f"{c}_moment" for c in LEG if c != "knee_angle_r_beta"] + ["knee_angle_r_beta_force"]
GRF = [f"ground_force_{s}_v{a}" for s in "rl" for a in "xyz"]


def storage(source: Path, target: Path, keep, step):
    lines = source.read_text().splitlines()
    end = lines.index("endheader")
    labels = lines[end + 1].split("\t")
    columns = [labels.index("time")] + [labels.index(k) for k in keep]
    rows = lines[end + 2::step]
    header = [l for l in lines[:end] if not l.startswith(("nRows", "nColumns"))]
    header += [f"nRows={len(rows)}", f"nColumns={len(columns)}", "endheader"]
    body = ["\t".join(labels[c] for c in columns)]
    body += ["\t".join(line.split("\t")[c] for c in columns) for line in rows]
    target.write_text("\n".join(header + body) + "\n")


def main(shared: Path):
    source = shared / "rajagopal-walk"
    out = Path(__file__).resolve().parent.parent / "fixtures/rajagopal-walk"
    out.mkdir(parents=True, exist_ok=True)
    storage(source / "ik_walk.mot", out / "ik_walk.mot", LEG, 1)
    storage(source / "id_walk.sto", out / "id_walk.sto", MOMENTS, 1)
    storage(source / "grf_walk.mot", out / "grf_walk.mot", GRF, 10)
    (out / "grf_walk.xml").write_text((source / "grf_walk.xml").read_text())
    lines = (source / "emg_walk_envelopes_pipeline.csv").read_text().splitlines()
    comments = [l for l in lines if l.startswith("#")]
    data = [l for l in lines if not l.startswith("#")]
    raw = "emg_walk_raw_2000Hz.csv"
    (out / raw).write_text((source / raw).read_text())
    (out / "emg_walk_envelopes.csv").write_text(
        "\n".join(comments + [data[0]] + data[1::20]) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
