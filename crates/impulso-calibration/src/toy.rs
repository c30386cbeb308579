//! A toy model for unit tests: cheap, deterministic, with the structure of the real one.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use impulso_model::{StrengthGroup, Subject, SubjectMtu};

use crate::layout::QuantityValues;
use crate::objective::TrialModel;
use crate::score::{ObjectiveSettings, TrialScore};
use crate::subject::set_quantity_values;
use crate::{Layout, ParameterSet, Quantity, Result};

#[derive(Clone)]
pub struct Toy {
    pub name: String,
    pub frames: usize,
    pub phase: f64,
    /// arms[mtu][dof]
    pub arms: Vec<Vec<Option<Vec<f64>>>>,
    pub simulations: Arc<AtomicU64>,
}

pub const DOFS: [&str; 2] = ["knee_angle_r", "ankle_angle_r"];
pub const SPANS: [&[usize]; 4] = [&[1], &[0, 1], &[0], &[0]];

/// A subject for unit tests: DOFs `dofs`, MTUs (name, short name, DOFs spanned, values by
/// [`Quantity::index`]) with F_max 1000 N and no pennation, strength groups (name, members).
pub fn subject(
    dofs: &[&str],
    mtus: &[(&str, &str, &[&str], QuantityValues)],
    groups: &[(&str, &[&str])],
) -> Subject {
    let strings = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mtus = mtus
        .iter()
        .map(|&(name, short, spans, values)| {
            let mut mtu = SubjectMtu::new(name, strings(spans), 1000.0, 0.05, 0.25, 0.0);
            mtu.short_name = short.into();
            set_quantity_values(&mut mtu, &values);
            mtu
        })
        .collect();
    let mut subject = Subject::new("toy", strings(dofs), mtus);
    subject.strength_groups = groups
        .iter()
        .map(|&(name, members)| StrengthGroup {
            name: name.into(),
            mtus: strings(members),
        })
        .collect();
    subject
}

pub fn table() -> Subject {
    let values = |m: usize| [-0.5, -0.5, -0.5, 0.05 + 0.01 * m as f64, 0.25, 1.0, 1.0];
    let (knee, ankle) = (&DOFS[..1], &DOFS[1..]);
    subject(
        &DOFS,
        &[
            ("soleus_r", "", ankle, values(0)),
            ("med_gas_r", "", &DOFS, values(1)),
            ("vas_lat_r", "", knee, values(2)),
            ("bifemsh_r", "", knee, values(3)),
        ],
        &[
            ("calf", &["soleus_r", "med_gas_r"]),
            ("knee", &["vas_lat_r", "bifemsh_r"]),
        ],
    )
}

impl Toy {
    pub fn new(name: &str, frames: usize, phase: f64, counter: Arc<AtomicU64>) -> Self {
        let arms = (0..4)
            .map(|m| {
                (0..2)
                    .map(|d| {
                        SPANS[m].contains(&d).then(|| {
                            let sign = if m == 3 { -1.0 } else { 1.0 };
                            (0..frames)
                                .map(|f| {
                                    sign * (0.03
                                        + 0.01 * (0.2 * f as f64 + m as f64 + d as f64).cos())
                                })
                                .collect()
                        })
                    })
                    .collect()
            })
            .collect();
        Toy {
            name: name.into(),
            frames,
            phase,
            arms,
            simulations: counter,
        }
    }

    /// The unit-strength force of MTU `m` at frame `f`.
    fn force(&self, m: usize, v: &QuantityValues, f: usize) -> f64 {
        let e = (0.15 * f as f64 + self.phase + m as f64).sin().abs();
        let (c1, c2, a, lopt, lts) = (v[0], v[1], v[2], v[3], v[4]);
        1000.0 * (e * (1.2 + c1 + 0.5 * c2) + a * e * e * 0.3 + (lts - 0.24) * 20.0 + lopt * 5.0)
    }
}

impl TrialModel for Toy {
    type Scratch = ();
    fn new_scratch(&self) {}
    fn name(&self) -> &str {
        &self.name
    }
    fn scored_frames(&self) -> usize {
        self.frames
    }
    fn moment_arm(&self, mtu: usize, dof: usize) -> Option<&[f64]> {
        self.arms[mtu][dof].as_deref()
    }
    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        _: &mut (),
    ) -> Result<f64> {
        self.simulations.fetch_add(1, Ordering::Relaxed);
        for (f, out) in force.iter_mut().enumerate() {
            *out = self.force(mtu, values, f);
        }
        let over = (values[Quantity::TendonSlackLength.index()] - 0.255).max(0.0);
        Ok(100.0 * over * self.frames as f64)
    }
}

/// Trials whose experimental moments are the toy's own at `truth` (strength included).
pub fn trials(
    layout: &Layout,
    truth: &[f64],
    settings: ObjectiveSettings,
    counter: &Arc<AtomicU64>,
) -> Vec<(Toy, TrialScore)> {
    let values = layout.values(truth);
    [("walk#1", 40, 0.0), ("run#2", 25, 1.3)]
        .iter()
        .map(|&(name, frames, phase)| {
            let toy = Toy::new(name, frames, phase, counter.clone());
            let exp: Vec<Vec<f64>> = (0..2)
                .map(|d| {
                    (0..frames)
                        .map(|f| {
                            (0..4)
                                .filter_map(|m| {
                                    toy.arms[m][d].as_ref().map(|r| {
                                        r[f] * values[m][Quantity::Strength.index()]
                                            * toy.force(m, &values[m], f)
                                    })
                                })
                                .sum()
                        })
                        .collect()
                })
                .collect();
            let dofs: Vec<String> = DOFS.iter().map(|s| s.to_string()).collect();
            let score = TrialScore::new(name, &dofs, exp, settings).expect("toy moments vary");
            (toy, score)
        })
        .collect()
}

pub fn layout() -> Layout {
    let dofs: Vec<String> = DOFS.iter().map(|s| s.to_string()).collect();
    Layout::resolve(&ParameterSet::sartori2013(), &table(), &dofs).expect("toy layout")
}
