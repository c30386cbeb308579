//! The model frame of `benches/benches/model.rs` (gait2392's 34 MTUs × 6 DOFs, walk36, CEINMS
//! default curves) as a small program for instruction counts, which a shared machine does not
//! disturb:
//!
//! ```text
//! cargo build --release -p impulso-benches --example frame_instructions
//! target/release/examples/frame_instructions prepare          # fits the subject once
//! valgrind --tool=callgrind --toggle-collect='*frames_of*' \
//!     target/release/examples/frame_instructions elastic 1000
//! ```
//!
//! `prepare` writes the subject (the kinematics fit is slow under valgrind) and the 1000
//! frames' inputs to `target/frame_instructions/`; the other modes (`elastic`, `rigid`,
//! `elastic-given`, `rigid-given`: geometry given; each with `-points` for CEINMS's default
//! spline curves instead of the subject's Thelen2003 ones) read them and step the model over
//! the frames, all inside `frames_of`, so `--toggle-collect` counts the frames and nothing
//! else.
//! Instructions per frame = `Ir` / frames. With `REPEAT=R` in the environment (and no
//! valgrind) it also times R more runs by the thread's CPU time.

use std::hint::black_box;
use std::path::PathBuf;

use impulso_benches::subjects::{ceinms_rt_mapping, gait2392, gait2392_34, walk36};
use impulso_model::{
    Curves, EmgDrive, Model, ModelOptions, PreparedTrial, Subject, SubjectCurves, TendonModel,
    TrialGeometry,
};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/frame_instructions")
}

/// The inputs of one frame: angles, MTU lengths, moment arms, excitations.
type Inputs = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn prepare(frames: usize) -> std::io::Result<()> {
    let subject = gait2392_34(&gait2392(), TendonModel::ElasticEquilibrium);
    let trial = walk36();
    let mapping = ceinms_rt_mapping(&subject, trial.emg.as_ref().expect("EMG").names());
    let geometry = TrialGeometry::from_angles(&subject, &trial.angles).expect("geometry");
    let emg = trial.emg.clone().expect("walk36 has EMG");
    let mut drive = EmgDrive::new(&subject, emg, &mapping).expect("drive");
    let prepared = PreparedTrial::new(&subject, geometry, &mut drive).expect("trial");
    let model = Model::new(&subject, prepared.rate(), ModelOptions::default()).expect("model");
    let n = subject.mtus.len();
    let g = prepared.geometry();
    let mut lines = Vec::with_capacity(frames + 1);
    lines.push(format!("{}", prepared.rate()));
    for k in 0..frames {
        let angles: Vec<f64> = model
            .angle_dofs()
            .iter()
            .map(|d| trial.angles.column(d).expect("angle")[k])
            .collect();
        let lengths: Vec<f64> = (0..n).map(|m| g.mtu_length(m)[k]).collect();
        let arms: Vec<f64> = (0..g.pairs().len()).map(|p| g.moment_arm(p)[k]).collect();
        let excitations: Vec<f64> = (0..n).map(|m| prepared.excitation(m)[k]).collect();
        let row = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        lines.push(
            [&angles, &lengths, &arms, &excitations]
                .map(|v| row(v))
                .join(";"),
        );
    }
    std::fs::create_dir_all(dir())?;
    std::fs::write(dir().join("subject.json"), subject.to_json().expect("json"))?;
    std::fs::write(dir().join("frames.txt"), lines.join("\n"))
}

fn load() -> (Subject, f64, Vec<Inputs>) {
    let read = |f: &str| std::fs::read_to_string(dir().join(f)).expect("run `prepare` first");
    let subject = Subject::from_json(&read("subject.json")).expect("subject");
    let text = read("frames.txt");
    let mut lines = text.lines();
    let rate: f64 = lines.next().expect("rate").parse().expect("rate");
    let parse = |s: &str| -> Vec<f64> {
        s.split_whitespace()
            .map(|x| x.parse().expect("number"))
            .collect()
    };
    let frames = lines
        .map(|l| {
            let p: Vec<&str> = l.split(';').collect();
            (parse(p[0]), parse(p[1]), parse(p[2]), parse(p[3]))
        })
        .collect();
    (subject, rate, frames)
}

/// Every frame, kinematics included (`given`: the geometry given instead).
#[inline(never)]
fn frames_of(model: &mut Model, frames: &[Inputs], given: bool) -> f64 {
    let mut total = 0.0;
    for (q, l, r, e) in frames {
        let out = if given {
            model.step_prescribed(black_box(l), black_box(r), black_box(e))
        } else {
            model.step(black_box(q), black_box(e))
        };
        total += out.expect("frame").moments()[4];
    }
    total
}

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = args.first().map(String::as_str).unwrap_or("elastic");
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
    if mode == "prepare" {
        return prepare(n.max(1000));
    }
    let (mut subject, rate, frames) = load();
    let (tendon, given) = match mode.trim_end_matches("-points") {
        "elastic" => (TendonModel::ElasticEquilibrium, false),
        "rigid" => (TendonModel::Rigid, false),
        "elastic-given" => (TendonModel::ElasticEquilibrium, true),
        "rigid-given" => (TendonModel::Rigid, true),
        other => panic!("unknown mode '{other}'"),
    };
    subject.tendon = tendon;
    if mode.ends_with("-points") {
        subject.curves = SubjectCurves::Points(Curves::default());
    }
    let mut model = Model::new(&subject, rate, ModelOptions::default()).expect("model");
    let frames = &frames[..n.min(frames.len())];
    let total = frames_of(&mut model, frames, given);
    println!("{mode}: {} frames, Σ moment = {total:.9e}", frames.len());
    // `REPEAT=R`: the frames R times more, timed together by the thread's CPU time (which
    // Linux updates at scheduler ticks: only long totals are exact).
    let repeat: usize = std::env::var("REPEAT")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(0);
    if repeat > 0 {
        let start = impulso_benches::thread_cpu_ns();
        for _ in 0..repeat {
            model.reset();
            black_box(frames_of(&mut model, frames, given));
        }
        let ns = (impulso_benches::thread_cpu_ns() - start) as f64;
        let per_frame = ns / (repeat * frames.len()) as f64;
        println!("{repeat} runs: {per_frame:.0} ns per frame (thread CPU time)");
    }
    Ok(())
}
