//! Errors name the file, line, column and the muscle, joint or coordinate concerned.

use impulso_osim::{Model, OsimError};

use crate::{gait2392_model, gait2392_text};

/// The 1-based line of the first occurrence of `needle`.
fn line_of(text: &str, needle: &str) -> u32 {
    let at = text.find(needle).unwrap();
    text[..at].matches('\n').count() as u32 + 1
}

#[test]
fn a_bad_number_names_file_line_muscle_and_point() {
    let text = gait2392_text().replacen(
        "<location>-0.029499999999999998 -0.031099999999999999 0.096799999999999997</location>",
        "<location>-0.0295 oops 0.0968</location>",
        1,
    );
    let line = line_of(&text, "oops");
    let err = Model::parse(&text, "gait.osim").unwrap_err();
    let message = err.to_string();
    assert!(
        message.starts_with(&format!("gait.osim:{line}:")),
        "{message}"
    );
    assert!(
        message.contains("muscle 'rect_fem_r', path point 'rect_fem_r-P1'"),
        "{message}"
    );
    assert!(message.contains("'oops'"), "{message}");
}

#[test]
fn an_unknown_coordinate_is_located() {
    let text = gait2392_text().replacen(
        "<socket_coordinate>/jointset/knee_r/knee_angle_r</socket_coordinate>",
        "<socket_coordinate>/jointset/knee_r/knee_flexion</socket_coordinate>",
        1,
    );
    let err = Model::parse(&text, "gait.osim").unwrap_err().to_string();
    assert!(
        err.contains("coordinate '/jointset/knee_r/knee_flexion' is not in the model"),
        "{err}"
    );
    assert!(err.contains("path point"), "{err}");
}

#[test]
fn an_invalid_parameter_names_muscle_and_field() {
    let text = gait2392_text().replacen(
        "<optimal_fiber_length>0.114</optimal_fiber_length>",
        "<optimal_fiber_length>-0.114</optimal_fiber_length>",
        1,
    );
    let line = line_of(&text, "<optimal_fiber_length>-0.114");
    let err = Model::parse(&text, "gait.osim").unwrap_err().to_string();
    assert!(err.starts_with(&format!("gait.osim:{line}:")), "{err}");
    assert!(
        err.contains("muscle 'rect_fem_r': invalid optimal_fiber_length = -0.114"),
        "{err}"
    );
}

#[test]
fn malformed_xml_and_missing_frames() {
    let err = Model::parse("<OpenSimDocument><Model>\n<BodySet></Model>", "x.osim").unwrap_err();
    assert!(matches!(err, OsimError::Xml { line: 2, .. }), "{err}");
    let text = gait2392_text().replacen(
        "<socket_child_frame>tibia_r_offset</socket_child_frame>",
        "<socket_child_frame>tibia_offset</socket_child_frame>",
        1,
    );
    let err = Model::parse(&text, "gait.osim").unwrap_err().to_string();
    assert!(
        err.contains("joint 'knee_r': frame 'tibia_offset'"),
        "{err}"
    );
    let err = Model::parse("<OpenSimDocument/>", "x.osim")
        .unwrap_err()
        .to_string();
    assert!(err.contains("no <Model> element"), "{err}");
}

#[test]
fn unknown_names_list_what_exists() {
    let model = gait2392_model();
    let err = model
        .evaluator(&["soleus"], &["knee_angle_r"])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no muscle named 'soleus'") && err.contains("92 muscles"),
        "{err}"
    );
    let err = model
        .evaluator(&["soleus_r"], &["knee"])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no coordinate named 'knee'") && err.contains("knee_angle_r"),
        "{err}"
    );
    let mut eval = model.evaluator(&["soleus_r"], &["knee_angle_r"]).unwrap();
    let mut q = model.default_coordinates();
    q[model.coordinate_index("ankle_angle_r").unwrap()] = f64::NAN;
    let err = eval.evaluate(&q).unwrap_err().to_string();
    assert!(err.contains("coordinate 'ankle_angle_r'"), "{err}");
    assert!(eval.evaluate(&q[1..]).is_err());
}

/// gait2392 with `object` (the XML of a wrap object) on the tibia and soleus_r wrapping over
/// it through `path_wrap` (the XML of a PathWrap).
fn with_wrap(object: &str, path_wrap: &str) -> String {
    let text = gait2392_text().replacen(
        "<Body name=\"tibia_r\">",
        &format!(
            "<Body name=\"tibia_r\"><WrapObjectSet><objects>{object}</objects></WrapObjectSet>"
        ),
        1,
    );
    let muscle = text.find("<Thelen2003Muscle name=\"soleus_r\">").unwrap();
    let wraps = muscle + text[muscle..].find("<PathWrapSet>").unwrap();
    let empty = wraps + text[wraps..].find("<objects />").unwrap();
    format!(
        "{}<objects>{path_wrap}</objects>{}",
        &text[..empty],
        &text[empty + "<objects />".len()..]
    )
}

const CYLINDER: &str =
    "<WrapCylinder name=\"calf_cyl\"><radius>0.05</radius><length>0.3</length></WrapCylinder>";
const PATH_WRAP: &str =
    "<PathWrap name=\"w\"><socket_wrap_object>calf_cyl</socket_wrap_object></PathWrap>";

#[test]
fn every_wrap_class_is_read_and_computed() {
    let text = with_wrap(
        "<WrapTorus name=\"calf_tor\"><inner_radius>0.01</inner_radius><outer_radius>0.05</outer_radius></WrapTorus>",
        "<PathWrap name=\"w\"><wrap_object>calf_tor</wrap_object></PathWrap>",
    );
    let model = Model::parse(&text, "wrap.osim").unwrap();
    let tori: Vec<_> = model
        .wrap_objects()
        .iter()
        .filter(|w| w.class == "WrapTorus")
        .collect();
    assert_eq!(tori.len(), 1);
    assert_eq!(tori[0].body, "tibia_r");
    assert_eq!(
        model.muscles_with_wrapping(),
        vec![("soleus_r", &["calf_tor".to_string()][..])]
    );
    let mut evaluator = model
        .evaluator(&["tib_ant_r", "soleus_r"], &["ankle_angle_r"])
        .unwrap();
    let frame = evaluator.evaluate(&model.default_coordinates()).unwrap();
    assert!(frame.length(1).is_finite() && frame.length(1) > 0.0);
    // A cylinder and an ellipsoid (by each method) are computed.
    let model = Model::parse(&with_wrap(CYLINDER, PATH_WRAP), "wrap.osim").unwrap();
    assert!(model.evaluator(&["soleus_r"], &["ankle_angle_r"]).is_ok());
    for method in ["hybrid", "midpoint", "axial"] {
        let text = with_wrap(
            "<WrapEllipsoid name=\"calf_ell\"><dimensions>0.05 0.04 0.2</dimensions></WrapEllipsoid>",
            &format!(
                "<PathWrap name=\"w\"><wrap_object>calf_ell</wrap_object><method>{method}</method></PathWrap>"
            ),
        );
        let model = Model::parse(&text, "wrap.osim").unwrap();
        let mut evaluator = model.evaluator(&["soleus_r"], &["ankle_angle_r"]).unwrap();
        let frame = evaluator.evaluate(&model.default_coordinates()).unwrap();
        assert!(
            frame.length(0).is_finite() && frame.length(0) > 0.0,
            "{method}"
        );
    }
}

#[test]
fn bad_wrap_objects_and_path_wraps_are_clear_errors() {
    let cases = [
        (
            with_wrap(&CYLINDER.replace("0.05<", "0<"), PATH_WRAP),
            "wrap object 'calf_cyl': <radius> must be positive, found 0",
        ),
        (
            with_wrap(&CYLINDER.replace("0.3<", "-0.3<"), PATH_WRAP),
            "wrap object 'calf_cyl': <length> must be positive, found -0.3",
        ),
        (
            with_wrap(
                "<WrapEllipsoid name=\"e\"><dimensions>0.05 0 0.2</dimensions></WrapEllipsoid>",
                "",
            ),
            "wrap object 'e': <dimensions> must be positive, found 0",
        ),
        (
            with_wrap(
                "<WrapEllipsoid name=\"e\"><dimensions>0.05 0.2</dimensions></WrapEllipsoid>",
                "",
            ),
            "wrap object 'e': <dimensions> must hold 3 numbers, found 2",
        ),
        (
            with_wrap(
                "<WrapTorus name=\"t\"><inner_radius>0.05</inner_radius><outer_radius>0.05</outer_radius></WrapTorus>",
                "",
            ),
            "wrap object 't': <outer_radius> 0.05 must exceed <inner_radius> 0.05",
        ),
        (
            with_wrap(CYLINDER, &PATH_WRAP.replace("calf_cyl", "nowhere")),
            "muscle 'soleus_r', PathWrap 'w': wrap object 'nowhere' is not in the model",
        ),
        (
            with_wrap(
                CYLINDER,
                &PATH_WRAP.replace("</PathWrap>", "<range>1 3</range></PathWrap>"),
            ),
            "muscle 'soleus_r', PathWrap 'w': range 1 3 is outside the path's 2 points",
        ),
        (
            with_wrap(
                CYLINDER,
                &PATH_WRAP.replace("</PathWrap>", "<range>2 1</range></PathWrap>"),
            ),
            "range 2 1 is outside the path's 2 points",
        ),
        (
            with_wrap(
                CYLINDER,
                &PATH_WRAP.replace("</PathWrap>", "<method>geodesic</method></PathWrap>"),
            ),
            "method 'geodesic' is none of hybrid, midpoint, axial",
        ),
        (
            with_wrap(
                &CYLINDER.replace("</WrapCylinder>", "<quadrant>+w</quadrant></WrapCylinder>"),
                PATH_WRAP,
            ),
            "wrap object 'calf_cyl': quadrant '+w' is none of",
        ),
        (
            with_wrap(
                "<WrapCylinderObst name=\"o\"><radius>0.05</radius></WrapCylinderObst>",
                "",
            ),
            "wrap object 'o': WrapCylinderObst was removed in OpenSim 4.6",
        ),
        (
            with_wrap("<WrapCone name=\"o\"/>", ""),
            "wrap object 'o': unknown wrap object class 'WrapCone'",
        ),
    ];
    for (text, expected) in cases {
        let err = Model::parse(&text, "wrap.osim").unwrap_err();
        let message = err.to_string();
        assert!(matches!(err, OsimError::Model { .. }), "{message}");
        assert!(message.starts_with("wrap.osim:"), "{message}");
        assert!(message.contains(expected), "{message}");
    }
}

#[test]
fn a_path_point_inside_a_cylinder_is_not_wrapped_as_opensim_does() {
    // OpenSim's WrapCylinder returns `insideRadius` (no wrap) when an end of the segment is
    // within the radius of the infinite axis: the length is the straight path's.
    let straight = Model::parse(&gait2392_text(), "g.osim").unwrap();
    let huge = CYLINDER.replace("0.05<", "2<");
    let model = Model::parse(&with_wrap(&huge, PATH_WRAP), "wrap.osim").unwrap();
    let q = model.default_coordinates();
    let wrapped = model
        .evaluator(&["soleus_r"], &["ankle_angle_r"])
        .unwrap()
        .evaluate(&q)
        .unwrap()
        .length(0);
    let plain = straight
        .evaluator(&["soleus_r"], &["ankle_angle_r"])
        .unwrap()
        .evaluate(&q)
        .unwrap()
        .length(0);
    assert_eq!(wrapped, plain);
}
