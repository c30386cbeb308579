//! Identities of degrees of freedom (DOFs) and musculotendon units (MTUs).
//!
//! Every DOF and MTU has a canonical name (OpenSim's, e.g. `knee_angle_r`, `med_gas_r`), a
//! short name (the paper's, e.g. `KneeFE`, `gasmed`) and any number of aliases (other spellings
//! found in files, e.g. `knee` in OpenSim reference tables). An [`IdSet`] holds an ordered set of
//! them and finds an index by any of these names. [`gait2392`] gives the set the paper uses
//! (6 DOFs, 34 MTUs), but any set works.

use std::collections::HashMap;

use crate::error::{Error, Result};

/// A named identity: a DOF or an MTU.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Identity {
    /// Canonical (OpenSim) name, e.g. `knee_angle_r` or `med_gas_r`.
    pub name: String,
    /// Short (paper) name, e.g. `KneeFE` or `gasmed`. Equal to `name` when there is none.
    pub short_name: String,
    /// Other accepted spellings.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub aliases: Vec<String>,
}

impl Identity {
    /// An identity whose short name is its name, with no aliases.
    pub fn new(name: impl Into<String>) -> Self {
        let name = name.into();
        Identity {
            short_name: name.clone(),
            name,
            aliases: Vec::new(),
        }
    }

    /// An identity with a distinct short name.
    pub fn with_short_name(name: impl Into<String>, short_name: impl Into<String>) -> Self {
        Identity {
            name: name.into(),
            short_name: short_name.into(),
            aliases: Vec::new(),
        }
    }

    /// Adds an alias.
    pub fn alias(mut self, alias: impl Into<String>) -> Self {
        self.aliases.push(alias.into());
        self
    }

    /// Every name this identity answers to: canonical, short, aliases.
    pub fn all_names(&self) -> impl Iterator<Item = &str> {
        std::iter::once(self.name.as_str())
            .chain(std::iter::once(self.short_name.as_str()))
            .chain(self.aliases.iter().map(String::as_str))
    }
}

/// The kind of thing an [`IdSet`] holds, for error messages.
pub trait IdKind: Clone + std::fmt::Debug {
    /// "DOF" or "MTU".
    const KIND: &'static str;
}

/// Marker for sets of degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DofKind;
impl IdKind for DofKind {
    const KIND: &'static str = "DOF";
}

/// Marker for sets of musculotendon units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MtuKind;
impl IdKind for MtuKind {
    const KIND: &'static str = "MTU";
}

/// An ordered set of identities with lookup by any name.
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(into = "Vec<Identity>", try_from = "Vec<Identity>")
)]
pub struct IdSet<K: IdKind> {
    items: Vec<Identity>,
    lookup: HashMap<String, usize>,
    kind: std::marker::PhantomData<K>,
}

/// An ordered set of DOFs.
pub type DofSet = IdSet<DofKind>;
/// An ordered set of MTUs.
pub type MtuSet = IdSet<MtuKind>;

impl<K: IdKind> PartialEq for IdSet<K> {
    fn eq(&self, other: &Self) -> bool {
        self.items == other.items
    }
}

impl<K: IdKind> IdSet<K> {
    /// Builds a set; fails when two identities share any name.
    pub fn new(items: Vec<Identity>) -> Result<Self> {
        let mut lookup = HashMap::new();
        for (index, item) in items.iter().enumerate() {
            for name in item.all_names() {
                if let Some(&other) = lookup.get(name)
                    && other != index
                {
                    return Err(Error::DuplicateName {
                        kind: K::KIND,
                        name: name.to_string(),
                    });
                }
                lookup.insert(name.to_string(), index);
            }
        }
        Ok(IdSet {
            items,
            lookup,
            kind: std::marker::PhantomData,
        })
    }

    /// Builds a set from canonical names only.
    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Result<Self> {
        Self::new(names.iter().map(|n| Identity::new(n.as_ref())).collect())
    }

    /// Number of identities.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when the set is empty.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Index of the identity answering to `name` (canonical, short or alias).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.lookup.get(name).copied()
    }

    /// Like [`IdSet::index_of`] but an error naming what was not found.
    pub fn require(&self, name: &str) -> Result<usize> {
        self.index_of(name).ok_or_else(|| Error::UnknownName {
            kind: K::KIND,
            name: name.to_string(),
        })
    }

    /// The identity at `index`.
    pub fn get(&self, index: usize) -> Option<&Identity> {
        self.items.get(index)
    }

    /// The identity answering to `name`.
    pub fn find(&self, name: &str) -> Option<&Identity> {
        self.index_of(name).map(|i| &self.items[i])
    }

    /// Iterates in order.
    pub fn iter(&self) -> std::slice::Iter<'_, Identity> {
        self.items.iter()
    }

    /// Canonical names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.items.iter().map(|i| i.name.as_str()).collect()
    }

    /// The subset answering to `names`, in the order given.
    pub fn subset<S: AsRef<str>>(&self, names: &[S]) -> Result<Self> {
        let items = names
            .iter()
            .map(|n| self.require(n.as_ref()).map(|i| self.items[i].clone()))
            .collect::<Result<Vec<_>>>()?;
        Self::new(items)
    }
}

impl<K: IdKind> std::ops::Index<usize> for IdSet<K> {
    type Output = Identity;
    fn index(&self, index: usize) -> &Identity {
        &self.items[index]
    }
}

impl<'a, K: IdKind> IntoIterator for &'a IdSet<K> {
    type Item = &'a Identity;
    type IntoIter = std::slice::Iter<'a, Identity>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

impl<K: IdKind> From<IdSet<K>> for Vec<Identity> {
    fn from(set: IdSet<K>) -> Self {
        set.items
    }
}

impl<K: IdKind> TryFrom<Vec<Identity>> for IdSet<K> {
    type Error = Error;
    fn try_from(items: Vec<Identity>) -> Result<Self> {
        Self::new(items)
    }
}

/// The paper's model: gait2392's right leg, 6 DOFs and 34 MTUs (SPEC §2).
pub mod gait2392 {
    use super::{DofSet, Identity, MtuSet};

    /// The 6 DOFs: (OpenSim name, paper name, short alias used by OpenSim reference tables).
    pub const DOFS: [(&str, &str, &str); 6] = [
        ("hip_flexion_r", "HipFE", "hipflex"),
        ("hip_adduction_r", "HipAA", "hipadd"),
        ("hip_rotation_r", "HipROT", "hiprot"),
        ("knee_angle_r", "KneeFE", "knee"),
        ("ankle_angle_r", "AnkleFE", "ankle"),
        ("subtalar_angle_r", "AnkleSF", "subtalar"),
    ];

    /// The 34 MTUs: (OpenSim name, paper name).
    pub const MTUS: [(&str, &str); 34] = [
        ("add_brev_r", "addbrev"),
        ("add_long_r", "addlong"),
        ("add_mag1_r", "addmag1"),
        ("add_mag2_r", "addmag2"),
        ("add_mag3_r", "addmag3"),
        ("bifemlh_r", "bicfemlh"),
        ("bifemsh_r", "bicfemsh"),
        ("lat_gas_r", "gaslat"),
        ("med_gas_r", "gasmed"),
        ("glut_max1_r", "gmax1"),
        ("glut_max2_r", "gmax2"),
        ("glut_max3_r", "gmax3"),
        ("glut_med1_r", "gmed1"),
        ("glut_med2_r", "gmed2"),
        ("glut_med3_r", "gmed3"),
        ("glut_min1_r", "gmin1"),
        ("glut_min2_r", "gmin2"),
        ("glut_min3_r", "gmin3"),
        ("grac_r", "gra"),
        ("per_brev_r", "perbrev"),
        ("per_long_r", "perlong"),
        ("per_tert_r", "pertert"),
        ("rect_fem_r", "recfem"),
        ("sar_r", "sar"),
        ("semimem_r", "semimem"),
        ("semiten_r", "semiten"),
        ("soleus_r", "sol"),
        ("tfl_r", "tfl"),
        ("tib_ant_r", "tibant"),
        ("vas_int_r", "vasint"),
        ("vas_lat_r", "vaslat"),
        ("vas_med_r", "vasmed"),
        ("iliacus_r", "iliacus"),
        ("psoas_r", "psoas"),
    ];

    /// The 6 DOFs as a set.
    pub fn dofs() -> DofSet {
        DofSet::new(
            DOFS.iter()
                .map(|(name, short, alias)| Identity::with_short_name(*name, *short).alias(*alias))
                .collect(),
        )
        .expect("the built-in DOF names are unique")
    }

    /// The 34 MTUs as a set.
    pub fn mtus() -> MtuSet {
        MtuSet::new(
            MTUS.iter()
                .map(|(name, short)| Identity::with_short_name(*name, *short))
                .collect(),
        )
        .expect("the built-in MTU names are unique")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gait2392_lookup_by_any_name() {
        let mtus = gait2392::mtus();
        assert_eq!(mtus.len(), 34);
        assert_eq!(mtus.index_of("med_gas_r"), mtus.index_of("gasmed"));
        assert_eq!(
            mtus.require("sol").unwrap(),
            mtus.require("soleus_r").unwrap()
        );
        let dofs = gait2392::dofs();
        assert_eq!(dofs.index_of("KneeFE"), Some(3));
        assert_eq!(dofs.index_of("knee"), Some(3));
        assert!(matches!(
            dofs.require("elbow"),
            Err(Error::UnknownName { kind: "DOF", .. })
        ));
    }

    #[test]
    fn duplicates_are_rejected() {
        let err = MtuSet::from_names(&["a", "b", "a"]).unwrap_err();
        assert_eq!(
            err,
            Error::DuplicateName {
                kind: "MTU",
                name: "a".into()
            }
        );
    }

    #[test]
    fn serde_round_trip_and_subset() {
        let dofs = gait2392::dofs();
        let json = serde_json::to_string(&dofs).unwrap();
        let back: DofSet = serde_json::from_str(&json).unwrap();
        assert_eq!(back, dofs);
        let sub = dofs.subset(&["ankle", "HipFE"]).unwrap();
        assert_eq!(sub.names(), vec!["ankle_angle_r", "hip_flexion_r"]);
    }
}
