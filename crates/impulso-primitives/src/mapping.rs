//! The XP→MTU mapping as data (contracts: the mapping JSON the model reads): modules, each a
//! list of primitives whose average excites a list of MTUs (paper Table 1; SPEC §5). Built from
//! Table 1 ([`MtuMapping::sartori2013`]) or derived from NMF weights with the 0.4 cut-off
//! ([`MtuMapping::from_weights`]); resolved against a model's MTUs and a primitive set into an
//! allocation-free evaluator ([`XpDrive`]).

use crate::anatomy::{Anatomy, ChannelTarget};
use crate::error::{PrimitivesError, Result};
use crate::primitive::{PrimitiveSet, StancePhase};
use crate::weights::{Labelling, Weights};
use impulso_core::MtuSet;

/// How an MTU came to its primitives.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Origin {
    /// Its own EMG channel(s), through the NMF weights and the cut-off.
    Emg {
        /// The channels.
        channels: Vec<String>,
    },
    /// No EMG of its own: those of anatomically related groups (e.g. iliacus ← rectus femoris).
    Anatomy {
        /// The related groups' channels.
        channels: Vec<String>,
    },
    /// No EMG for it or its related groups: the XPs of its module in the paper's Table 1.
    #[default]
    Table1,
}

/// An MTU of a module.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Member {
    /// The MTU (gait2392 name).
    pub mtu: String,
    /// How it came to this module.
    #[cfg_attr(feature = "serde", serde(default))]
    pub origin: Origin,
}

/// A module: MTUs excited by the average of the same primitives.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Module {
    /// A name for reports (`module 1`, …).
    pub name: String,
    /// The primitives averaged, by name or XP label.
    pub primitives: Vec<String>,
    /// The MTUs.
    pub mtus: Vec<Member>,
}

/// The XP→MTU mapping: every MTU in exactly one module.
///
/// ```
/// use impulso_primitives::MtuMapping;
/// let table1 = MtuMapping::sartori2013();
/// assert_eq!(table1.modules.len(), 7);
/// assert_eq!(table1.module_of("tfl_r").unwrap().primitives, vec!["XP2", "XP3", "XP4"]);
/// let json = serde_json::to_string_pretty(&table1).unwrap();
/// assert_eq!(serde_json::from_str::<MtuMapping>(&json).unwrap(), table1);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawMapping"))]
pub struct MtuMapping {
    /// The modules.
    pub modules: Vec<Module>,
}

#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct RawMapping {
    modules: Vec<Module>,
}

#[cfg(feature = "serde")]
impl TryFrom<RawMapping> for MtuMapping {
    type Error = PrimitivesError;
    fn try_from(raw: RawMapping) -> Result<Self> {
        MtuMapping::new(raw.modules)
    }
}

/// A derived mapping and what was left out of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The mapping.
    pub mapping: MtuMapping,
    /// EMG channels the anatomy does not know (their weights were not used).
    pub ignored_channels: Vec<String>,
}

impl MtuMapping {
    /// A mapping checked for empty modules and MTUs named twice.
    pub fn new(modules: Vec<Module>) -> Result<Self> {
        let mut seen: std::collections::HashMap<&str, &str> = std::collections::HashMap::new();
        for module in &modules {
            if module.primitives.is_empty() {
                return Err(PrimitivesError::EmptyModule(module.name.clone()));
            }
            for member in &module.mtus {
                if let Some(first) = seen.insert(&member.mtu, &module.name) {
                    return Err(PrimitivesError::DuplicateMtu {
                        mtu: member.mtu.clone(),
                        first: first.to_string(),
                        second: module.name.clone(),
                    });
                }
            }
        }
        Ok(MtuMapping { modules })
    }

    /// Paper Table 1 for the 34 gait2392 MTUs: module 1 XP1 (hamstrings), 2 XP2 (rectus femoris,
    /// sartorius, iliacus, psoas), 3 XP3 (gluteals, vasti), 4 XP4 (calf, peronei), 5 XP5
    /// (tibialis anterior), 6 (XP1 + XP5)/2 (adductors, gracilis), 7 (XP2 + XP3 + XP4)/3 (tfl).
    pub fn sartori2013() -> Self {
        let anatomy = Anatomy::sartori2013();
        let xps = anatomy.table1_xps();
        let entries = anatomy
            .mtus()
            .into_iter()
            .map(|(mtu, groups)| {
                let indices = groups
                    .iter()
                    .flat_map(|&g| anatomy.groups[g].table1.iter())
                    .filter_map(|xp| xps.iter().position(|x| x == xp))
                    .collect();
                (mtu, indices, Origin::Table1)
            })
            .collect();
        build(entries, &xps).expect("the built-in Table 1 is consistent")
    }

    /// Derives the mapping from NMF weights as the paper does (SPEC §5): each recorded group
    /// gets the factors on which its normalised weight `W̄ ≥ cutoff` (averaged when several);
    /// MTUs without EMG of their own take the factors of their anatomically related recorded
    /// groups; MTUs with neither take their Table 1 XPs, each replaced by the factor standing
    /// for it in `labelling`. Primitive names are the factor names of `weights`.
    pub fn from_weights(
        weights: &Weights,
        labelling: &Labelling,
        anatomy: &Anatomy,
        mtus: &MtuSet,
        cutoff: f64,
    ) -> Result<Derivation> {
        if !(cutoff > 0.0 && cutoff <= 1.0) {
            return Err(PrimitivesError::invalid(
                "cutoff",
                cutoff,
                "must be in (0, 1]",
            ));
        }
        anatomy.check(mtus)?;
        let modules = weights.modules(cutoff);
        let mut group_factors: Vec<Vec<usize>> = vec![Vec::new(); anatomy.groups.len()];
        let mut group_channels: Vec<Vec<String>> = vec![Vec::new(); anatomy.groups.len()];
        let mut own_factors: Vec<Vec<usize>> = vec![Vec::new(); anatomy.companions.len()];
        let mut own_channels: Vec<Vec<String>> = vec![Vec::new(); anatomy.companions.len()];
        let mut ignored_channels = Vec::new();
        for (i, channel) in weights.groups().iter().enumerate() {
            if modules[i].is_empty() {
                ignored_channels.push(channel.clone());
                continue;
            }
            match anatomy.channel_target(channel, mtus) {
                Some(ChannelTarget::Group(g)) => {
                    group_factors[g].extend(&modules[i]);
                    group_channels[g].push(channel.clone());
                }
                Some(ChannelTarget::Companion(c)) => {
                    own_factors[c].extend(&modules[i]);
                    own_channels[c].push(channel.clone());
                }
                None => ignored_channels.push(channel.clone()),
            }
        }
        let mut entries = Vec::new();
        for (g, group) in anatomy.groups.iter().enumerate() {
            for mtu in &group.mtus {
                let entry = if group_factors[g].is_empty() {
                    table1_entry(mtu, &[g], anatomy, labelling)?
                } else {
                    let origin = Origin::Emg {
                        channels: group_channels[g].clone(),
                    };
                    (mtu.clone(), group_factors[g].clone(), origin)
                };
                entries.push(entry);
            }
        }
        for (c, companion) in anatomy.companions.iter().enumerate() {
            let related: Vec<usize> = companion
                .groups
                .iter()
                .filter_map(|n| anatomy.group_index(n))
                .collect();
            let entry = if !own_factors[c].is_empty() {
                let origin = Origin::Emg {
                    channels: own_channels[c].clone(),
                };
                (companion.mtu.clone(), own_factors[c].clone(), origin)
            } else if related.iter().any(|&g| !group_factors[g].is_empty()) {
                let factors = related
                    .iter()
                    .flat_map(|&g| group_factors[g].iter().copied())
                    .collect();
                let channels = related
                    .iter()
                    .flat_map(|&g| group_channels[g].iter().cloned())
                    .collect();
                (companion.mtu.clone(), factors, Origin::Anatomy { channels })
            } else {
                table1_entry(&companion.mtu, &related, anatomy, labelling)?
            };
            entries.push(entry);
        }
        // Canonical names of the model's set.
        for entry in &mut entries {
            if let Some(id) = mtus.find(&entry.0) {
                entry.0 = id.name.clone();
            }
        }
        Ok(Derivation {
            mapping: build(entries, weights.factors())?,
            ignored_channels,
        })
    }

    /// The module holding `mtu` (by its name in the mapping).
    pub fn module_of(&self, mtu: &str) -> Option<&Module> {
        self.modules
            .iter()
            .find(|m| m.mtus.iter().any(|x| x.mtu == mtu))
    }

    /// Resolves the mapping for a model's MTUs and a primitive set: every MTU of `mtus` must be
    /// in exactly one module, every MTU of the mapping in `mtus`, every primitive in `set`
    /// (by name or XP label).
    pub fn resolve(&self, mtus: &MtuSet, set: &PrimitiveSet) -> Result<ResolvedMapping> {
        let mut per_mtu: Vec<Option<(usize, Vec<usize>)>> = vec![None; mtus.len()];
        for (k, module) in self.modules.iter().enumerate() {
            let mut indices: Vec<usize> = Vec::with_capacity(module.primitives.len());
            for name in &module.primitives {
                let index =
                    set.index_of(name)
                        .ok_or_else(|| PrimitivesError::UnknownPrimitive {
                            module: module.name.clone(),
                            primitive: name.clone(),
                            available: set.names_and_labels(),
                        })?;
                if !indices.contains(&index) {
                    indices.push(index);
                }
            }
            for member in &module.mtus {
                let i = mtus
                    .index_of(&member.mtu)
                    .ok_or_else(|| PrimitivesError::UnknownMtu {
                        mtu: member.mtu.clone(),
                        what: "the model's MTU set",
                    })?;
                if let Some((first, _)) = &per_mtu[i] {
                    return Err(PrimitivesError::DuplicateMtu {
                        mtu: member.mtu.clone(),
                        first: self.modules[*first].name.clone(),
                        second: module.name.clone(),
                    });
                }
                per_mtu[i] = Some((k, indices.clone()));
            }
        }
        let mut offsets = Vec::with_capacity(mtus.len() + 1);
        let mut primitives = Vec::new();
        offsets.push(0);
        for (i, entry) in per_mtu.into_iter().enumerate() {
            let (_, indices) = entry.ok_or_else(|| PrimitivesError::UnknownMtu {
                mtu: mtus[i].name.clone(),
                what: "the mapping",
            })?;
            primitives.extend(indices);
            offsets.push(primitives.len());
        }
        Ok(ResolvedMapping {
            offsets,
            primitives,
            n_primitives: set.len(),
        })
    }
}

type Entry = (String, Vec<usize>, Origin);

/// The Table 1 XPs of `groups`, each replaced by the factor standing for it.
fn table1_entry(
    mtu: &str,
    groups: &[usize],
    anatomy: &Anatomy,
    labelling: &Labelling,
) -> Result<Entry> {
    let mut factors = Vec::new();
    for xp in groups.iter().flat_map(|&g| anatomy.groups[g].table1.iter()) {
        let factor = labelling
            .factor_of(xp)
            .ok_or_else(|| PrimitivesError::UnknownPrimitive {
                module: format!("Table 1 module of {mtu}"),
                primitive: xp.clone(),
                available: format!(
                    "no factor stands for {xp}: none of its muscle groups was recorded"
                ),
            })?;
        factors.push(factor);
    }
    Ok((mtu.to_string(), factors, Origin::Table1))
}

/// Groups MTUs by their (sorted, distinct) primitive set into modules, ordered single
/// primitives first, then by size and index: for Table 1 this is its module order.
fn build(entries: Vec<Entry>, names: &[String]) -> Result<MtuMapping> {
    let mut keyed: Vec<(Vec<usize>, Member)> = entries
        .into_iter()
        .map(|(mtu, mut indices, origin)| {
            indices.sort_unstable();
            indices.dedup();
            (indices, Member { mtu, origin })
        })
        .collect();
    let mut keys: Vec<Vec<usize>> = Vec::new();
    for (key, _) in &keyed {
        if !keys.contains(key) {
            keys.push(key.clone());
        }
    }
    keys.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    let modules = keys
        .iter()
        .enumerate()
        .map(|(k, key)| Module {
            name: format!("module {}", k + 1),
            primitives: key.iter().map(|&j| names[j].clone()).collect(),
            mtus: keyed
                .iter_mut()
                .filter(|(other, _)| other == key)
                .map(|(_, m)| {
                    std::mem::replace(
                        m,
                        Member {
                            mtu: String::new(),
                            origin: Origin::Table1,
                        },
                    )
                })
                .collect(),
        })
        .collect();
    MtuMapping::new(modules)
}

/// A mapping resolved to indices: MTU `i` is excited by the average of primitives
/// `primitives[offsets[i]..offsets[i + 1]]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResolvedMapping {
    offsets: Vec<usize>,
    primitives: Vec<usize>,
    n_primitives: usize,
}

impl ResolvedMapping {
    /// Number of MTUs.
    pub fn n_mtus(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The primitive indices averaged for MTU `i`.
    ///
    /// # Panics
    ///
    /// If `i` is not below [`Self::n_mtus`].
    pub fn primitives_of(&self, i: usize) -> &[usize] {
        &self.primitives[self.offsets[i]..self.offsets[i + 1]]
    }

    /// MTU excitations from primitive values (`xp[k]` = primitive `k`, in [0, 1]).
    #[inline]
    pub fn excitations(&self, xp: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate().take(self.n_mtus()) {
            let used = &self.primitives[self.offsets[i]..self.offsets[i + 1]];
            let sum: f64 = used.iter().map(|&k| xp[k]).sum();
            *o = sum / used.len() as f64;
        }
    }
}

/// XP-driven excitations of a model's MTUs: a primitive set and a resolved mapping, ready to
/// evaluate any frame of any stance without allocating.
///
/// ```
/// use impulso_core::ids::gait2392;
/// use impulso_primitives::{MtuMapping, Primitive, PrimitiveSet, XpDrive};
/// let set = PrimitiveSet::new((1..=5).map(|k| {
///     Primitive::gaussian(format!("XP{k}"), 0.8, 10.0 + 20.0 * (k - 1) as f64, 8.0, 0.0)
/// }).collect()).unwrap();
/// let mtus = gait2392::mtus();
/// let mut drive = XpDrive::new(set, &MtuMapping::sartori2013(), &mtus).unwrap();
/// let mut e = vec![0.0; 34];
/// drive.excitations_at(0.06, 0.6, &mut e).unwrap(); // 10 % of a 0.6-s stance
/// let semimem = mtus.require("semimem").unwrap();
/// assert!((e[semimem] - 0.8).abs() < 1e-12); // XP1 at its peak
/// ```
#[derive(Debug, Clone)]
pub struct XpDrive {
    set: PrimitiveSet,
    mapping: ResolvedMapping,
    values: Vec<f64>,
}

impl XpDrive {
    /// Resolves `mapping` for `mtus` and `set`.
    pub fn new(set: PrimitiveSet, mapping: &MtuMapping, mtus: &MtuSet) -> Result<Self> {
        let resolved = mapping.resolve(mtus, &set)?;
        Ok(XpDrive {
            values: vec![0.0; resolved.n_primitives],
            set,
            mapping: resolved,
        })
    }

    /// The primitive set.
    pub fn primitives(&self) -> &PrimitiveSet {
        &self.set
    }

    /// The resolved mapping.
    pub fn mapping(&self) -> &ResolvedMapping {
        &self.mapping
    }

    /// Excitation of every MTU (in the order of the MTU set) at `phase`.
    #[inline]
    pub fn excitations(&mut self, phase: StancePhase, out: &mut [f64]) {
        self.set.evaluate(phase, &mut self.values);
        self.mapping.excitations(&self.values, out);
    }

    /// Excitation of every MTU `time` seconds after foot strike in a stance of `duration` s.
    pub fn excitations_at(&mut self, time: f64, duration: f64, out: &mut [f64]) -> Result<()> {
        if out.len() < self.mapping.n_mtus() {
            return Err(PrimitivesError::invalid(
                "output length",
                out.len(),
                format!("one value per MTU ({}) is needed", self.mapping.n_mtus()),
            ));
        }
        self.excitations(StancePhase::new(time, duration)?, out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impulso_core::ids::gait2392;

    #[test]
    fn table1_has_the_papers_modules() {
        let m = MtuMapping::sartori2013();
        let primitives: Vec<Vec<&str>> = m
            .modules
            .iter()
            .map(|k| k.primitives.iter().map(String::as_str).collect())
            .collect();
        assert_eq!(
            primitives,
            vec![
                vec!["XP1"],
                vec!["XP2"],
                vec!["XP3"],
                vec!["XP4"],
                vec!["XP5"],
                vec!["XP1", "XP5"],
                vec!["XP2", "XP3", "XP4"]
            ]
        );
        let sizes: Vec<usize> = m.modules.iter().map(|k| k.mtus.len()).collect();
        assert_eq!(sizes, vec![4, 4, 12, 6, 1, 6, 1]);
        for (module, mtu) in [
            (1, "iliacus_r"),
            (2, "glut_min2_r"),
            (2, "vas_int_r"),
            (5, "add_brev_r"),
        ] {
            assert!(m.modules[module].mtus.iter().any(|x| x.mtu == mtu), "{mtu}");
        }
    }

    #[test]
    fn resolution_errors_name_the_problem() {
        let mtus = gait2392::mtus();
        let set = PrimitiveSet::new(vec![crate::Primitive::gaussian(
            "XP1", 1.0, 50.0, 10.0, 0.0,
        )])
        .unwrap();
        let err = MtuMapping::sartori2013().resolve(&mtus, &set).unwrap_err();
        assert!(
            matches!(err, PrimitivesError::UnknownPrimitive { ref primitive, .. } if primitive == "XP2")
        );
        let partial = MtuMapping::new(vec![Module {
            name: "m".into(),
            primitives: vec!["XP1".into()],
            mtus: vec![Member {
                mtu: "semimem_r".into(),
                origin: Origin::Table1,
            }],
        }])
        .unwrap();
        assert!(matches!(
            partial.resolve(&mtus, &set),
            Err(PrimitivesError::UnknownMtu {
                what: "the mapping",
                ..
            })
        ));
        let twice = vec![
            Module {
                name: "a".into(),
                primitives: vec!["XP1".into()],
                mtus: vec![Member {
                    mtu: "tfl_r".into(),
                    origin: Origin::Table1,
                }],
            },
            Module {
                name: "b".into(),
                primitives: vec!["XP1".into()],
                mtus: vec![Member {
                    mtu: "tfl_r".into(),
                    origin: Origin::Table1,
                }],
            },
        ];
        assert!(matches!(
            MtuMapping::new(twice),
            Err(PrimitivesError::DuplicateMtu { .. })
        ));
    }
}
