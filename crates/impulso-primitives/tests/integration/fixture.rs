//! The real fixture: the nine EMG channels of the CEINMS-RT subject (walking at 3.6 and
//! 4.5 km/h, running at 8.1 km/h; 181 stances) factorised by scikit-learn (NMF, k = 5,
//! nndsvda, cd; `scripts/primitives_reference.py`, outputs in `fixtures/primitives/`).
//!
//! * Cutting and averaging: the envelopes are rebuilt here from the fixture files with
//!   `impulso_io` and `impulso_core::normalize`, `H` is recomputed for scikit-learn's `W` by
//!   non-negative least squares, and this crate's cut + average must give scikit-learn's mean
//!   and SD curves.
//! * Fits: every factor's Gaussian fit is reported next to the paper's R² 0.74–0.94 and NRMSD
//!   0.0003–0.25, and the quality reached is pinned as a floor.
//! * Labels and mapping: which factor stands for each of the paper's XPs, and how the 34 MTUs
//!   get their excitation from nine channels.

#![allow(clippy::needless_range_loop)] // point-by-point comparisons read best indexed

use std::collections::BTreeMap;

use impulso_core::StanceDetector;
use impulso_core::ids::gait2392;
use impulso_core::normalize::normalize_stances;
use impulso_io::csv::read_table;
use impulso_io::{TrialFiles, load_trial};
use impulso_primitives::{
    Anatomy, Averaging, FactorFit, Factorisation, FitSettings, MODULE_CUTOFF, MtuMapping, Origin,
    Primitive, PrimitiveSet, Segment, Weights, XpDrive, fit_factor, label_factors,
};

use super::{fixtures, percent};

const TASKS: [&str; 3] = ["walk36", "walk45", "run81"];

fn reference_weights() -> Weights {
    let table = read_table(fixtures().join("primitives/nmf_k5_weights.csv")).unwrap();
    let factors: Vec<String> = (1..=5).map(|j| format!("factor{j}")).collect();
    let columns: Vec<Vec<f64>> = factors.iter().map(|f| table.column(f).unwrap()).collect();
    let groups: Vec<String> = table
        .text_column("group")
        .unwrap()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let values = (0..groups.len())
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect();
    Weights::new(groups, factors, values).unwrap()
}

fn reference_curves() -> impulso_io::csv::Table {
    read_table(fixtures().join("primitives/nmf_k5_factors.csv")).unwrap()
}

/// Non-negative least squares for one column: min ‖W h − v‖², h ≥ 0 (5 unknowns), by cyclic
/// projected coordinate descent on the normal equations.
fn nnls(gram: &[[f64; 5]; 5], wtv: &[f64; 5]) -> [f64; 5] {
    let mut h = [0.0; 5];
    for _ in 0..2000 {
        let mut change = 0.0f64;
        for k in 0..5 {
            let grad: f64 = (0..5).map(|l| gram[k][l] * h[l]).sum::<f64>() - wtv[k];
            let new = (h[k] - grad / gram[k][k]).max(0.0);
            change = change.max((new - h[k]).abs());
            h[k] = new;
        }
        if change < 1e-15 {
            break;
        }
    }
    h
}

#[test]
fn cutting_and_averaging_reproduce_scikit_learn() {
    // V exactly as scripts/primitives_reference.py builds it.
    let fixture = fixtures().join("ceinmsrt-lowerlimb");
    let mut blocks: Vec<(String, impulso_core::Stance, Vec<Vec<f64>>)> = Vec::new();
    let mut channels = Vec::new();
    for task in TASKS {
        let trial = load_trial(
            task,
            &TrialFiles::ceinms_rt(fixture.join(task)),
            &StanceDetector::default(),
        )
        .unwrap();
        let emg = trial.emg.unwrap();
        channels = emg.names().to_vec();
        for (cycle, stance) in normalize_stances(&emg, &trial.stances, 101)
            .unwrap()
            .iter()
            .zip(&trial.stances)
        {
            blocks.push((task.to_string(), *stance, cycle.columns().to_vec()));
        }
    }
    assert_eq!(blocks.len(), 181);
    let m = channels.len();
    let mut peaks = vec![0.0f64; m];
    for (_, _, cols) in &blocks {
        for (p, c) in peaks.iter_mut().zip(cols) {
            *p = c.iter().fold(*p, |a, &v| a.max(v));
        }
    }
    let weights = reference_weights();
    assert_eq!(weights.groups(), channels.as_slice());
    let w = weights.values();
    let mut gram = [[0.0; 5]; 5];
    for k in 0..5 {
        for l in 0..5 {
            gram[k][l] = (0..m).map(|i| w[i][k] * w[i][l]).sum();
        }
    }
    let mut h: Vec<Vec<f64>> = (0..5)
        .map(|_| Vec::with_capacity(blocks.len() * 101))
        .collect();
    let mut segments = Vec::new();
    for (task, stance, cols) in &blocks {
        segments.push(Segment {
            source: format!("{task}/emgFilt.sto"),
            trial: "emgFilt".into(),
            start_s: stance.start,
            end_s: stance.end,
            first_sample: h[0].len(),
            n_samples: 101,
            normalised: true,
        });
        for p in 0..101 {
            let v: Vec<f64> = (0..m).map(|i| (cols[i][p] / peaks[i]).max(0.0)).collect();
            let mut wtv = [0.0; 5];
            for (k, x) in wtv.iter_mut().enumerate() {
                *x = (0..m).map(|i| w[i][k] * v[i]).sum();
            }
            for (row, value) in h.iter_mut().zip(nnls(&gram, &wtv)) {
                row.push(value);
            }
        }
    }
    let names: Vec<String> = weights.factors().to_vec();
    let factorisation = Factorisation::new(names, h, segments).unwrap();
    let curves = factorisation.stance_curves(&BTreeMap::new(), 101).unwrap();
    let averaged = curves.average(Averaging::Stances).unwrap();
    let reference = reference_curves();
    let mut worst: f64 = 0.0;
    for (j, factor) in averaged.factors.iter().enumerate() {
        let name = format!("factor{}", j + 1);
        let mean = reference.column(&format!("{name}_mean")).unwrap();
        let sd = reference.column(&format!("{name}_sd")).unwrap();
        let peak = mean.iter().copied().fold(0.0, f64::max);
        for p in 0..101 {
            worst = worst.max((factor.mean[p] - mean[p]).abs() / peak);
            worst = worst.max((factor.sd[p] - sd[p]).abs() / peak);
        }
        assert_eq!(factor.n_stances, 181);
        for (task, by) in TASKS.iter().zip(&factor.by_source) {
            let task_mean = reference.column(&format!("{name}_{task}")).unwrap();
            assert_eq!(by.source, format!("{task}/emgFilt.sto"));
            for p in 0..101 {
                worst = worst.max((by.mean[p] - task_mean[p]).abs() / peak);
            }
        }
    }
    println!("cut + average vs scikit-learn: largest difference {worst:.2e} of the factor's peak");
    // scikit-learn's H is its own iterate at tol 1e-6, ours the exact NNLS for its W.
    assert!(worst < 2e-3, "{worst}");
}

/// The paper's range (Results, first test): R² 0.74–0.94, NRMSD 0.0003–0.25.
const PAPER_R2: (f64, f64) = (0.74, 0.94);
const PAPER_NRMSD: (f64, f64) = (0.0003, 0.25);

fn fits() -> Vec<FactorFit> {
    let reference = reference_curves();
    let t = percent();
    (1..=5)
        .map(|j| {
            let curve = reference.column(&format!("factor{j}_mean")).unwrap();
            fit_factor(&format!("factor{j}"), &t, &curve, &FitSettings::default()).unwrap()
        })
        .collect()
}

#[test]
fn gaussian_fits_of_the_real_factors_against_the_paper() {
    let fits = fits();
    println!(
        "factor   h       b (%)   c (%)   s        R²     NRMSD   one impulse   (paper: R² {:.2}–{:.2}, NRMSD {}–{})",
        PAPER_R2.0, PAPER_R2.1, PAPER_NRMSD.0, PAPER_NRMSD.1
    );
    for fit in &fits {
        let g = fit.single.gaussian;
        let q = fit.single.quality;
        println!(
            "{}  {:.4}  {:6.2}  {:6.2}  {:7.4}  {:.3}  {:.4}  {}",
            fit.name,
            g.h,
            g.b,
            g.c,
            g.s,
            q.r2,
            q.nrmsd,
            match (&fit.pattern, &fit.two) {
                (Some(p), Some(two)) => format!(
                    "no: {p}; two Gaussians R² {:.3}, NRMSD {:.4}",
                    two.quality.r2, two.quality.nrmsd
                ),
                _ => "yes".into(),
            }
        );
    }
    // scipy's global optimiser on the same objective and bounds (dual_annealing + Nelder–Mead,
    // scripts/primitives_peer.py) is the independent reference: the same optimum, or better.
    let scipy = read_table(fixtures().join("primitives/scipy_gaussian_fits.csv")).unwrap();
    let scipy_rmse = scipy.column("rmse").unwrap();
    let scipy_b = scipy.column("b").unwrap();
    for (fit, (rmse, b)) in fits.iter().zip(scipy_rmse.iter().zip(&scipy_b)) {
        let ours = fit.single.quality.rmse;
        println!("{}: RMSE {ours:.9} (scipy {rmse:.9})", fit.name);
        assert!(
            ours <= rmse * (1.0 + 1e-6),
            "{}: {ours} vs scipy {rmse}",
            fit.name
        );
        assert!((fit.single.gaussian.b - b).abs() < 1e-3, "{}", fit.name);
    }
    let scipy_two = read_table(fixtures().join("primitives/scipy_two_gaussian_fits.csv")).unwrap();
    for (name, rmse) in scipy_two
        .text_column("factor")
        .unwrap()
        .iter()
        .zip(scipy_two.column("rmse").unwrap())
    {
        let fit = fits.iter().find(|f| f.name == *name).unwrap();
        let ours = fit.two.unwrap().quality.rmse;
        println!("{name}, two Gaussians: RMSE {ours:.9} (scipy {rmse:.9})");
        assert!(
            ours <= rmse * (1.0 + 1e-6),
            "{name}: {ours} vs scipy {rmse}"
        );
    }
    // Regression floors: the quality reached on this fixture (R² 0.998, 0.887, 0.988 for the
    // three one-impulse factors; the hamstring and tibialis factors are two bursts each).
    let single: Vec<&FactorFit> = fits.iter().filter(|f| f.single_impulse).collect();
    let names: Vec<&str> = single.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, vec!["factor1", "factor2", "factor5"]);
    let floors = [(0.995, 0.02), (0.88, 0.12), (0.985, 0.045)];
    for (fit, (r2, nrmsd)) in single.iter().zip(floors) {
        assert!(
            fit.single.quality.r2 >= r2 && fit.single.quality.nrmsd <= nrmsd,
            "{fit:?}"
        );
        // Within or above the paper's range.
        assert!(fit.single.quality.r2 >= PAPER_R2.0 && fit.single.quality.nrmsd <= PAPER_NRMSD.1);
    }
    let hamstrings = &fits[2];
    let tibialis = &fits[3];
    assert!(hamstrings.single.quality.r2 < 0.7 && tibialis.single.quality.r2 < 0.7);
    let two_h = hamstrings.two.unwrap().quality;
    let two_t = tibialis.two.unwrap().quality;
    assert!(two_h.r2 >= 0.99 && two_h.nrmsd <= 0.02, "{two_h:?}");
    assert!(two_t.r2 >= 0.74 && two_t.nrmsd <= 0.1, "{two_t:?}");
    assert!(
        tibialis
            .pattern
            .as_deref()
            .unwrap()
            .starts_with("bursts at both ends of stance")
    );
}

#[test]
fn labels_and_the_34_mtu_mapping_from_nine_channels() {
    let mtus = gait2392::mtus();
    let anatomy = Anatomy::sartori2013();
    let weights = reference_weights();
    let labelling = label_factors(&weights, &anatomy, &mtus);
    let stands_for: Vec<(&str, Option<usize>)> = labelling
        .xps
        .iter()
        .map(|m| (m.xp.as_str(), m.factor))
        .collect();
    // XP1 hamstrings → factor3; XP2 rectus femoris → factor1 (it loads with the vasti, no
    // factor of its own); XP3 vasti → factor1; XP4 calf → factor5 (lateral gastrocnemius and
    // soleus; the medial gastrocnemius has factor2 to itself); XP5 tibialis anterior → factor4.
    assert_eq!(
        stands_for,
        vec![
            ("XP1", Some(2)),
            ("XP2", Some(0)),
            ("XP3", Some(0)),
            ("XP4", Some(4)),
            ("XP5", Some(3))
        ]
    );
    assert!(labelling.factors[1].xps.is_empty());
    assert_eq!(labelling.factors[1].dominant[0].0, "med_gas_r");
    let derivation =
        MtuMapping::from_weights(&weights, &labelling, &anatomy, &mtus, MODULE_CUTOFF).unwrap();
    assert!(derivation.ignored_channels.is_empty());
    let mapping = &derivation.mapping;
    let of = |mtu: &str| {
        let module = mapping.module_of(mtu).unwrap();
        let origin = module
            .mtus
            .iter()
            .find(|m| m.mtu == mtu)
            .unwrap()
            .origin
            .clone();
        (module.primitives.clone(), origin)
    };
    let strings = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let emg = |v: &[&str]| Origin::Emg {
        channels: strings(v),
    };
    assert_eq!(
        of("med_gas_r"),
        (strings(&["factor2"]), emg(&["med_gas_r"]))
    );
    assert_eq!(of("soleus_r"), (strings(&["factor5"]), emg(&["soleus_r"])));
    assert_eq!(
        of("tib_ant_r"),
        (strings(&["factor4", "factor5"]), emg(&["tib_ant_r"]))
    );
    assert_eq!(
        of("semiten_r"),
        (strings(&["factor3"]), emg(&["semimem_r"]))
    );
    assert_eq!(
        of("bifemsh_r"),
        (strings(&["factor3", "factor5"]), emg(&["bifemlh_r"]))
    );
    assert_eq!(
        of("rect_fem_r"),
        (strings(&["factor1"]), emg(&["rect_fem_r"]))
    );
    assert_eq!(of("vas_int_r").0, strings(&["factor1"]));
    assert!(matches!(of("iliacus_r").1, Origin::Anatomy { .. }));
    assert_eq!(of("glut_max2_r"), (strings(&["factor1"]), Origin::Table1));
    assert_eq!(of("per_long_r"), (strings(&["factor5"]), Origin::Table1));
    assert_eq!(
        of("add_long_r"),
        (strings(&["factor3", "factor4"]), Origin::Table1)
    );
    assert_eq!(
        of("tfl_r"),
        (strings(&["factor1", "factor5"]), Origin::Table1)
    );
    println!("{}", serde_json::to_string_pretty(mapping).unwrap());
    // The fitted primitives drive all 34 MTUs through it.
    let t = percent();
    let reference = reference_curves();
    let primitives = fits()
        .iter()
        .map(|fit| {
            let j: usize = fit.name["factor".len()..].parse().unwrap();
            let mean = reference.column(&format!("factor{j}_mean")).unwrap();
            let mut p = Primitive::from_fit(fit, None, &t, false);
            p.labels = labelling.factors[j - 1].xps.clone();
            assert!(mean.len() == 101);
            p
        })
        .collect();
    let set = PrimitiveSet::new(primitives).unwrap();
    let mut drive = XpDrive::new(set, mapping, &mtus).unwrap();
    let mut e = vec![0.0; 34];
    drive.excitations_at(0.1, 0.62, &mut e).unwrap();
    assert!(e.iter().all(|v| (0.0..=1.0).contains(v)));
    // Table 1 itself also resolves against this set through the XP labels.
    assert!(
        XpDrive::new(
            drive.primitives().clone(),
            &MtuMapping::sartori2013(),
            &mtus
        )
        .is_ok()
    );
}
