//! What is calibrated, as data: [`ParameterSet`] is a list of [`ParameterSpec`]s, each naming a
//! [`Quantity`], how it is shared between MTUs ([`Assignment`]) and its bounds ([`Range`]).
//!
//! The JSON form (serde) is meant to be written by hand:
//!
//! ```json
//! { "parameters": [
//!     { "quantity": "c1", "assignment": "per_mtu", "range": { "absolute": [-0.95, -0.05] } },
//!     { "quantity": "tendon_slack_length", "assignment": "per_mtu",
//!       "range": { "relative": [0.95, 1.05] } },
//!     { "quantity": "strength", "assignment": "subject_groups",
//!       "range": { "absolute": [0.5, 2.0] } },
//!     { "quantity": "shape_factor", "assignment": { "groups": [
//!         { "name": "calf", "mtus": ["soleus_r", "med_gas_r", "lat_gas_r"] } ] },
//!       "range": { "absolute": [-2.999, -0.001] }, "mtus": null }
//! ] }
//! ```

use serde::{Deserialize, Serialize};

/// A calibratable quantity of one MTU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// `C1` of the activation filter (SPEC §6).
    C1,
    /// `C2` of the activation filter.
    C2,
    /// The shape factor `A` of the activation non-linearity.
    ShapeFactor,
    /// `l_opt`, m.
    OptimalFiberLength,
    /// `l_ts`, m.
    TendonSlackLength,
    /// The strength coefficient `s` (scales `F_max`).
    #[serde(alias = "strength_coefficient")]
    Strength,
    /// The MTU's path scale `k` (issue 20): its length is `k l(q)` and its moment arms
    /// `k r(q)`, `l` the model's own B-spline geometry (`impulso_model::PathScale`). An
    /// absolute coordinate whose range must hold 1 (the model's own geometry), regularised
    /// toward 1 by [`ParameterSpec::regularisation`].
    PathScale,
}

impl Quantity {
    /// Every quantity, in the order of [`Quantity::index`].
    pub const ALL: [Quantity; 7] = [
        Quantity::C1,
        Quantity::C2,
        Quantity::ShapeFactor,
        Quantity::OptimalFiberLength,
        Quantity::TendonSlackLength,
        Quantity::Strength,
        Quantity::PathScale,
    ];

    /// Number of quantities.
    pub const COUNT: usize = 7;

    /// Position in [`Quantity::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in files and messages (`c1`, `tendon_slack_length`, …).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::C1 => "c1",
            Quantity::C2 => "c2",
            Quantity::ShapeFactor => "shape_factor",
            Quantity::OptimalFiberLength => "optimal_fiber_length",
            Quantity::TendonSlackLength => "tendon_slack_length",
            Quantity::Strength => "strength",
            Quantity::PathScale => "path_scale",
        }
    }

    /// True when a change of this quantity needs the MTU to be simulated again. The strength
    /// coefficient scales every force of the MTU — the fibre's and, with an elastic tendon, the
    /// tendon's — so it cancels from the equilibrium: the fibre lengths do not change and the
    /// force is proportional to it. Only the strength needs no new simulation.
    pub fn needs_simulation(self) -> bool {
        self != Quantity::Strength
    }

    /// The range a value must lie in for the model to accept it, as an open or half-open
    /// interval: `(lower, upper, upper_inclusive)`. Bounds of a parameter set must lie inside.
    pub fn physical_range(self) -> (f64, f64, bool) {
        match self {
            Quantity::C1 | Quantity::C2 => (-1.0, 0.0, false),
            Quantity::ShapeFactor => (-3.0, 0.0, true),
            Quantity::OptimalFiberLength | Quantity::TendonSlackLength | Quantity::Strength => {
                (0.0, f64::INFINITY, false)
            }
            Quantity::PathScale => {
                let [lo, hi] = impulso_model::PATH_SCALE_RANGE;
                // Closed at both ends in the subject; the open lower end costs nothing.
                (lo - f64::EPSILON, hi, true)
            }
        }
    }
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A named group of MTUs sharing one value.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MtuGroup {
    /// The group's name, used in reports (e.g. `hip_flexors`).
    pub name: String,
    /// Its MTUs, by OpenSim or short name.
    pub mtus: Vec<String>,
}

impl MtuGroup {
    /// A group from its name and members.
    pub fn new<S: Into<String>>(
        name: impl Into<String>,
        mtus: impl IntoIterator<Item = S>,
    ) -> Self {
        MtuGroup {
            name: name.into(),
            mtus: mtus.into_iter().map(Into::into).collect(),
        }
    }
}

/// How one quantity is shared between the MTUs it calibrates (CEINMS's `single`, `global`,
/// `muscleGroups`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Assignment {
    /// One value per MTU (CEINMS `single`).
    PerMtu,
    /// One value shared by all of them (CEINMS `global`).
    Global,
    /// One value per group listed (CEINMS `muscleGroups`); MTUs in no group are not calibrated.
    Groups(Vec<MtuGroup>),
    /// One value per strength group of the subject (SPEC §9's eleven functional groups for
    /// gait2392, or whatever grouping the subject file gives).
    SubjectGroups,
}

/// The bounds of a quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Range {
    /// `[lower, upper]` in the quantity's units; the coordinate is the value itself.
    Absolute([f64; 2]),
    /// `[lower, upper]` as factors of each MTU's initial value (CEINMS
    /// `relativeToSubjectValue`); the coordinate is that factor, and every MTU of a group gets
    /// its own initial value times it.
    Relative([f64; 2]),
}

impl Range {
    /// The two numbers.
    pub fn limits(&self) -> [f64; 2] {
        match *self {
            Range::Absolute(l) | Range::Relative(l) => l,
        }
    }

    /// True for [`Range::Relative`].
    pub fn is_relative(&self) -> bool {
        matches!(self, Range::Relative(_))
    }
}

/// One entry of a parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterSpec {
    /// What is calibrated.
    pub quantity: Quantity,
    /// How it is shared.
    pub assignment: Assignment,
    /// Its bounds.
    pub range: Range,
    /// When given, only these MTUs (by OpenSim or short name) are calibrated for this quantity;
    /// otherwise every MTU that spans a calibrated DOF.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mtus: Option<Vec<String>>,
    /// `path_scale` only: the weight `w` of the penalty `w Σ_m (k_m − 1)²` over the entry's
    /// MTUs added to the objective, keeping the personalised geometry near the model's own
    /// ([`DEFAULT_PATH_REGULARISATION`] when not given; 0 switches it off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regularisation: Option<f64>,
}

/// The default weight of the path-scale penalty: a 10 % scale of one MTU costs 0.1, a tenth of
/// what predicting the mean moment of one DOF on one trial costs in SPEC §9's objective.
pub const DEFAULT_PATH_REGULARISATION: f64 = 10.0;

/// The bounds of [`ParameterSet::personalised`]'s path scales.
pub const PERSONALISED_PATH_SCALE: [f64; 2] = [0.8, 1.2];

impl ParameterSpec {
    /// An entry for every MTU spanning a calibrated DOF.
    pub fn new(quantity: Quantity, assignment: Assignment, range: Range) -> Self {
        ParameterSpec {
            quantity,
            assignment,
            range,
            mtus: None,
            regularisation: None,
        }
    }

    /// Restricts the entry to these MTUs.
    pub fn only<S: Into<String>>(mut self, mtus: impl IntoIterator<Item = S>) -> Self {
        self.mtus = Some(mtus.into_iter().map(Into::into).collect());
        self
    }
}

/// What a calibration adjusts: an ordered list of entries. The order fixes the order of the
/// optimiser's coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterSet {
    /// The entries.
    pub parameters: Vec<ParameterSpec>,
}

impl ParameterSet {
    /// SPEC §9 (Sartori et al. 2013): per MTU `C1, C2 ∈ [−0.95, −0.05]`,
    /// `A ∈ [−2.999, −0.001]`, tendon slack length within ±5 % and optimal fibre length
    /// within ±2.5 % of their initial values; strength coefficients in `[0.5, 2]` shared by the
    /// subject's strength groups.
    ///
    /// ```
    /// use impulso_calibration::{ParameterSet, Quantity};
    /// let set = ParameterSet::sartori2013();
    /// assert_eq!(set.parameters.len(), 6);
    /// assert_eq!(set.parameters[5].quantity, Quantity::Strength);
    /// ```
    pub fn sartori2013() -> Self {
        use Assignment::{PerMtu, SubjectGroups};
        use Range::{Absolute, Relative};
        ParameterSet {
            parameters: vec![
                ParameterSpec::new(Quantity::C1, PerMtu, Absolute([-0.95, -0.05])),
                ParameterSpec::new(Quantity::C2, PerMtu, Absolute([-0.95, -0.05])),
                ParameterSpec::new(Quantity::ShapeFactor, PerMtu, Absolute([-2.999, -0.001])),
                ParameterSpec::new(Quantity::TendonSlackLength, PerMtu, Relative([0.95, 1.05])),
                ParameterSpec::new(
                    Quantity::OptimalFiberLength,
                    PerMtu,
                    Relative([0.975, 1.025]),
                ),
                ParameterSpec::new(Quantity::Strength, SubjectGroups, Absolute([0.5, 2.0])),
            ],
        }
    }

    /// SPEC §9's set ([`ParameterSet::sartori2013`]) plus geometry personalisation: a path
    /// scale per MTU in [`PERSONALISED_PATH_SCALE`], regularised toward the model's geometry
    /// with [`DEFAULT_PATH_REGULARISATION`] (`docs/calibration.md`).
    ///
    /// ```
    /// use impulso_calibration::{ParameterSet, Quantity};
    /// let set = ParameterSet::personalised();
    /// assert_eq!(set.parameters.last().unwrap().quantity, Quantity::PathScale);
    /// ```
    pub fn personalised() -> Self {
        let mut set = Self::sartori2013();
        set.parameters.push(ParameterSpec::new(
            Quantity::PathScale,
            Assignment::PerMtu,
            Range::Absolute(PERSONALISED_PATH_SCALE),
        ));
        set
    }

    /// The same set without the entries of `quantity`.
    ///
    /// ```
    /// use impulso_calibration::{ParameterSet, Quantity};
    /// let set = ParameterSet::sartori2013().without(Quantity::OptimalFiberLength);
    /// assert_eq!(set.parameters.len(), 5);
    /// ```
    pub fn without(mut self, quantity: Quantity) -> Self {
        self.parameters.retain(|p| p.quantity != quantity);
        self
    }

    /// Only the entries of these quantities (e.g. strength and shape factors).
    pub fn only(mut self, quantities: &[Quantity]) -> Self {
        self.parameters.retain(|p| quantities.contains(&p.quantity));
        self
    }
}

impl Default for ParameterSet {
    fn default() -> Self {
        Self::sartori2013()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_and_hand_written_form() {
        let set = ParameterSet::sartori2013();
        let json = serde_json::to_string_pretty(&set).unwrap();
        let back: ParameterSet = serde_json::from_str(&json).unwrap();
        assert_eq!(back, set);
        let hand = r#"{ "parameters": [
            { "quantity": "strength_coefficient", "assignment": { "groups": [
                { "name": "calf", "mtus": ["soleus_r", "gasmed"] } ] },
              "range": { "absolute": [0.5, 2.0] } },
            { "quantity": "c1", "assignment": "global", "range": { "absolute": [-0.9, -0.1] },
              "mtus": ["soleus_r"] }
        ] }"#;
        let set: ParameterSet = serde_json::from_str(hand).unwrap();
        assert_eq!(set.parameters[0].quantity, Quantity::Strength);
        assert_eq!(
            set.parameters[0].assignment,
            Assignment::Groups(vec![MtuGroup::new("calf", ["soleus_r", "gasmed"])])
        );
        assert_eq!(
            set.parameters[1].mtus.as_deref(),
            Some(&["soleus_r".to_string()][..])
        );
        let bad = r#"{ "parameters": [ { "quantity": "pennation", "assignment": "global",
            "range": { "absolute": [0, 1] } } ] }"#;
        assert!(serde_json::from_str::<ParameterSet>(bad).is_err());
    }

    #[test]
    fn only_strength_needs_no_simulation() {
        for q in Quantity::ALL {
            assert_eq!(q.needs_simulation(), q != Quantity::Strength);
            assert_eq!(Quantity::ALL[q.index()], q);
        }
    }
}
