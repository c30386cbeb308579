//! Impulso's figures next to the peers': the scipy, scikit-learn and OpenSim figures
//! `scripts/peers/run_all.sh` measures on the same data in the same session (JSON lines,
//! one figure each), and the fixed figures of CEINMS 0.9 and of the paper (`PEERS.md`: they
//! cannot be run here). Written to `target/bench/peers.md`.

use std::fmt::Write;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Deserialize;

use super::records::{Record, Summary, format_time};
use super::report::machine_line;

/// One peer figure, as `scripts/peers/record.py` writes it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PeerFigure {
    /// What was timed, e.g. `scipy/envelope 16 ch x 60 s`.
    pub key: String,
    /// Seconds (best of the repeats, or per frame where the key says so).
    pub seconds: f64,
    /// The peer and its version, e.g. `scipy 1.17.0`.
    #[serde(default)]
    pub peer: String,
    /// Anything else worth printing (iterations reached, VAF…).
    #[serde(default)]
    pub note: String,
}

/// The machine note `scripts/peers/run_all.sh` writes beside its figures
/// (`peers-machine.txt`: processor, load before and after, versions), if there is one.
pub fn machine_note(peers_file: &Path) -> Option<String> {
    let path = peers_file.with_file_name("peers-machine.txt");
    std::fs::read_to_string(path).ok().map(|text| {
        text.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ")
    })
}

/// Reads the JSON lines of a peer run (later lines replace earlier ones with the same key).
pub fn read(path: &Path) -> Result<Vec<PeerFigure>> {
    let text = std::fs::read_to_string(path).with_context(|| {
        format!(
            "reading {} (write it with scripts/peers/run_all.sh)",
            path.display()
        )
    })?;
    let mut figures: Vec<PeerFigure> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let figure: PeerFigure = serde_json::from_str(line)
            .with_context(|| format!("{}:{}: not a peer figure", path.display(), i + 1))?;
        figures.retain(|f| f.key != figure.key);
        figures.push(figure);
    }
    Ok(figures)
}

/// Which Impulso benchmark a row uses.
#[derive(Debug, Clone, Copy)]
enum Ours {
    /// This id.
    Id(&'static str),
    /// The benchmark with this id prefix and the largest numeric parameter.
    Largest(&'static str),
    /// The sum of these benchmarks (steps of one job timed apart, e.g. prepare + simulate).
    Sum(&'static [&'static str]),
}

/// How a figure is scaled before comparing.
#[derive(Debug, Clone, Copy)]
enum Per {
    /// Per iteration of the benchmark.
    Iteration,
    /// Per declared element (frame, MTU-frame, …).
    Element,
}

/// Where the peer figure comes from.
#[derive(Debug, Clone, Copy)]
enum Peer {
    /// Measured by `run_all.sh`: the figure with this key, in seconds.
    Measured(&'static str),
    /// A fixed figure (seconds) and its source.
    Fixed(f64, &'static str),
}

/// One row of the comparison.
struct Row {
    figure: &'static str,
    ours: Ours,
    per: Per,
    peer: Peer,
    peer_name: &'static str,
}

/// The B-spline kinematics benchmarks (parameter: number of coefficients).
const SPLINE_FRAME: &str = "gait2392 34 MTUs + 96 moment arms, one frame/B-splines (coefficients)/";

/// The comparisons, in the order of docs/performance.md.
const ROWS: &[Row] = &[
    Row {
        figure: "EMG envelope, 16 ch x 60 s at 2 kHz (band-pass, rectify, low-pass; zero phase), 1 thread",
        ours: Ours::Id("envelope 60 s at 2 kHz/1 thread/16"),
        per: Per::Iteration,
        peer: Peer::Measured("scipy/envelope 16 ch x 60 s"),
        peer_name: "scipy sosfiltfilt",
    },
    Row {
        figure: "EMG envelope, 16 ch x 60 s at 2 kHz, rayon (2 threads)",
        ours: Ours::Id("envelope 60 s at 2 kHz/rayon/16"),
        per: Per::Iteration,
        peer: Peer::Measured("scipy/envelope 16 ch x 60 s"),
        peer_name: "scipy sosfiltfilt",
    },
    Row {
        figure: "NMF 16 x 4000, k = 5, HALS, NNDSVDa, tol 1e-4 (same iterations, same VAF)",
        ours: Ours::Id("nmf 16x4000 k5/scikit-learn rule tol 1e-4/16x4000"),
        per: Per::Iteration,
        peer: Peer::Measured("scikit-learn/nmf 16x4000 tol 1e-4"),
        peer_name: "scikit-learn NMF(cd)",
    },
    Row {
        figure: "NMF 16 x 4000, k = 5, tol 1e-6",
        ours: Ours::Id("nmf 16x4000 k5/scikit-learn rule tol 1e-6/16x4000"),
        per: Per::Iteration,
        peer: Peer::Measured("scikit-learn/nmf 16x4000 tol 1e-6"),
        peer_name: "scikit-learn NMF(cd)",
    },
    Row {
        figure: "NMF 16 x 1 000 000, k = 5, tol 1e-4 (same iterations, same VAF), rayon",
        ours: Ours::Id("nmf 16x1e6 k5/scikit-learn rule tol 1e-4/16x1000000"),
        per: Per::Iteration,
        peer: Peer::Measured("scikit-learn/nmf 16x1000000 tol 1e-4"),
        peer_name: "scikit-learn NMF(cd)",
    },
    Row {
        figure: "NMF 16 x 256 000, k = 5, 50 iterations, rayon",
        ours: Ours::Id("scaling/nmf 16 x n, k 5, 50 iterations/rayon/256000"),
        per: Per::Iteration,
        peer: Peer::Measured("scikit-learn/nmf 16x256000 50 iterations"),
        peer_name: "scikit-learn NMF(cd)",
    },
    Row {
        figure: "Gaussian fit of one factor (101 points), global: 1 annealing chain + Nelder-Mead",
        ours: Ours::Id("Gaussian fit of one factor (101 points)/1 chain(s)/factor1"),
        per: Per::Iteration,
        peer: Peer::Measured("scipy/gaussian fit factor1 dual_annealing+nelder-mead"),
        peer_name: "scipy dual_annealing + Nelder-Mead",
    },
    Row {
        figure: "Gaussian fit of one factor (101 points), default: 4 annealing chains + Nelder-Mead",
        ours: Ours::Id("Gaussian fit of one factor (101 points)/4 chain(s)/factor1"),
        per: Per::Iteration,
        peer: Peer::Measured("scipy/gaussian fit factor1 dual_annealing+nelder-mead"),
        peer_name: "scipy dual_annealing + Nelder-Mead",
    },
    Row {
        figure: "Gaussian fit of one factor (101 points), 1 chain, against a local fit from the peak",
        ours: Ours::Id("Gaussian fit of one factor (101 points)/1 chain(s)/factor1"),
        per: Per::Iteration,
        peer: Peer::Measured("scipy/gaussian fit factor1 curve_fit"),
        peer_name: "scipy curve_fit (local)",
    },
    Row {
        figure: "34 MTU lengths, one pose (exact paths from the .osim)",
        ours: Ours::Id("gait2392 34 MTUs, one frame/lengths/34"),
        per: Per::Iteration,
        peer: Peer::Measured("opensim/34 lengths per frame"),
        peer_name: "OpenSim 4.6 realizePosition + getLength",
    },
    Row {
        figure: "34 lengths + 96 moment arms, one pose (exact paths)",
        ours: Ours::Id("gait2392 34 MTUs, one frame/lengths + 96 moment arms (6 DOFs)/34"),
        per: Per::Iteration,
        peer: Peer::Measured("opensim/34 lengths + moment arms by central differences per frame"),
        peer_name: "OpenSim 4.6, central differences",
    },
    Row {
        figure: "34 lengths + 96 moment arms, one pose (exact paths)",
        ours: Ours::Id("gait2392 34 MTUs, one frame/lengths + 96 moment arms (6 DOFs)/34"),
        per: Per::Iteration,
        peer: Peer::Measured("opensim/34 lengths + 96 computeMomentArm per frame"),
        peer_name: "OpenSim 4.6 computeMomentArm",
    },
    Row {
        figure: "34 lengths + 96 moment arms, one pose (B-splines)",
        ours: Ours::Largest(SPLINE_FRAME),
        per: Per::Iteration,
        peer: Peer::Measured("opensim/34 lengths + moment arms by central differences per frame"),
        peer_name: "OpenSim 4.6, central differences",
    },
    Row {
        figure: "muscle equilibrium, 92 muscles, one walk36 pose (Thelen2003, static)",
        ours: Ours::Id("wall/Thelen2003 static equilibrium/walk36 poses, all muscles/92"),
        per: Per::Iteration,
        peer: Peer::Measured("opensim/equilibrateMuscles 92"),
        peer_name: "OpenSim 4.6 equilibrateMuscles",
    },
    Row {
        figure: "whole trial: walk36 61 s, 34 MTUs, elastic tendon, angles and EMG to moments (prepare + simulate, rayon)",
        ours: Ours::Sum(&[
            "trial: walk36, 61 s/prepare (kinematics + EMG), wall/6097",
            "trial: walk36, 61 s/simulate elastic, rayon/6097",
        ]),
        per: Per::Element,
        peer: Peer::Measured("opensim/muscle analysis per frame"),
        peer_name: "OpenSim 4.6 AnalyzeTool + MuscleAnalysis, per frame",
    },
    Row {
        figure: "one model frame, 34 MTUs x 6 DOFs, rigid tendon (kinematics included, 1 thread)",
        ours: Ours::Id("frame: step, 34 MTUs x 6 DOFs, kinematics included/rigid cpu/1000"),
        per: Per::Element,
        peer: Peer::Fixed(6.4e-6, "CEINMS 0.9 model work, stiff, 6 DOFs (PEERS.md)"),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "one model frame, 34 MTUs x 6 DOFs, elastic tendon (kinematics included, 1 thread)",
        ours: Ours::Id("frame: step, 34 MTUs x 6 DOFs, kinematics included/elastic cpu/1000"),
        per: Per::Element,
        peer: Peer::Fixed(
            171e-6,
            "CEINMS 0.9 model work, equilibrium elastic, 6 DOFs (PEERS.md)",
        ),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "one model frame, 34 MTUs x 6 DOFs, elastic tendon (kinematics included, 1 thread)",
        ours: Ours::Id("frame: step, 34 MTUs x 6 DOFs, kinematics included/elastic cpu/1000"),
        per: Per::Element,
        peer: Peer::Fixed(20.32e-3, "the paper: 20.32 ms per frame (Intel i7, 2013)"),
        peer_name: "Sartori et al. 2013",
    },
    Row {
        figure: "CEINMS's own run reproduced (offline, stiff, 6 DOFs), per frame",
        ours: Ours::Id("ceinms/open loop, model work (34 MTUs, 1000 frames)/cpu/stiff/6 DOF"),
        per: Per::Element,
        peer: Peer::Fixed(6.4e-6, "CEINMS 0.9 model work, stiff, 6 DOFs (PEERS.md)"),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "CEINMS's own run reproduced (offline, equilibrium elastic, 6 DOFs), per frame",
        ours: Ours::Id("ceinms/open loop, model work (34 MTUs, 1000 frames)/cpu/elastic/6 DOF"),
        per: Per::Element,
        peer: Peer::Fixed(
            171e-6,
            "CEINMS 0.9 model work, equilibrium elastic, 6 DOFs (PEERS.md)",
        ),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "one calibration objective evaluation, CEINMS case (1000 frames, 147 parameters), rigid tendon",
        ours: Ours::Id(
            "calibration/objective evaluation, CEINMS case (34 MTUs, 1000 frames, 3 DOFs)/rigid, any coordinate, cpu/147",
        ),
        per: Per::Iteration,
        peer: Peer::Fixed(
            1.19e-3,
            "CEINMS 0.9, stiff tendon, per evaluation (PEERS.md)",
        ),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "one calibration objective evaluation, CEINMS case, elastic tendon",
        ours: Ours::Id(
            "calibration/objective evaluation, CEINMS case (34 MTUs, 1000 frames, 3 DOFs)/elastic, any coordinate, cpu/147",
        ),
        per: Per::Iteration,
        peer: Peer::Fixed(
            8.36e-3,
            "CEINMS 0.9, equilibrium elastic, per evaluation (PEERS.md)",
        ),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "whole calibration, CEINMS case and annealing (20 581 evaluations), rigid tendon",
        ours: Ours::Id("calibration/run, CEINMS case and annealing/rigid, 20581 evaluations/147"),
        per: Per::Iteration,
        peer: Peer::Fixed(24.5, "CEINMS 0.9, stiff tendon (PEERS.md)"),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "whole calibration, CEINMS case and annealing (20 581 evaluations), elastic tendon",
        ours: Ours::Id("calibration/run, CEINMS case and annealing/elastic, 20581 evaluations/147"),
        per: Per::Iteration,
        peer: Peer::Fixed(172.1, "CEINMS 0.9, equilibrium elastic (PEERS.md)"),
        peer_name: "CEINMS 0.9",
    },
    Row {
        figure: "whole calibration on 8 trials (8 stance windows, 181 parameters, elastic, rayon)",
        ours: Ours::Id(
            "calibration/run, 8 stance windows, recommended settings/elastic, rayon/181",
        ),
        per: Per::Iteration,
        peer: Peer::Fixed(
            77_040.0,
            "the paper: 21 h 24 min on 8 calibration trials (Intel i7, 2013)",
        ),
        peer_name: "Sartori et al. 2013",
    },
];

/// A resolved row: our record and both times in seconds.
struct Resolved<'a> {
    row: &'a Row,
    /// Our benchmarks (one, or the parts of a sum).
    records: Vec<&'a Record>,
    ours: f64,
    peer: f64,
    peer_source: String,
}

fn resolve<'a>(row: &'a Row, summary: &'a Summary, peers: &[PeerFigure]) -> Option<Resolved<'a>> {
    let records = match row.ours {
        Ours::Id(id) => vec![summary.get(id)?],
        Ours::Largest(prefix) => vec![
            summary
                .records
                .iter()
                .filter(|r| r.id.starts_with(prefix))
                .max_by(|a, b| {
                    let v = |r: &Record| r.parameter_value().unwrap_or(0.0);
                    v(a).total_cmp(&v(b))
                })?,
        ],
        Ours::Sum(ids) => ids
            .iter()
            .map(|id| summary.get(id))
            .collect::<Option<Vec<_>>>()?,
    };
    let mut ours = 0.0;
    for record in &records {
        ours += match row.per {
            Per::Iteration => record.median_ns,
            Per::Element => record.per_element_ns()?,
        } * 1e-9;
    }
    let (peer, peer_source) = match row.peer {
        Peer::Measured(key) => {
            let f = peers.iter().find(|f| f.key == key)?;
            let note = if f.note.is_empty() {
                String::new()
            } else {
                format!("; {}", f.note)
            };
            (f.seconds, format!("{}, this session{note}", f.peer))
        }
        Peer::Fixed(seconds, source) => (seconds, source.to_string()),
    };
    Some(Resolved {
        row,
        records,
        ours,
        peer,
        peer_source,
    })
}

/// The comparison table in Markdown; rows whose figures are missing are listed below it.
pub fn table(summary: &Summary, peers: &[PeerFigure], peer_machine: Option<&str>) -> String {
    let mut out = String::from("# Impulso next to its peers\n\n");
    let _ = writeln!(out, "Impulso: {}\n", machine_line(summary));
    if let Some(note) = peer_machine {
        let _ = writeln!(out, "Peers: {note}\n");
    }
    out.push_str(
        "Ratio = peer time / Impulso time (above 1: Impulso is faster). Impulso's figure is \
         criterion's median; `cpu` benchmarks are the thread's CPU time.\n\n\
         | figure | Impulso | peer | peer time | ratio | Impulso benchmark | peer figure |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let mut missing = Vec::new();
    for row in ROWS {
        match resolve(row, summary, peers) {
            Some(r) => {
                let ids: Vec<String> = r.records.iter().map(|c| format!("`{}`", c.id)).collect();
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    r.row.figure,
                    format_time(r.ours * 1e9),
                    r.row.peer_name,
                    format_time(r.peer * 1e9),
                    format_ratio(r.peer / r.ours),
                    ids.join(" + "),
                    r.peer_source
                );
            }
            None => missing.push(row),
        }
    }
    if !missing.is_empty() {
        out.push_str(
            "\nNot compared (a figure is missing from this run or from the peers' file):\n",
        );
        for row in missing {
            let ours = match row.ours {
                Ours::Id(id) | Ours::Largest(id) => id.to_string(),
                Ours::Sum(ids) => ids.join("` + `"),
            };
            let peer = match row.peer {
                Peer::Measured(key) => key,
                Peer::Fixed(_, source) => source,
            };
            let _ = writeln!(out, "* {} (`{ours}` vs {peer})", row.figure);
        }
    }
    out
}

/// `12.3×`, `1.52×`, `0.84×`.
pub fn format_ratio(ratio: f64) -> String {
    match ratio {
        r if r >= 100.0 => format!("{r:.0}×"),
        r if r >= 10.0 => format!("{r:.1}×"),
        r => format!("{r:.2}×"),
    }
}

#[cfg(test)]
mod tests {
    use super::super::records::{Machine, tests::record};
    use super::*;

    #[test]
    fn reads_json_lines_and_pairs_figures() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("peers.jsonl");
        std::fs::write(
            &file,
            "{\"key\": \"scipy/envelope 16 ch x 60 s\", \"seconds\": 0.1, \"peer\": \"scipy 1\"}\n\
             \n\
             {\"key\": \"scipy/envelope 16 ch x 60 s\", \"seconds\": 0.064, \"peer\": \"scipy 1.17\"}\n",
        )
        .unwrap();
        let peers = read(&file).unwrap();
        assert_eq!(peers.len(), 1);
        assert_eq!(peers[0].seconds, 0.064);
        let summary = Summary::new(
            Machine::default(),
            vec![
                record(
                    "envelope 60 s at 2 kHz/1 thread/16",
                    8e6,
                    [7e6, 9e6],
                    Some(1_920_000),
                ),
                record(
                    "frame: step, 34 MTUs x 6 DOFs, kinematics included/elastic cpu/1000",
                    20e6,
                    [19e6, 21e6],
                    Some(1000),
                ),
                record(&format!("{SPLINE_FRAME}100"), 9e3, [9e3, 9e3], None),
                record(&format!("{SPLINE_FRAME}2000"), 3e3, [3e3, 3e3], None),
            ],
        );
        let md = table(&summary, &peers, Some("cpus: 2; load before: 1 2 3"));
        assert!(md.contains("Peers: cpus: 2; load before: 1 2 3"), "{md}");
        // 64 ms / 8 ms.
        assert!(
            md.contains("| 8.00 ms | scipy sosfiltfilt | 64.0 ms | 8.00× |"),
            "{md}"
        );
        // 171 µs and 20.32 ms against 20 µs per frame.
        assert!(
            md.contains("| 20.0 µs | CEINMS 0.9 | 171 µs | 8.55× |"),
            "{md}"
        );
        assert!(
            md.contains("| 20.0 µs | Sartori et al. 2013 | 20.3 ms | 1016× |"),
            "{md}"
        );
        assert!(md.contains("Not compared"));
        assert!(md.contains("scikit-learn/nmf 16x4000 tol 1e-4"));
        // The finest spline grid is the one compared, and it needs a peer figure.
        assert!(!md.contains(&format!("`{SPLINE_FRAME}2000`")));
        assert_eq!(machine_note(&file), None);
        std::fs::write(
            dir.path().join("peers-machine.txt"),
            "cpu: Xeon\ncpus: 2\n\nload before: 5.49 3.34 4.55\n",
        )
        .unwrap();
        assert_eq!(
            machine_note(&file).as_deref(),
            Some("cpu: Xeon; cpus: 2; load before: 5.49 3.34 4.55")
        );
        std::fs::write(&file, "not json\n").unwrap();
        assert!(read(&file).is_err());
    }

    #[test]
    fn summed_benchmarks_are_compared_as_one_job() {
        let peers = vec![PeerFigure {
            key: "opensim/muscle analysis per frame".into(),
            seconds: 0.012,
            peer: "OpenSim 4.6".into(),
            note: String::new(),
        }];
        let trial = |name: &str, ns: f64| {
            record(
                &format!("trial: walk36, 61 s/{name}/6097"),
                ns,
                [ns, ns],
                Some(6097),
            )
        };
        // 18.291 ms + 42.679 ms over 6097 frames: 10.0 µs per frame, against 12 ms.
        let both = Summary::new(
            Machine::default(),
            vec![
                trial("prepare (kinematics + EMG), wall", 18.291e6),
                trial("simulate elastic, rayon", 42.679e6),
            ],
        );
        let md = table(&both, &peers, None);
        assert!(md.contains("| 10.0 µs | OpenSim 4.6 AnalyzeTool"), "{md}");
        assert!(
            md.contains("| 1200× | `trial: walk36, 61 s/prepare"),
            "{md}"
        );
        assert!(md.contains("6097` + `trial: walk36, 61 s/simulate"), "{md}");
        // One part missing: the row is not compared, never compared on the part alone.
        let one = Summary::new(
            Machine::default(),
            vec![trial("simulate elastic, rayon", 42.679e6)],
        );
        let md = table(&one, &peers, None);
        assert!(!md.contains("1200×") && !md.contains("| 7.00 µs |"), "{md}");
        assert!(md.contains("* whole trial"), "{md}");
    }

    #[test]
    fn ratios_keep_three_figures() {
        assert_eq!(format_ratio(1016.2), "1016×");
        assert_eq!(format_ratio(12.34), "12.3×");
        assert_eq!(format_ratio(0.842), "0.84×");
    }
}
