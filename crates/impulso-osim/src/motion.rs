//! Motions: the model's coordinates at every frame of a trial (an inverse-kinematics `.mot`
//! read by `impulso-io`), set as OpenSim's analyses set them, and the lengths and moment arms
//! along it.
//!
//! From a time series whose columns are coordinate names (`knee_angle_r`) or OpenSim state
//! paths (`/jointset/knee_r/knee_angle_r/value`):
//! * when the file says `inDegrees=yes`, the columns of **rotational** coordinates are
//!   converted to radians, and only those (OpenSim's `SimbodyEngine::convertDegreesToRadians`
//!   rule: translational and coupled coordinates are left as they are);
//! * coordinates that have no column keep their default value (listed in
//!   [`Motion::defaulted`]), except those a `CoordinateCouplerConstraint` drives: they are
//!   computed from the coordinate they follow, as OpenSim's assembly sets them
//!   ([`Motion::coupled`]);
//! * a `locked` coordinate keeps its default value whatever the file says, as OpenSim's
//!   `Coordinate::setValue` refuses to move it ([`Motion::held_locked`]);
//! * a `clamped` coordinate is clamped to its range ([`Motion::clamped`]);
//! * columns that are not coordinates (speeds, other data) are skipped ([`Motion::unused`]).

use impulso_core::{TimeSeries, Unit};

use crate::error::{OsimError, Result};
use crate::evaluator::MtuEvaluator;
use crate::model::{Model, MotionType};

/// Every model coordinate at every frame of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    time: Vec<f64>,
    n_coordinates: usize,
    values: Vec<f64>,
    /// Coordinates read from the series.
    pub from_series: Vec<String>,
    /// Coordinates with no column, held at their default value.
    pub defaulted: Vec<String>,
    /// Coordinates with no column that a coupler computes from the coordinate it follows.
    pub coupled: Vec<String>,
    /// Locked coordinates the series gave values for, held at their default value.
    pub held_locked: Vec<String>,
    /// Clamped coordinates with values outside their range: (name, number of frames clamped).
    pub clamped: Vec<(String, usize)>,
    /// Columns converted from degrees to radians.
    pub converted: Vec<String>,
    /// Columns that are not coordinates of the model.
    pub unused: Vec<String>,
}

/// The coordinate a column label names: `knee_angle_r` or `/jointset/knee_r/knee_angle_r/value`.
fn coordinate_of(model: &Model, label: &str) -> Option<usize> {
    if label.ends_with("/speed") || label.ends_with("/acceleration") {
        return None;
    }
    model.coordinate_index(label.strip_suffix("/value").unwrap_or(label))
}

impl Motion {
    /// The poses of `series` (time in s). Angles are in degrees when `in_degrees` (as the
    /// storage header says) or when the column's unit is [`Unit::Degree`], else in radians.
    /// Fails when two columns name the same coordinate.
    pub fn from_series(model: &Model, series: &TimeSeries, in_degrees: bool) -> Result<Motion> {
        let coordinates = model.coordinates();
        let n = coordinates.len();
        let frames = series.len();
        let mut values = Vec::with_capacity(frames * n);
        for _ in 0..frames {
            values.extend(coordinates.iter().map(|c| c.default_value));
        }
        let mut source: Vec<Option<usize>> = vec![None; n];
        let mut unused = Vec::new();
        for (k, label) in series.names().iter().enumerate() {
            match coordinate_of(model, label) {
                Some(c) => {
                    if let Some(first) = source[c] {
                        return Err(OsimError::Core(impulso_core::Error::DuplicateColumn(
                            format!(
                                "{} and {label} both give coordinate '{}'",
                                series.names()[first],
                                coordinates[c].name
                            ),
                        )));
                    }
                    source[c] = Some(k);
                }
                None => unused.push(label.clone()),
            }
        }
        let mut motion = Motion {
            time: series.time().to_vec(),
            n_coordinates: n,
            values,
            from_series: Vec::new(),
            defaulted: Vec::new(),
            coupled: Vec::new(),
            held_locked: Vec::new(),
            clamped: Vec::new(),
            converted: Vec::new(),
            unused,
        };
        for (c, coordinate) in coordinates.iter().enumerate() {
            let Some(k) = source[c] else {
                match model.couplers.iter().find(|k| k.dependent == c) {
                    Some(_) => motion.coupled.push(coordinate.name.clone()),
                    None => motion.defaulted.push(coordinate.name.clone()),
                }
                continue;
            };
            if coordinate.locked {
                motion.held_locked.push(coordinate.name.clone());
                continue;
            }
            motion.from_series.push(coordinate.name.clone());
            let convert = (in_degrees || series.unit(k) == Unit::Degree)
                && coordinate.motion_type == MotionType::Rotational;
            if convert {
                motion.converted.push(series.names()[k].clone());
            }
            let mut clamped = 0;
            for (i, &raw) in series.column_at(k).iter().enumerate() {
                let mut value = if convert { raw.to_radians() } else { raw };
                if coordinate.clamped
                    && !(coordinate.range[0]..=coordinate.range[1]).contains(&value)
                {
                    value = value.clamp(coordinate.range[0], coordinate.range[1]);
                    clamped += 1;
                }
                motion.values[i * n + c] = value;
            }
            if clamped > 0 {
                motion.clamped.push((coordinate.name.clone(), clamped));
            }
        }
        for coupler in model
            .couplers
            .iter()
            .filter(|k| source[k.dependent].is_none())
        {
            for pose in motion.values.chunks_exact_mut(n) {
                pose[coupler.dependent] = coupler.eval(pose).0;
            }
        }
        Ok(motion)
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no frames.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Time of every frame, s.
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// The model coordinates at frame `i` (radians, metres), in [`Model::coordinates`] order.
    pub fn pose(&self, i: usize) -> &[f64] {
        &self.values[i * self.n_coordinates..(i + 1) * self.n_coordinates]
    }
}

/// Lengths and moment arms along a motion.
#[derive(Debug, Clone, PartialEq)]
pub struct MtuSeries {
    /// Time of every frame, s.
    pub time: Vec<f64>,
    /// The muscles.
    pub muscles: Vec<String>,
    /// The coordinates of the moment arms.
    pub coordinates: Vec<String>,
    /// `lengths[m][frame]`, m.
    pub lengths: Vec<Vec<f64>>,
    /// `moment_arms[c][m][frame]`, m.
    pub moment_arms: Vec<Vec<Vec<f64>>>,
}

impl MtuSeries {
    /// The lengths as a time series, one column per muscle (metres).
    pub fn length_series(&self) -> Result<TimeSeries> {
        let series = TimeSeries::new(
            self.time.clone(),
            self.muscles.clone(),
            self.lengths.clone(),
        )?;
        Ok(series.with_units(Unit::Metre))
    }

    /// The moment arms about coordinate `c` (index in [`MtuSeries::coordinates`]) as a time
    /// series, one column per muscle (metres).
    pub fn moment_arm_series(&self, c: usize) -> Result<TimeSeries> {
        let series = TimeSeries::new(
            self.time.clone(),
            self.muscles.clone(),
            self.moment_arms[c].clone(),
        )?;
        Ok(series.with_units(Unit::Metre))
    }
}

impl MtuEvaluator {
    /// Evaluates every frame of a motion; `progress` is called after each frame with the
    /// number of frames done.
    pub fn evaluate_motion(
        &mut self,
        motion: &Motion,
        mut progress: impl FnMut(usize),
    ) -> Result<MtuSeries> {
        let frames = motion.len();
        let n_muscles = self.muscles().len();
        let n_columns = self.coordinates().len();
        let mut lengths = vec![Vec::with_capacity(frames); n_muscles];
        let mut moment_arms = vec![vec![Vec::with_capacity(frames); n_muscles]; n_columns];
        for i in 0..frames {
            let frame = self
                .evaluate(motion.pose(i))
                .map_err(|cause| OsimError::AtFrame {
                    time: motion.time[i],
                    cause: Box::new(cause),
                })?;
            for m in 0..n_muscles {
                lengths[m].push(frame.length(m));
                for (c, column) in moment_arms.iter_mut().enumerate() {
                    column[m].push(frame.moment_arm(m, c));
                }
            }
            progress(i + 1);
        }
        Ok(MtuSeries {
            time: motion.time.clone(),
            muscles: self.muscles().to_vec(),
            coordinates: self.coordinates().to_vec(),
            lengths,
            moment_arms,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MODEL: &str = r#"<OpenSimDocument Version="40000"><Model name="m"><Ground name="ground"/>
      <BodySet name="bodyset"><objects><Body name="a"/><Body name="b"/></objects></BodySet>
      <JointSet name="jointset"><objects>
        <PlanarJoint name="slide">
          <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/a</socket_child_frame>
          <coordinates><Coordinate name="rz"><range>-1 1</range><clamped>true</clamped></Coordinate>
            <Coordinate name="tx"><default_value>0.5</default_value></Coordinate>
            <Coordinate name="ty"><locked>true</locked><default_value>0.25</default_value></Coordinate></coordinates>
        </PlanarJoint>
        <PinJoint name="pin"><socket_parent_frame>/bodyset/a</socket_parent_frame>
          <socket_child_frame>/bodyset/b</socket_child_frame>
          <coordinates><Coordinate name="angle"/></coordinates></PinJoint>
      </objects></JointSet></Model></OpenSimDocument>"#;

    fn series(names: &[&str], columns: Vec<Vec<f64>>) -> TimeSeries {
        let n = columns[0].len();
        TimeSeries::new(
            (0..n).map(|i| i as f64 * 0.01).collect(),
            names.iter().map(|s| s.to_string()).collect(),
            columns,
        )
        .unwrap()
    }

    #[test]
    fn degrees_defaults_locks_and_clamps_follow_opensim() {
        let model = Model::parse(MODEL, "m.osim").unwrap();
        let s = series(
            &[
                "/jointset/slide/rz/value",
                "/jointset/slide/rz/speed",
                "ty",
                "angle",
                "grf",
            ],
            vec![
                vec![10.0, 90.0],
                vec![0.0, 0.0],
                vec![3.0, 4.0],
                vec![-30.0, 45.0],
                vec![1.0, 2.0],
            ],
        );
        let motion = Motion::from_series(&model, &s, true).unwrap();
        assert_eq!(motion.len(), 2);
        // rz: degrees → radians, then clamped to [-1, 1] at 90°.
        assert!((motion.pose(0)[0] - 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(motion.pose(1)[0], 1.0);
        assert_eq!(motion.clamped, vec![("rz".to_string(), 1)]);
        // tx: not in the file, default; ty: locked, held at its default; translations are
        // never converted.
        assert_eq!(motion.pose(1)[1], 0.5);
        assert_eq!(motion.pose(1)[2], 0.25);
        assert_eq!(motion.defaulted, vec!["tx"]);
        assert_eq!(motion.held_locked, vec!["ty"]);
        assert!((motion.pose(1)[3] - 45f64.to_radians()).abs() < 1e-15);
        assert_eq!(motion.converted, vec!["/jointset/slide/rz/value", "angle"]);
        assert_eq!(motion.unused, vec!["/jointset/slide/rz/speed", "grf"]);
        // Radians stay radians.
        let motion = Motion::from_series(&model, &s, false).unwrap();
        assert_eq!(motion.pose(0)[3], -30.0);
    }

    #[test]
    fn a_coordinate_given_twice_is_an_error() {
        let model = Model::parse(MODEL, "m.osim").unwrap();
        let s = series(
            &["angle", "/jointset/pin/angle/value"],
            vec![vec![1.0], vec![2.0]],
        );
        let err = Motion::from_series(&model, &s, false)
            .unwrap_err()
            .to_string();
        assert!(err.contains("both give coordinate 'angle'"), "{err}");
    }

    #[test]
    fn a_motion_evaluates_frame_by_frame() {
        let model = Model::parse(MODEL, "m.osim").unwrap();
        let s = series(&["angle"], vec![vec![0.0, 0.1, 0.2]]);
        let motion = Motion::from_series(&model, &s, false).unwrap();
        let mut evaluator = model.evaluator(&[] as &[&str], &["angle"]).unwrap();
        let mut calls = 0;
        let out = evaluator.evaluate_motion(&motion, |_| calls += 1).unwrap();
        assert_eq!(calls, 3);
        assert_eq!(out.time, vec![0.0, 0.01, 0.02]);
        assert!(out.lengths.is_empty());
        assert_eq!(out.length_series().unwrap().n_columns(), 0);
    }
}
