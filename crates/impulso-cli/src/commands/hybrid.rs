//! `impulso run --hybrid`: the EMG-assisted mode on an Impulso subject (`impulso-model`'s
//! `Model::simulate_hybrid`), the options parsed and checked here.

use anyhow::{Context, Result, bail};
use impulso_core::TimeSeries;
use impulso_model::{HybridRoles, HybridWeights, Model, PreparedTrial, Subject, TrialOutput};

/// The hybrid options of `impulso run`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct HybridArgs {
    /// EMG-assisted: the weights ALPHA,BETA,GAMMA of CEINMS's per-frame objective
    /// α·Σ(M − M_ID)² + β·Σe² + γ·Σ|e − e_EMG| (each ≥ 0, not all 0); needs the
    /// inverse-dynamics moments (id.sto of a trial folder, or --id).
    #[arg(
        long,
        value_name = "ALPHA,BETA,GAMMA",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub hybrid: Option<Vec<f64>>,
    /// MTUs whose excitation the hybrid mode finds without EMG (comma-separated).
    #[arg(long, value_name = "MTU,…", value_delimiter = ',', requires = "hybrid")]
    pub synthesise: Vec<String>,
    /// MTUs whose EMG-driven excitation the hybrid mode adjusts (comma-separated).
    #[arg(long, value_name = "MTU,…", value_delimiter = ',', requires = "hybrid")]
    pub adjust: Vec<String>,
}

impl HybridArgs {
    /// The weights and roles asked for, checked against `subject` (`None` without --hybrid).
    pub fn setup(&self, subject: &Subject) -> Result<Option<(HybridWeights, HybridRoles)>> {
        let Some(w) = &self.hybrid else {
            return Ok(None);
        };
        let &[alpha, beta, gamma] = w.as_slice() else {
            bail!(
                "--hybrid takes three weights ALPHA,BETA,GAMMA, found {}",
                w.len()
            );
        };
        let weights = HybridWeights::new(alpha, beta, gamma).context("--hybrid")?;
        let names: Vec<&str> = subject.mtus.iter().map(|m| m.name.as_str()).collect();
        let roles = HybridRoles::new(&names, &self.synthesise, &self.adjust)
            .with_context(|| format!("--synthesise/--adjust for subject '{}'", subject.name))?;
        Ok(Some((weights, roles)))
    }
}

/// Runs `prepared` in the hybrid mode, tracking `moments`; returns the output and a line
/// describing the optimisation.
pub fn simulate(
    model: &Model,
    prepared: &PreparedTrial,
    moments: Option<&TimeSeries>,
    (weights, roles): (HybridWeights, HybridRoles),
) -> Result<(TrialOutput, String)> {
    let moments = moments.context(
        "--hybrid tracks the inverse-dynamics moments: give --id (or id.sto in the trial folder)",
    )?;
    roles.check_drive(prepared, model.mtu_names())?;
    let (n_synth, n_adjust) = (
        roles
            .roles()
            .iter()
            .filter(|r| **r == impulso_model::HybridRole::Synthesised)
            .count(),
        roles
            .roles()
            .iter()
            .filter(|r| **r == impulso_model::HybridRole::Adjusted)
            .count(),
    );
    let out = model.simulate_hybrid(prepared, moments, roles, weights)?;
    let n = out.objective.len().max(1) as f64;
    let line = format!(
        "hybrid (α = {}, β = {}, γ = {}; {n_synth} MTUs synthesised, {n_adjust} adjusted): mean \
         objective {:.4} per frame, {:.0} force evaluations per frame",
        weights.alpha,
        weights.beta,
        weights.gamma,
        out.objective.iter().sum::<f64>() / n,
        out.evaluations as f64 / n
    );
    Ok((out.output, line))
}
