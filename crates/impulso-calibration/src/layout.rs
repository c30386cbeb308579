//! A [`ParameterSet`] resolved against one subject and one set of calibrated DOFs: the
//! optimiser's coordinates, their bounds and starting point, and which MTUs each one moves.

use impulso_model::Subject;
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};
use crate::parameters::{Assignment, DEFAULT_PATH_REGULARISATION, ParameterSet, Quantity, Range};
use crate::subject::quantity_values;

/// The values of every [`Quantity`] of one MTU, indexed by [`Quantity::index`].
pub type QuantityValues = [f64; Quantity::COUNT];

/// The MTU of `subject` called `name` (OpenSim or short name), or an error naming `what`.
fn require_mtu(subject: &Subject, name: &str, what: impl FnOnce() -> String) -> Result<usize> {
    subject
        .mtu_index(name)
        .ok_or_else(|| CalibrationError::UnknownMtu {
            mtu: name.to_string(),
            what: what(),
            available: subject
                .mtus
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Indices of the MTUs of `subject` spanning at least one of `dofs`, in the subject's order.
fn mtus_spanning(subject: &Subject, dofs: &[String]) -> Vec<usize> {
    (0..subject.mtus.len())
        .filter(|&m| subject.mtus[m].dofs.iter().any(|d| dofs.contains(d)))
        .collect()
}

/// One coordinate of the optimiser.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coordinate {
    /// The quantity it sets.
    pub quantity: Quantity,
    /// A name for reports: `quantity[mtu]`, `quantity[group]` or `quantity[all]`.
    pub label: String,
    /// The MTUs it sets (indices into the subject), never empty.
    pub members: Vec<usize>,
    /// True when the coordinate is a factor of each member's initial value.
    pub relative: bool,
    /// Lower bound of the coordinate.
    pub lower: f64,
    /// Upper bound of the coordinate.
    pub upper: f64,
    /// Where the search starts.
    pub start: f64,
    /// The parameter-set entry it comes from (0-based).
    pub entry: usize,
    /// The weight of its penalty `w Σ_members (value − 1)²` in the objective (path scales;
    /// 0 for every other quantity).
    #[serde(default)]
    pub regularisation: f64,
}

/// A parameter set resolved against a subject and a set of calibrated DOFs.
///
/// ```
/// use impulso_calibration::{Layout, ParameterSet, Quantity};
/// use impulso_model::{StrengthGroup, Subject, SubjectMtu};
/// // F_max 1000 N, l_opt 0.05 m, l_ts 0.25 m, no pennation; C1 = C2 = A = −0.5, strength 1.
/// let mtu = |name: &str, dofs: &[&str]| {
///     SubjectMtu::new(name, dofs.iter().map(|d| d.to_string()).collect(), 1000.0, 0.05, 0.25, 0.0)
/// };
/// let mut subject = Subject::new(
///     "example",
///     vec!["knee_angle_r".into(), "ankle_angle_r".into()],
///     vec![mtu("soleus_r", &["ankle_angle_r"]), mtu("med_gas_r", &["knee_angle_r", "ankle_angle_r"]),
///          mtu("vas_lat_r", &["knee_angle_r"])],
/// );
/// let group = |name: &str, mtus: &[&str]| StrengthGroup {
///     name: name.into(),
///     mtus: mtus.iter().map(|m| m.to_string()).collect(),
/// };
/// subject.strength_groups =
///     vec![group("plantar_flexors", &["soleus_r", "med_gas_r"]), group("knee_extensors", &["vas_lat_r"])];
/// // Only the ankle: the vastus and its group drop out.
/// let layout = Layout::resolve(&ParameterSet::sartori2013(), &subject, &["ankle_angle_r".into()]).unwrap();
/// assert_eq!(layout.len(), 5 * 2 + 1);
/// assert_eq!(layout.coordinates()[10].label, "strength[plantar_flexors]");
/// // Tendon slack length is relative: the coordinate is a factor of the initial value.
/// let mut x = layout.start();
/// x[6] = 1.04; // tendon_slack_length[soleus_r]
/// let values = layout.values(&x);
/// assert!((values[0][Quantity::TendonSlackLength.index()] - 0.26).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    coordinates: Vec<Coordinate>,
    initial: Vec<QuantityValues>,
    mtu_names: Vec<String>,
    calibrated_mtus: Vec<usize>,
    dofs: Vec<String>,
    clamped: Vec<usize>,
}

fn check_range(entry: usize, quantity: Quantity, range: &Range) -> Result<()> {
    let [lo, hi] = range.limits();
    let bad = |reason: String| {
        Err(CalibrationError::InvalidParameter {
            entry,
            quantity: quantity.name(),
            reason,
        })
    };
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return bad(format!(
            "range [{lo}, {hi}] must be finite with lower < upper"
        ));
    }
    match range {
        Range::Relative(_) => {
            if lo <= 0.0 {
                return bad(format!(
                    "relative range [{lo}, {hi}] must be positive factors"
                ));
            }
            if quantity == Quantity::PathScale {
                return bad(
                    "a path scale is relative to the model's own geometry already: give an absolute range holding 1"
                        .into(),
                );
            }
            if quantity == Quantity::C1
                || quantity == Quantity::C2
                || quantity == Quantity::ShapeFactor
            {
                return bad(
                    "a relative range of a negative quantity flips its bounds: give an absolute range"
                        .into(),
                );
            }
        }
        Range::Absolute(_) if quantity == Quantity::PathScale && !(lo <= 1.0 && 1.0 <= hi) => {
            return bad(format!(
                "range [{lo}, {hi}] excludes the model's own geometry (path scale 1): the \
                 personalised path is regularised toward it and must be able to stay there"
            ));
        }
        Range::Absolute(_) => {
            let (pl, ph, inclusive) = quantity.physical_range();
            let inside = lo > pl && (hi < ph || (inclusive && hi <= ph));
            if !inside {
                let close = if inclusive { ']' } else { ')' };
                return bad(format!(
                    "absolute range [{lo}, {hi}] must lie inside ({pl}, {ph}{close}"
                ));
            }
        }
    }
    Ok(())
}

impl Layout {
    /// Resolves `set` for `subject`, calibrating the DOFs `dofs`: only MTUs spanning one of them
    /// are calibrated (as in CEINMS), groups lose the other MTUs and empty groups are dropped.
    /// Errors name the entry, the MTU or the DOF.
    ///
    /// With an absolute range, a group starts at its first member's value (CEINMS) clamped into
    /// the range ([`Layout::clamped`] lists the coordinates that needed it); with a relative
    /// range every coordinate starts at 1.
    pub fn resolve(set: &ParameterSet, subject: &Subject, dofs: &[String]) -> Result<Self> {
        for dof in dofs {
            if !subject.dofs.contains(dof) {
                return Err(CalibrationError::UnknownDof {
                    dof: dof.clone(),
                    what: "the subject".into(),
                    available: subject.dofs.join(", "),
                });
            }
        }
        let calibrated = mtus_spanning(subject, dofs);
        let values: Vec<QuantityValues> = (0..subject.mtus.len())
            .map(|m| quantity_values(subject, m))
            .collect();
        let mut owner: Vec<[Option<usize>; Quantity::COUNT]> =
            vec![[None; Quantity::COUNT]; subject.mtus.len()];
        let mut coordinates = Vec::new();
        let mut clamped = Vec::new();
        for (entry, spec) in set.parameters.iter().enumerate() {
            let q = spec.quantity;
            check_range(entry, q, &spec.range)?;
            let invalid = |reason: String| CalibrationError::InvalidParameter {
                entry,
                quantity: q.name(),
                reason,
            };
            let regularisation = match (q, spec.regularisation) {
                (Quantity::PathScale, None) => DEFAULT_PATH_REGULARISATION,
                (Quantity::PathScale, Some(w)) if w.is_finite() && w >= 0.0 => w,
                (Quantity::PathScale, Some(w)) => {
                    return Err(invalid(format!(
                        "regularisation {w} must be finite and >= 0"
                    )));
                }
                (_, None) => 0.0,
                (_, Some(_)) => {
                    return Err(invalid(
                        "a regularisation applies to path_scale entries only".into(),
                    ));
                }
            };
            let candidates: Vec<usize> = match &spec.mtus {
                Some(names) => {
                    let mut idx = Vec::with_capacity(names.len());
                    for n in names {
                        let i = require_mtu(subject, n, || {
                            format!("entry {entry} ({q}) of the parameter set")
                        })?;
                        if calibrated.contains(&i) && !idx.contains(&i) {
                            idx.push(i);
                        }
                    }
                    idx.sort_unstable();
                    idx
                }
                None => calibrated.clone(),
            };
            let groups: Vec<(String, Vec<usize>)> = match &spec.assignment {
                Assignment::PerMtu => candidates
                    .iter()
                    .map(|&m| (subject.mtus[m].name.clone(), vec![m]))
                    .collect(),
                Assignment::Global => vec![("all".into(), candidates.clone())],
                Assignment::Groups(groups) => Self::groups(
                    subject,
                    groups.iter().map(|g| (&g.name, &g.mtus[..])),
                    &candidates,
                    entry,
                    q,
                    "the parameter set",
                )?,
                Assignment::SubjectGroups => {
                    if subject.strength_groups.is_empty() {
                        return Err(invalid("the subject has no strength groups".into()));
                    }
                    Self::groups(
                        subject,
                        subject
                            .strength_groups
                            .iter()
                            .map(|g| (&g.name, &g.mtus[..])),
                        &candidates,
                        entry,
                        q,
                        "the subject's strength groups",
                    )?
                }
            };
            for (name, members) in groups {
                if members.is_empty() {
                    continue;
                }
                if q == Quantity::PathScale && subject.kinematics.is_none() {
                    return Err(invalid(format!(
                        "MTU '{}': the subject has no kinematics (its geometry is prescribed, \
                         e.g. CEINMS's lmt.sto and ma files), so a path scale cannot act on it",
                        subject.mtus[members[0]].name
                    )));
                }
                for &m in &members {
                    if let Some(first) = owner[m][q.index()] {
                        return Err(CalibrationError::Conflict {
                            quantity: q.name(),
                            mtu: subject.mtus[m].name.clone(),
                            first,
                            second: entry,
                        });
                    }
                    owner[m][q.index()] = Some(entry);
                }
                let [lower, upper] = spec.range.limits();
                let relative = spec.range.is_relative();
                let start = if relative {
                    1.0
                } else {
                    let v = values[members[0]][q.index()];
                    let c = v.clamp(lower, upper);
                    if c != v || !v.is_finite() {
                        clamped.push(coordinates.len());
                    }
                    if c.is_finite() {
                        c
                    } else {
                        0.5 * (lower + upper)
                    }
                };
                coordinates.push(Coordinate {
                    quantity: q,
                    label: format!("{q}[{name}]"),
                    members,
                    relative,
                    lower,
                    upper,
                    start,
                    entry,
                    regularisation,
                });
            }
        }
        if coordinates.is_empty() {
            return Err(CalibrationError::NothingToCalibrate {
                dofs: dofs.join(", "),
            });
        }
        Ok(Layout {
            coordinates,
            initial: values,
            mtu_names: subject.mtus.iter().map(|m| m.name.clone()).collect(),
            calibrated_mtus: calibrated,
            dofs: dofs.to_vec(),
            clamped,
        })
    }

    fn groups<'g>(
        subject: &Subject,
        groups: impl Iterator<Item = (&'g String, &'g [String])>,
        candidates: &[usize],
        entry: usize,
        q: Quantity,
        what: &str,
    ) -> Result<Vec<(String, Vec<usize>)>> {
        groups
            .map(|(name, mtus)| {
                let mut members = Vec::with_capacity(mtus.len());
                for n in mtus {
                    let i = require_mtu(subject, n, || {
                        format!("group '{name}' of {what} (entry {entry}, {q})")
                    })?;
                    if candidates.contains(&i) && !members.contains(&i) {
                        members.push(i);
                    }
                }
                Ok((name.clone(), members))
            })
            .collect()
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.coordinates.len()
    }

    /// Always false: a layout has at least one coordinate.
    pub fn is_empty(&self) -> bool {
        self.coordinates.is_empty()
    }

    /// The coordinates, in the optimiser's order.
    pub fn coordinates(&self) -> &[Coordinate] {
        &self.coordinates
    }

    /// The MTUs spanning a calibrated DOF (indices into the subject), in the subject's order.
    pub fn calibrated_mtus(&self) -> &[usize] {
        &self.calibrated_mtus
    }

    /// The calibrated DOFs.
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }

    /// The subject's MTU names.
    pub fn mtu_names(&self) -> &[String] {
        &self.mtu_names
    }

    /// The values every MTU had before calibration.
    pub fn initial_values(&self) -> &[QuantityValues] {
        &self.initial
    }

    /// Coordinates whose starting value had to be clamped into the bounds.
    pub fn clamped(&self) -> &[usize] {
        &self.clamped
    }

    /// The optimiser's box.
    pub fn bounds(&self) -> Result<impulso_anneal::Bounds> {
        Ok(impulso_anneal::Bounds::new(
            self.coordinates.iter().map(|c| c.lower).collect(),
            self.coordinates.iter().map(|c| c.upper).collect(),
        )?)
    }

    /// The starting point.
    pub fn start(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.start).collect()
    }

    /// The value coordinate `i` at `xi` gives MTU `mtu` (one of its members).
    ///
    /// # Panics
    ///
    /// If `i` is not below [`Layout::len`] or `mtu` not below the subject's number of MTUs
    /// (a per-evaluation path: the indices come from the layout itself).
    #[inline]
    pub fn member_value(&self, i: usize, xi: f64, mtu: usize) -> f64 {
        let c = &self.coordinates[i];
        if c.relative {
            xi * self.initial[mtu][c.quantity.index()]
        } else {
            xi
        }
    }

    /// Writes coordinate `i` at `xi` into `values` (one row per MTU of the subject).
    ///
    /// # Panics
    ///
    /// If `i` is not below [`Layout::len`] or `values` has fewer rows than the subject has
    /// MTUs.
    #[inline]
    pub fn apply_coordinate(&self, i: usize, xi: f64, values: &mut [QuantityValues]) {
        let c = &self.coordinates[i];
        for &m in &c.members {
            values[m][c.quantity.index()] = self.member_value(i, xi, m);
        }
    }

    /// Every MTU's values at point `x` into `values` (which must have one row per MTU).
    ///
    /// # Panics
    ///
    /// If `values` does not have one row per MTU of the subject, or `x` more coordinates
    /// than [`Layout::len`].
    pub fn values_into(&self, x: &[f64], values: &mut [QuantityValues]) {
        values.copy_from_slice(&self.initial);
        for (i, &xi) in x.iter().enumerate() {
            self.apply_coordinate(i, xi, values);
        }
    }

    /// True when some coordinate personalises the geometry ([`Quantity::PathScale`]).
    pub fn personalises_geometry(&self) -> bool {
        self.coordinates
            .iter()
            .any(|c| c.quantity == Quantity::PathScale)
    }

    /// The geometry penalty at the MTU values `values` (one row per MTU of the subject):
    /// `Σ_c w_c Σ_{m ∈ members(c)} (k_m − 1)²` over the path-scale coordinates, 0 at the
    /// model's own geometry (every `k = 1`) and without path scales. A function of the point
    /// alone, summed in a fixed order.
    pub fn geometry_penalty(&self, values: &[QuantityValues]) -> f64 {
        let k = Quantity::PathScale.index();
        self.coordinates
            .iter()
            .filter(|c| c.quantity == Quantity::PathScale)
            .map(|c| {
                c.regularisation
                    * c.members
                        .iter()
                        .map(|&m| (values[m][k] - 1.0).powi(2))
                        .sum::<f64>()
            })
            .sum()
    }

    /// Every MTU's values at point `x`.
    pub fn values(&self, x: &[f64]) -> Vec<QuantityValues> {
        let mut v = self.initial.clone();
        self.values_into(x, &mut v);
        v
    }

    /// One line per coordinate: label, value, bounds (all in the quantity's units: relative
    /// coordinates are shown for their first member) and whether it ended on a bound (within
    /// 0.1 % of the range).
    pub fn describe(&self, x: &[f64]) -> Vec<CoordinateReport> {
        self.coordinates
            .iter()
            .zip(x)
            .enumerate()
            .map(|(i, (c, &xi))| {
                let m = c.members[0];
                let tol = 1e-3 * (c.upper - c.lower);
                CoordinateReport {
                    label: c.label.clone(),
                    initial: self.member_value(i, c.start, m),
                    value: self.member_value(i, xi, m),
                    lower: self.member_value(i, c.lower, m),
                    upper: self.member_value(i, c.upper, m),
                    at_bound: xi - c.lower <= tol || c.upper - xi <= tol,
                }
            })
            .collect()
    }
}

/// One row of [`Layout::describe`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoordinateReport {
    /// `quantity[mtu or group]`.
    pub label: String,
    /// The starting value.
    pub initial: f64,
    /// The value.
    pub value: f64,
    /// The lower bound.
    pub lower: f64,
    /// The upper bound.
    pub upper: f64,
    /// True when the value is within 0.1 % of the range from a bound.
    pub at_bound: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::ParameterSpec;

    fn table() -> Subject {
        let values = |strength| [-0.5, -0.4, -1.0, 0.05, 0.25, strength, 1.0];
        crate::toy::subject(
            &["hip_flexion_r", "knee_angle_r", "ankle_angle_r"],
            &[
                ("soleus_r", "sol", &["ankle_angle_r"], values(1.0)),
                (
                    "med_gas_r",
                    "gasmed",
                    &["knee_angle_r", "ankle_angle_r"],
                    values(1.0),
                ),
                (
                    "rect_fem_r",
                    "recfem",
                    &["hip_flexion_r", "knee_angle_r"],
                    values(1.2),
                ),
                ("psoas_r", "psoas", &["hip_flexion_r"], values(1.0)),
            ],
            &[
                ("calf", &["sol", "gasmed"]),
                ("quads", &["recfem"]),
                ("flexors", &["psoas"]),
            ],
        )
    }

    fn dofs(d: &[&str]) -> Vec<String> {
        d.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn per_mtu_global_and_groups() {
        let t = table();
        let set = ParameterSet {
            parameters: vec![
                ParameterSpec::new(
                    Quantity::C1,
                    Assignment::Global,
                    Range::Absolute([-0.95, -0.05]),
                ),
                ParameterSpec::new(
                    Quantity::Strength,
                    Assignment::SubjectGroups,
                    Range::Absolute([0.5, 2.0]),
                ),
                ParameterSpec::new(
                    Quantity::TendonSlackLength,
                    Assignment::PerMtu,
                    Range::Relative([0.95, 1.05]),
                )
                .only(["gasmed", "psoas"]),
            ],
        };
        let l = Layout::resolve(&set, &t, &dofs(&["knee_angle_r", "ankle_angle_r"])).unwrap();
        assert_eq!(l.calibrated_mtus(), &[0, 1, 2]);
        let labels: Vec<&str> = l.coordinates().iter().map(|c| c.label.as_str()).collect();
        // psoas spans no calibrated DOF: dropped from the l_ts entry and the flexors group.
        assert_eq!(
            labels,
            [
                "c1[all]",
                "strength[calf]",
                "strength[quads]",
                "tendon_slack_length[med_gas_r]"
            ]
        );
        assert_eq!(l.coordinates()[0].members, vec![0, 1, 2]);
        assert_eq!(l.start(), vec![-0.5, 1.0, 1.2, 1.0]);
        let v = l.values(&[-0.7, 1.5, 0.8, 0.96]);
        assert_eq!(v[2][Quantity::C1.index()], -0.7);
        assert_eq!(v[1][Quantity::Strength.index()], 1.5);
        assert_eq!(v[2][Quantity::Strength.index()], 0.8);
        assert!((v[1][Quantity::TendonSlackLength.index()] - 0.24).abs() < 1e-15);
        // Untouched: psoas, and soleus's slack length.
        assert_eq!(v[3], quantity_values(&t, 3));
        assert_eq!(v[0][Quantity::TendonSlackLength.index()], 0.25);
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let t = table();
        let d = dofs(&["ankle_angle_r"]);
        let one = |spec: ParameterSpec| ParameterSet {
            parameters: vec![spec],
        };
        let err =
            Layout::resolve(&ParameterSet::sartori2013(), &t, &dofs(&["lumbar"])).unwrap_err();
        assert!(matches!(err, CalibrationError::UnknownDof { .. }), "{err}");
        let err = Layout::resolve(
            &one(ParameterSpec::new(
                Quantity::C1,
                Assignment::PerMtu,
                Range::Absolute([-1.2, -0.05]),
            )),
            &t,
            &d,
        )
        .unwrap_err();
        assert!(err.to_string().contains("entry 0 (c1)"), "{err}");
        let err = Layout::resolve(
            &one(ParameterSpec::new(
                Quantity::C1,
                Assignment::PerMtu,
                Range::Relative([0.9, 1.1]),
            )),
            &t,
            &d,
        )
        .unwrap_err();
        assert!(err.to_string().contains("absolute"), "{err}");
        let err = Layout::resolve(
            &one(ParameterSpec::new(
                Quantity::Strength,
                Assignment::PerMtu,
                Range::Absolute([0.5, 2.0]),
            )
            .only(["tib_ant_r"])),
            &t,
            &d,
        )
        .unwrap_err();
        assert!(matches!(err, CalibrationError::UnknownMtu { ref mtu, .. } if mtu == "tib_ant_r"));
        let twice = ParameterSet {
            parameters: vec![
                ParameterSpec::new(
                    Quantity::Strength,
                    Assignment::Global,
                    Range::Absolute([0.5, 2.0]),
                ),
                ParameterSpec::new(
                    Quantity::Strength,
                    Assignment::PerMtu,
                    Range::Absolute([0.5, 2.0]),
                )
                .only(["sol"]),
            ],
        };
        let err = Layout::resolve(&twice, &t, &d).unwrap_err();
        assert!(
            matches!(
                &err,
                CalibrationError::Conflict { quantity: "strength", mtu, first: 0, second: 1 }
                    if mtu == "soleus_r"
            ),
            "{err}"
        );
        let nothing = one(ParameterSpec::new(
            Quantity::C1,
            Assignment::PerMtu,
            Range::Absolute([-0.9, -0.1]),
        )
        .only(["psoas"]));
        assert!(matches!(
            Layout::resolve(&nothing, &t, &d),
            Err(CalibrationError::NothingToCalibrate { .. })
        ));
    }

    #[test]
    fn starts_outside_the_range_are_clamped_and_listed() {
        let mut t = table();
        t.mtus[0].strength = 3.0;
        let l =
            Layout::resolve(&ParameterSet::sartori2013(), &t, &dofs(&["ankle_angle_r"])).unwrap();
        let i = l
            .coordinates()
            .iter()
            .position(|c| c.label == "strength[calf]")
            .unwrap();
        assert_eq!(l.start()[i], 2.0);
        assert_eq!(l.clamped(), &[i]);
        let rows = l.describe(&l.start());
        assert!(rows[i].at_bound);
        assert_eq!(rows[i].initial, 2.0);
    }
}
