//! XP-driven excitation: the primitives stretched to each stance of the trial.

use impulso_core::Stance;
use impulso_primitives::{Module, MtuMapping, PrimitiveSet, XpDrive};

use crate::drive::ExcitationDrive;
use crate::subject::Subject;
use crate::{ModelError, Result};

/// What XP-driven MTUs receive outside the stances. The paper models the stance phase only
/// (the primitives are defined on 0–100 % of stance); the validation compares stances only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutsideStance {
    /// Hold: during the swing before a stance, the excitation that stance starts with (its
    /// 0 % value); after the last stance, the excitation it ended with (100 %). The
    /// activation then enters each stance settled at the level the stance begins with,
    /// without a start-up transient of the activation filter inside the compared window.
    /// The default.
    #[default]
    Hold,
    /// Zero: no excitation outside stance (passive MTUs during swing); the activation rises
    /// from rest at each foot strike.
    Zero,
}

/// Excitation primitives time-scaled to the stances of a trial (SPEC §5: "only stretched or
/// compressed to the stance duration"), mapped onto the subject's MTUs by modules.
#[derive(Debug, Clone)]
pub struct XpStanceDrive {
    drive: XpDrive,
    stances: Vec<Stance>,
    outside: OutsideStance,
    n_mtus: usize,
    buffer: Vec<f64>,
}

impl XpStanceDrive {
    /// Primitives `set` mapped by `mapping` onto `subject`'s MTUs over `stances` (in time
    /// order, not overlapping). MTUs of the mapping that the subject does not have are
    /// ignored; every MTU of the subject must be in a module.
    pub fn new(
        subject: &Subject,
        set: PrimitiveSet,
        mapping: &MtuMapping,
        stances: Vec<Stance>,
        outside: OutsideStance,
    ) -> Result<Self> {
        if stances.is_empty() {
            return Err(ModelError::input(
                "XP-driven trial",
                "has no stance: the primitives are defined on stances (give ground reactions \
                 to detect them)",
            ));
        }
        for w in stances.windows(2) {
            if w[1].start < w[0].end {
                return Err(ModelError::input(
                    "stances",
                    format!(
                        "[{}, {}] s and [{}, {}] s overlap or are not in time order",
                        w[0].start, w[0].end, w[1].start, w[1].end
                    ),
                ));
            }
        }
        let modules: Vec<Module> = mapping
            .modules
            .iter()
            .map(|module| Module {
                mtus: module
                    .mtus
                    .iter()
                    .filter(|member| subject.mtu_index(&member.mtu).is_some())
                    .cloned()
                    .collect(),
                ..module.clone()
            })
            .filter(|module| !module.mtus.is_empty())
            .collect();
        let mtus = subject.mtu_set()?;
        let drive = XpDrive::new(set, &MtuMapping::new(modules)?, &mtus)?;
        Ok(XpStanceDrive {
            drive,
            stances,
            outside,
            n_mtus: mtus.len(),
            buffer: vec![0.0; mtus.len()],
        })
    }

    /// The stances.
    pub fn stances(&self) -> &[Stance] {
        &self.stances
    }

    /// Excitations of every MTU at `t` into `self.buffer`.
    fn at(&mut self, t: f64) -> Result<()> {
        // The last stance starting at or before t.
        let i = self.stances.partition_point(|s| s.start <= t);
        let inside = i > 0 && t <= self.stances[i - 1].end;
        let (stance, offset) = match (inside, self.outside) {
            (true, _) => (self.stances[i - 1], t - self.stances[i - 1].start),
            (false, OutsideStance::Zero) => {
                self.buffer.fill(0.0);
                return Ok(());
            }
            (false, OutsideStance::Hold) => match self.stances.get(i) {
                Some(next) => (*next, 0.0),
                None => {
                    let last = self.stances[self.stances.len() - 1];
                    (last, last.duration())
                }
            },
        };
        self.drive
            .excitations_at(offset, stance.duration(), &mut self.buffer)?;
        Ok(())
    }
}

impl ExcitationDrive for XpStanceDrive {
    fn describe(&self) -> String {
        format!(
            "XP-driven: {} primitives over {} stances → {} MTUs ({} outside stance)",
            self.drive.primitives().len(),
            self.stances.len(),
            self.n_mtus,
            match self.outside {
                OutsideStance::Hold => "held",
                OutsideStance::Zero => "zero",
            }
        )
    }

    fn n_mtus(&self) -> usize {
        self.n_mtus
    }

    fn excitations(&mut self, times: &[f64], out: &mut [Vec<f64>]) -> Result<()> {
        crate::error::check_len("excitation columns", self.n_mtus, out.len())?;
        for column in out.iter_mut() {
            column.clear();
            column.reserve(times.len());
        }
        for &t in times {
            self.at(t)?;
            for (column, &e) in out.iter_mut().zip(&self.buffer) {
                column.push(e);
            }
        }
        Ok(())
    }
}
