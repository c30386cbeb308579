//! The XP-driven model of the scaled subject: the paper's synergy extraction
//! ([`synergies::factorise`], the CEINMS-RT path's own) on the ten channels over the trial's two
//! right stances, its Gaussian primitives, and modules onto the 40 MTUs through an anatomy in
//! Rajagopal's names ([`anatomy`]).

use anyhow::{Context, Result};
use impulso_core::Trial;
use impulso_core::normalize::STANCE_POINTS;
use impulso_model::{EmgMapping, OutsideStance, Subject, XpStanceDrive};
use impulso_nmf::segments::MatrixBuilder;
use impulso_primitives::{Anatomy, Companion, MuscleGroup};

use super::super::Mode;
use super::super::synergies::{self, Factorised};

/// Each channel's XPs in the paper's Table 1 (by the group it records: SOL, GAS sol/gas XP4;
/// TA XP5; MH, BF hamstrings XP1; VL, VM, GMAX, GMED XP3; RF XP2).
const TABLE1: [(&str, &str); 10] = [
    ("SOL", "XP4"),
    ("GAS", "XP4"),
    ("TA", "XP5"),
    ("MH", "XP1"),
    ("BF", "XP1"),
    ("VL", "XP3"),
    ("VM", "XP3"),
    ("RF", "XP2"),
    ("GMAX", "XP3"),
    ("GMED", "XP3"),
];

/// The MTUs without EMG and the channels whose factors they take: the paper's companions
/// (gluteus minimus ← gluteus medius, vastus intermedius ← vasti, iliacus and psoas ← rectus
/// femoris) and its Table 1 modules by the channels recorded here (sartorius with rectus femoris;
/// the short head with the long head of biceps femoris, one group in the paper; adductors and
/// gracilis XP1 + XP5 ← hamstrings and tibialis anterior; tfl XP2 + XP3 + XP4 ← rectus femoris,
/// gluteus medius, soleus; peronei XP4 ← calf); muscles the paper's model lacks by their action
/// in stance: the deep plantarflexors with the calf, the toe extensors with tibialis anterior,
/// piriformis with gluteus maximus.
const COMPANIONS: [(&str, &[&str]); 24] = [
    ("glmin1_r", &["GMED"]),
    ("glmin2_r", &["GMED"]),
    ("glmin3_r", &["GMED"]),
    ("vasint_r", &["VL", "VM"]),
    ("iliacus_r", &["RF"]),
    ("psoas_r", &["RF"]),
    ("sart_r", &["RF"]),
    ("bfsh_r", &["BF"]),
    ("addbrev_r", &["MH", "TA"]),
    ("addlong_r", &["MH", "TA"]),
    ("addmagDist_r", &["MH", "TA"]),
    ("addmagIsch_r", &["MH", "TA"]),
    ("addmagMid_r", &["MH", "TA"]),
    ("addmagProx_r", &["MH", "TA"]),
    ("grac_r", &["MH", "TA"]),
    ("tfl_r", &["RF", "GMED", "SOL"]),
    ("perbrev_r", &["SOL", "GAS"]),
    ("perlong_r", &["SOL", "GAS"]),
    ("tibpost_r", &["SOL", "GAS"]),
    ("fdl_r", &["SOL", "GAS"]),
    ("fhl_r", &["SOL", "GAS"]),
    ("edl_r", &["TA"]),
    ("ehl_r", &["TA"]),
    ("piri_r", &["GMAX"]),
];

/// The anatomy of the scaled subject: one group per channel holding the MTUs `mapping` drives
/// from it, and [`COMPANIONS`].
pub fn anatomy(mapping: &EmgMapping) -> Result<Anatomy> {
    let groups = TABLE1
        .iter()
        .map(|&(channel, xp)| MuscleGroup {
            name: channel.to_string(),
            mtus: mapping
                .mtus
                .iter()
                .filter(|m| m.channels.iter().any(|c| c.channel == channel))
                .map(|m| m.mtu.clone())
                .collect(),
            table1: vec![xp.to_string()],
        })
        .collect();
    let companions = COMPANIONS
        .iter()
        .map(|&(mtu, groups)| Companion {
            mtu: mtu.to_string(),
            groups: groups.iter().map(|g| g.to_string()).collect(),
        })
        .collect();
    Ok(Anatomy { groups, companions })
}

/// The synergies of the trial's envelopes over its stances, mapped onto `subject`'s MTUs.
pub fn synergies(
    subject: &Subject,
    trial: &Trial,
    mapping: &EmgMapping,
    mode: Mode,
) -> Result<Factorised> {
    let emg = trial.emg.as_ref().context("rajagopal-walk: no EMG")?;
    let mut builder = MatrixBuilder::new().clip_negative(true);
    builder.add_stances(&trial.name, &trial.name, emg, &trial.stances, STANCE_POINTS)?;
    let built = builder.build()?;
    synergies::factorise(&built, &anatomy(mapping)?, &subject.mtu_set()?, mode)
}

/// The XP drive of `subject` over the trial's stances (held outside them, as the CEINMS-RT path).
pub fn drive(subject: &Subject, trial: &Trial, factorised: &Factorised) -> Result<XpStanceDrive> {
    Ok(XpStanceDrive::new(
        subject,
        factorised.primitives.clone(),
        &factorised.derived.mapping,
        trial.stances.clone(),
        OutsideStance::Hold,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::data::root;
    use impulso_model::{OsimSubjectOptions, subject_from_osim};

    /// Every MTU of the scaled subject is in the anatomy exactly once: the 16 with EMG in the
    /// channels' groups, the other 24 as companions of recorded channels.
    #[test]
    fn the_anatomy_covers_every_mtu_of_the_scaled_subject_once() {
        let mapping = super::super::mapping().unwrap();
        let a = anatomy(&mapping).unwrap();
        let model = impulso_osim::Model::from_file(
            root().join("fixtures/osim/wrap/subject_scaled_walk.osim"),
        )
        .unwrap();
        let options = OsimSubjectOptions {
            dofs: super::super::DOFS.map(String::from).to_vec(),
            ..OsimSubjectOptions::default()
        };
        let (subject, _) = subject_from_osim(&model, &options, &|_, _| {}).unwrap();
        let mtus = subject.mtu_set().unwrap();
        a.check(&mtus).unwrap();
        let mut named: Vec<&str> = a
            .groups
            .iter()
            .flat_map(|g| g.mtus.iter().map(String::as_str))
            .chain(a.companions.iter().map(|c| c.mtu.as_str()))
            .collect();
        named.sort_unstable();
        let mut all: Vec<&str> = subject.mtus.iter().map(|m| m.name.as_str()).collect();
        all.sort_unstable();
        assert_eq!(named, all);
        for c in &a.companions {
            for g in &c.groups {
                assert!(a.group_index(g).is_some(), "{}: {g}", c.mtu);
            }
        }
    }
}
