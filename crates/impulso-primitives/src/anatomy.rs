//! The anatomical side of the XP→MTU mapping, as data: the paper's 16 muscle groups (the EMG
//! channels of Sartori et al. 2013), the MTUs each stands for, the XPs Table 1 gives it, and
//! the MTUs that had no EMG of their own and take the XPs of anatomically related groups
//! (gluteus minimus ← gluteus medius; vastus intermedius ← vasti; iliacus, psoas ← rectus
//! femoris and sartorius: "two MTUs that shared the same innervation and contributed to the
//! same mechanical action").

use crate::error::{PrimitivesError, Result};
use impulso_core::MtuSet;

/// A muscle group: one EMG channel's worth of MTUs.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MuscleGroup {
    /// Short name (the paper's: `medham`, `sol`, …).
    pub name: String,
    /// The MTUs it stands for (gait2392 names).
    pub mtus: Vec<String>,
    /// The XPs Table 1 gives it (averaged when several).
    pub table1: Vec<String>,
}

/// An MTU with no EMG channel of its own, and the groups whose XPs it takes.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Companion {
    /// The MTU (gait2392 name).
    pub mtu: String,
    /// The groups (by name) it follows.
    pub groups: Vec<String>,
}

/// Muscle groups and companions; see [`Anatomy::sartori2013`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Anatomy {
    /// The muscle groups.
    pub groups: Vec<MuscleGroup>,
    /// MTUs without EMG of their own.
    pub companions: Vec<Companion>,
}

/// What an EMG channel name refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelTarget {
    /// A muscle group (index into [`Anatomy::groups`]).
    Group(usize),
    /// A companion MTU recorded directly (index into [`Anatomy::companions`]).
    Companion(usize),
}

fn strings(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

impl Anatomy {
    /// Sartori et al. (2013), Table 1 and "Musculoskeletal modeling": the 16 recorded groups of
    /// the 34 gait2392 MTUs, their modules, and the four kinds of MTUs without EMG.
    pub fn sartori2013() -> Self {
        let group = |name: &str, mtus: &[&str], table1: &[&str]| MuscleGroup {
            name: name.into(),
            mtus: strings(mtus),
            table1: strings(table1),
        };
        let groups = vec![
            group("medham", &["semimem_r", "semiten_r"], &["XP1"]),
            group("latham", &["bifemlh_r", "bifemsh_r"], &["XP1"]),
            group("recfem", &["rect_fem_r"], &["XP2"]),
            group("sar", &["sar_r"], &["XP2"]),
            group(
                "gmax",
                &["glut_max1_r", "glut_max2_r", "glut_max3_r"],
                &["XP3"],
            ),
            group(
                "gmed",
                &["glut_med1_r", "glut_med2_r", "glut_med3_r"],
                &["XP3"],
            ),
            group("vaslat", &["vas_lat_r"], &["XP3"]),
            group("vasmed", &["vas_med_r"], &["XP3"]),
            group("gaslat", &["lat_gas_r"], &["XP4"]),
            group("gasmed", &["med_gas_r"], &["XP4"]),
            group("per", &["per_long_r", "per_brev_r", "per_tert_r"], &["XP4"]),
            group("sol", &["soleus_r"], &["XP4"]),
            group("tibant", &["tib_ant_r"], &["XP5"]),
            group(
                "add",
                &[
                    "add_mag1_r",
                    "add_mag2_r",
                    "add_mag3_r",
                    "add_long_r",
                    "add_brev_r",
                ],
                &["XP1", "XP5"],
            ),
            group("gra", &["grac_r"], &["XP1", "XP5"]),
            group("tfl", &["tfl_r"], &["XP2", "XP3", "XP4"]),
        ];
        let companion = |mtu: &str, groups: &[&str]| Companion {
            mtu: mtu.into(),
            groups: strings(groups),
        };
        let companions = vec![
            companion("glut_min1_r", &["gmed"]),
            companion("glut_min2_r", &["gmed"]),
            companion("glut_min3_r", &["gmed"]),
            companion("vas_int_r", &["vaslat", "vasmed"]),
            companion("iliacus_r", &["recfem", "sar"]),
            companion("psoas_r", &["recfem", "sar"]),
        ];
        Anatomy { groups, companions }
    }

    /// Index of the group named `name`.
    pub fn group_index(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g.name == name)
    }

    /// What `channel` records: a group by its name, or the group (or companion) holding the
    /// MTU it names (any name `mtus` knows: `soleus_r`, `sol`, …).
    pub fn channel_target(&self, channel: &str, mtus: &MtuSet) -> Option<ChannelTarget> {
        if let Some(g) = self.group_index(channel) {
            return Some(ChannelTarget::Group(g));
        }
        let canonical = mtus.find(channel).map_or(channel, |id| id.name.as_str());
        if let Some(g) = self
            .groups
            .iter()
            .position(|g| g.mtus.iter().any(|m| m == canonical))
        {
            return Some(ChannelTarget::Group(g));
        }
        self.companions
            .iter()
            .position(|c| c.mtu == canonical)
            .map(ChannelTarget::Companion)
    }

    /// The XP names Table 1 uses, in order (`XP1` … `XP5`).
    pub fn table1_xps(&self) -> Vec<String> {
        let mut xps: Vec<String> = Vec::new();
        for g in &self.groups {
            for xp in &g.table1 {
                if !xps.contains(xp) {
                    xps.push(xp.clone());
                }
            }
        }
        xps.sort();
        xps
    }

    /// The groups that define an XP: those Table 1 gives that XP alone (XP1: medial and lateral
    /// hamstrings; XP2: rectus femoris, sartorius; XP3: gluteus maximus and medius, vasti;
    /// XP4: gastrocnemii, peronei, soleus; XP5: tibialis anterior).
    pub fn signature(&self, xp: &str) -> Vec<usize> {
        (0..self.groups.len())
            .filter(|&g| self.groups[g].table1 == [xp])
            .collect()
    }

    /// Every MTU named, with the groups that give it its Table 1 XPs: `(mtu, groups)`.
    pub fn mtus(&self) -> Vec<(String, Vec<usize>)> {
        let mut out = Vec::new();
        for (g, group) in self.groups.iter().enumerate() {
            for mtu in &group.mtus {
                out.push((mtu.clone(), vec![g]));
            }
        }
        for c in &self.companions {
            let groups = c
                .groups
                .iter()
                .filter_map(|n| self.group_index(n))
                .collect();
            out.push((c.mtu.clone(), groups));
        }
        out
    }

    /// Checks that names are unique, every companion's groups exist, and every MTU of `mtus`
    /// is named exactly once.
    pub fn check(&self, mtus: &MtuSet) -> Result<()> {
        for c in &self.companions {
            if let Some(g) = c.groups.iter().find(|g| self.group_index(g).is_none()) {
                return Err(PrimitivesError::invalid(
                    format!("groups of companion '{}'", c.mtu),
                    g,
                    "no muscle group has this name",
                ));
            }
        }
        let named = self.mtus();
        for (i, (mtu, _)) in named.iter().enumerate() {
            let canonical = mtus.find(mtu).map(|id| id.name.as_str()).ok_or_else(|| {
                PrimitivesError::UnknownMtu {
                    mtu: mtu.clone(),
                    what: "the model's MTU set",
                }
            })?;
            if named[..i]
                .iter()
                .any(|(m, _)| mtus.find(m).map(|id| id.name.as_str()) == Some(canonical))
            {
                return Err(PrimitivesError::invalid(
                    "anatomy",
                    mtu,
                    "this MTU is named twice",
                ));
            }
        }
        for id in mtus {
            if !named.iter().any(|(m, _)| mtus.find(m) == Some(id)) {
                return Err(PrimitivesError::UnknownMtu {
                    mtu: id.name.clone(),
                    what: "the anatomy",
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impulso_core::ids::gait2392;

    #[test]
    fn the_paper_anatomy_covers_the_34_mtus_once() {
        let anatomy = Anatomy::sartori2013();
        let mtus = gait2392::mtus();
        anatomy.check(&mtus).unwrap();
        assert_eq!(anatomy.mtus().len(), 34);
        assert_eq!(anatomy.groups.len(), 16);
        assert_eq!(
            anatomy.table1_xps(),
            vec!["XP1", "XP2", "XP3", "XP4", "XP5"]
        );
        let names = |xp: &str| -> Vec<String> {
            anatomy
                .signature(xp)
                .iter()
                .map(|&g| anatomy.groups[g].name.clone())
                .collect()
        };
        assert_eq!(names("XP1"), vec!["medham", "latham"]);
        assert_eq!(names("XP5"), vec!["tibant"]);
        assert_eq!(
            anatomy.channel_target("semimem_r", &mtus),
            anatomy.group_index("medham").map(ChannelTarget::Group)
        );
        assert_eq!(
            anatomy.channel_target("sol", &mtus),
            anatomy.group_index("sol").map(ChannelTarget::Group)
        );
        assert_eq!(
            anatomy.channel_target("vas_int_r", &mtus),
            Some(ChannelTarget::Companion(3))
        );
        assert_eq!(anatomy.channel_target("biceps", &mtus), None);
    }
}
