#!/usr/bin/env python3
"""Reference numbers for impulso-osim on two small test models, computed by OpenSim 4.6.

The models exercise what gait2392 does not: every joint class Impulso reads (Free, Universal,
Custom with non-orthogonal axes and every function class, Pin, Slider, Gimbal, Ball, Planar,
Weld, and a joint OpenSim has to reverse), offset frames with orientations, path points on
offset frames, moving points driven by several function classes, coordinates outside the knots
of their splines and outside their ranges, four muscle classes, a wrapping path and a path
actuator that is not a muscle. The second model is written in the OpenSim 3 layout (joints
inside bodies, location_in_parent, <body>/<coordinate> path point elements).

    python scripts/osim_reference_models.py [SHARED_DATA]

writes into fixtures/osim/:
  joints_and_functions.osim            the OpenSim 4 model, as OpenSim 4.6 re-serialises it
                                       (comments stripped)
  joints_and_functions_opensim46.csv   poses (rad, m), Muscle.getLength, Muscle.computeMomentArm
  legacy_opensim3.osim                 the OpenSim 3 model, as written here
  legacy_opensim3_opensim46.csv        the same quantities
  subject01_simbody_34.osim            the scaled subject01 gait2392 model of SHARED_DATA
                                       (default ../shared/data)/opensim-models, trimmed: comments,
                                       display geometry and the 58 muscles other than the 34 of
                                       SPEC section 2 removed (checked: same lengths in OpenSim)
  mtu_walk1_subject01scaled_every5.csv every 5th row of SHARED_DATA/opensim-reference/
                                       mtu_walk1_subject01scaled.csv, unchanged text
Every number in the generated CSVs is OpenSim's (repr of the double: exact round trip).
"""

import os
import random
import re
import sys
import tempfile

import opensim as osim

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "fixtures", "osim")

# ---------------------------------------------------------------------------------------------
# XML helpers


def v(*xs):
    return " ".join(repr(float(x)) for x in xs)


def knots(xs, ys):
    return f"<x>{v(*xs)}</x><y>{v(*ys)}</y>"


def offset(name, parent, translation=(0, 0, 0), orientation=(0, 0, 0)):
    return (
        f'<PhysicalOffsetFrame name="{name}"><socket_parent>{parent}</socket_parent>'
        f"<translation>{v(*translation)}</translation><orientation>{v(*orientation)}</orientation>"
        f"</PhysicalOffsetFrame>"
    )


def coordinate(name, lo, hi, default=0.0):
    return (
        f'<Coordinate name="{name}"><default_value>{default!r}</default_value>'
        f"<range>{v(lo, hi)}</range><clamped>false</clamped><locked>false</locked></Coordinate>"
    )


def joint(cls, name, parent_body, child_body, coords, p=((0, 0, 0), (0, 0, 0)), c=((0, 0, 0), (0, 0, 0)), extra=""):
    pf, cf = f"{name}_parent", f"{name}_child"
    return (
        f'<{cls} name="{name}"><socket_parent_frame>{pf}</socket_parent_frame>'
        f"<socket_child_frame>{cf}</socket_child_frame>"
        f"<coordinates>{''.join(coords)}</coordinates>"
        f"<frames>{offset(pf, parent_body, *p)}{offset(cf, child_body, *c)}</frames>{extra}</{cls}>"
    )


def axis(name, coords, direction, function):
    return (
        f'<TransformAxis name="{name}"><coordinates>{coords}</coordinates>'
        f"<axis>{v(*direction)}</axis>{function}</TransformAxis>"
    )


def fn(cls, body, name="function"):
    return f'<{cls} name="{name}">{body}</{cls}>'


def body(name, components=""):
    return (
        f'<Body name="{name}"><mass>1</mass><mass_center>0 0 0</mass_center>'
        f"<inertia>0.1 0.1 0.1 0 0 0</inertia>{components}</Body>"
    )


def point(name, frame, location):
    return f'<PathPoint name="{name}"><socket_parent_frame>{frame}</socket_parent_frame><location>{v(*location)}</location></PathPoint>'


def conditional(name, frame, location, coord, lo, hi):
    return (
        f'<ConditionalPathPoint name="{name}"><socket_parent_frame>{frame}</socket_parent_frame>'
        f"<location>{v(*location)}</location><socket_coordinate>{coord}</socket_coordinate>"
        f"<range>{v(lo, hi)}</range></ConditionalPathPoint>"
    )


def moving(name, frame, coord, fx, fy, fz):
    return (
        f'<MovingPathPoint name="{name}"><socket_parent_frame>{frame}</socket_parent_frame>'
        f"<socket_x_coordinate>{coord}</socket_x_coordinate><socket_y_coordinate>{coord}</socket_y_coordinate>"
        f"<socket_z_coordinate>{coord}</socket_z_coordinate>"
        f"<x_location>{fx}</x_location><y_location>{fy}</y_location><z_location>{fz}</z_location>"
        f"</MovingPathPoint>"
    )


def muscle(cls, name, points, f0, lopt, lts, pennation, wraps=""):
    return (
        f'<{cls} name="{name}"><GeometryPath name="path"><PathPointSet><objects>{"".join(points)}</objects>'
        f"</PathPointSet><PathWrapSet><objects>{wraps}</objects></PathWrapSet></GeometryPath>"
        f"<max_isometric_force>{f0!r}</max_isometric_force><optimal_fiber_length>{lopt!r}</optimal_fiber_length>"
        f"<tendon_slack_length>{lts!r}</tendon_slack_length><pennation_angle_at_optimal>{pennation!r}"
        f"</pennation_angle_at_optimal></{cls}>"
    )


# ---------------------------------------------------------------------------------------------
# The OpenSim 4 model

KNEE_X = [-2.0, -1.4, -0.9, -0.5, -0.2, 0.0, 0.3]
SPLINE = fn("SimmSpline", knots(KNEE_X, [-0.004, 0.002, 0.004, 0.003, -0.001, -0.003, -0.005]))
PIECEWISE = fn("PiecewiseLinearFunction", knots([-2.0, -1.0, -0.3, 0.2], [-0.42, -0.405, -0.398, -0.396]))
MULTIPLIER = fn(
    "MultiplierFunction",
    "<function>" + fn("SimmSpline", knots([-2.0, -1.0, 0.0, 0.3], [0.1, 0.02, -0.01, 0.0]), "x") + "</function><scale>0.7</scale>",
)
POLYNOMIAL = fn("PolynomialFunction", f"<coefficients>{v(0.02, -0.01, 0.03)}</coefficients>")


def v4_model():
    knee_transform = (
        "<SpatialTransform>"
        + axis("rotation1", "knee", (0.05, 0.1, 0.99), fn("LinearFunction", f"<coefficients>{v(0.9, 0.05)}</coefficients>"))
        + axis("rotation2", "knee", (0, 1, 0.3), MULTIPLIER)
        + axis("rotation3", "knee", (1, 0, 0), POLYNOMIAL)
        + axis("translation1", "knee", (1, 0, 0), SPLINE)
        + axis("translation2", "knee", (0, 1, 0), PIECEWISE)
        + axis("translation3", "", (0, 0, 1), fn("Constant", "<value>0.01</value>"))
        + "</SpatialTransform>"
    )
    joints = [
        joint(
            "FreeJoint", "ground_pelvis", "/ground", "/bodyset/pelvis",
            [coordinate(n, -1.5, 1.5) for n in ["p_rx", "p_ry", "p_rz"]]
            + [coordinate("p_tx", -2, 2), coordinate("p_ty", -2, 2, 0.9), coordinate("p_tz", -2, 2)],
            p=((0, 1, 0), (0.1, -0.2, 0.3)), c=((0.02, 0, 0.01), (0, 0.3, 0)),
        ),
        joint(
            "UniversalJoint", "hip", "/bodyset/pelvis", "/bodyset/thigh",
            [coordinate("hip_x", -1, 1), coordinate("hip_y", -1, 1)],
            p=((-0.07, -0.06, 0.08), (0.2, 0, -0.1)), c=((0, 0.17, 0), (0, 0, 0.05)),
        ),
        joint("CustomJoint", "knee", "/bodyset/thigh", "/bodyset/shank", [coordinate("knee", -2.2, 0.4)],
              p=((0, -0.4, 0), (0, 0, 0)), extra=knee_transform),
        joint("PinJoint", "ankle", "/bodyset/shank", "/bodyset/foot", [coordinate("ankle", -1, 1)],
              p=((0, -0.43, 0), (0.1, 0.2, 0))),
        joint("SliderJoint", "toe_slide", "/bodyset/foot", "/bodyset/toe", [coordinate("slide", -0.05, 0.05)],
              p=((0.15, -0.02, 0), (0, 0, 0.4))),
        joint("GimbalJoint", "shoulder", "/bodyset/pelvis", "/bodyset/arm",
              [coordinate(n, -1.2, 1.2) for n in ["g1", "g2", "g3"]], p=((0, 0.4, 0.2), (0, 0.1, 0))),
        joint("BallJoint", "elbow", "/bodyset/arm", "/bodyset/hand",
              [coordinate(n, -1.2, 1.2) for n in ["b1", "b2", "b3"]], p=((0, -0.3, 0), (0.2, 0, 0))),
        joint("WeldJoint", "weld", "/bodyset/foot", "/bodyset/block", [],
              p=((0.05, -0.05, 0.02), (0.3, 0.2, 0.1)), c=((0.01, 0, 0), (0, 0, 0))),
        # The tree can only reach 'flipped' from 'hand': OpenSim reverses this joint.
        joint("PinJoint", "flip", "/bodyset/flipped", "/bodyset/hand", [coordinate("flip_q", -2, 2)],
              p=((0.1, 0, 0), (0, 0.5, 0)), c=((0, -0.1, 0), (0.2, 0, 0))),
        joint("PlanarJoint", "planar", "/bodyset/thigh", "/bodyset/spring",
              [coordinate("pl_rz", -1, 1), coordinate("pl_tx", -0.1, 0.1), coordinate("pl_ty", -0.1, 0.1)],
              p=((0.05, -0.1, 0), (0, 0.4, 0))),
    ]
    bodies = [
        body("pelvis"),
        body("thigh", "<components>" + offset("site", "/bodyset/thigh", (0.03, -0.2, 0.01), (0.1, 0.2, 0.3)) + "</components>"),
        body("shank", '<WrapObjectSet name="wrapobjectset"><objects><WrapCylinder name="calf"><xyz_body_rotation>0 0 0</xyz_body_rotation>'
             '<translation>0 -0.2 0</translation><radius>0.04</radius><length>0.3</length></WrapCylinder></objects></WrapObjectSet>'),
        body("foot"), body("toe"), body("arm"), body("hand"), body("block"), body("flipped"), body("spring"),
    ]
    muscles = [
        muscle("Millard2012EquilibriumMuscle", "hip_knee", [
            point("P1", "/bodyset/pelvis", (-0.03, -0.03, 0.09)),
            point("P2", "/bodyset/thigh/site", (0.01, 0.02, -0.01)),
            conditional("P3", "/bodyset/thigh", (0.033, -0.40, 0.002), "/jointset/knee/knee", -2.2, -1.0),
            moving("P4", "/bodyset/shank", "/jointset/knee/knee",
                   fn("SimmSpline", knots(KNEE_X, [0.016, 0.028, 0.037, 0.045, 0.053, 0.062, 0.073]), "x_location"),
                   fn("PiecewiseLinearFunction", knots([-2.0, -1.0, 0.0, 0.3], [0.023, 0.025, 0.021, 0.016]), "y_location"),
                   fn("MultiplierFunction", "<function>" + fn("LinearFunction", f"<coefficients>{v(0.002, 0.0014)}</coefficients>", "f")
                      + "</function><scale>1.5</scale>", "z_location")),
        ], 1169.0, 0.114, 0.31, 0.0873),
        muscle("Thelen2003Muscle", "ankle_toe", [
            point("P1", "/bodyset/shank", (-0.002, -0.15, 0.007)),
            point("P2", "/bodyset/foot", (0.05, 0.02, 0.01)),
            point("P3", "/bodyset/toe", (0.02, -0.01, 0.0)),
        ], 3549.0, 0.05, 0.25, 0.4363),
        muscle("RigidTendonMuscle", "arm_chain", [
            point("P1", "/bodyset/pelvis", (0.0, 0.2, 0.1)),
            point("P2", "/bodyset/arm", (0.02, -0.1, 0.0)),
            point("P3", "/bodyset/hand", (0.0, -0.05, 0.01)),
            point("P4", "/bodyset/flipped", (0.05, 0.02, 0.0)),
        ], 500.0, 0.2, 0.1, 0.0),
        muscle("DeGrooteFregly2016Muscle", "planar", [
            conditional("P1", "/bodyset/pelvis", (0.01, 0.0, 0.05), "/jointset/hip/hip_x", -0.5, 0.3),
            point("P2", "/bodyset/pelvis", (0.0, -0.02, 0.06)),
            point("P3", "/bodyset/spring", (0.02, 0.03, 0.0)),
        ], 800.0, 0.1, 0.2, 0.1),
        muscle("Thelen2003Muscle", "to_block", [
            point("P1", "/bodyset/thigh", (0.0, -0.1, 0.02)),
            moving("P2", "/bodyset/foot", "/jointset/ankle/ankle", POLYNOMIAL.replace('name="function"', 'name="x_location"'),
                   fn("Constant", "<value>0.03</value>", "y_location"),
                   fn("LinearFunction", f"<coefficients>{v(-0.01, 0.02)}</coefficients>", "z_location")),
            point("P3", "/bodyset/block", (0.01, 0.01, 0.01)),
        ], 900.0, 0.08, 0.3, 0.05),
        muscle("Thelen2003Muscle", "wrapped", [
            point("P1", "/bodyset/thigh", (0.0, -0.3, 0.0)),
            point("P2", "/bodyset/foot", (-0.05, 0.03, 0.0)),
        ], 1000.0, 0.1, 0.3, 0.0, wraps='<PathWrap name="w"><wrap_object>calf</wrap_object><method>hybrid</method></PathWrap>'),
        '<PathActuator name="actuator"><GeometryPath name="path"><PathPointSet><objects>'
        + point("A1", "/bodyset/pelvis", (0, 0, 0)) + point("A2", "/bodyset/foot", (0, 0, 0))
        + "</objects></PathPointSet></GeometryPath><optimal_force>10</optimal_force></PathActuator>",
    ]
    return (
        '<?xml version="1.0" encoding="UTF-8" ?><OpenSimDocument Version="40000"><Model name="joints_and_functions">'
        '<Ground name="ground"/>'
        f'<BodySet name="bodyset"><objects>{"".join(bodies)}</objects></BodySet>'
        f'<JointSet name="jointset"><objects>{"".join(joints)}</objects></JointSet>'
        f'<ForceSet name="forceset"><objects>{"".join(muscles)}</objects></ForceSet>'
        "</Model></OpenSimDocument>"
    )


# ---------------------------------------------------------------------------------------------
# The OpenSim 3 model


def v3_coordinate(name, lo, hi, motion="rotational"):
    return (
        f'<Coordinate name="{name}"><motion_type>{motion}</motion_type><default_value>0</default_value>'
        f"<range>{v(lo, hi)}</range><clamped>false</clamped><locked>false</locked></Coordinate>"
    )


def v3_axis(name, coords, direction, function):
    return (
        f'<TransformAxis name="{name}"><function>{function}</function>'
        f"<coordinates>{coords}</coordinates><axis>{v(*direction)}</axis></TransformAxis>"
    )


def v3_model():
    linear = "<LinearFunction><coefficients> 1 0</coefficients></LinearFunction>"
    zero = "<Constant><value>0</value></Constant>"
    hip = (
        '<CustomJoint name="hip"><parent_body>ground</parent_body>'
        f"<location_in_parent>{v(0.0, 1.0, 0.1)}</location_in_parent>"
        f"<orientation_in_parent>{v(0.2, -0.1, 0.3)}</orientation_in_parent>"
        f"<location>{v(0.0, 0.3, 0.0)}</location><orientation>{v(0.0, 0.2, 0.0)}</orientation>"
        f'<CoordinateSet name=""><objects>{v3_coordinate("hip_flexion", -1.5, 2.0)}{v3_coordinate("hip_adduction", -1.0, 1.0)}</objects></CoordinateSet>'
        "<reverse>false</reverse><SpatialTransform>"
        + v3_axis("rotation1", "hip_flexion", (0, 0, 1), linear)
        + v3_axis("rotation2", "hip_adduction", (1, 0, 0), linear)
        + v3_axis("rotation3", "", (0, 1, 0), zero)
        + v3_axis("translation1", "", (1, 0, 0), zero)
        + v3_axis("translation2", "", (0, 1, 0), zero)
        + v3_axis("translation3", "", (0, 0, 1), zero)
        + "</SpatialTransform></CustomJoint>"
    )
    knee = (
        '<PinJoint name="knee"><parent_body>femur</parent_body>'
        f"<location_in_parent>{v(0.0, -0.4, 0.0)}</location_in_parent>"
        f"<orientation_in_parent>{v(0.0, 0.0, 0.1)}</orientation_in_parent>"
        f"<location>{v(0.0, 0.02, 0.0)}</location><orientation>{v(0.1, 0.0, 0.0)}</orientation>"
        f'<CoordinateSet name=""><objects>{v3_coordinate("knee_angle", -2.0, 0.2)}</objects></CoordinateSet>'
        "<reverse>false</reverse></PinJoint>"
    )

    def v3_body(name, joint_xml):
        return (
            f'<Body name="{name}"><mass>1</mass><mass_center>0 0 0</mass_center>'
            f"<inertia_xx>0.1</inertia_xx><inertia_yy>0.1</inertia_yy><inertia_zz>0.1</inertia_zz>"
            f"<inertia_xy>0</inertia_xy><inertia_xz>0</inertia_xz><inertia_yz>0</inertia_yz>"
            f"<Joint>{joint_xml}</Joint></Body>"
        )

    def p(name, body_name, location):
        return f'<PathPoint name="{name}"><location>{v(*location)}</location><body>{body_name}</body></PathPoint>'

    spline = f'<SimmSpline name="">{knots([-2.0, -1.0, -0.5, 0.0, 0.2], [0.03, 0.045, 0.05, 0.06, 0.065])}</SimmSpline>'
    spline_y = f'<SimmSpline name="">{knots([-2.0, 0.2], [0.02, 0.02])}</SimmSpline>'
    forces = (
        '<Thelen2003Muscle name="quad"><GeometryPath><PathPointSet><objects>'
        + p("Q1", "femur", (0.03, -0.2, 0.02))
        + '<ConditionalPathPoint name="Q2"><location>0.035 -0.39 0.0</location><body>femur</body>'
        "<coordinate>knee_angle</coordinate><range>-2.0 -1.2</range></ConditionalPathPoint>"
        '<MovingPathPoint name="Q3"><location>0 0 0</location><body>tibia</body>'
        f"<x_location>{spline}</x_location><x_coordinate>knee_angle</x_coordinate>"
        f"<y_location>{spline_y}</y_location><y_coordinate>knee_angle</y_coordinate>"
        f'<z_location><Constant name=""><value>0.001</value></Constant></z_location><z_coordinate>knee_angle</z_coordinate>'
        "</MovingPathPoint></objects></PathPointSet></GeometryPath>"
        "<max_isometric_force>1294</max_isometric_force><optimal_fiber_length>0.089</optimal_fiber_length>"
        "<tendon_slack_length>0.126</tendon_slack_length><pennation_angle_at_optimal>0.0873</pennation_angle_at_optimal>"
        "</Thelen2003Muscle>"
        '<Thelen2003Muscle name="ham"><GeometryPath><PathPointSet><objects>'
        + p("H1", "ground", (-0.1, 0.95, 0.05))
        + p("H2", "femur", (-0.02, -0.3, 0.0))
        + p("H3", "tibia", (-0.03, -0.05, 0.01))
        + "</objects></PathPointSet></GeometryPath><max_isometric_force>1000</max_isometric_force>"
        "<optimal_fiber_length>0.11</optimal_fiber_length><tendon_slack_length>0.3</tendon_slack_length>"
        "</Thelen2003Muscle>"
    )
    return (
        '<?xml version="1.0" encoding="UTF-8" ?><OpenSimDocument Version="30000"><Model name="legacy">'
        '<BodySet><objects><Body name="ground"><mass>0</mass><Joint/></Body>'
        + v3_body("femur", hip)
        + v3_body("tibia", knee)
        + f"</objects></BodySet><ForceSet><objects>{forces}</objects></ForceSet></Model></OpenSimDocument>"
    )


# ---------------------------------------------------------------------------------------------
# Reference numbers


def pretty(xml_text):
    import xml.dom.minidom

    return xml.dom.minidom.parseString(xml_text).toprettyxml(indent="\t")


def reference(model_path, csv_path, n_poses, seed, outside=()):
    model = osim.Model(model_path)
    state = model.initSystem()
    coords = [model.getCoordinateSet().get(i) for i in range(model.getCoordinateSet().getSize())]
    muscles = [model.getMuscles().get(i) for i in range(model.getMuscles().getSize())]
    muscles = [m for m in muscles if m.getGeometryPath().getWrapSet().getSize() == 0]
    rng = random.Random(seed)
    header = [f"q_{c.getName()}" for c in coords] + [f"L_{m.getName()}" for m in muscles]
    header += [f"MA_{m.getName()}__{c.getName()}" for m in muscles for c in coords]
    rows = []
    for k in range(n_poses):
        pose = []
        for c in coords:
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if c.getName() in outside and k % 4 == 3:
                lo, hi = lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo)  # beyond the range
            pose.append(rng.uniform(lo, hi))
        for c, q in zip(coords, pose):
            c.setValue(state, q, False)
        model.realizePosition(state)
        row = pose + [m.getLength(state) for m in muscles]
        row += [m.computeMomentArm(state, c) for m in muscles for c in coords]
        rows.append(row)
    with open(csv_path, "w") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join("0" if x == 0 else repr(x) for x in row) + "\n")
    print(f"{csv_path}: {len(rows)} poses, {len(muscles)} muscles, {len(coords)} coordinates")


def main():
    osim.Logger.removeFileSink()
    os.makedirs(OUT, exist_ok=True)
    # OpenSim 4: write the hand-made text, let OpenSim read and re-serialise it, keep that.
    with tempfile.TemporaryDirectory() as tmp:
        raw = os.path.join(tmp, "raw.osim")
        with open(raw, "w") as f:
            f.write(pretty(v4_model()))
        model = osim.Model(raw)
        model.initSystem()
        v4 = os.path.join(OUT, "joints_and_functions.osim")
        model.printToXML(v4)
    with open(v4) as f:
        text = re.sub(r"[ \t]*<!--.*?-->\n?", "", f.read(), flags=re.S)
    with open(v4, "w") as f:
        f.write(text)
    reference(v4, os.path.join(OUT, "joints_and_functions_opensim46.csv"), 40, 20260612, outside=("knee", "ankle"))
    v3 = os.path.join(OUT, "legacy_opensim3.osim")
    with open(v3, "w") as f:
        f.write(pretty(v3_model()))
    reference(v3, os.path.join(OUT, "legacy_opensim3_opensim46.csv"), 30, 7, outside=("knee_angle",))
    shared = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "..", "shared", "data")
    trim_subject01(shared)


MTUS_34 = (
    "add_brev_r add_long_r add_mag1_r add_mag2_r add_mag3_r bifemlh_r bifemsh_r lat_gas_r med_gas_r "
    "glut_max1_r glut_max2_r glut_max3_r glut_med1_r glut_med2_r glut_med3_r glut_min1_r glut_min2_r "
    "glut_min3_r grac_r per_brev_r per_long_r per_tert_r rect_fem_r sar_r semimem_r semiten_r soleus_r "
    "tfl_r tib_ant_r vas_int_r vas_lat_r vas_med_r iliacus_r psoas_r"
).split()


def trim_subject01(shared):
    source = os.path.join(shared, "opensim-models/Pipelines/Gait2392_Simbody/OutputReference/subject01_simbody.osim")
    with open(source) as f:
        text = f.read()
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    text = re.sub(r"<attached_geometry>.*?</attached_geometry>", "", text, flags=re.S)
    text = re.sub(r"<FrameGeometry.*?</FrameGeometry>", "", text, flags=re.S)
    keep = set(MTUS_34)
    text = re.sub(
        r'<(Thelen2003Muscle) name="([^"]+)">.*?</\1>',
        lambda m: m.group(0) if m.group(2) in keep else "",
        text,
        flags=re.S,
    )
    text = re.sub(r"\n\s*\n+", "\n", text)
    trimmed = os.path.join(OUT, "subject01_simbody_34.osim")
    with open(trimmed, "w") as f:
        f.write(text)
    rows_src = os.path.join(shared, "opensim-reference/mtu_walk1_subject01scaled.csv")
    with open(rows_src) as f:
        lines = f.read().splitlines()
    kept = [lines[0]] + lines[1::5]
    rows_dst = os.path.join(OUT, "mtu_walk1_subject01scaled_every5.csv")
    with open(rows_dst, "w") as f:
        f.write("\n".join(kept) + "\n")
    # The trimmed model gives the full model's lengths (OpenSim 4.6, all coordinates at 0 but
    # the right leg's, every kept row).
    worst = 0.0
    for path in [source, trimmed]:
        model = osim.Model(path)
        state = model.initSystem()
        header = kept[0].split(",")
        dofs = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r", "subtalar_angle_r"]
        short = ["hipflex", "hipadd", "hiprot", "knee", "ankle", "subtalar"]
        lengths = []
        for line in kept[1:]:
            cells = line.split(",")
            for dof, s in zip(dofs, short):
                value = float(cells[header.index(f"q_{s}_deg")])
                model.getCoordinateSet().get(dof).setValue(state, value * 3.141592653589793 / 180, False)
            model.realizePosition(state)
            lengths.append([model.getMuscles().get(m).getLength(state) for m in MTUS_34])
        if path == source:
            full = lengths
        else:
            worst = max(abs(a - b) for ra, rb in zip(full, lengths) for a, b in zip(ra, rb))
    assert worst == 0.0, worst
    print(f"{trimmed}: {len(text)} characters, lengths identical to the full model; {rows_dst}: {len(kept) - 1} rows")


if __name__ == "__main__":
    main()
