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

use crate::error::MtuPart;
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
/// property names (`impulso_hill::Thelen2003Parameters`, [`MillardMuscle`]).
#[derive(Debug, Clone, PartialEq)]
pub enum SubjectCurves {
    /// Point sets every MTU shares, interpolated as CEINMS interpolates them.
    Points(Curves),
    /// OpenSim 4.6's `Thelen2003Muscle` curves from each MTU's properties.
    Thelen2003(PerMtu<Thelen2003Parameters>),
    /// OpenSim 4.6's `Millard2012EquilibriumMuscle` curves from each MTU's properties (the
    /// damped model's adjustments when its `fiber_damping` ≥ 0.001).
    Millard2012(PerMtu<MillardMuscle>),
}

/// The curves of one `Millard2012EquilibriumMuscle`: `impulso-hill`'s parameters, and the
/// muscle's `fiber_damping`, which selects OpenSim's damped (≥ [`MILLARD_MIN_DAMPING`]) or
/// undamped curve adjustments. Written as one object: `fiber_damping`, then the parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MillardMuscle {
    /// OpenSim's `fiber_damping` (default 0.1).
    pub fiber_damping: f64,
    /// The four curves' properties.
    #[serde(flatten)]
    pub curves: Millard2012Parameters,
}

impl MillardMuscle {
    /// OpenSim 4.6's defaults.
    pub const OPENSIM_DEFAULT: MillardMuscle = MillardMuscle {
        fiber_damping: 0.1,
        curves: Millard2012Parameters::OPENSIM_DEFAULT,
    };

    /// Whether OpenSim's damped model applies (`fiber_damping` ≥ [`MILLARD_MIN_DAMPING`]).
    pub fn damped(&self) -> bool {
        self.fiber_damping >= MILLARD_MIN_DAMPING
    }
}

impl<'de> Deserialize<'de> for MillardMuscle {
    /// `fiber_damping`, then the rest as [`Millard2012Parameters`] (whose unknown fields are
    /// errors: serde's `flatten` would let them pass).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        use serde::de::Error as _;
        let mut fields = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
        let fiber_damping = fields
            .remove("fiber_damping")
            .ok_or_else(|| D::Error::missing_field("fiber_damping"))
            .and_then(|v| f64::deserialize(v).map_err(D::Error::custom))?;
        let curves = Millard2012Parameters::deserialize(serde_json::Value::Object(fields))
            .map_err(D::Error::custom)?;
        Ok(MillardMuscle {
            fiber_damping,
            curves,
        })
    }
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
    Thelen2003(PerMtu<Thelen2003Parameters>),
    Millard2012(PerMtu<MillardMuscle>),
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
            ModelError::mtu(mtu, MtuPart::Curves, e.to_string())
        };
        match self {
            SubjectCurves::Points(c) => {
                let set = c.curve_set()?;
                Ok(mtus.into_iter().map(|_| set.clone()).collect())
            }
            SubjectCurves::Thelen2003(p) => mtus
                .into_iter()
                .map(|m| CurveSet::thelen2003(p.of(m)).map_err(|e| named(m, e)))
                .collect(),
            SubjectCurves::Millard2012(p) => mtus
                .into_iter()
                .map(|m| {
                    let muscle = p.of(m);
                    CurveSet::millard2012(muscle.curves, muscle.damped()).map_err(|e| named(m, e))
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
        let mut other = MillardMuscle::OPENSIM_DEFAULT;
        other.curves.tendon_strain_at_one_norm_force = 0.06;
        let list = vec![
            ("a".to_string(), MillardMuscle::OPENSIM_DEFAULT),
            ("b".to_string(), other),
            ("c".to_string(), MillardMuscle::OPENSIM_DEFAULT),
        ];
        let curves = SubjectCurves::Millard2012(PerMtu::from_list(&list).unwrap());
        let text = serde_json::to_string(&curves).unwrap();
        assert!(text.starts_with(r#"{"millard2012":{"default":"#), "{text}");
        let back: SubjectCurves = serde_json::from_str(&text).unwrap();
        assert_eq!(back, curves);
        // A misspelt property is an error, as is a missing damping.
        for (edit, needle) in [
            (
                text.replacen("\"minimum_value\"", "\"minimum_valeu\"", 1),
                "minimum_valeu",
            ),
            (
                text.replacen("\"fiber_damping\"", "\"fibre_damping\"", 1),
                "fiber_damping",
            ),
        ] {
            let e = serde_json::from_str::<SubjectCurves>(&edit).unwrap_err();
            assert!(e.to_string().contains(needle), "{e}");
        }
        let SubjectCurves::Millard2012(p) = &back else {
            panic!()
        };
        assert_eq!(p.mtus.len(), 1);
        assert_eq!(p.of("b").curves.tendon_strain_at_one_norm_force, 0.06);
        assert!(curves.validate(["a", "b", "c"]).is_ok());
        // The old format (point sets) still reads.
        let old = serde_json::to_string(&Curves::default()).unwrap();
        assert_eq!(
            serde_json::from_str::<SubjectCurves>(&old).unwrap(),
            SubjectCurves::default()
        );
        // A bad property is named with its MTU.
        let mut bad = other;
        bad.curves.max_eccentric_velocity_force_multiplier = 0.5;
        let list = vec![
            ("a".to_string(), MillardMuscle::OPENSIM_DEFAULT),
            ("b".to_string(), bad),
        ];
        let curves = SubjectCurves::Millard2012(PerMtu::from_list(&list).unwrap());
        let e = curves.validate(["a", "b"]).unwrap_err().to_string();
        assert!(
            e.contains("MTU 'b'") && e.contains("max_eccentric_velocity_force_multiplier"),
            "{e}"
        );
        let thelen = SubjectCurves::Thelen2003(PerMtu {
            default: Thelen2003Parameters::OPENSIM_DEFAULT,
            mtus: BTreeMap::new(),
        });
        let text = serde_json::to_string(&thelen).unwrap();
        assert_eq!(
            serde_json::from_str::<SubjectCurves>(&text).unwrap(),
            thelen
        );
    }
}
