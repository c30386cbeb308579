//! Fixture readers shared by the tests: CEINMS's subject file (the few values the tests need)
//! and storage files.

use std::path::PathBuf;

use impulso_activation::ActivationParameters;
use impulso_core::TimeSeries;
use impulso_hill::{
    CurveSet, Mtu, MtuOptions, MtuOutput, MtuParameters, PointSet, SplineCurves, TendonModel,
    VelocityEstimate, simulate_trial,
};

pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

pub fn ceinms(path: &str) -> PathBuf {
    fixtures().join("ceinms-reference").join(path)
}

pub fn read(path: PathBuf) -> TimeSeries {
    impulso_io::read_series(path).unwrap()
}

fn numbers(text: &str) -> Vec<f64> {
    text.split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

/// What `subject_3dof.xml` says about each MTU and the defaults.
pub struct Subject {
    pub mtus: Vec<(MtuParameters, ActivationParameters)>,
    pub curves: SplineCurves,
    pub curve_points: Vec<(String, Vec<f64>, Vec<f64>)>,
    pub em_delay: f64,
}

pub fn subject() -> Subject {
    let text = std::fs::read_to_string(ceinms("inputs/subject_3dof.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let child = |node: roxmltree::Node<'_, '_>, tag: &str| -> String {
        node.children()
            .find(|n| n.has_tag_name(tag))
            .and_then(|n| n.text())
            .unwrap_or_else(|| panic!("no <{tag}>"))
            .trim()
            .to_string()
    };
    let value = |node, tag| -> f64 { child(node, tag).parse().unwrap() };
    let default = doc
        .descendants()
        .find(|n| n.has_tag_name("mtuDefault"))
        .unwrap();
    let damping = value(default, "damping");
    let gamma = value(default, "percentageChange");
    let em_delay = value(default, "emDelay");
    let curve_points: Vec<(String, Vec<f64>, Vec<f64>)> = default
        .children()
        .filter(|n| n.has_tag_name("curve"))
        .map(|c| {
            (
                child(c, "name"),
                numbers(&child(c, "xPoints")),
                numbers(&child(c, "yPoints")),
            )
        })
        .collect();
    let points = |name: &str| {
        let (_, x, y) = curve_points.iter().find(|(n, _, _)| n == name).unwrap();
        PointSet { x, y }
    };
    let curves = SplineCurves::from_points(
        points("activeForceLength"),
        points("passiveForceLength"),
        points("forceVelocity"),
        points("tendonForceStrain"),
        impulso_hill::CEINMS_END_CONDITION,
    )
    .unwrap();
    let mtus = doc
        .descendants()
        .filter(|n| n.has_tag_name("mtu"))
        .map(|m| {
            let p = MtuParameters::new(
                child(m, "name"),
                value(m, "maxIsometricForce"),
                value(m, "optimalFibreLength"),
                value(m, "tendonSlackLength"),
                value(m, "pennationAngle"),
            )
            .with_max_contraction_velocity(value(m, "maxContractionVelocity"))
            .with_strength(value(m, "strengthCoefficient"))
            .with_damping(damping)
            .with_optimal_length_change(gamma);
            let a =
                ActivationParameters::new(value(m, "c1"), value(m, "c2"), value(m, "shapeFactor"));
            (p, a)
        })
        .collect();
    Subject {
        mtus,
        curves,
        curve_points,
        em_delay,
    }
}

/// Activations of the 34 MTUs computed by `impulso-activation` from CEINMS's inputs (the EMG
/// mapped by `excitationGenerator.xml`), on CEINMS's frame times: full precision, unlike the 6
/// digits of `Activations.sto`.
pub fn activations(subject: &Subject, frames: &[f64]) -> TimeSeries {
    use impulso_activation::{ActivationSet, ElectromechanicalDelay, Startup};
    let emg = read(ceinms("inputs/emg.sto"));
    let text = std::fs::read_to_string(ceinms("inputs/excitationGenerator.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let names: Vec<String> = subject.mtus.iter().map(|(p, _)| p.name.clone()).collect();
    let columns = names
        .iter()
        .map(|name| {
            let e = doc
                .descendants()
                .find(|n| n.has_tag_name("excitation") && n.attribute("id") == Some(name))
                .unwrap();
            let mut col = vec![0.0; emg.len()];
            for input in e.children().filter(|n| n.has_tag_name("input")) {
                let w: f64 = input.attribute("weight").unwrap().parse().unwrap();
                let channel = emg.column(input.text().unwrap().trim()).unwrap();
                col.iter_mut().zip(channel).for_each(|(c, v)| *c += w * v);
            }
            col
        })
        .collect();
    let excitations = TimeSeries::new(emg.time().to_vec(), names.clone(), columns).unwrap();
    let delay =
        ElectromechanicalDelay::from_seconds(subject.em_delay, excitations.sample_rate().unwrap())
            .unwrap();
    let mut set = ActivationSet::new(
        subject.mtus.iter().map(|(p, a)| (p.name.clone(), *a)),
        Startup::Ceinms,
    )
    .unwrap();
    let all = set.activate(&excitations, delay).unwrap();
    // Keep the samples at the frame times.
    let rows: Vec<usize> = frames
        .iter()
        .map(|t| {
            let k = all.time().partition_point(|&x| x < t - 1e-9);
            assert!((all.time()[k] - t).abs() < 1e-9);
            k
        })
        .collect();
    let cols = names
        .iter()
        .map(|n| rows.iter().map(|&k| all.column(n).unwrap()[k]).collect())
        .collect();
    TimeSeries::new(frames.to_vec(), names, cols).unwrap()
}

/// Every MTU of the CEINMS subject with `curves`, CEINMS's options for `tendon`, over the
/// lengths of CEINMS's `lmt.sto` driven by `activation` (a column per MTU).
pub fn simulate_subject(
    curves: &CurveSet,
    tendon: TendonModel,
    activation: &TimeSeries,
    velocity: VelocityEstimate,
) -> Vec<(String, Vec<MtuOutput>)> {
    let s = subject();
    let lmt = read(ceinms("inputs/lmt.sto"));
    s.mtus
        .iter()
        .map(|(p, _)| {
            let mtu = Mtu::new(p.clone(), curves.clone(), MtuOptions::ceinms(tendon)).unwrap();
            let out = simulate_trial(
                &mtu,
                lmt.time(),
                lmt.column(&p.name).unwrap(),
                activation.column(&p.name).unwrap(),
                velocity,
            )
            .unwrap();
            (p.name.clone(), out)
        })
        .collect()
}
