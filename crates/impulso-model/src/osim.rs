//! A [`Subject`] from an OpenSim model (`impulso-osim`): the muscles' parameters, the DOFs
//! they span, and their kinematics fitted on a grid from the exact path lengths
//! (`impulso-kinematics`), split where the paths switch.

use std::sync::Mutex;

use impulso_core::ids::{DofSet, Identity, MtuSet, gait2392};
use impulso_kinematics::{
    Axis, EndCondition, GridOptions, GridSpec, KinkOptions, LengthSampler, SamplerError,
    detect_kinks, fit_grid, merge_breaks,
};
use impulso_osim::{Model as OsimModel, MtuEvaluator, PathPointKind};

use crate::error::MtuPart;
use crate::groups::{StrengthGroup, default_strength_groups};
use crate::osim_curves::{CurveChoice, curves_from_osim};
use crate::subject::{Subject, SubjectMtu};
use crate::{ModelError, Result};
use impulso_activation::ActivationParameters;
use impulso_hill::{MtuParameters, TendonModel};

/// The box of the kinematics grid, degrees, for gait2392's six DOFs (hip flexion, adduction,
/// rotation, knee, ankle, subtalar): walking, running and the OpenSim reference sweeps with a
/// margin, as `impulso-kinematics` validates it against OpenSim (the models' own ±120° hip
/// and ±90° ankle spend nodes on poses no one reaches). Angles beyond are clamped and reported.
pub const GAIT_BOX_DEGREES: [(&str, f64, f64, usize); 6] = [
    ("hip_flexion_r", -40.0, 130.0, 12),
    ("hip_adduction_r", -50.0, 40.0, 12),
    ("hip_rotation_r", -50.0, 50.0, 12),
    ("knee_angle_r", -120.0, 10.0, 18),
    ("ankle_angle_r", -60.0, 50.0, 12),
    ("subtalar_angle_r", -35.0, 35.0, 12),
];

/// The gait box of a model coordinate (radians, intervals): [`GAIT_BOX_DEGREES`]'s entry of
/// its name when the coordinate's range covers at least half of it, else `None` (the
/// model's range is used). Rajagopal's knee flexes positive (0…120°), gait2392's negative:
/// the same name, another convention.
pub fn gait_box(coordinate: &impulso_osim::Coordinate) -> Option<(f64, f64, usize)> {
    let &(_, lo, hi, n) = GAIT_BOX_DEGREES.iter().find(|g| g.0 == coordinate.name)?;
    let (lo, hi) = (lo.to_radians(), hi.to_radians());
    let overlap = hi.min(coordinate.range[1]) - lo.max(coordinate.range[0]);
    (overlap >= 0.5 * (hi - lo)).then_some((lo, hi, n))
}

/// One DOF of the kinematics grid: its range (radians) and number of intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    /// The coordinate.
    pub dof: String,
    /// Lower bound, rad.
    pub lower: f64,
    /// Upper bound, rad.
    pub upper: f64,
    /// Intervals (before the refinement of low-dimensional splines).
    pub intervals: usize,
}

/// How [`subject_from_osim`] builds a subject.
#[derive(Debug, Clone, PartialEq)]
pub struct OsimSubjectOptions {
    /// The subject's name (the model's when `None`).
    pub name: Option<String>,
    /// The DOFs whose moments are computed. Empty: gait2392's six right-leg DOFs when the
    /// model has them all, else every coordinate the chosen muscles span.
    pub dofs: Vec<String>,
    /// The muscles. Empty: gait2392's 34 right-leg MTUs when the model has them all, else
    /// every muscle (but those over wrap surfaces not computed yet) that spans 1 to 4
    /// independent coordinates, one of them a DOF.
    pub muscles: Vec<String>,
    /// Grid ranges and intervals per coordinate; coordinates not listed use
    /// [`gait_box`] when they are gait2392's (and the model's range agrees), else the model's
    /// range and 12 intervals.
    pub grid: Vec<GridAxis>,
    /// Interval factors for splines of 1, 2, 3, 4 DOFs ([`GridOptions::refine`]).
    pub refine: [usize; 4],
    /// Spline end conditions.
    pub end: EndCondition,
    /// Scan each coordinate for kinks and split the splines there (as well as at the
    /// conditional path points, which always split them).
    pub kink_scan: bool,
    /// Every MTU's damping `δ`.
    pub damping: f64,
    /// Every MTU's activation parameters.
    pub activation: ActivationParameters,
    /// Every MTU's strength coefficient.
    pub strength: f64,
    /// The tendon model.
    pub tendon: TendonModel,
    /// The electromechanical delay, s.
    pub electromechanical_delay: f64,
    /// `γ` of the activation-dependent optimal fibre length.
    pub optimal_fiber_length_change: f64,
    /// The strength groups; `None`: SPEC §9's, or Rajagopal's for its muscle names (the
    /// members present; [`default_strength_groups`]).
    pub strength_groups: Option<Vec<StrengthGroup>>,
    /// The force curves (default: the muscle class's own, [`CurveChoice::Model`]).
    pub curves: CurveChoice,
}

impl Default for OsimSubjectOptions {
    /// The paper's model from gait2392: its 6 DOFs and 34 MTUs, elastic tendons, CEINMS's
    /// uncalibrated activation (`C1 = C2 = A = −0.5`), damping 0.1 (CEINMS), strength 1,
    /// 10 ms delay, `γ = 0.15`, SPEC §9's strength groups, splines over [`GAIT_BOX_DEGREES`],
    /// the muscle class's own curves.
    fn default() -> Self {
        OsimSubjectOptions {
            name: None,
            dofs: Vec::new(),
            muscles: Vec::new(),
            grid: Vec::new(),
            refine: GridOptions::default().refine,
            end: EndCondition::NotAKnot,
            kink_scan: true,
            damping: 0.1,
            activation: ActivationParameters::CEINMS_DEFAULT,
            strength: 1.0,
            tendon: TendonModel::ElasticEquilibrium,
            electromechanical_delay: 0.01,
            optimal_fiber_length_change: 0.15,
            strength_groups: None,
            curves: CurveChoice::Model,
        }
    }
}

/// An OpenSim model's exact MTU lengths as the [`LengthSampler`] the kinematics fit samples
/// (`impulso-kinematics`): the grid DOFs are set in the model's default pose, the other
/// coordinates keep their defaults. One evaluator per thread, kept in a pool between calls, so
/// the fit's parallel sampling allocates only the first time a thread samples.
pub struct OsimLengthSampler<'a> {
    template: &'a MtuEvaluator,
    pool: Mutex<Vec<MtuEvaluator>>,
    default: Vec<f64>,
    /// Model coordinate of each grid DOF.
    columns: Vec<usize>,
}

impl<'a> OsimLengthSampler<'a> {
    /// A sampler of `template`'s MTUs: `default_pose` holds every model coordinate (radians or
    /// metres), `columns[k]` is the model coordinate of the fit's `k`-th DOF.
    pub fn new(template: &'a MtuEvaluator, default_pose: Vec<f64>, columns: Vec<usize>) -> Self {
        Self {
            template,
            pool: Mutex::new(Vec::new()),
            default: default_pose,
            columns,
        }
    }
}

impl LengthSampler for OsimLengthSampler<'_> {
    fn lengths(
        &self,
        pose: &[f64],
        mtus: &[usize],
        lengths: &mut [f64],
    ) -> std::result::Result<(), SamplerError> {
        let pooled = self.pool.lock().map_err(|_| "sampler pool poisoned")?.pop();
        let mut evaluator = pooled.unwrap_or_else(|| self.template.clone());
        let mut q = self.default.clone();
        for (&c, &v) in self.columns.iter().zip(pose) {
            q[c] = v;
        }
        // The coordinates a coupler drives (Rajagopal's patellae) follow the sampled ones.
        evaluator.apply_couplers(&mut q);
        evaluator.lengths_of(&q, mtus, lengths)?;
        self.pool
            .lock()
            .map_err(|_| "sampler pool poisoned")?
            .push(evaluator);
        Ok(())
    }
}

/// What [`subject_from_osim`] noticed: muscles left out and why, splines split.
pub type Notes = Vec<String>;

/// The identity `known` has for `name`, or a plain one.
fn identity<K: impulso_core::ids::IdKind>(
    known: &impulso_core::ids::IdSet<K>,
    name: &str,
) -> Identity {
    known
        .find(name)
        .cloned()
        .unwrap_or_else(|| Identity::new(name))
}

fn gait2392_if_complete<'a>(
    have: impl Fn(&str) -> bool,
    names: impl Iterator<Item = &'a str>,
) -> Option<Vec<String>> {
    let names: Vec<String> = names.map(str::to_string).collect();
    names.iter().all(|n| have(n)).then_some(names)
}

/// A muscle a kinematics fit takes, with the model coordinates it spans.
#[derive(Debug, Clone, PartialEq)]
pub struct FitMuscle {
    /// The muscle's name in the model.
    pub name: String,
    /// The model coordinates it spans (independent ones: a coupled coordinate is folded into
    /// the one it follows).
    pub spans: Vec<usize>,
}

/// The muscles [`fit_muscles`] sorted.
#[derive(Debug, Clone, PartialEq)]
pub struct FitMuscles {
    /// Those a kinematics fit takes, in the order given.
    pub kept: Vec<FitMuscle>,
    /// The others, each with the reason (`"spans 5 coordinates (1 to 4 are supported)"`).
    pub left_out: Vec<(String, String)>,
}

/// Sorts `candidates`, muscles of `model`, into those a kinematics fit can take (spanning 1
/// to 4 independent coordinates, one of them in `dofs` unless `dofs` is empty) and the others.
/// An unknown muscle is an error.
pub fn fit_muscles(
    model: &OsimModel,
    candidates: &[String],
    dofs: &[String],
) -> Result<FitMuscles> {
    let coordinates = model.coordinates();
    let mut kept = Vec::new();
    let mut left_out = Vec::new();
    for name in candidates {
        model.muscle(name)?;
        let spans = model.spanned_coordinates(name)?;
        let reason = if !(1..=4).contains(&spans.len()) {
            Some(format!(
                "spans {} coordinates (1 to 4 are supported)",
                spans.len()
            ))
        } else if !dofs.is_empty() && !spans.iter().any(|&c| dofs.contains(&coordinates[c].name)) {
            Some("spans none of the subject's DOFs".into())
        } else {
            None
        };
        match reason {
            Some(why) => left_out.push((name.clone(), why)),
            None => kept.push(FitMuscle {
                name: name.clone(),
                spans,
            }),
        }
    }
    Ok(FitMuscles { kept, left_out })
}

/// Where a kinematics fit splits the splines (a path that switches makes a kink or a jump in
/// the length, which one smooth spline would round off).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplineSplits {
    /// Nowhere: one smooth spline per muscle, as CEINMS-RT fits them.
    Unsplit,
    /// At the ranges of conditional path points.
    ConditionalPoints,
    /// At the ranges of conditional path points and at the kinks a scan of each coordinate
    /// finds ([`detect_kinks`]).
    ConditionalPointsAndKinks,
}

/// The grid of a kinematics fit of some muscles of a model: every coordinate one of them
/// spans, in model order, each muscle's spline over the coordinates it spans.
pub struct OsimGrid<'m> {
    model: &'m OsimModel,
    muscles: Vec<FitMuscle>,
    columns: Vec<usize>,
    dofs: DofSet,
}

impl<'m> OsimGrid<'m> {
    /// The grid of `muscles` (from [`fit_muscles`]); its DOFs and MTUs answer to gait2392's
    /// names and aliases when they are its own.
    pub fn new(model: &'m OsimModel, muscles: Vec<FitMuscle>) -> Result<Self> {
        let coordinates = model.coordinates();
        if muscles.is_empty() {
            return Err(ModelError::OsimModel {
                model: model.name().to_string(),
                reason: "no muscle can be used".into(),
            });
        }
        let mut spanned = vec![false; coordinates.len()];
        for m in &muscles {
            m.spans.iter().for_each(|&c| spanned[c] = true);
        }
        let columns: Vec<usize> = (0..coordinates.len()).filter(|&c| spanned[c]).collect();
        let known = gait2392::dofs();
        let dofs = DofSet::new(
            columns
                .iter()
                .map(|&c| identity(&known, &coordinates[c].name))
                .collect(),
        )?;
        Ok(OsimGrid {
            model,
            muscles,
            columns,
            dofs,
        })
    }

    /// The muscles, in fit order.
    pub fn muscles(&self) -> &[FitMuscle] {
        &self.muscles
    }

    /// The model coordinate of each grid DOF.
    pub fn columns(&self) -> &[usize] {
        &self.columns
    }

    /// The grid DOFs.
    pub fn dofs(&self) -> &DofSet {
        &self.dofs
    }

    /// The model's default value of each grid DOF (radians or metres).
    pub fn reference(&self) -> Vec<f64> {
        let default = self.model.default_coordinates();
        self.columns.iter().map(|&c| default[c]).collect()
    }

    /// The grid DOF of model coordinate `c`, if the grid has it.
    fn grid_dof(&self, c: usize) -> Option<usize> {
        self.columns.iter().position(|&x| x == c)
    }

    /// Fits every muscle's length on `axes` (one per grid DOF) from the model's exact paths,
    /// split at `splits`; `source(fit)` names the result from the fit's own description.
    /// `progress(done, total)` follows the sampling of poses.
    pub fn fit(
        &self,
        axes: Vec<Axis>,
        splits: SplineSplits,
        options: &GridOptions,
        source: impl FnOnce(&str) -> String,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<impulso_kinematics::MtuKinematics> {
        let model = self.model;
        let known = gait2392::mtus();
        let mtus = MtuSet::new(
            self.muscles
                .iter()
                .map(|m| identity(&known, &m.name))
                .collect(),
        )?;
        let spans: Vec<Vec<usize>> = self
            .muscles
            .iter()
            .map(|m| m.spans.iter().filter_map(|&c| self.grid_dof(c)).collect())
            .collect();
        let default = model.default_coordinates();
        let spec = GridSpec::new(self.dofs.clone(), axes, self.reference())?;
        // OpenSim keeps a conditional point while its coordinate is within its range ± 1e-5.
        let mut breaks: Vec<Vec<(usize, f64)>> = Vec::with_capacity(self.muscles.len());
        for m in &self.muscles {
            let mut own = Vec::new();
            for p in &model.muscle(&m.name)?.path_points {
                if let PathPointKind::Conditional { coordinate, range } = &p.kind
                    && splits != SplineSplits::Unsplit
                    && let Some(d) = model
                        .coordinate_index(coordinate)
                        .and_then(|c| self.grid_dof(c))
                {
                    own.push((d, range[0] - 1e-5));
                    own.push((d, range[1] + 1e-5));
                }
            }
            breaks.push(own);
        }
        let names: Vec<&str> = self.muscles.iter().map(|m| m.name.as_str()).collect();
        let none: [&str; 0] = [];
        let template = model.evaluator(&names, &none)?;
        let sampler = OsimLengthSampler::new(&template, default, self.columns.clone());
        if splits == SplineSplits::ConditionalPointsAndKinks {
            let kinks = detect_kinks(&spec, &spans, &sampler, &KinkOptions::default())?;
            breaks = merge_breaks(&breaks, &kinks, 1e-3);
        }
        let fitted = fit_grid(&spec, mtus, &spans, &breaks, &sampler, options, progress)?;
        let source = source(fitted.source());
        Ok(impulso_kinematics::MtuKinematics::new(
            fitted.dofs().clone(),
            fitted.mtus().clone(),
            (0..fitted.mtus().len())
                .map(|m| fitted.spline(m).clone())
                .collect(),
            source,
        )?)
    }
}

/// `"soleus_r split at ankle_angle_r 3.00°, …"` for every spline of `k` that has breaks.
pub fn split_notes(k: &impulso_kinematics::MtuKinematics) -> Vec<String> {
    (0..k.mtus().len())
        .filter_map(|m| {
            let s = k.spline(m);
            let listing: Vec<String> = s
                .dofs
                .iter()
                .enumerate()
                .flat_map(|(i, &d)| {
                    s.spline
                        .breaks(i)
                        .iter()
                        .map(move |b| format!("{} {:.2}°", k.dofs()[d].name, b.to_degrees()))
                })
                .collect();
            (!listing.is_empty())
                .then(|| format!("{} split at {}", k.mtus()[m].name, listing.join(", ")))
        })
        .collect()
}

/// Builds a subject from an OpenSim model: parameters from the model's muscles, the DOFs each
/// spans, and its kinematics fitted on a grid (see [`OsimSubjectOptions`]). `progress(done,
/// total)` follows the sampling of poses. Returns the subject (validated) and notes.
pub fn subject_from_osim(
    model: &OsimModel,
    options: &OsimSubjectOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Subject, Notes)> {
    let mut notes = Notes::new();
    let coordinates = model.coordinates();
    let dofs: Vec<String> = if options.dofs.is_empty() {
        gait2392_if_complete(
            |n| model.coordinate_index(n).is_some(),
            gait2392::DOFS.iter().map(|d| d.0),
        )
        .unwrap_or_default()
    } else {
        options.dofs.clone()
    };
    for d in &dofs {
        let c = model.require_coordinate(d)?;
        // A coupled coordinate is never a DOF: its moments belong to the one it follows
        // (inverse dynamics has none for it), and its moment arms are folded into that one.
        if let Some((_, independent)) = model
            .coupled_coordinates()
            .into_iter()
            .find(|(dependent, _)| *dependent == c)
        {
            let independent = &coordinates[independent].name;
            return Err(ModelError::Dof {
                dof: d.clone(),
                grid: false,
                reason: format!(
                    "a CoordinateCouplerConstraint drives it from '{independent}': it is not a \
                     DOF of its own (its moment arms are folded into '{independent}'); give \
                     '{independent}' instead"
                ),
            });
        }
    }
    let explicit = !options.muscles.is_empty();
    let candidates: Vec<String> = if explicit {
        options.muscles.clone()
    } else {
        gait2392_if_complete(
            |n| model.muscle_index(n).is_some(),
            gait2392::MTUS.iter().map(|m| m.0),
        )
        .unwrap_or_else(|| model.muscles().iter().map(|m| m.name.clone()).collect())
    };
    let FitMuscles {
        kept: muscles,
        left_out,
    } = fit_muscles(model, &candidates, &dofs)?;
    for (name, why) in left_out {
        if explicit {
            return Err(ModelError::mtu(name, MtuPart::Muscle, why));
        }
        notes.push(format!("{name} left out: {why}"));
    }
    let grid = OsimGrid::new(model, muscles)?;
    // The curves first: a muscle class without curves fails before the kinematics fit.
    let curve_names: Vec<&str> = grid.muscles().iter().map(|m| m.name.as_str()).collect();
    let curves = curves_from_osim(model, &curve_names, options.curves)?;
    let rigid: Vec<&str> = curve_names
        .iter()
        .copied()
        .filter(|n| model.muscle(n).is_ok_and(|m| m.ignore_tendon_compliance))
        .collect();
    if !rigid.is_empty() && options.tendon != TendonModel::Rigid {
        notes.push(format!(
            "{} muscle(s) ignore tendon compliance in the model ({}); the subject gives every \
             MTU the same tendon model ({:?})",
            rigid.len(),
            rigid.join(", "),
            options.tendon
        ));
    }
    // The DOFs, when not given: every coordinate some muscle spans, in model order.
    let dofs = if dofs.is_empty() {
        grid.columns()
            .iter()
            .map(|&c| coordinates[c].name.clone())
            .collect()
    } else {
        dofs
    };
    let mut axes = Vec::with_capacity(grid.columns().len());
    for &c in grid.columns() {
        let coordinate = &coordinates[c];
        let given = options.grid.iter().find(|g| g.dof == coordinate.name);
        let (lower, upper, n) = match (given, gait_box(coordinate)) {
            (Some(g), _) => (g.lower, g.upper, g.intervals),
            (None, Some(gait)) => gait,
            (None, None) => (coordinate.range[0], coordinate.range[1], 12),
        };
        axes.push(Axis::new(lower, upper, n).map_err(|e| ModelError::Dof {
            dof: coordinate.name.clone(),
            grid: true,
            reason: e.to_string(),
        })?);
    }
    let splits = if options.kink_scan {
        SplineSplits::ConditionalPointsAndKinks
    } else {
        SplineSplits::ConditionalPoints
    };
    let fit_options = GridOptions {
        end: options.end,
        refine: options.refine,
    };
    let kinematics = grid.fit(
        axes,
        splits,
        &fit_options,
        |fit| format!("{fit} from the paths of '{}'", model.name()),
        progress,
    )?;

    let subject_mtus = grid
        .muscles()
        .iter()
        .enumerate()
        .map(|(m, FitMuscle { name, spans: s })| {
            let p = &model.muscle(name)?.parameters;
            let id = &kinematics.mtus()[m];
            Ok(SubjectMtu {
                parameters: MtuParameters::new(
                    name.clone(),
                    p.max_isometric_force(),
                    p.optimal_fiber_length(),
                    p.tendon_slack_length(),
                    p.pennation_angle_at_optimal(),
                )
                .with_max_contraction_velocity(p.max_contraction_velocity())
                .with_damping(options.damping)
                .with_strength(options.strength)
                .with_optimal_length_change(options.optimal_fiber_length_change),
                short_name: id.short_name.clone(),
                dofs: s
                    .iter()
                    .map(|&c| coordinates[c].name.clone())
                    .filter(|n| dofs.contains(n))
                    .collect(),
                activation: options.activation,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let strength_groups = match &options.strength_groups {
        Some(g) => g.clone(),
        None => default_strength_groups(|n| subject_mtus.iter().any(|m| m.name == n)),
    };
    notes.extend(split_notes(&kinematics));
    let subject = Subject {
        name: options
            .name
            .clone()
            .unwrap_or_else(|| model.name().to_string()),
        dofs,
        mtus: subject_mtus,
        strength_groups,
        electromechanical_delay: options.electromechanical_delay,
        tendon: options.tendon,
        optimal_fiber_length_change: options.optimal_fiber_length_change,
        curves,
        kinematics: Some(kinematics),
        path_scales: Vec::new(),
    };
    subject.validate()?;
    Ok((subject, notes))
}
