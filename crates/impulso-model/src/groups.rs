//! Strength groups: MTUs that share one strength coefficient in a calibration (SPEC §9).

use serde::{Deserialize, Serialize};

/// MTUs sharing one strength coefficient. Any grouping is allowed; every MTU is in at most one
/// group, and the members of a group must have the same `strength` in the subject file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrengthGroup {
    /// A name for reports, e.g. `biarticular calf`.
    pub name: String,
    /// The MTUs, by name (any of their names).
    pub mtus: Vec<String>,
}

/// SPEC §9's eleven functional groups of the 34 gait2392 MTUs (Sartori et al. 2013), paper
/// names: (group, members).
pub const GAIT2392_STRENGTH_GROUPS: [(&str, &[&str]); 11] = [
    ("uniarticular hip flexors", &["iliacus", "psoas"]),
    ("uniarticular hip extensors", &["gmax1", "gmax2", "gmax3"]),
    (
        "hip adductors",
        &["addbrev", "addlong", "addmag1", "addmag2", "addmag3", "gra"],
    ),
    (
        "hip abductors",
        &["gmed1", "gmed2", "gmed3", "gmin1", "gmin2", "gmin3", "tfl"],
    ),
    ("uniarticular knee flexors", &["bicfemsh"]),
    (
        "uniarticular knee extensors",
        &["vasint", "vaslat", "vasmed"],
    ),
    (
        "uniarticular plantar flexors",
        &["sol", "perbrev", "perlong"],
    ),
    ("uniarticular dorsiflexors", &["tibant", "pertert"]),
    ("biarticular quadriceps", &["recfem", "sar"]),
    (
        "biarticular hamstrings",
        &["bicfemlh", "semimem", "semiten"],
    ),
    ("biarticular calf", &["gasmed", "gaslat"]),
];

/// [`GAIT2392_STRENGTH_GROUPS`] with gait2392 (OpenSim) names, keeping only the members for
/// which `present` is true (groups left empty are dropped).
pub fn gait2392_strength_groups(present: impl Fn(&str) -> bool) -> Vec<StrengthGroup> {
    let mtus = impulso_core::ids::gait2392::mtus();
    GAIT2392_STRENGTH_GROUPS
        .iter()
        .filter_map(|(name, members)| {
            let mtus: Vec<String> = members
                .iter()
                .filter_map(|short| mtus.find(short))
                .map(|id| id.name.clone())
                .filter(|n| present(n))
                .collect();
            (!mtus.is_empty()).then(|| StrengthGroup {
                name: (*name).into(),
                mtus,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eleven_groups_cover_the_34_mtus_once() {
        let groups = gait2392_strength_groups(|_| true);
        assert_eq!(groups.len(), 11);
        let mut all: Vec<&str> = groups
            .iter()
            .flat_map(|g| g.mtus.iter().map(String::as_str))
            .collect();
        assert_eq!(all.len(), 34);
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), 34);
        let calf = groups
            .iter()
            .find(|g| g.name == "biarticular calf")
            .unwrap();
        assert_eq!(calf.mtus, ["med_gas_r", "lat_gas_r"]);
        let some = gait2392_strength_groups(|n| n == "soleus_r");
        assert_eq!(some.len(), 1);
        assert_eq!(some[0].mtus, ["soleus_r"]);
    }
}
