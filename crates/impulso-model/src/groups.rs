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

/// The same functional groups for the right- and left-leg muscles of Rajagopal et al.
/// (2016)'s model and the models built on it (Lai–Arnold 2017, Uhlrich 2023): their names
/// without the `_r`/`_l` suffix. The extrinsic toe muscles join the uniarticular plantar
/// flexors (`fdl`, `fhl`, `tibpost`) and dorsiflexors (`edl`, `ehl`) they act with at the
/// ankle; the piriformis is a group of its own.
pub const RAJAGOPAL_STRENGTH_GROUPS: [(&str, &[&str]); 12] = [
    ("uniarticular hip flexors", &["iliacus", "psoas"]),
    (
        "uniarticular hip extensors",
        &["glmax1", "glmax2", "glmax3"],
    ),
    (
        "hip adductors",
        &[
            "addbrev",
            "addlong",
            "addmagDist",
            "addmagIsch",
            "addmagMid",
            "addmagProx",
            "grac",
        ],
    ),
    (
        "hip abductors",
        &[
            "glmed1", "glmed2", "glmed3", "glmin1", "glmin2", "glmin3", "tfl",
        ],
    ),
    ("hip external rotators", &["piri"]),
    ("uniarticular knee flexors", &["bfsh"]),
    (
        "uniarticular knee extensors",
        &["vasint", "vaslat", "vasmed"],
    ),
    (
        "uniarticular plantar flexors",
        &["soleus", "perbrev", "perlong", "tibpost", "fdl", "fhl"],
    ),
    ("uniarticular dorsiflexors", &["tibant", "edl", "ehl"]),
    ("biarticular quadriceps", &["recfem", "sart"]),
    ("biarticular hamstrings", &["bflh", "semimem", "semiten"]),
    ("biarticular calf", &["gasmed", "gaslat"]),
];

/// [`RAJAGOPAL_STRENGTH_GROUPS`] per leg (`name_r`, `name_l`), keeping the members for which
/// `present` is true; when both legs have members, the groups' names end in ` (r)` / ` (l)`.
pub fn rajagopal_strength_groups(present: impl Fn(&str) -> bool) -> Vec<StrengthGroup> {
    let per_side: Vec<(&str, Vec<StrengthGroup>)> = [("r", "_r"), ("l", "_l")]
        .iter()
        .map(|&(side, suffix)| {
            let groups = RAJAGOPAL_STRENGTH_GROUPS
                .iter()
                .filter_map(|(name, members)| {
                    let mtus: Vec<String> = members
                        .iter()
                        .map(|m| format!("{m}{suffix}"))
                        .filter(|n| present(n))
                        .collect();
                    (!mtus.is_empty()).then(|| StrengthGroup {
                        name: (*name).into(),
                        mtus,
                    })
                })
                .collect();
            (side, groups)
        })
        .collect();
    let both = per_side.iter().all(|(_, g)| !g.is_empty());
    per_side
        .into_iter()
        .flat_map(|(side, groups)| {
            groups.into_iter().map(move |mut g| {
                if both {
                    g.name = format!("{} ({side})", g.name);
                }
                g
            })
        })
        .collect()
}

/// The default strength groups of a subject whose MTUs `present` names: SPEC §9's
/// ([`gait2392_strength_groups`]) or Rajagopal's ([`rajagopal_strength_groups`]), whichever
/// groups more of them.
pub fn default_strength_groups(present: impl Fn(&str) -> bool) -> Vec<StrengthGroup> {
    let gait = gait2392_strength_groups(&present);
    let rajagopal = rajagopal_strength_groups(&present);
    let count = |g: &[StrengthGroup]| g.iter().map(|g| g.mtus.len()).sum::<usize>();
    if count(&rajagopal) > count(&gait) {
        rajagopal
    } else {
        gait
    }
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

    /// The 40 right-leg muscles of Rajagopal2016.osim (its ForceSet).
    const RAJAGOPAL_RIGHT: &str = "addbrev_r addlong_r addmagDist_r addmagIsch_r addmagMid_r \
        addmagProx_r bflh_r bfsh_r edl_r ehl_r fdl_r fhl_r gaslat_r gasmed_r glmax1_r glmax2_r \
        glmax3_r glmed1_r glmed2_r glmed3_r glmin1_r glmin2_r glmin3_r grac_r iliacus_r \
        perbrev_r perlong_r piri_r psoas_r recfem_r sart_r semimem_r semiten_r soleus_r tfl_r \
        tibant_r tibpost_r vasint_r vaslat_r vasmed_r";

    #[test]
    fn rajagopal_groups_cover_the_40_muscles_of_a_leg_once() {
        let right: Vec<&str> = RAJAGOPAL_RIGHT.split_whitespace().collect();
        assert_eq!(right.len(), 40);
        let groups = default_strength_groups(|n| right.contains(&n));
        assert_eq!(groups.len(), 12);
        let mut all: Vec<&str> = groups
            .iter()
            .flat_map(|g| g.mtus.iter().map(String::as_str))
            .collect();
        all.sort_unstable();
        let mut expected = right.clone();
        expected.sort_unstable();
        assert_eq!(all, expected);
        assert!(
            groups
                .iter()
                .any(|g| g.name == "biarticular calf" && g.mtus == ["gasmed_r", "gaslat_r"])
        );
        // Both legs: one set per side, named by side.
        let both = rajagopal_strength_groups(|n| n.starts_with("gas"));
        let names: Vec<&str> = both.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, ["biarticular calf (r)", "biarticular calf (l)"]);
        // gait2392's names keep SPEC §9's groups.
        assert_eq!(
            default_strength_groups(|n| n == "med_gas_r")[0].mtus,
            ["med_gas_r"]
        );
    }
}
