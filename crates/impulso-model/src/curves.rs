//! The force curves of a subject ([`SubjectCurves`]): four point sets every MTU shares, a
//! person can read and edit (CEINMS's default points unless the subject file gives others,
//! [`Curves`]), or OpenSim's Thelen2003 or Millard2012 curves from each MTU's properties.

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use impulso_hill::{
    CEINMS_ACTIVE_FORCE_LENGTH, CEINMS_END_CONDITION, CEINMS_FORCE_VELOCITY,
    CEINMS_PASSIVE_FORCE_LENGTH, CEINMS_TENDON_FORCE_STRAIN, CurveSet, MILLARD_MIN_DAMPING,
    Millard2012Parameters, PointSet, SplineCurves, Thelen2003Parameters,
};
use impulso_osim::{Millard2012Properties, Thelen2003Properties};

use crate::{ModelError, Result};

/// One curve's points: abscissae (strictly increasing) and ordinates, the same number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvePoints {
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

impl CurvePoints {
    fn from_set(points: PointSet<'_>) -> Self {
        CurvePoints {
            x: points.x.to_vec(),
            y: points.y.to_vec(),
        }
    }

    fn as_set(&self) -> PointSet<'_> {
        PointSet {
            x: &self.x,
            y: &self.y,
        }
    }
}

/// The force–length, force–velocity and tendon curves of every MTU of a subject (SPEC §7).
/// They are interpolated as CEINMS 0.9 interpolates them (Forsythe–Malcolm–Moler cubic
/// splines, held constant beyond their end points; `docs/hill.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curves {
    /// `f_A(l̃_a)`: active force against normalised fibre length.
    pub active_force_length: CurvePoints,
    /// `f_P(l̃)`: passive force against normalised fibre length.
    pub passive_force_length: CurvePoints,
    /// `f_V(ṽ)`: force against normalised fibre velocity (negative = shortening).
    pub force_velocity: CurvePoints,
    /// `f_T(ε)`: tendon force against tendon strain.
    pub tendon_force_strain: CurvePoints,
}

impl Default for Curves {
    /// CEINMS's default points (SPEC §7).
    fn default() -> Self {
        Curves {
            active_force_length: CurvePoints::from_set(CEINMS_ACTIVE_FORCE_LENGTH),
            passive_force_length: CurvePoints::from_set(CEINMS_PASSIVE_FORCE_LENGTH),
            force_velocity: CurvePoints::from_set(CEINMS_FORCE_VELOCITY),
            tendon_force_strain: CurvePoints::from_set(CEINMS_TENDON_FORCE_STRAIN),
        }
    }
}

impl Curves {
    /// Checks every curve's ordinates against [`impulso_hill::limits::check_curve_values`]:
    /// non-negative, not all zero.
    pub fn check_plausible(&self) -> Result<()> {
        use impulso_hill::limits::check_curve_values;
        check_curve_values("activeForceLength", &self.active_force_length.y)?;
        check_curve_values("passiveForceLength", &self.passive_force_length.y)?;
        check_curve_values("forceVelocity", &self.force_velocity.y)?;
        check_curve_values("tendonForceStrain", &self.tendon_force_strain.y)?;
        Ok(())
    }

    /// The curve set the MTUs share (one copy behind an `Arc`). Fails naming the curve when
    /// its points are not usable (lengths differ, abscissae not increasing, non-finite).
    pub fn curve_set(&self) -> Result<CurveSet> {
        Ok(CurveSet::Spline(Arc::new(SplineCurves::from_points(
            self.active_force_length.as_set(),
            self.passive_force_length.as_set(),
            self.force_velocity.as_set(),
            self.tendon_force_strain.as_set(),
            CEINMS_END_CONDITION,
        )?)))
    }
}

/// Curve properties for every MTU: one set, and the MTUs whose own differ from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerMtu<P> {
    /// The properties of every MTU not listed in `mtus`.
    pub default: P,
    /// MTU name → its own properties.
    #[serde(default = "BTreeMap::new", skip_serializing_if = "BTreeMap::is_empty")]
    pub mtus: BTreeMap<String, P>,
}

impl<P: Copy + PartialEq> PerMtu<P> {
    /// From each MTU's properties (at least one): the first MTU's are the default.
    pub fn from_list(list: &[(String, P)]) -> Option<Self> {
        let (_, default) = list.first()?;
        Some(PerMtu {
            default: *default,
            mtus: list
                .iter()
                .filter(|(_, p)| p != default)
                .map(|(n, p)| (n.clone(), *p))
                .collect(),
        })
    }

    /// The properties of MTU `name`.
    pub fn of(&self, name: &str) -> P {
        self.mtus.get(name).copied().unwrap_or(self.default)
    }
}

/// The force curves of a subject's MTUs.
///
/// In a subject file: the four point sets as before (`{"active_force_length": …}`), or
/// `{"thelen2003": {"default": {…}, "mtus": {…}}}` / `{"millard2012": {…}}` with OpenSim's
/// property names (`impulso_osim::Thelen2003Properties`, `Millard2012Properties`).
#[derive(Debug, Clone, PartialEq)]
pub enum SubjectCurves {
    /// Point sets every MTU shares, interpolated as CEINMS interpolates them.
    Points(Curves),
    /// OpenSim 4.6's `Thelen2003Muscle` curves from each MTU's properties.
    Thelen2003(PerMtu<Thelen2003Properties>),
    /// OpenSim 4.6's `Millard2012EquilibriumMuscle` curves from each MTU's properties (the
    /// damped model's adjustments when its `fiber_damping` ≥ 0.001).
    Millard2012(PerMtu<Millard2012Properties>),
}

impl Default for SubjectCurves {
    /// CEINMS's default points.
    fn default() -> Self {
        SubjectCurves::Points(Curves::default())
    }
}

impl From<Curves> for SubjectCurves {
    fn from(c: Curves) -> Self {
        SubjectCurves::Points(c)
    }
}

/// The tagged form of the OpenSim curve sets in a subject file.
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum Tagged {
    Thelen2003(PerMtu<Thelen2003Properties>),
    Millard2012(PerMtu<Millard2012Properties>),
}

impl Serialize for SubjectCurves {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            SubjectCurves::Points(c) => c.serialize(s),
            SubjectCurves::Thelen2003(p) => Tagged::Thelen2003(p.clone()).serialize(s),
            SubjectCurves::Millard2012(p) => Tagged::Millard2012(p.clone()).serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for SubjectCurves {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let value = serde_json::Value::deserialize(d)?;
        let tagged = value
            .as_object()
            .is_some_and(|o| o.contains_key("thelen2003") || o.contains_key("millard2012"));
        if tagged {
            Ok(
                match Tagged::deserialize(value).map_err(D::Error::custom)? {
                    Tagged::Thelen2003(p) => SubjectCurves::Thelen2003(p),
                    Tagged::Millard2012(p) => SubjectCurves::Millard2012(p),
                },
            )
        } else {
            Curves::deserialize(value)
                .map(SubjectCurves::Points)
                .map_err(D::Error::custom)
        }
    }
}

/// Which curves a subject built from an `.osim` gets ([`crate::subject_from_osim`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CurveChoice {
    /// The muscle class's own curves (the natural default: the model's author chose them):
    /// Thelen2003 for `Thelen2003Muscle`, Millard2012 for `Millard2012EquilibriumMuscle`,
    /// from each muscle's properties. A muscle of another class, or MTUs of two classes, is
    /// an error naming the MTU and class.
    #[default]
    Model,
    /// CEINMS's default point sets (the paper's and CEINMS's curves), for every MTU.
    Ceinms,
    /// OpenSim's Thelen2003 curves: each `Thelen2003Muscle`'s properties, OpenSim's defaults
    /// for muscles of other classes.
    Thelen2003,
    /// OpenSim's Millard2012 curves: each `Millard2012EquilibriumMuscle`'s properties,
    /// OpenSim's defaults for muscles of other classes.
    Millard2012,
}

/// The curves of the subject MTUs `names` of `model` by `choice`.
pub fn curves_from_osim(
    model: &impulso_osim::Model,
    names: &[&str],
    choice: CurveChoice,
) -> Result<SubjectCurves> {
    use impulso_osim::MuscleCurves;
    let empty = || {
        ModelError::invalid(
            format!("model '{}'", model.name()),
            "no muscle to take curves from",
        )
    };
    let muscles = names
        .iter()
        .map(|n| Ok((n.to_string(), model.muscle(n)?)))
        .collect::<Result<Vec<_>>>()?;
    let thelen = |m: &impulso_osim::Muscle| match m.curves {
        Some(MuscleCurves::Thelen2003(p)) => p,
        _ => Thelen2003Properties::OPENSIM_DEFAULT,
    };
    let millard = |m: &impulso_osim::Muscle| match m.curves {
        Some(MuscleCurves::Millard2012(p)) => p,
        _ => Millard2012Properties::OPENSIM_DEFAULT,
    };
    let thelen_list = || -> Vec<(String, Thelen2003Properties)> {
        muscles
            .iter()
            .map(|(n, m)| (n.clone(), thelen(m)))
            .collect()
    };
    let millard_list = || -> Vec<(String, Millard2012Properties)> {
        muscles
            .iter()
            .map(|(n, m)| (n.clone(), millard(m)))
            .collect()
    };
    match choice {
        CurveChoice::Ceinms => Ok(SubjectCurves::default()),
        CurveChoice::Thelen2003 => Ok(SubjectCurves::Thelen2003(
            PerMtu::from_list(&thelen_list()).ok_or_else(empty)?,
        )),
        CurveChoice::Millard2012 => Ok(SubjectCurves::Millard2012(
            PerMtu::from_list(&millard_list()).ok_or_else(empty)?,
        )),
        CurveChoice::Model => {
            let (first_name, first) = muscles.first().ok_or_else(empty)?;
            for (name, m) in &muscles {
                if m.curves.is_none() {
                    return Err(ModelError::invalid(
                        format!("MTU '{name}'"),
                        format!(
                            "its class {} has no curve set in Impulso (Thelen2003Muscle and                              Millard2012EquilibriumMuscle have): choose the curves with                              --curves ceinms|thelen2003|millard2012",
                            m.class
                        ),
                    ));
                }
                if m.class != first.class {
                    return Err(ModelError::invalid(
                        format!("MTU '{name}'"),
                        format!(
                            "its class {} differs from {first_name}'s {}: a subject has one                              curve set; choose it with --curves ceinms|thelen2003|millard2012",
                            m.class, first.class
                        ),
                    ));
                }
            }
            Ok(match first.curves {
                Some(MuscleCurves::Thelen2003(_)) => {
                    SubjectCurves::Thelen2003(PerMtu::from_list(&thelen_list()).ok_or_else(empty)?)
                }
                _ => SubjectCurves::Millard2012(
                    PerMtu::from_list(&millard_list()).ok_or_else(empty)?,
                ),
            })
        }
    }
}

/// `impulso-hill`'s Thelen2003 constants from OpenSim's properties.
pub fn thelen2003_parameters(p: &Thelen2003Properties) -> Thelen2003Parameters {
    Thelen2003Parameters {
        fmax_tendon_strain: p.FmaxTendonStrain,
        fmax_muscle_strain: p.FmaxMuscleStrain,
        kshape_active: p.KshapeActive,
        kshape_passive: p.KshapePassive,
        af: p.Af,
        flen: p.Flen,
        fv_linear_extrap_threshold: p.fv_linear_extrap_threshold,
    }
}

/// `impulso-hill`'s Millard2012 parameters from OpenSim's properties, and whether the muscle
/// is damped (OpenSim's damped model: `fiber_damping` ≥ 0.001).
pub fn millard2012_parameters(p: &Millard2012Properties) -> (Millard2012Parameters, bool) {
    let shape = |s: Option<impulso_osim::CurveShape>| {
        s.map(|s| impulso_hill::CurveShape {
            low: s.low,
            stiffness_at_one_norm_force: s.stiffness_at_one_norm_force,
            curviness: s.curviness,
        })
    };
    (
        Millard2012Parameters {
            min_norm_active_fiber_length: p.min_norm_active_fiber_length,
            transition_norm_fiber_length: p.transition_norm_fiber_length,
            max_norm_active_fiber_length: p.max_norm_active_fiber_length,
            shallow_ascending_slope: p.shallow_ascending_slope,
            minimum_value: p.minimum_value,
            concentric_slope_at_vmax: p.concentric_slope_at_vmax,
            concentric_slope_near_vmax: p.concentric_slope_near_vmax,
            isometric_slope: p.isometric_slope,
            eccentric_slope_at_vmax: p.eccentric_slope_at_vmax,
            eccentric_slope_near_vmax: p.eccentric_slope_near_vmax,
            max_eccentric_velocity_force_multiplier: p.max_eccentric_velocity_force_multiplier,
            concentric_curviness: p.concentric_curviness,
            eccentric_curviness: p.eccentric_curviness,
            passive_strain_at_zero_force: p.passive_strain_at_zero_force,
            passive_strain_at_one_norm_force: p.passive_strain_at_one_norm_force,
            passive_shape: shape(p.passive_shape),
            tendon_strain_at_one_norm_force: p.tendon_strain_at_one_norm_force,
            tendon_shape: shape(p.tendon_shape),
        },
        p.fiber_damping >= MILLARD_MIN_DAMPING,
    )
}

impl SubjectCurves {
    /// Checks the curves: the point sets' ordinates ([`Curves::check_plausible`]) and that
    /// they build; OpenSim's properties of every MTU in `mtus` build (errors name the MTU).
    pub fn validate<'a>(&self, mtus: impl IntoIterator<Item = &'a str>) -> Result<()> {
        if let SubjectCurves::Points(c) = self {
            c.check_plausible()?;
        }
        self.curve_sets(mtus).map(|_| ())
    }

    /// The curve set of each MTU of `mtus`, in order (one shared copy for point sets); errors
    /// name the MTU and the curve property.
    pub fn curve_sets<'a>(&self, mtus: impl IntoIterator<Item = &'a str>) -> Result<Vec<CurveSet>> {
        let named = |mtu: &str, e: impulso_hill::HillError| {
            ModelError::invalid(
                format!("MTU '{mtu}', subject field 'curves'"),
                e.to_string(),
            )
        };
        match self {
            SubjectCurves::Points(c) => {
                let set = c.curve_set()?;
                Ok(mtus.into_iter().map(|_| set.clone()).collect())
            }
            SubjectCurves::Thelen2003(p) => mtus
                .into_iter()
                .map(|m| {
                    CurveSet::thelen2003(thelen2003_parameters(&p.of(m))).map_err(|e| named(m, e))
                })
                .collect(),
            SubjectCurves::Millard2012(p) => mtus
                .into_iter()
                .map(|m| {
                    let (params, damped) = millard2012_parameters(&p.of(m));
                    CurveSet::millard2012(params, damped).map_err(|e| named(m, e))
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_ceinms_and_bad_points_are_named() {
        let c = Curves::default();
        assert_eq!(c.active_force_length.x, CEINMS_ACTIVE_FORCE_LENGTH.x);
        assert!(c.curve_set().is_ok());
        let mut bad = c.clone();
        bad.force_velocity.x[3] = 5.0;
        let msg = bad.curve_set().unwrap_err().to_string();
        assert!(msg.contains("forceVelocity"), "{msg}");
    }

    #[test]
    fn opensim_curve_sets_round_trip_and_name_the_mtu() {
        let mut other = Millard2012Properties::OPENSIM_DEFAULT;
        other.tendon_strain_at_one_norm_force = 0.06;
        let list = vec![
            ("a".to_string(), Millard2012Properties::OPENSIM_DEFAULT),
            ("b".to_string(), other),
            ("c".to_string(), Millard2012Properties::OPENSIM_DEFAULT),
        ];
        let curves = SubjectCurves::Millard2012(PerMtu::from_list(&list).unwrap());
        let text = serde_json::to_string(&curves).unwrap();
        assert!(text.starts_with(r#"{"millard2012":{"default":"#), "{text}");
        let back: SubjectCurves = serde_json::from_str(&text).unwrap();
        assert_eq!(back, curves);
        let SubjectCurves::Millard2012(p) = &back else {
            panic!()
        };
        assert_eq!(p.mtus.len(), 1);
        assert_eq!(p.of("b").tendon_strain_at_one_norm_force, 0.06);
        assert!(curves.validate(["a", "b", "c"]).is_ok());
        // The old format (point sets) still reads.
        let old = serde_json::to_string(&Curves::default()).unwrap();
        assert_eq!(
            serde_json::from_str::<SubjectCurves>(&old).unwrap(),
            SubjectCurves::default()
        );
        // A bad property is named with its MTU.
        let mut bad = other;
        bad.max_eccentric_velocity_force_multiplier = 0.5;
        let list = vec![
            ("a".to_string(), Millard2012Properties::OPENSIM_DEFAULT),
            ("b".to_string(), bad),
        ];
        let curves = SubjectCurves::Millard2012(PerMtu::from_list(&list).unwrap());
        let e = curves.validate(["a", "b"]).unwrap_err().to_string();
        assert!(
            e.contains("MTU 'b'") && e.contains("max_eccentric_velocity_force_multiplier"),
            "{e}"
        );
        let thelen = SubjectCurves::Thelen2003(PerMtu {
            default: Thelen2003Properties::OPENSIM_DEFAULT,
            mtus: BTreeMap::new(),
        });
        let text = serde_json::to_string(&thelen).unwrap();
        assert_eq!(
            serde_json::from_str::<SubjectCurves>(&text).unwrap(),
            thelen
        );
    }
}
