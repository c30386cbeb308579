//! CEINMS 0.9's own open-loop run on walk36 (an independent reference): the activations it
//! wrote, from the excitations it read.

use std::collections::HashMap;
use std::path::PathBuf;

use impulso_activation::{ActivationParameters, ActivationSet, ElectromechanicalDelay, Startup};
use impulso_core::TimeSeries;

fn ceinms_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/ceinms-reference")
}

/// The MTUs of `subject_3dof.xml` with their activation parameters, and the global emDelay.
fn subject() -> (Vec<(String, ActivationParameters)>, f64) {
    let text = std::fs::read_to_string(ceinms_dir().join("inputs/subject_3dof.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let value = |node: roxmltree::Node<'_, '_>, tag: &str| -> f64 {
        node.children()
            .find(|n| n.has_tag_name(tag))
            .and_then(|n| n.text())
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    let default = doc
        .descendants()
        .find(|n| n.has_tag_name("mtuDefault"))
        .unwrap();
    let delay = value(default, "emDelay");
    let mtus = doc
        .descendants()
        .filter(|n| n.has_tag_name("mtu"))
        .map(|m| {
            let name = m.children().find(|n| n.has_tag_name("name")).unwrap();
            let p =
                ActivationParameters::new(value(m, "c1"), value(m, "c2"), value(m, "shapeFactor"));
            (name.text().unwrap().trim().to_string(), p)
        })
        .collect();
    (mtus, delay)
}

/// `emg.sto` mapped onto the MTUs as `excitationGenerator.xml` says (weighted sums; MTUs with
/// no input get zero excitation).
fn excitations(mtus: &[(String, ActivationParameters)]) -> TimeSeries {
    let emg = impulso_io::read_series(ceinms_dir().join("inputs/emg.sto")).unwrap();
    let text =
        std::fs::read_to_string(ceinms_dir().join("inputs/excitationGenerator.xml")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut mapping: HashMap<String, Vec<(f64, String)>> = HashMap::new();
    for e in doc.descendants().filter(|n| n.has_tag_name("excitation")) {
        let inputs = e
            .children()
            .filter(|n| n.has_tag_name("input"))
            .map(|i| {
                let w: f64 = i.attribute("weight").unwrap().parse().unwrap();
                (w, i.text().unwrap().trim().to_string())
            })
            .collect();
        mapping.insert(e.attribute("id").unwrap().to_string(), inputs);
    }
    let columns = mtus
        .iter()
        .map(|(name, _)| {
            let mut col = vec![0.0; emg.len()];
            for (w, channel) in &mapping[name] {
                for (c, v) in col.iter_mut().zip(emg.column(channel).unwrap()) {
                    *c += w * v;
                }
            }
            col
        })
        .collect();
    let names = mtus.iter().map(|(n, _)| n.clone()).collect();
    TimeSeries::new(emg.time().to_vec(), names, columns).unwrap()
}

/// CEINMS 0.9 open loop on walk36: our filter on the mapped excitations, delayed by emDelay,
/// reproduces `Activations.sto` to the 6 significant digits CEINMS printed.
#[test]
fn reproduces_ceinms_activations() {
    let (mtus, em_delay) = subject();
    assert_eq!(mtus.len(), 34);
    let e = excitations(&mtus);
    let rate = e.sample_rate().unwrap();
    let delay = ElectromechanicalDelay::from_seconds(em_delay, rate).unwrap();
    let mut model = ActivationSet::new(mtus.clone(), Startup::Ceinms).unwrap();
    let ours = model.activate(&e, delay).unwrap();
    let reference =
        impulso_io::read_series(ceinms_dir().join("outputs-stiff/Activations.sto")).unwrap();
    assert_eq!(reference.len(), 1000);
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (row, t) in reference.time().iter().enumerate() {
        // Frame t of CEINMS uses EMG(t − emDelay): our output sample at t.
        let k = ours.time().partition_point(|&x| x < t - 1e-9);
        assert!((ours.time()[k] - t).abs() < 1e-9, "no output at t = {t}");
        for (name, _) in &mtus {
            let r = reference.column(name).unwrap()[row];
            let o = ours.column(name).unwrap()[k];
            let rel = (o - r).abs() / r.abs().max(1e-300);
            assert!(
                (o - r).abs() <= 1e-5 * r.abs() + 1e-12,
                "{name} at t = {t}: ours {o}, CEINMS {r} (rel {rel:e})"
            );
            if r != 0.0 {
                worst = worst.max(rel);
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 34_000);
    println!("activation vs CEINMS: worst relative difference {worst:.2e} over {compared} values");
    // Without CEINMS's start-up rule the first frames differ by far more than the print
    // precision: the test can tell the conventions apart.
    let mut rest = ActivationSet::new(mtus, Startup::Rest).unwrap();
    let plain = rest.activate(&e, delay).unwrap();
    let r = reference.column("soleus_r").unwrap()[5];
    let o = plain.column("soleus_r").unwrap()[5];
    assert!(
        (o - r).abs() > 1e-3 * r,
        "Rest start-up should differ from CEINMS"
    );
}
