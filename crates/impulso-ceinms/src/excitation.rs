//! Excitation generators (`excitationGenerator.xsd`): each MTU's excitation is a weighted sum
//! of input signals (EMG envelopes), `e_m = Σ_k w_mk s_k`; an MTU with no `<input>` gets zero
//! (it is passive). CEINMS's `ExcitationGeneratorFromXml::convert` computes exactly this, and
//! clamps each result into `[0, 1]` afterwards (in `ExponentialActivation::setEmg`).

use std::path::Path;

use crate::error::{CeinmsError, Result};
use crate::xml::{Element, XmlWriter, parse_xml, read_xml_file};

/// One input of an excitation: a signal and its weight.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightedInput {
    /// The input signal's name (an `<inputSignals>` entry).
    pub signal: String,
    /// Its weight.
    pub weight: f64,
}

/// The excitation of one MTU.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// The MTU's name (`id`).
    pub mtu: String,
    /// Its inputs (none: the MTU is passive).
    pub inputs: Vec<WeightedInput>,
}

/// An excitation generator: input signals → MTU excitations.
#[derive(Debug, Clone, PartialEq)]
pub struct ExcitationGenerator {
    /// The `type` attribute of `<inputSignals>` (`EMG` in CEINMS's files), when given.
    pub signal_type: Option<String>,
    /// The input signals, in the file's order.
    pub input_signals: Vec<String>,
    /// One excitation per MTU, in the file's order.
    pub excitations: Vec<Excitation>,
}

impl ExcitationGenerator {
    /// The excitation of `mtu`.
    pub fn excitation(&self, mtu: &str) -> Option<&Excitation> {
        self.excitations.iter().find(|e| e.mtu == mtu)
    }

    /// The inputs of each MTU of `mtus` as (index into
    /// [`ExcitationGenerator::input_signals`], weight), in the file's order — the order in
    /// which CEINMS adds them up.
    ///
    /// Every MTU must have an `<excitation>` (CEINMS stops otherwise).
    pub fn inputs_for(&self, mtus: &[&str]) -> Result<Vec<Vec<(usize, f64)>>> {
        mtus.iter()
            .map(|m| {
                let e = self
                    .excitation(m)
                    .ok_or_else(|| CeinmsError::MissingExcitation { mtu: m.to_string() })?;
                Ok(e.inputs
                    .iter()
                    // Checked on reading: every input names a signal.
                    .filter_map(|input| {
                        let k = self.input_signals.iter().position(|s| *s == input.signal)?;
                        Some((k, input.weight))
                    })
                    .collect())
            })
            .collect()
    }

    /// The weights as a dense matrix over `mtus` × [`ExcitationGenerator::input_signals`]:
    /// row `m` holds the weight of each signal in MTU `mtus[m]`'s excitation.
    pub fn weights_for(&self, mtus: &[&str]) -> Result<Vec<Vec<f64>>> {
        Ok(self
            .inputs_for(mtus)?
            .into_iter()
            .map(|inputs| {
                let mut row = vec![0.0; self.input_signals.len()];
                for (k, w) in inputs {
                    row[k] += w;
                }
                row
            })
            .collect())
    }

    /// The excitation of each MTU of `mtus` from one sample of the input signals (in the
    /// order of [`ExcitationGenerator::input_signals`]), summed as CEINMS sums: from 0, in the
    /// file's order of the inputs.
    ///
    /// # Panics
    ///
    /// If an input's index is not below `signals.len()` (the indices
    /// [`ExcitationGenerator::inputs_for`] gives are below the number of input signals).
    pub fn excite(inputs: &[Vec<(usize, f64)>], signals: &[f64], out: &mut [f64]) {
        for (e, mtu_inputs) in out.iter_mut().zip(inputs) {
            *e = mtu_inputs
                .iter()
                .fold(0.0, |acc, (k, w)| acc + w * signals[*k]);
        }
    }
}

/// Reads an excitation generator file.
pub fn read_excitation_generator(path: impl AsRef<Path>) -> Result<ExcitationGenerator> {
    read_xml_file(path.as_ref(), generator_from_xml)
}

/// Parses the text of an excitation generator file; `path` is used in messages only.
pub fn parse_excitation_generator(
    text: &str,
    path: impl AsRef<Path>,
) -> Result<ExcitationGenerator> {
    parse_xml(text, path.as_ref(), generator_from_xml)
}

fn generator_from_xml(root: Element<'_, '_>) -> Result<ExcitationGenerator> {
    if root.tag() != "excitationGenerator" {
        return Err(root.error(format!(
            "an excitation generator starts with <excitationGenerator>, not <{}>",
            root.tag()
        )));
    }
    root.only(&["inputSignals", "mapping"])?;
    let signals_el = root.required("inputSignals")?;
    let input_signals = signals_el.tokens();
    if let Some(dup) = duplicate(&input_signals) {
        return Err(signals_el.error(format!("input signal '{dup}' is listed twice")));
    }
    let mapping = root.required("mapping")?;
    mapping.only(&["excitation"])?;
    let mut excitations: Vec<Excitation> = Vec::new();
    for e in mapping.all("excitation") {
        e.only(&["input"])?;
        let mtu = e
            .attribute("id")
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .ok_or_else(|| e.error("<excitation> has no id"))?
            .to_string();
        if excitations.iter().any(|k| k.mtu == mtu) {
            return Err(e.error(format!("excitation '{mtu}' is given twice")));
        }
        let mut inputs = Vec::new();
        for input in e.all("input") {
            let weight_text = input
                .attribute("weight")
                .ok_or_else(|| input.error("<input> has no weight"))?;
            let weight = weight_text
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|w| w.is_finite())
                .ok_or_else(|| {
                    input.error(format!("weight '{weight_text}' is not a finite number"))
                })?;
            let signal = input.token()?;
            if !input_signals.contains(&signal) {
                return Err(input.error(format!(
                    "excitation '{mtu}' uses '{signal}', which is not in <inputSignals>"
                )));
            }
            inputs.push(WeightedInput { signal, weight });
        }
        excitations.push(Excitation { mtu, inputs });
    }
    Ok(ExcitationGenerator {
        signal_type: signals_el.attribute("type").map(str::to_string),
        input_signals,
        excitations,
    })
}

fn duplicate(names: &[String]) -> Option<&str> {
    names
        .iter()
        .enumerate()
        .find(|(i, n)| names[..*i].contains(n))
        .map(|(_, n)| n.as_str())
}

/// The text of an excitation generator file; it reads back as `generator`.
pub fn format_excitation_generator(generator: &ExcitationGenerator) -> String {
    let mut w = XmlWriter::new();
    w.open("excitationGenerator", &[]);
    let signals = generator.input_signals.join(" ");
    match &generator.signal_type {
        Some(t) => w.leaf("inputSignals", &[("type", t)], &signals),
        None => w.leaf("inputSignals", &[], &signals),
    }
    w.open("mapping", &[]);
    for e in &generator.excitations {
        if e.inputs.is_empty() {
            w.leaf("excitation", &[("id", &e.mtu)], "");
        } else {
            w.open("excitation", &[("id", &e.mtu)]);
            for input in &e.inputs {
                let weight = impulso_io::format_number(input.weight);
                w.leaf("input", &[("weight", &weight)], &input.signal);
            }
            w.close();
        }
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"<excitationGenerator>
  <inputSignals type="EMG">vas_med_r vas_lat_r</inputSignals>
  <mapping>
    <excitation id="vas_int_r"><input weight="0.5">vas_med_r</input><input weight="0.5">vas_lat_r</input></excitation>
    <excitation id="psoas_r"/>
  </mapping>
</excitationGenerator>"#;

    #[test]
    fn weights_and_round_trip() {
        let g = parse_excitation_generator(TEXT, "g.xml").unwrap();
        assert_eq!(
            g.weights_for(&["psoas_r", "vas_int_r"]).unwrap(),
            vec![vec![0.0, 0.0], vec![0.5, 0.5]]
        );
        assert!(g.weights_for(&["soleus_r"]).is_err());
        let again = parse_excitation_generator(&format_excitation_generator(&g), "x").unwrap();
        assert_eq!(again, g);
    }

    #[test]
    fn unknown_signal_is_located() {
        let bad = TEXT.replace(">vas_lat_r</input>", ">vas_lateral</input>");
        let err = parse_excitation_generator(&bad, "g.xml")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("g.xml:4:") && err.contains("'vas_lateral'"),
            "{err}"
        );
    }
}
