//! Re-simulation: the optimal controls flown by the simulator's adaptive integrator.
//!
//! Each phase is integrated from the optimizer's initial state of that phase with the
//! library's Dormand–Prince 8(5,3) (`lvsim::sim::integrate::Dop853`, tight tolerances) on the
//! same model, the controls taken from the transcription's own control interpolant
//! ([`crate::refine::Sampler`]). The deviation of the integrated final state from the
//! optimizer's final state measures the transcription error of the solution — the check the
//! issue asks for and that no peer does automatically.

use lvsim::sim::integrate::{AdaptiveSettings, Dop853, FnSystem, integrate};
use nalgebra::SVector;

use crate::model::PointFunctions;
use crate::refine::Sampler;
use crate::three_dof::{StateForm, ThreeDofPhase, form_state, model_state};
use crate::transcription::PhaseTrajectory;

/// Relative tolerance of the re-simulation (far below any transcription error of interest).
pub const RESIM_RTOL: f64 = 1e-11;

/// Final-state deviation of one phase.
#[derive(Debug, Clone)]
pub struct PhaseDeviation {
    /// Phase name.
    pub phase: String,
    /// Simulated final state (the phase's state coordinates).
    pub simulated: Vec<f64>,
    /// Optimizer's final state.
    pub optimal: Vec<f64>,
    /// |Δr| of the CG position (m).
    pub position_m: f64,
    /// |Δv| of the Earth-relative velocity (m/s).
    pub velocity_m_s: f64,
    /// Δ propellant (kg).
    pub propellant_kg: f64,
    /// Error message if the integration failed.
    pub error: Option<String>,
}

/// Re-simulates every phase of a solution.
pub fn resimulate(
    models: &[ThreeDofPhase],
    points: &[&dyn PointFunctions],
    phases: &[PhaseTrajectory],
) -> Vec<PhaseDeviation> {
    phases
        .iter()
        .zip(models)
        .zip(points)
        .map(|((tr, m), pf)| one(m, *pf, tr))
        .collect()
}

fn one(m: &ThreeDofPhase, pf: &dyn PointFunctions, tr: &PhaseTrajectory) -> PhaseDeviation {
    let mut dev = PhaseDeviation {
        phase: tr.name.clone(),
        simulated: vec![],
        optimal: tr.states.last().cloned().unwrap_or_default(),
        position_m: f64::NAN,
        velocity_m_s: f64::NAN,
        propellant_kg: f64::NAN,
        error: None,
    };
    let x0m = model_state(&m.model, m.form, tr.t0, &tr.states[0]);
    let mut ecef = m.clone();
    ecef.form = StateForm::Ecef;
    let sampler = match Sampler::new(pf, tr) {
        Ok(s) => s,
        Err(e) => {
            dev.error = Some(e.to_string());
            return dev;
        }
    };
    let mut sys = FnSystem(|t: f64, x: &SVector<f64, 7>| {
        let u = sampler.at(t).1;
        match ecef.evaluate(t, x.as_slice(), &u) {
            Ok((dx, _)) => dx,
            Err(_) => SVector::<f64, 7>::from_element(f64::NAN),
        }
    });
    let x0 = SVector::<f64, 7>::from_fn(|i, _| x0m[i]);
    let settings = AdaptiveSettings::uniform(1e-9, RESIM_RTOL);
    let result = Dop853::<7>::new(settings)
        .map_err(|e| e.to_string())
        .and_then(|mut ig| {
            integrate(&mut ig, &mut sys, tr.t0, &x0, tr.tf, |_| {}).map_err(|e| e.to_string())
        });
    match result {
        Ok(xf) => {
            let of = model_state(&m.model, m.form, tr.tf, &dev.optimal);
            let d =
                |a: usize, b: usize| ((a..b).map(|i| (xf[i] - of[i]).powi(2)).sum::<f64>()).sqrt();
            dev.position_m = d(0, 3);
            dev.velocity_m_s = d(3, 6);
            dev.propellant_kg = xf[6] - of[6];
            dev.simulated = form_state(&m.model, m.form, tr.tf, xf.as_slice());
        }
        Err(e) => dev.error = Some(e),
    }
    dev
}
