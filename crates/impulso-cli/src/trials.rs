//! Trials as a lab has them, shared by `impulso calibrate` and `impulso run`: a folder in the
//! CEINMS-RT layout (`ik.sto`, `id.sto`, `emgFilt.sto`, `XLD.mot`), a trial manifest (JSON,
//! [`Manifest`]), or the same fields given on the command line (`ik=…,id=…,grf=…`).
//!
//! A manifest names the IK, ID, EMG-envelope and ground-reaction files (relative to the
//! manifest's folder), how to find the vertical force (a column, a foot, or an OpenSim
//! `ExternalLoads` file saying which force acts on which foot), and an optional time window.
//! Every problem is an error naming the manifest (or argument), the field and the file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_core::{StanceDetector, Trial};
use impulso_io::{TrialFiles, load_trial};
use serde::Deserialize;

use crate::commands::Foot;

/// A trial manifest (JSON). Only `ik` is required.
///
/// ```json
/// {"name": "walk", "ik": "ik_walk.mot", "id": "id_walk.sto", "emg": "emg_walk_envelopes.csv",
///  "grf": "grf_walk.mot", "external_loads": "grf_walk.xml", "model": "subject.osim",
///  "foot": "r", "window": [0.2, 1.5]}
/// ```
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// A name for reports (default: the manifest's file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Joint angles (`.mot`/`.sto`, OpenSim IK).
    pub ik: PathBuf,
    /// Inverse-dynamics moments (`<dof>_moment` columns).
    #[serde(default)]
    pub id: Option<PathBuf>,
    /// EMG envelopes (`.sto`/`.mot`/`.csv`, one column per channel, normalised).
    #[serde(default)]
    pub emg: Option<PathBuf>,
    /// Ground reactions (`.mot`), for the stances.
    #[serde(default)]
    pub grf: Option<PathBuf>,
    /// An OpenSim `ExternalLoads` file: the vertical force of the foot's `ExternalForce`
    /// (`force_identifier` + `y`).
    #[serde(default)]
    pub external_loads: Option<PathBuf>,
    /// The `.osim` whose bodies the `ExternalLoads` forces must be applied to (checked).
    #[serde(default)]
    pub model: Option<PathBuf>,
    /// The foot whose stances are used (default `r`).
    #[serde(default)]
    pub foot: Option<Foot>,
    /// The vertical-force column itself (overrides `foot` and `external_loads`).
    #[serde(default)]
    pub vertical_force: Option<String>,
    /// Only this time window, `[start, end]` s.
    #[serde(default)]
    pub window: Option<[f64; 2]>,
}

/// A trial resolved to its files.
#[derive(Debug, Clone)]
pub struct TrialSource {
    /// A name for reports.
    pub name: String,
    /// Its files.
    pub files: TrialFiles,
    /// The manifest's time window.
    pub window: Option<(f64, f64)>,
    /// What the trial was given as (for messages): the folder, manifest or argument.
    pub given_as: String,
}

/// The field names of a manifest, for `key=value` arguments.
const KEYS: &str = "ik, id, emg, grf, external_loads, model, foot, vertical_force, window, name";

impl TrialSource {
    /// A CEINMS-RT folder, a manifest (`.json`) or a `key=value,…` argument.
    pub fn resolve(arg: &Path) -> Result<TrialSource> {
        let text = arg.to_string_lossy();
        if arg.is_dir() {
            if !arg.join("ik.sto").exists() {
                bail!(
                    "{}: not a trial folder (no ik.sto); give a folder in the CEINMS-RT layout, a \
                     trial manifest (.json) or ik=…,id=…",
                    arg.display()
                );
            }
            let name = arg
                .file_name()
                .and_then(|s| s.to_str())
                .unwrap_or("trial")
                .to_string();
            return Ok(TrialSource {
                name,
                files: TrialFiles::ceinms_rt(arg),
                window: None,
                given_as: arg.display().to_string(),
            });
        }
        if text.contains('=') && !arg.exists() {
            let manifest = parse_pairs(&text)?;
            return from_manifest(manifest, Path::new("."), &format!("'{text}'"), "trial");
        }
        if arg.extension().is_some_and(|e| e == "json") {
            let manifest: Manifest = crate::files::read_json(arg)
                .with_context(|| format!("{}: not a trial manifest", arg.display()))?;
            let dir = arg.parent().unwrap_or(Path::new("."));
            let stem = arg
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("trial")
                .to_string();
            return from_manifest(manifest, dir, &arg.display().to_string(), &stem);
        }
        bail!(
            "{}: not a trial folder, a trial manifest (.json) or ik=…,id=… ({KEYS})",
            arg.display()
        )
    }

    /// A joint-angle file alone (no moments, EMG or ground reactions).
    pub fn angles(path: &Path) -> TrialSource {
        TrialSource {
            name: path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("trial")
                .to_string(),
            files: TrialFiles {
                angles: path.to_path_buf(),
                moments: None,
                emg: None,
                ground_reaction: None,
                dofs: None,
                channels: None,
                vertical_force: String::new(),
                moment_suffix: "_moment".into(),
            },
            window: None,
            given_as: path.display().to_string(),
        }
    }

    /// Loads the trial, its stances found with `detector`, and checks that its EMG covers
    /// the frames used (the window, or every frame).
    pub fn load(&self, detector: &StanceDetector) -> Result<Trial> {
        let trial = load_trial(self.name.clone(), &self.files, detector)
            .with_context(|| format!("loading {}", self.given_as))?;
        if let (Some(emg), Some(path)) = (&trial.emg, &self.files.emg) {
            let (start, end) = match self.window {
                Some(w) => w,
                None => trial.angles.span().context("the trial has no frame")?,
            };
            check_covers(path, emg, start, end, &self.given_as)?;
        }
        Ok(trial)
    }
}

/// Fails, naming the EMG file and its time column, when `emg` does not cover `[start, end]`
/// (to within one EMG sample).
pub fn check_covers(
    path: &Path,
    emg: &impulso_core::TimeSeries,
    start: f64,
    end: f64,
    given_as: &str,
) -> Result<()> {
    let (first, last) = emg.span().context("the EMG has no sample")?;
    let step = emg
        .time()
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(0.0, f64::max);
    if first > start + step || last < end - step {
        bail!(
            "{given_as}: {}, field 'time': the EMG covers {first} s to {last} s, the trial's frames \
             {start} s to {end} s; give envelopes over the whole trial or a window inside them",
            path.display()
        );
    }
    Ok(())
}

/// `ik=…,id=…,…` into a manifest.
fn parse_pairs(text: &str) -> Result<Manifest> {
    let mut m = Manifest::default();
    let mut ik = None;
    for pair in text.split(',') {
        let (key, value) = pair
            .split_once('=')
            .with_context(|| format!("'{text}': '{pair}' is not key=value ({KEYS})"))?;
        let value = value.trim();
        let path = || Some(PathBuf::from(value));
        match key.trim() {
            "ik" => ik = path(),
            "id" => m.id = path(),
            "emg" => m.emg = path(),
            "grf" => m.grf = path(),
            "external_loads" => m.external_loads = path(),
            "model" => m.model = path(),
            "name" => m.name = Some(value.to_string()),
            "vertical_force" => m.vertical_force = Some(value.to_string()),
            "foot" => {
                m.foot = Some(match value {
                    "r" => Foot::R,
                    "l" => Foot::L,
                    _ => bail!("'{text}': foot={value}: give r or l"),
                })
            }
            "window" => {
                let parsed = value.split_once(':').and_then(|(a, b)| {
                    Some([a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?])
                });
                m.window = Some(parsed.with_context(|| {
                    format!("'{text}': window={value}: give START:END in seconds")
                })?);
            }
            other => bail!("'{text}': unknown key '{other}' (keys: {KEYS})"),
        }
    }
    m.ik = ik.with_context(|| format!("'{text}': no ik=FILE (the joint angles)"))?;
    Ok(m)
}

/// The files of a manifest, every one checked to exist and the vertical-force column to be
/// in the ground reactions; `dir` resolves relative paths.
fn from_manifest(m: Manifest, dir: &Path, given_as: &str, stem: &str) -> Result<TrialSource> {
    let resolve = |field: &str, p: &Path| -> Result<PathBuf> {
        let full = if p.is_absolute() {
            p.to_path_buf()
        } else {
            dir.join(p)
        };
        if !full.is_file() {
            bail!(
                "{given_as}, field '{field}': {} does not exist",
                full.display()
            );
        }
        Ok(full)
    };
    let opt =
        |field: &str, p: &Option<PathBuf>| p.as_deref().map(|p| resolve(field, p)).transpose();
    let angles = resolve("ik", &m.ik)?;
    let moments = opt("id", &m.id)?;
    let emg = opt("emg", &m.emg)?;
    let ground_reaction = opt("grf", &m.grf)?;
    let external_loads = opt("external_loads", &m.external_loads)?;
    let model = opt("model", &m.model)?;
    let foot = m.foot.unwrap_or(Foot::R);
    let vertical_force = match (&m.vertical_force, &external_loads) {
        (Some(column), _) => column.clone(),
        (None, Some(xml)) => {
            let loads = impulso_osim::ExternalLoads::from_file(xml)
                .with_context(|| format!("{given_as}, field 'external_loads'"))?;
            if let Some(model) = &model {
                let model = crate::files::read_osim(model)
                    .with_context(|| format!("{given_as}, field 'model'"))?;
                loads
                    .check_bodies(&model)
                    .with_context(|| format!("{given_as}, field 'external_loads'"))?;
            }
            let side = match foot {
                Foot::R => "r",
                Foot::L => "l",
            };
            loads
                .force_on_side(side)
                .with_context(|| format!("{given_as}, field 'external_loads' (foot {side})"))?
                .vertical_force_column()
        }
        (None, None) => match &ground_reaction {
            Some(grf) => {
                let series = impulso_io::read_series(grf)?;
                crate::commands::vertical_force_column(series.names(), foot)
                    .with_context(|| format!("{given_as}, field 'grf' ({})", grf.display()))?
            }
            None => String::new(),
        },
    };
    if let Some(grf) = &ground_reaction {
        let series = impulso_io::read_series(grf)?;
        if series.column_index(&vertical_force).is_none() {
            let field = if m.vertical_force.is_some() {
                "vertical_force"
            } else {
                "external_loads"
            };
            bail!(
                "{given_as}, field '{field}': {} has no column '{vertical_force}'",
                grf.display()
            );
        }
    }
    let window = match m.window {
        Some([a, b]) if a.is_finite() && b.is_finite() && a < b => Some((a, b)),
        Some([a, b]) => bail!("{given_as}, field 'window': [{a}, {b}] is not START < END"),
        None => None,
    };
    Ok(TrialSource {
        name: m.name.unwrap_or_else(|| stem.to_string()),
        files: TrialFiles {
            angles,
            moments,
            emg,
            ground_reaction,
            dofs: None,
            channels: None,
            vertical_force,
            moment_suffix: "_moment".into(),
        },
        window,
        given_as: given_as.to_string(),
    })
}
