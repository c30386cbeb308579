//! Test 1: synergies of the nine EMG channels over the validation stances (NMF, the VAF curve,
//! k at VAF ≥ 0.8 and the paper's 5-factor solution), weights with and without the XP peak
//! (Table A1), modules (Table 1), Gaussian primitives with R²/NRMSD, Figure 2.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use impulso_core::ids::MtuSet;
use impulso_core::ids::gait2392;
use impulso_core::normalize::STANCE_POINTS;
use impulso_nmf::segments::{MatrixBuilder, SegmentedMatrix};
use impulso_nmf::vaf::{DEFAULT_THRESHOLD, smallest_rank};
use impulso_nmf::{NmfSettings, RankChoice, VafPoint, select_rank};
use impulso_primitives::{
    Anatomy, Averaging, Derivation, FactorCurves, FitParams, Labelling, MODULE_CUTOFF, MtuMapping,
    Origin, Primitive, PrimitiveSet, Weights, fit_factor, label_factors,
};

use super::data::TaskData;
use super::plot::{self, Bars, Curve, Grid, Panel};
use super::report::Report;
use super::table::Table;
use super::{Mode, PAPER};

/// The paper's number of factors.
pub const PAPER_RANK: usize = 5;

/// What Test 1 hands to the models and to the summary.
pub struct Synergies {
    /// VAF for k = 1..9.
    pub curve: Vec<VafPoint>,
    /// The smallest k with VAF ≥ 0.8.
    pub k: usize,
    /// Its VAF.
    pub vaf: f64,
    /// The primitives fitted to the 5-factor solution.
    pub primitives: PrimitiveSet,
    /// Their mapping onto the 34 MTUs (modules derived from the weights, as the paper).
    pub mapping: MtuMapping,
}

/// Runs Test 1 and reports it.
pub fn run(tasks: &[TaskData], mode: Mode, report: &mut Report) -> Result<Synergies> {
    report.section("Test 1: synergies and excitation primitives (Figure 2, Tables 1 and A1)");
    let mut builder = MatrixBuilder::new().clip_negative(true);
    for t in tasks {
        let emg = t
            .trial
            .emg
            .as_ref()
            .with_context(|| format!("{} has no EMG", t.trial.name))?;
        builder.add_stances(
            &t.trial.name,
            &t.trial.name,
            emg,
            &t.validation,
            STANCE_POINTS,
        )?;
    }
    let built = builder.build()?;
    let v = &built.matrix;
    report.text(format!(
        "V: {} EMG channels × {} samples ({} validation stances × {} points); {} negative \
         envelope samples (zero-phase filter undershoot, most negative {:.4}) set to 0.",
        v.n_groups(),
        v.n_samples(),
        built.segments.len(),
        STANCE_POINTS,
        built.clipped + built.clamped,
        built.most_negative
    ));
    let Factorised {
        curve,
        weights,
        averaged,
        labelling,
        primitives,
        derived,
    } = factorise(&built, &Anatomy::sartori2013(), &gait2392::mtus(), mode)?;
    let k = smallest_rank(&curve, DEFAULT_THRESHOLD).context("no k reaches VAF 0.8")?;
    let vaf = curve[k - 1].vaf;
    report.table(vaf_table(&curve, k))?;
    report.figure(
        "vaf_curve",
        "VAF against the number of factors k",
        vaf_figure(&curve)?,
    )?;
    let mtus = gait2392::mtus();
    let mapping = derived.mapping;
    mapping.resolve(&mtus, &primitives)?;

    report.write(
        "primitives.json",
        &serde_json::to_string_pretty(&primitives)?,
    )?;
    report.write("xp_mapping.json", &serde_json::to_string_pretty(&mapping)?)?;
    report.table(primitives_table(&primitives))?;
    let (a1, same_modules) = table_a1(&weights, &primitives, &labelling)?;
    report.table(a1)?;
    report.text(if same_modules {
        "Accounting for the XP peaks assigns every channel to the same factors (W̄ ≥ 0.4), as the \
         paper found."
            .to_string()
    } else {
        "Accounting for the XP peaks changes the assignment of some channels (W̄ ≥ 0.4): the \
         paper found none; the modules below use the weights without the peaks, as the paper."
            .to_string()
    });
    report.table(table_1(&mapping, &primitives))?;
    if !derived.ignored_channels.is_empty() {
        report.text(format!(
            "channels not used by the mapping: {}",
            derived.ignored_channels.join(", ")
        ));
    }
    report.figure(
        "fig2_factors",
        "Figure 2B-like: each factor (mean ± SD over the validation stances) and its Gaussian primitive",
        factors_figure(&averaged, &primitives)?,
    )?;
    report.figure(
        "fig2_weights",
        "Figure 2A-like: normalised weights W̄ of each channel on each factor (dashed: the 0.4 cut-off)",
        weights_figure(&weights, &primitives)?,
    )?;
    Ok(Synergies {
        curve,
        k,
        vaf,
        primitives,
        mapping,
    })
}

/// What [`factorise`] hands back.
pub struct Factorised {
    /// VAF for k = 1..m.
    pub curve: Vec<VafPoint>,
    /// The paper's-rank weights (H rows of unit norm).
    pub weights: Weights,
    /// Each factor averaged over the stances, in the units of the envelopes.
    pub averaged: FactorCurves,
    /// Which factor stands for which of the paper's XPs.
    pub labelling: Labelling,
    /// The Gaussian primitives fitted to the averaged factors.
    pub primitives: PrimitiveSet,
    /// Their modules (every MTU of `mtus`).
    pub derived: Derivation,
}

/// The paper's synergy extraction on a stance matrix (SPEC §5): NMF at k = 1..m (the paper's
/// rank kept), factors ordered by peak phase and rescaled to the envelopes' units, averaged
/// over the stances, a Gaussian primitive fitted to each, labelled and mapped onto `mtus`
/// through `anatomy` (modules from the weights, `MODULE_CUTOFF`). Both datasets use it.
pub fn factorise(
    built: &SegmentedMatrix,
    anatomy: &Anatomy,
    mtus: &MtuSet,
    mode: Mode,
) -> Result<Factorised> {
    let template = NmfSettings {
        starts: mode.pick(2, 4),
        ..NmfSettings::new(1)
    };
    let mut selection = select_rank(
        &built.matrix,
        &template,
        RankChoice::Fixed(PAPER_RANK),
        |p| {
            eprint!("\r   NMF k = {} VAF {:.4}   ", p.rank, p.vaf);
        },
    )?;
    eprintln!();
    let f = &mut selection.chosen;
    f.order_by_peak_phase(STANCE_POINTS)?;
    let names: Vec<String> = (1..=PAPER_RANK).map(|j| format!("factor{j}")).collect();
    // W as the factorisation leaves it (H rows of unit norm, MATLAB nnmf's convention, which
    // the paper used): the basis of the "not accounting for the XP peak" weights and of the
    // modules.
    let weights = Weights::new(f.groups().to_vec(), names.clone(), f.weights())?;
    let segments = built.segments.clone();
    let h: Vec<Vec<f64>> = (0..PAPER_RANK).map(|j| f.activation(j)).collect();
    let mut factors = impulso_primitives::Factorisation::new(names.clone(), h, segments)?;
    // Each factor in the units of the envelopes: the excitation of its most weighted channel
    // (W·H unchanged).
    factors.rescale(&weights.unit_peak_scales())?;
    let curves = factors.stance_curves(&BTreeMap::new(), STANCE_POINTS)?;
    let averaged = curves.average(Averaging::Stances)?;

    let labelling = label_factors(&weights, anatomy, mtus);
    let settings = FitParams {
        chains: mode.pick(2, 4),
        ..FitParams::default()
    }
    .check()?;
    let mut primitives = Vec::with_capacity(PAPER_RANK);
    for (j, factor) in averaged.factors.iter().enumerate() {
        let fit = fit_factor(&factor.name, &averaged.percent, &factor.mean, &settings)?;
        let mut p = Primitive::from_fit(&fit, Some(factor), &averaged.percent, false);
        p.labels = labelling.factors[j].xps.clone();
        primitives.push(p);
    }
    let primitives = PrimitiveSet::new(primitives)?;
    let derived = MtuMapping::from_weights(&weights, &labelling, anatomy, mtus, MODULE_CUTOFF)?;
    Ok(Factorised {
        curve: selection.curve,
        weights,
        averaged,
        labelling,
        primitives,
        derived,
    })
}

fn vaf_table(curve: &[VafPoint], k: usize) -> Table {
    let mut t = Table::new(
        "test1_vaf",
        "Test 1: VAF of the NMF of the validation stances against k",
        &["k", "VAF (uncentred)", "VAF (centred)", "iterations", ""],
    );
    for p in curve {
        let mark = match (p.rank == k, p.rank == PAPER_RANK) {
            (true, true) => "chosen (VAF ≥ 0.8) and the paper's k",
            (true, false) => "chosen: smallest k with VAF ≥ 0.8",
            (false, true) => "the paper's k (primitives below)",
            _ => "",
        };
        t.row(vec![
            p.rank.to_string(),
            format!("{:.4}", p.vaf),
            format!("{:.4}", p.vaf_centred),
            format!(
                "{}{}",
                p.iterations,
                if p.converged { "" } else { " (limit)" }
            ),
            mark.into(),
        ]);
    }
    t.note(format!(
        "paper: k = 5 at VAF 0.89 on 16 muscle groups ({}); here 9 channels.",
        PAPER
    ));
    t
}

fn factor_title(p: &Primitive) -> String {
    if p.labels.is_empty() {
        format!("{} (no XP)", p.name)
    } else {
        format!("{} ({})", p.name, p.labels.join("+"))
    }
}

fn primitives_table(set: &PrimitiveSet) -> Table {
    let mut t = Table::new(
        "test1_primitives",
        "Test 1: Gaussian primitives g(t) = h·exp(−(t − b)²/(2c²)) − s fitted to the averaged factors",
        &[
            "factor",
            "h",
            "b (%)",
            "c (%)",
            "s",
            "R²",
            "NRMSD",
            "bars met",
            "one impulse",
        ],
    );
    for p in set.primitives() {
        let met = p.r2 >= impulso_core::metrics::R2_ACCEPTABLE
            && p.nrmsd <= impulso_core::metrics::NRMSD_ACCEPTABLE;
        let impulse = match &p.not_single_impulse {
            None => "yes".to_string(),
            Some(n) => format!(
                "no: {} (two Gaussians R² {:.3}, NRMSD {:.3})",
                n.pattern, n.two_fit.r2, n.two_fit.nrmsd
            ),
        };
        t.row(vec![
            factor_title(p),
            format!("{:.4}", p.h),
            format!("{:.1}", p.b),
            format!("{:.1}", p.c),
            format!("{:.4}", p.s),
            format!("{:.3}", p.r2),
            format!("{:.4}", p.nrmsd),
            if met { "yes".into() } else { "no*".into() },
            impulse,
        ]);
    }
    t.note("paper: R² 0.74–0.94, NRMSD 0.0003–0.25; bars R² ≥ 0.7, NRMSD ≤ 0.3 (* not met).");
    t.note("The model uses the single Gaussian, the paper's method, even where one does not describe the factor.");
    t
}

/// The peak of each primitive as evaluated (clamped to [0, 1]) over the stance.
fn primitive_peaks(set: &PrimitiveSet) -> Vec<f64> {
    set.primitives()
        .iter()
        .map(|p| {
            (0..=1000)
                .map(|i| p.curve(f64::from(i) / 10.0).clamp(0.0, 1.0))
                .fold(0.0, f64::max)
        })
        .collect()
}

/// Table A1 and whether both weightings give the same modules.
fn table_a1(weights: &Weights, set: &PrimitiveSet, labelling: &Labelling) -> Result<(Table, bool)> {
    let plain = weights.normalised();
    // The XPs were fitted to factors rescaled by `unit_peak_scales`; in the units of `weights`
    // (unit-norm H) a primitive's peak is its peak divided by that scale. W_j,i × peak_j is the
    // same in either convention.
    let scales = weights.unit_peak_scales();
    let peaks: Vec<f64> = primitive_peaks(set)
        .iter()
        .zip(&scales)
        .map(|(p, s)| p / s)
        .collect();
    let scaled = impulso_nmf::weights::scaled_by(weights.values(), &peaks);
    let n = set.len();
    let mut header: Vec<String> = vec!["channel".into()];
    header.extend((1..=n).map(|j| format!("f{j}")));
    header.extend((1..=n).map(|j| format!("f{j}·peak")));
    let mut t = Table::new(
        "table_a1",
        "Table A1: normalised weights W̄ without (fj) and with (fj·peak) the XP peak",
        &header,
    );
    for (i, group) in weights.groups().iter().enumerate() {
        let mut row = vec![short_channel(group)];
        row.extend(plain[i].iter().map(|v| format!("{v:.2}")));
        row.extend(scaled[i].iter().map(|v| format!("{v:.2}")));
        t.row(row);
    }
    let assign = |w: &[Vec<f64>]| -> Vec<Vec<usize>> {
        w.iter()
            .map(|row| {
                (0..row.len())
                    .filter(|&j| row[j] >= MODULE_CUTOFF)
                    .collect()
            })
            .collect()
    };
    let same = assign(&plain) == assign(&scaled);
    let xps: Vec<String> = labelling
        .xps
        .iter()
        .map(|m| match m.factor {
            Some(j) => format!("{} → factor{}", m.xp, j + 1),
            None => format!("{} → none", m.xp),
        })
        .collect();
    let factors: Vec<String> = set
        .primitives()
        .iter()
        .enumerate()
        .map(|(j, p)| format!("f{} = {}", j + 1, factor_title(p)))
        .collect();
    t.note(format!("{}.", factors.join(", ")));
    t.note(format!(
        "Which factor stands for each of the paper's XPs (by dominant channels): {}.",
        xps.join(", ")
    ));
    t.note("W̄ = W / max over factors per channel (H of unit norm, MATLAB nnmf's convention); XP peak: W × the primitive's peak, then normalised.");
    Ok((t, same))
}

/// The paper's short name of a gait2392 MTU, or the name itself.
pub fn short_mtu(name: &str) -> String {
    gait2392::MTUS
        .iter()
        .find(|(n, _)| *n == name)
        .map_or_else(|| name.to_string(), |(_, s)| s.to_string())
}

fn short_channel(name: &str) -> String {
    format!("{} ({})", short_mtu(name), name)
}

fn table_1(mapping: &MtuMapping, set: &PrimitiveSet) -> Table {
    let mut t = Table::new(
        "table_1",
        "Table 1: muscle modules and their primitives (W̄ ≥ 0.4)",
        &["module", "primitives", "EMG channels", "MTUs"],
    );
    let label = |name: &str| {
        set.primitives()
            .iter()
            .find(|p| p.name == name)
            .map_or_else(|| name.to_string(), factor_title)
    };
    for module in &mapping.modules {
        let mut channels: Vec<String> = Vec::new();
        for m in &module.mtus {
            if let Origin::Emg { channels: c } = &m.origin {
                for ch in c {
                    let s = short_mtu(ch);
                    if !channels.contains(&s) {
                        channels.push(s);
                    }
                }
            }
        }
        let mtus: Vec<String> = module
            .mtus
            .iter()
            .map(|m| {
                let tag = match &m.origin {
                    Origin::Emg { .. } => "",
                    Origin::Anatomy { .. } => " (A)",
                    Origin::Table1 => " (T1)",
                };
                format!("{}{tag}", short_mtu(&m.mtu))
            })
            .collect();
        let primitives: Vec<String> = module.primitives.iter().map(|p| label(p)).collect();
        let using = if primitives.len() == 1 {
            primitives[0].clone()
        } else {
            format!("({})/{}", primitives.join(" + "), primitives.len())
        };
        t.row(vec![
            module.name.clone(),
            using,
            if channels.is_empty() {
                "no EMG".into()
            } else {
                channels.join(", ")
            },
            mtus.join(", "),
        ]);
    }
    t.note("MTUs without a channel of their own take those of anatomically related channels (A), else their module in the paper's Table 1 through the factor that stands for its XP (T1).");
    t
}

fn vaf_figure(curve: &[VafPoint]) -> Result<String> {
    let x: Vec<f64> = curve.iter().map(|p| p.rank as f64).collect();
    let panel = Panel {
        title: "VAF of V ≈ W·H".into(),
        x,
        curves: vec![
            Curve {
                markers: true,
                ..Curve::line(
                    "uncentred",
                    plot::PALETTE[0],
                    curve.iter().map(|p| p.vaf).collect(),
                )
            },
            Curve {
                markers: true,
                ..Curve::line(
                    "centred",
                    plot::PALETTE[1],
                    curve.iter().map(|p| p.vaf_centred).collect(),
                )
            },
        ],
        reference: Some(DEFAULT_THRESHOLD),
    };
    Grid {
        panels: &[panel],
        columns: 1,
        x_label: "k (factors)",
        y_label: "VAF",
        panel_size: (480, 320),
    }
    .render()
}

fn factors_figure(averaged: &FactorCurves, set: &PrimitiveSet) -> Result<String> {
    let x = averaged.percent.clone();
    let panels: Vec<Panel> = averaged
        .factors
        .iter()
        .zip(set.primitives())
        .map(|(f, p)| Panel {
            title: format!("{}: R² {:.2}, NRMSD {:.3}", factor_title(p), p.r2, p.nrmsd),
            x: x.clone(),
            curves: vec![
                Curve::with_sd(
                    format!("factor (mean ± SD, {} stances)", f.n_stances),
                    plot::EXPERIMENTAL,
                    f.mean.clone(),
                    f.sd.clone(),
                ),
                Curve::line(
                    "Gaussian primitive",
                    plot::XP,
                    x.iter().map(|&t| p.curve(t).clamp(0.0, 1.0)).collect(),
                ),
            ],
            reference: None,
        })
        .collect();
    Grid {
        panels: &panels,
        columns: 3,
        x_label: "% of stance",
        y_label: "excitation",
        panel_size: (380, 260),
    }
    .render()
}

fn weights_figure(weights: &Weights, set: &PrimitiveSet) -> Result<String> {
    let normalised = weights.normalised();
    let categories: Vec<String> = weights.groups().iter().map(|g| short_mtu(g)).collect();
    let series: Vec<String> = set.primitives().iter().map(factor_title).collect();
    let values: Vec<Vec<f64>> = (0..series.len())
        .map(|j| normalised.iter().map(|row| row[j]).collect())
        .collect();
    Bars {
        title: "normalised weights W̄ (per channel)",
        categories: &categories,
        series: &series,
        values: &values,
        y_label: "W̄",
        reference: Some(MODULE_CUTOFF),
    }
    .render()
}
