//! EMG-driven excitation: envelope channels → MTUs by a weighted mapping given as data.

use serde::{Deserialize, Serialize};

use impulso_core::TimeSeries;

use crate::drive::ExcitationDrive;
use crate::json::to_readable_json;
use crate::subject::Subject;
use crate::{EmgMappingProblem, ModelError, Result};

/// One EMG channel's share of an MTU's excitation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightedChannel {
    /// The channel (a column of the envelope file).
    pub channel: String,
    /// Its weight (finite, ≥ 0).
    pub weight: f64,
}

/// The channels of one MTU: `e = Σ weight · channel`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MtuChannels {
    /// The MTU (any of its names).
    pub mtu: String,
    /// Its channels.
    pub channels: Vec<WeightedChannel>,
}

/// Which EMG channels excite which MTUs, with weights (CEINMS's excitation generator is such
/// a mapping). MTUs that are not listed get zero excitation: passive force only, as in the
/// paper.
///
/// ```
/// use impulso_model::{EmgMapping, MtuChannels, WeightedChannel};
/// let mapping = EmgMapping {
///     mtus: vec![MtuChannels {
///         mtu: "vas_int_r".into(),
///         channels: vec![
///             WeightedChannel { channel: "vas_med_r".into(), weight: 0.5 },
///             WeightedChannel { channel: "vas_lat_r".into(), weight: 0.5 },
///         ],
///     }],
/// };
/// let json = mapping.to_json().unwrap();
/// assert_eq!(EmgMapping::from_json(&json).unwrap(), mapping);
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmgMapping {
    /// The driven MTUs.
    pub mtus: Vec<MtuChannels>,
}

impl EmgMapping {
    /// Each MTU of `subject` driven by the channel of the same name (any of the MTU's names),
    /// weight 1; MTUs without such a channel are left out (passive).
    pub fn by_name<S: AsRef<str>>(subject: &Subject, channels: &[S]) -> Result<Self> {
        let ids = subject.mtu_set()?;
        Ok(EmgMapping {
            mtus: ids
                .iter()
                .filter_map(|id| {
                    let channel = channels
                        .iter()
                        .map(AsRef::as_ref)
                        .find(|c| id.all_names().any(|n| n == *c))?;
                    Some(MtuChannels {
                        mtu: id.name.clone(),
                        channels: vec![WeightedChannel {
                            channel: channel.to_string(),
                            weight: 1.0,
                        }],
                    })
                })
                .collect(),
        })
    }

    /// Reads a mapping (JSON).
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| ModelError::json("EMG mapping", e))
    }

    /// The mapping as readable JSON.
    pub fn to_json(&self) -> Result<String> {
        to_readable_json(self, "EMG mapping")
    }

    /// Resolves the mapping for `subject`'s MTUs and the `channels` of an envelope file:
    /// every MTU and channel named must exist, no MTU twice, weights finite and ≥ 0.
    pub fn resolve<S: AsRef<str>>(
        &self,
        subject: &Subject,
        channels: &[S],
    ) -> Result<ResolvedEmgMapping> {
        let ids = subject.mtu_set()?;
        let mut per_mtu: Vec<Option<Vec<(usize, f64)>>> = vec![None; ids.len()];
        for entry in &self.mtus {
            let m = ids
                .index_of(&entry.mtu)
                .ok_or_else(|| ModelError::EmgMapping {
                    mtu: entry.mtu.clone(),
                    problem: EmgMappingProblem::UnknownMtu,
                })?;
            if per_mtu[m].is_some() {
                return Err(ModelError::EmgMapping {
                    mtu: entry.mtu.clone(),
                    problem: EmgMappingProblem::ListedTwice,
                });
            }
            let mut inputs = Vec::with_capacity(entry.channels.len());
            for c in &entry.channels {
                let error = |problem| ModelError::EmgMapping {
                    mtu: entry.mtu.clone(),
                    problem,
                };
                let k = channels
                    .iter()
                    .position(|x| x.as_ref() == c.channel)
                    .ok_or_else(|| {
                        error(EmgMappingProblem::UnknownChannel {
                            channel: c.channel.clone(),
                            channels: channels
                                .iter()
                                .map(AsRef::as_ref)
                                .collect::<Vec<_>>()
                                .join(", "),
                        })
                    })?;
                if !(c.weight.is_finite() && c.weight >= 0.0) {
                    return Err(error(EmgMappingProblem::Weight {
                        channel: c.channel.clone(),
                        weight: c.weight,
                    }));
                }
                inputs.push((k, c.weight));
            }
            per_mtu[m] = Some(inputs);
        }
        let mut offsets = vec![0];
        let mut inputs = Vec::new();
        for entry in per_mtu {
            inputs.extend(entry.unwrap_or_default());
            offsets.push(inputs.len());
        }
        Ok(ResolvedEmgMapping {
            offsets,
            inputs,
            n_channels: channels.len(),
        })
    }
}

/// A mapping resolved to indices, ready to turn one frame of channel values into MTU
/// excitations without allocating (for streaming use with `Model::step`).
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedEmgMapping {
    offsets: Vec<usize>,
    inputs: Vec<(usize, f64)>,
    n_channels: usize,
}

impl ResolvedEmgMapping {
    /// Number of MTUs.
    pub fn n_mtus(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of channels a frame has.
    pub fn n_channels(&self) -> usize {
        self.n_channels
    }

    /// The (channel, weight) inputs of MTU `m` (empty: not driven).
    ///
    /// # Panics
    /// If `m` is not below the number of MTUs.
    pub fn inputs(&self, m: usize) -> &[(usize, f64)] {
        &self.inputs[self.offsets[m]..self.offsets[m + 1]]
    }

    /// Number of MTUs with at least one channel.
    pub fn n_driven(&self) -> usize {
        (0..self.n_mtus())
            .filter(|&m| !self.inputs(m).is_empty())
            .count()
    }

    /// `Σ weight · value(channel)` over MTU `m`'s inputs, in their order (0 without any).
    #[inline]
    fn mix(&self, m: usize, value: impl Fn(usize) -> f64) -> f64 {
        self.inputs(m)
            .iter()
            .fold(0.0, |sum, &(c, w)| sum + w * value(c))
    }

    /// `out[m] = Σ weight · channels[channel]` over MTU `m`'s inputs (0 without any).
    pub fn apply(&self, channels: &[f64], out: &mut [f64]) -> Result<()> {
        crate::error::check_len("EMG channels", self.n_channels, channels.len())?;
        crate::error::check_len("MTU excitations", self.n_mtus(), out.len())?;
        for (m, e) in out.iter_mut().enumerate() {
            *e = self.mix(m, |c| channels[c]);
        }
        Ok(())
    }
}

/// EMG-driven excitation: an envelope series (one column per channel) and a mapping.
///
/// At each instant the model asks for, the channels are read from the envelopes: the sample
/// itself when the envelopes are sampled at the model's rate on the same time grid (the usual
/// case, and CEINMS's pairing), otherwise the not-a-knot cubic spline through them
/// (`TimeSeries::resample_at`, said in the notes). Instants before the first sample or after
/// the last take the first or last sample (held, said in the notes).
#[derive(Debug, Clone)]
pub struct EmgDrive {
    envelopes: TimeSeries,
    mapping: ResolvedEmgMapping,
    notes: Vec<String>,
}

/// Tolerance, in samples, for an instant to count as one of the envelope samples.
const ALIGNED: f64 = 1e-6;

impl EmgDrive {
    /// A drive from `envelopes` and `mapping` for `subject`'s MTUs.
    pub fn new(subject: &Subject, envelopes: TimeSeries, mapping: &EmgMapping) -> Result<Self> {
        let mapping = mapping.resolve(subject, envelopes.names())?;
        if envelopes.len() < 2 {
            return Err(ModelError::input(
                "EMG envelopes",
                "need at least 2 samples",
            ));
        }
        Ok(EmgDrive {
            envelopes,
            mapping,
            notes: Vec::new(),
        })
    }

    /// The resolved mapping (for streaming use).
    pub fn mapping(&self) -> &ResolvedEmgMapping {
        &self.mapping
    }

    /// The channel values at `times`: `[channel][k]`.
    fn channels_at(&mut self, times: &[f64]) -> Result<Vec<Vec<f64>>> {
        let e = &self.envelopes;
        let (start, end) = e.span().ok_or_else(|| ModelError::input("EMG", "empty"))?;
        let held = times.iter().filter(|&&t| t < start || t > end).count();
        if held > 0 {
            self.notes.push(format!(
                "EMG envelopes span {start}–{end} s: {held} instants outside take the nearest \
                 sample"
            ));
        }
        let clamped: Vec<f64> = times.iter().map(|t| t.clamp(start, end)).collect();
        let index = e.sample_rate().and_then(|rate| {
            clamped
                .iter()
                .map(|&t| {
                    let x = (t - start) * rate;
                    let j = x.round();
                    ((x - j).abs() <= ALIGNED).then_some(j as usize)
                })
                .collect::<Option<Vec<usize>>>()
        });
        let emg_rate = e
            .sample_rate()
            .map_or("not uniformly sampled".into(), |r| format!("{r:.6} Hz"));
        let model_rate = (times.len() > 1).then(|| 1.0 / (times[1] - times[0]));
        let same_rate = matches!((e.sample_rate(), model_rate),
            (Some(a), Some(b)) if ((a - b) / b).abs() <= ALIGNED);
        let model_rate = model_rate.map_or("?".into(), |r| format!("{r:.6} Hz"));
        match index {
            Some(index) => {
                if !same_rate {
                    self.notes.push(format!(
                        "EMG envelopes at {emg_rate}: their samples at the model's frames \
                         ({model_rate}) are used"
                    ));
                }
                Ok(e.columns()
                    .iter()
                    .map(|c| index.iter().map(|&j| c[j.min(c.len() - 1)]).collect())
                    .collect())
            }
            None => {
                self.notes.push(format!(
                    "EMG envelopes ({emg_rate}) resampled at the model's frames ({model_rate}) by \
                     a not-a-knot cubic spline"
                ));
                Ok(e.resample_at(&clamped)?.columns().to_vec())
            }
        }
    }
}

impl ExcitationDrive for EmgDrive {
    fn describe(&self) -> String {
        format!(
            "EMG-driven: {} channels → {} of {} MTUs (the others passive)",
            self.mapping.n_channels(),
            self.mapping.n_driven(),
            self.mapping.n_mtus()
        )
    }

    fn n_mtus(&self) -> usize {
        self.mapping.n_mtus()
    }

    fn excitations(&mut self, times: &[f64], out: &mut [Vec<f64>]) -> Result<()> {
        crate::error::check_len("excitation columns", self.n_mtus(), out.len())?;
        let channels = self.channels_at(times)?;
        for (m, column) in out.iter_mut().enumerate() {
            column.clear();
            column.extend((0..times.len()).map(|k| self.mapping.mix(m, |c| channels[c][k])));
        }
        Ok(())
    }

    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }
}
