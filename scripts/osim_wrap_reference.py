#!/usr/bin/env python3
"""OpenSim 4.6 lengths and moment arms of wrapped muscle paths, the reference of impulso-osim's
wrapping tests.

    python scripts/osim_wrap_reference.py [SHARED_DATA]

SHARED_DATA defaults to ../shared/data. Writes into fixtures/osim/wrap/:

  <model>.osim        the model trimmed to what the right leg's paths need (comments, display
                      geometry, markers, contact geometry and every force but the right-leg
                      muscles removed; checked here: the trimmed model gives the full model's
                      lengths and moment arms, bit for bit, at the first 50 poses)
  <model>_random.csv  1000 random right-leg poses (hip flexion, adduction, rotation, knee,
                      ankle uniform in their ranges; knee_angle_r_beta from the model's
                      CoordinateCouplerConstraint, every other coordinate at its default)
  <model>_walk.csv    (the scaled subject only) every 2nd frame of rajagopal-walk/ik_walk.mot:
                      its right-leg coordinates, degrees converted to radians except the
                      coupled knee_angle_r_beta, which OpenSim writes in radians
for <model> = Rajagopal2016, subject_scaled_walk, RajagopalLaiUhlrich2023; and arm26.osim with
arm26_random.csv (1000 random shoulder/elbow poses, every muscle). And
sphere_all.osim, sphere_minus_x.osim with sphere_all_random.csv, sphere_minus_x_random.csv:
fixtures/osim/joints_and_functions.osim with its wrap cylinder made a WrapSphere (quadrant all,
and -x); 500 random knee/ankle/hip poses each, the wrapped muscle's length and moment arms, and
`wraps` (1 when OpenSim's path holds the tangent points). Likewise ellipsoid_hybrid_all,
ellipsoid_midpoint_minus_x, ellipsoid_axial_minus_x (.osim and _random.csv): a rotated
WrapEllipsoid (0.04 0.06 0.03) by each PathWrap method, quadrant all or -x
(`python scripts/osim_wrap_reference.py --surfaces` writes only these, the spheres and the
torus). And torus.osim with torus_random.csv: a model built here (a link on a pin about ground
z, coordinate theta; two WrapTorus on ground, quadrant all and +y) whose five muscles pass
through, outside, across the tube, (+y) over the ring, and (three points: two segments in the
ring's range) outside it again, at 1000 random poses: q_theta,
L_<muscle>, MA_<muscle>__theta and W_<muscle> (1 when OpenSim's path holds tangent points). Also
fixtures/rajagopal-walk/grf_walk_vy.mot: the time and the two vertical forces of
rajagopal-walk/grf_walk.mot, every 10th row, unchanged text (for `impulso stances --foot`).

Columns: q_<coordinate> (rad, the exact values set), L_<muscle> (Muscle.getLength, m) and
MA_<muscle>__<coordinate> (Muscle.computeMomentArm) for the coordinates of hip, knee and ankle
the muscle spans (OpenSim's moment arm above 1e-9 m at some pose). Lengths and moment arms are
written in nanometres, rounded to integers (the files stay small; 0.5 nm is far below the
tested tolerances).

It also prints OpenSim's time per pose for the 40 right-leg muscles of the scaled subject
(lengths + spanned moment arms), the peer figure of `benches/osim_wrap.rs`.
"""

import math
import os
import random
import re
import sys
import time

import opensim as osim

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "fixtures", "osim", "wrap")
SEED = 20261222
N_RANDOM = 1000
LEG = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r"]
LEG_ALL = LEG[:4] + ["knee_angle_r_beta", "ankle_angle_r", "subtalar_angle_r", "mtp_angle_r"]
MOMENT_COORDS = LEG


def trim(source, target, keep_muscle):
    with open(source) as f:
        text = f.read()
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    text = re.sub(r"<attached_geometry>.*?</attached_geometry>", "", text, flags=re.S)
    text = re.sub(r"<FrameGeometry.*?</FrameGeometry>", "", text, flags=re.S)
    text = re.sub(r"<Appearance>.*?</Appearance>", "", text, flags=re.S)
    text = re.sub(r"<MarkerSet.*?</MarkerSet>", "", text, flags=re.S)
    text = re.sub(r"<ContactGeometrySet.*?</ContactGeometrySet>", "", text, flags=re.S)
    start = text.index("<ForceSet")
    end = text.index("</ForceSet>")
    forces = text[start:end]
    forces = re.sub(
        r'<([A-Za-z0-9]+) name="([^"]+)">.*?</\1>',
        lambda m: m.group(0) if keep_muscle(m.group(1), m.group(2)) else "",
        forces,
        flags=re.S,
    )
    text = text[:start] + forces + text[end:]
    text = re.sub(r"\n\s*\n+", "\n", text)
    with open(target, "w") as f:
        f.write(text)


class Evaluated:
    def __init__(self, path, muscle_filter, coords):
        self.model = osim.Model(path)
        self.state = self.model.initSystem()
        cs = self.model.getCoordinateSet()
        self.coords = {c: cs.get(c) for c in coords}
        ms = self.model.getMuscles()
        self.muscles = [ms.get(i) for i in range(ms.getSize()) if muscle_filter(ms.get(i).getName())]
        self.couplers = []
        constraints = self.model.getConstraintSet()
        for i in range(constraints.getSize()):
            c = osim.CoordinateCouplerConstraint.safeDownCast(constraints.get(i))
            if c is None:
                continue
            independent = c.getIndependentCoordinateNames().get(0)
            self.couplers.append((independent, c.getDependentCoordinateName(), c.getFunction(), c.getPropertyByName("scale_factor").toString()))

    def set_pose(self, pose):
        for name, value in pose.items():
            self.model.getCoordinateSet().get(name).setValue(self.state, value, False)
        self.model.realizePosition(self.state)

    def coupled(self, pose):
        """The dependent coordinates of the couplers, from their independent ones."""
        out = dict(pose)
        for independent, dependent, function, scale in self.couplers:
            if independent in out:
                args = osim.Vector(1, out[independent])
                out[dependent] = float(scale) * function.calcValue(args)
        return out

    def measure(self, coords):
        lengths = [m.getLength(self.state) for m in self.muscles]
        arms = [[m.computeMomentArm(self.state, self.coords[c]) for c in coords] for m in self.muscles]
        return lengths, arms


def sample(ev, names, rng):
    pose = {}
    for name in names:
        c = ev.model.getCoordinateSet().get(name)
        pose[name] = round(rng.uniform(c.getRangeMin(), c.getRangeMax()), 6)
    return pose


def g(x):
    return str(round(x * 1e9))


def write(path, q_names, poses, ev, lengths, arms, coords):
    spanned = [
        [c for k, c in enumerate(coords) if max(abs(a[m][k]) for a in arms) > 1e-9]
        for m in range(len(ev.muscles))
    ]
    names = [m.getName() for m in ev.muscles]
    header = [f"q_{c}" for c in q_names] + [f"L_{n}" for n in names]
    header += [f"MA_{n}__{c}" for n, cs in zip(names, spanned) for c in cs]
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for pose, ls, arm in zip(poses, lengths, arms):
            row = [repr(pose[c]) for c in q_names] + [g(x) for x in ls]
            row += [g(arm[m][coords.index(c)]) for m in range(len(names)) for c in spanned[m]]
            f.write(",".join(row) + "\n")
    size = os.path.getsize(path)
    print(f"{path}: {len(poses)} poses, {len(names)} muscles, {len(header)} columns, {size} bytes")


def random_poses(ev, names, n, seed):
    rng = random.Random(seed)
    return [ev.coupled(sample(ev, names, rng)) for _ in range(n)]


def run(ev, poses, coords):
    lengths, arms = [], []
    for pose in poses:
        ev.set_pose(pose)
        ls, arm = ev.measure(coords)
        lengths.append(ls)
        arms.append(arm)
    return lengths, arms


def check_trim(full, trimmed, muscle_filter, poses):
    a = Evaluated(full, muscle_filter, MOMENT_COORDS)
    b = Evaluated(trimmed, muscle_filter, MOMENT_COORDS)
    ra = run(a, poses[:50], MOMENT_COORDS)
    rb = run(b, poses[:50], MOMENT_COORDS)
    assert ra == rb, f"{trimmed}: the trimmed model differs from {full}"


def walk_poses(shared):
    path = os.path.join(shared, "rajagopal-walk", "ik_walk.mot")
    table = osim.TimeSeriesTable(path)
    labels = list(table.getColumnLabels())
    poses = []
    for row in range(0, table.getNumRows(), 2):
        values = table.getRowAtIndex(row)
        pose = {}
        for name in LEG_ALL:
            x = values[labels.index(name)]
            pose[name] = x if name.endswith("_beta") else x * math.pi / 180
        poses.append(pose)
    return poses


def trim_grf(shared):
    source = os.path.join(shared, "rajagopal-walk", "grf_walk.mot")
    with open(source) as f:
        lines = f.read().splitlines()
    end = lines.index("endheader")
    labels = lines[end + 1].split("\t")
    keep = [labels.index(c) for c in ["time", "ground_force_r_vy", "ground_force_l_vy"]]
    rows = [lines[end + 1]] + lines[end + 2 :: 10]
    body = ["\t".join(line.split("\t")[k] for k in keep) for line in rows]
    header = [l for l in lines[:end] if not l.startswith(("nRows", "nColumns"))]
    header += [f"nRows={len(body) - 1}", f"nColumns={len(keep)}", "endheader"]
    target = os.path.join(ROOT, "fixtures", "rajagopal-walk", "grf_walk_vy.mot")
    os.makedirs(os.path.dirname(target), exist_ok=True)
    with open(target, "w") as f:
        f.write("\n".join(header + body) + "\n")
    print(f"{target}: {len(body) - 1} rows")


def surface_references(variants):
    """Each (name, wrap object XML, PathWrap method, seed offset): the wrapped muscle of
    fixtures/osim/joints_and_functions.osim over that object, at 500 random poses."""
    with open(os.path.join(ROOT, "fixtures", "osim", "joints_and_functions.osim")) as f:
        text = f.read()
    start = text.index('<WrapCylinder name="calf">')
    end = text.index("</WrapCylinder>") + len("</WrapCylinder>")
    coords = ["hip_x", "knee", "ankle"]
    for name, surface, method, offset in variants:
        path = os.path.join(OUT, f"{name}.osim")
        with open(path, "w") as f:
            model_text = text[:start] + surface + text[end:]
            model_text = model_text.replace("<method>hybrid</method>", f"<method>{method}</method>")
            f.write(model_text)
        model = osim.Model(path)
        state = model.initSystem()
        muscle = model.getMuscles().get("wrapped")
        cs = model.getCoordinateSet()
        rng = random.Random(SEED + offset)
        rows = []
        for _ in range(500):
            pose = {c: round(rng.uniform(cs.get(c).getRangeMin(), cs.get(c).getRangeMax()), 6) for c in coords}
            for c, v in pose.items():
                cs.get(c).setValue(state, v, False)
            model.realizePosition(state)
            length = muscle.getLength(state)
            arms = [muscle.computeMomentArm(state, cs.get(c)) for c in coords]
            wraps = int(muscle.getGeometryPath().getCurrentPath(state).getSize() > 2)
            rows.append([repr(pose[c]) for c in coords] + [g(length)] + [g(a) for a in arms] + [str(wraps)])
        csv_path = os.path.join(OUT, f"{name}_random.csv")
        with open(csv_path, "w") as f:
            header = [f"q_{c}" for c in coords] + ["L_wrapped"] + [f"MA_wrapped__{c}" for c in coords] + ["wraps"]
            f.write(",".join(header) + "\n")
            for row in rows:
                f.write(",".join(row) + "\n")
        print(f"{csv_path}: {len(rows)} poses, {sum(int(r[-1]) for r in rows)} wrapped")


def sphere(quadrant):
    return (
        '<WrapSphere name="calf"><xyz_body_rotation>0 0 0</xyz_body_rotation>'
        f"<translation>0.01 -0.2 0</translation><quadrant>{quadrant}</quadrant>"
        "<radius>0.05</radius></WrapSphere>"
    )


def ellipsoid(quadrant):
    return (
        '<WrapEllipsoid name="calf"><xyz_body_rotation>0.3 -0.2 0.5</xyz_body_rotation>'
        f"<translation>0.01 -0.2 0</translation><quadrant>{quadrant}</quadrant>"
        "<dimensions>0.04 0.06 0.03</dimensions></WrapEllipsoid>"
    )


SURFACES = [
    ("sphere_all", sphere("all"), "hybrid", 20 + 3),
    ("sphere_minus_x", sphere("-x"), "hybrid", 20 + 2),
    ("ellipsoid_hybrid_all", ellipsoid("all"), "hybrid", 30),
    ("ellipsoid_midpoint_minus_x", ellipsoid("-x"), "midpoint", 31),
    ("ellipsoid_axial_minus_x", ellipsoid("-x"), "axial", 32),
]


TORUS_MUSCLES = [
    # name, origin (ground), insertion (link), torus
    ("through", (-0.15, 0.0, 0.01), (0.0, 0.09, 0.0), "ring"),
    ("outside", (-0.15, 0.07, 0.03), (0.0, 0.1, 0.03), "ring"),
    ("across", (-0.15, -0.05, 0.05), (0.0, 0.03, 0.06), "ring"),
    ("upper", (-0.15, 0.02, -0.04), (0.0, 0.08, 0.04), "ring_y"),
    # Three points, two segments in the ring's range (a via point on ground before the ring).
    ("bent", (-0.15, 0.07, 0.03), (0.0, 0.1, 0.03), "ring", (-0.06, 0.03, 0.01)),
]


def torus_reference():
    """torus.osim (built with OpenSim's API) and torus_random.csv."""
    model = osim.Model()
    model.setName("torus")
    ground = model.getGround()
    link = osim.Body("link", 1.0, osim.Vec3(0), osim.Inertia(0.01, 0.01, 0.01))
    model.addBody(link)
    pin = osim.PinJoint("pin", ground, osim.Vec3(0.15, 0, 0), osim.Vec3(0.3, 0, 0), link, osim.Vec3(0), osim.Vec3(0))
    theta = pin.upd_coordinates(0)
    theta.setName("theta")
    theta.setRangeMin(-1.6)
    theta.setRangeMax(1.6)
    model.addJoint(pin)
    # The tori's axis (their z) near ground x; centre circle 0.05 m, tube 0.015 m.
    for name, quadrant in [("ring", "all"), ("ring_y", "+y")]:
        torus = osim.WrapTorus()
        torus.setName(name)
        torus.set_inner_radius(0.015)
        torus.set_outer_radius(0.05)
        torus.set_xyz_body_rotation(osim.Vec3(0.2, math.pi / 2, 0.1))
        torus.set_quadrant(quadrant)
        ground.addWrapObject(torus)
    for name, origin, insertion, ring, *via in TORUS_MUSCLES:
        muscle = osim.Thelen2003Muscle(name, 100.0, 0.1, 0.1, 0.0)
        muscle.addNewPathPoint(f"{name}_origin", ground, osim.Vec3(*origin))
        for k, point in enumerate(via):
            muscle.addNewPathPoint(f"{name}_via{k}", ground, osim.Vec3(*point))
        muscle.addNewPathPoint(f"{name}_insertion", link, osim.Vec3(*insertion))
        model.addForce(muscle)
        muscle.updGeometryPath().addPathWrap(ground.getWrapObject(ring))
    model.finalizeConnections()
    path = os.path.join(OUT, "torus.osim")
    model.printToXML(path)
    model = osim.Model(path)
    state = model.initSystem()
    theta = model.getCoordinateSet().get("theta")
    muscles = [model.getMuscles().get(m[0]) for m in TORUS_MUSCLES]
    rng = random.Random(SEED + 40)
    rows = []
    for _ in range(N_RANDOM):
        q = round(rng.uniform(theta.getRangeMin(), theta.getRangeMax()), 6)
        theta.setValue(state, q, False)
        model.realizePosition(state)
        lengths = [m.getLength(state) for m in muscles]
        arms = [m.computeMomentArm(state, theta) for m in muscles]
        wraps = [int(m.getGeometryPath().getCurrentPath(state).getSize() > 2) for m in muscles]
        rows.append([repr(q)] + [g(x) for x in lengths] + [g(x) for x in arms] + [str(w) for w in wraps])
    names = [m[0] for m in TORUS_MUSCLES]
    header = ["q_theta"] + [f"L_{n}" for n in names] + [f"MA_{n}__theta" for n in names] + [f"W_{n}" for n in names]
    csv_path = os.path.join(OUT, "torus_random.csv")
    with open(csv_path, "w") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(row) + "\n")
    wrapped = [sum(int(r[1 + 2 * len(names) + k]) for r in rows) for k in range(len(names))]
    print(f"{csv_path}: {len(rows)} poses, wrapped {dict(zip(names, wrapped))}")


def leg(name):
    return name.endswith("_r")


def main():
    osim.Logger.setLevelString("error")
    if sys.argv[1:] == ["--surfaces"]:
        surface_references(SURFACES)
        torus_reference()
        return
    shared = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "..", "shared", "data")
    os.makedirs(OUT, exist_ok=True)
    trim_grf(shared)
    surface_references(SURFACES)
    torus_reference()
    models = [
        ("Rajagopal2016", os.path.join(shared, "opensim-models/Models/Rajagopal/Rajagopal2016.osim")),
        ("subject_scaled_walk", os.path.join(shared, "rajagopal-walk/subject_scaled_walk.osim")),
        ("RajagopalLaiUhlrich2023", os.path.join(shared, "opensim-models/Models/Rajagopal/RajagopalLaiUhlrich2023.osim")),
    ]
    for k, (name, source) in enumerate(models):
        trimmed = os.path.join(OUT, f"{name}.osim")
        trim(source, trimmed, lambda cls, n: n.endswith("_r") and "Muscle" in cls)
        ev = Evaluated(trimmed, leg, MOMENT_COORDS)
        poses = random_poses(ev, LEG, N_RANDOM, SEED + k)
        check_trim(source, trimmed, leg, poses)
        t0 = time.perf_counter()
        lengths, arms = run(ev, poses, MOMENT_COORDS)
        elapsed = time.perf_counter() - t0
        write(os.path.join(OUT, f"{name}_random.csv"), LEG_ALL[:6], poses, ev, lengths, arms, MOMENT_COORDS)
        if name == "subject_scaled_walk":
            n_arms = sum(1 for m in range(len(ev.muscles)) for c in range(len(MOMENT_COORDS))
                         if max(abs(a[m][c]) for a in arms) > 1e-9)
            print(f"OpenSim 4.6: {1e3 * elapsed / len(poses):.2f} ms per pose for {len(ev.muscles)} lengths + "
                  f"{len(MOMENT_COORDS)} computeMomentArm calls per muscle ({n_arms} spanned)")
            poses = walk_poses(shared)
            lengths, arms = run(ev, poses, MOMENT_COORDS)
            write(os.path.join(OUT, f"{name}_walk.csv"), LEG_ALL, poses, ev, lengths, arms, MOMENT_COORDS)
    # arm26: cylinders and ellipsoids.
    source = os.path.join(shared, "opensim-models/Models/Arm26/arm26.osim")
    trimmed = os.path.join(OUT, "arm26.osim")
    trim(source, trimmed, lambda cls, n: "Muscle" in cls)
    arm = ["r_shoulder_elev", "r_elbow_flex"]
    ev = Evaluated(trimmed, lambda n: True, arm)
    poses = random_poses(ev, arm, N_RANDOM, SEED + 10)
    lengths, arms = run(ev, poses, arm)
    write(os.path.join(OUT, "arm26_random.csv"), arm, poses, ev, lengths, arms, arm)


if __name__ == "__main__":
    main()
