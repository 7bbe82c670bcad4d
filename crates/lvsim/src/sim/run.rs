//! Running a mission: phases with end events, integration, sampled outputs, statuses.
//!
//! A [`Mission`] is a model choice (3-DOF or 6-DOF), an environment, an initial state and a
//! sequence of [`Phase`]s. Each phase has its own body configuration (stages, burning tank),
//! control law, integrator and end events; the first end event to fire ends the phase and
//! either starts the next one or stops the run. Outcomes are statuses ([`Status`]), not errors;
//! a run that fails part-way (model error, NaN, step underflow) keeps everything computed up to
//! the failure, which the caller writes out.
//!
//! **Output rows.** Rows are sampled at multiples of the output step (the integration stops at
//! each), plus one at every phase start and event. A row is one evaluation of the model at its
//! time and state, computing the signals the mission records (`Mission::output_signals`, all
//! by default) and what they read (`SignalPlan`: the geodetic, flight-path, aerodynamic and
//! Euler angles only for signals that read them; the other columns NaN). With the Adams
//! methods the step that reaches a sample ends with a derivative evaluation there; that
//! evaluation is made with the rows' output groups and handed to the row (`Sys::row_t`), so
//! the row costs no second evaluation — the row then shows the state the integrator reached,
//! before the quaternion's renormalization at the sample (a change at round-off level: 1e-11
//! relative in the benchmark cases, see `val_row_evaluation…`).

use nalgebra::SVector;

use super::dynamics::{
    AttitudeHold, BodyConfig, Controls, DynamicsError, Evaluation, MAX_RCS_THRUSTERS, OutputNeeds,
    SixDof, SixDofEuler, ThreeDof,
};
use super::integrate::{
    Adams, AdamsDense, AdaptiveSettings, DenseOutput, Direction, Dop853, Dop853Dense, Dopri5,
    Dopri5Dense, EventDetector, HermiteDense, IntegrateError, Integrator, OdeSystem, Outcome, Rk4,
    RunError, Stats, Step, integrate_to_event, integrate_to_event_adams,
};
use crate::env::environment::Environment;
use crate::kinematics::attitude::EulerAngles;
use crate::math::frames::{Body, Ned};
use crate::math::table::Table1;
use crate::math::{Quat, Vec3};
use crate::output::{Catalogue, RowMut, Rows, SignalId};
use crate::vehicle::aero::MAX_SURFACES;
use crate::vehicle::propulsion::Rcs;

/// Most end events per phase (the event detector's fixed size).
pub const MAX_EVENTS: usize = 8;

/// Which dynamics.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Point mass, attitude from (α, β, μ) controls.
    Three,
    /// Rigid body, quaternion attitude states (default).
    Six,
    /// Rigid body, 3-2-1 Euler-angle attitude states.
    SixEuler,
}

/// What a control schedule is tabulated against: time, or a quantity of the state alone (so
/// that a control never depends on itself).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ScheduleInput {
    /// Time since the phase start (s).
    PhaseTime,
    /// Mission time (s).
    Time,
    /// Altitude above the ellipsoid (m).
    Altitude,
    /// Earth-relative speed (m/s).
    Speed,
    /// Mach number (air-relative speed over the local speed of sound).
    Mach,
}

/// A control value: constant, or a table against a [`ScheduleInput`].
#[derive(Clone, Debug)]
pub enum Schedule {
    /// Constant.
    Constant(f64),
    /// Interpolated in a table of phase time (s).
    Table(Table1),
    /// Interpolated in a table of another input.
    TableOf(ScheduleInput, Table1),
}

/// The values schedules may be tabulated against, at one instant.
#[derive(Copy, Clone, Debug)]
pub struct ScheduleInputs {
    /// Phase time (s).
    pub t_phase: f64,
    /// Mission time (s).
    pub t: f64,
    /// Altitude (m), NaN when no schedule needs it.
    pub altitude: f64,
    /// Speed (m/s), NaN when not needed.
    pub speed: f64,
    /// Mach, NaN when not needed.
    pub mach: f64,
}

impl Schedule {
    fn at(&self, i: &ScheduleInputs) -> Result<f64, crate::math::table::TableError> {
        match self {
            Schedule::Constant(v) => Ok(*v),
            Schedule::Table(tb) => tb.eval1(i.t_phase),
            Schedule::TableOf(input, tb) => tb.eval1(match input {
                ScheduleInput::PhaseTime => i.t_phase,
                ScheduleInput::Time => i.t,
                ScheduleInput::Altitude => i.altitude,
                ScheduleInput::Speed => i.speed,
                ScheduleInput::Mach => i.mach,
            }),
        }
    }

    fn input(&self) -> Option<ScheduleInput> {
        match self {
            Schedule::TableOf(i, _) => Some(*i),
            _ => None,
        }
    }
}

/// A user control law for the API: called after the schedules with the schedule inputs (time,
/// and state quantities) and the scheduled controls, which it may change. It must be a pure
/// function of its inputs (the integrator evaluates it at trial states).
pub type ControlFn = std::sync::Arc<dyn Fn(&ScheduleInputs, &mut Controls<f64>) + Send + Sync>;

/// A user control law that also needs the state: altitude, speed and Mach are filled in for it.
#[derive(Clone)]
pub struct CustomLaw(pub ControlFn);

impl std::fmt::Debug for CustomLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("CustomLaw(<closure>)")
    }
}

/// The control law of a phase: schedules (SI, radians) for each command, and optionally a user
/// closure (API only) applied after them.
#[derive(Clone, Debug)]
pub struct ControlLaw {
    /// α (rad), 3-DOF.
    pub alpha: Schedule,
    /// β (rad), 3-DOF.
    pub beta: Schedule,
    /// μ (rad), 3-DOF.
    pub mu: Schedule,
    /// Throttle.
    pub throttle: Schedule,
    /// Gimbal pitch, yaw (rad).
    pub gimbal: [Schedule; 2],
    /// Commanded attitude: roll, pitch, yaw (rad) relative to NED (3-DOF: imposed instead of
    /// α, β, μ; 6-DOF: tracked by the attitude hold).
    pub euler: Option<[Schedule; 3]>,
    /// Surface deflections (rad) by the aerodynamic stage's surface index.
    pub deflection: Vec<(usize, Schedule)>,
    /// RCS duty cycles by thruster index (stage then thruster order of the phase's stages).
    pub rcs_duty: Vec<(usize, Schedule)>,
    /// External body moment about the CG (N·m), 6-DOF (e.g. an ideal RCS).
    pub moment_b: [Schedule; 3],
    /// A user closure refining the scheduled controls (API only; case files use schedules).
    pub custom: Option<CustomLaw>,
    /// The 6-DOF attitude hold's actuator (with `euler` or `hold_aero_angles`).
    pub hold: super::dynamics::AttitudeHold,
    /// 6-DOF: the attitude hold tracks `alpha`, `beta`, `mu` (`Controls::hold_aero_angles`).
    pub hold_aero_angles: bool,
}

/// The bit of a schedule input in the mask of inputs a control law needs.
fn input_bit(k: ScheduleInput) -> u8 {
    1 << (k as u8)
}

impl ControlLaw {
    /// All commands zero (coasting, zero attitude angles).
    pub fn coast() -> Self {
        let z = || Schedule::Constant(0.0);
        Self {
            alpha: z(),
            beta: z(),
            mu: z(),
            throttle: z(),
            gimbal: [z(), z()],
            euler: None,
            deflection: Vec::new(),
            rcs_duty: Vec::new(),
            moment_b: [z(), z(), z()],
            custom: None,
            hold: super::dynamics::AttitudeHold::IdealMoment,
            hold_aero_angles: false,
        }
    }

    fn schedules(&self) -> impl Iterator<Item = &Schedule> {
        [
            &self.alpha,
            &self.beta,
            &self.mu,
            &self.throttle,
            &self.gimbal[0],
            &self.gimbal[1],
        ]
        .into_iter()
        .chain(self.euler.iter().flatten())
        .chain(self.deflection.iter().map(|(_, s)| s))
        .chain(self.rcs_duty.iter().map(|(_, s)| s))
        .chain(self.moment_b.iter())
    }

    /// The schedule inputs at `(t, x)`: only what some schedule needs is computed (Mach needs
    /// an environment evaluation).
    fn inputs(&self, env: &Environment, t: f64, t_phase: f64, x: &[f64]) -> ScheduleInputs {
        let mut i = ScheduleInputs {
            t_phase,
            t,
            altitude: f64::NAN,
            speed: f64::NAN,
            mach: f64::NAN,
        };
        // A custom law may read any input: it gets them all. One pass over the schedules.
        let mask = if self.custom.is_some() {
            u8::MAX
        } else {
            self.schedules()
                .filter_map(Schedule::input)
                .fold(0u8, |m, k| m | input_bit(k))
        };
        let needs = |k: ScheduleInput| mask & input_bit(k) != 0;
        let r_e = Vec3::<crate::math::frames::Ecef>::new(x[0], x[1], x[2]);
        let v_n = Vec3::<Ned>::new(x[3], x[4], x[5]);
        if needs(ScheduleInput::Altitude) {
            i.altitude = crate::world::ellipsoid::GeodeticFix::altitude(&r_e, &env.ellipsoid);
        }
        if needs(ScheduleInput::Speed) {
            i.speed = v_n.norm();
        }
        if needs(ScheduleInput::Mach) {
            // A failed environment evaluation leaves NaN, which the table lookup reports.
            if let Ok(s) = env.evaluate(t, &r_e, None, &Vec3::zeros()) {
                i.mach = (v_n - s.wind_n).norm() / s.atmosphere.speed_of_sound;
            }
        }
        i
    }

    fn controls_at(
        &self,
        env: &Environment,
        t: f64,
        t_phase: f64,
        x: &[f64],
    ) -> Result<Controls<f64>, crate::math::table::TableError> {
        let i = self.inputs(env, t, t_phase, x);
        self.controls(&i)
    }

    fn controls(
        &self,
        inputs: &ScheduleInputs,
    ) -> Result<Controls<f64>, crate::math::table::TableError> {
        let t_phase = inputs.t_phase;
        let mut c = Controls::zero();
        c.alpha = self.alpha.at(inputs)?;
        c.beta = self.beta.at(inputs)?;
        c.mu = self.mu.at(inputs)?;
        c.throttle = self.throttle.at(inputs)?;
        c.burn_time_s = t_phase;
        c.gimbal = [self.gimbal[0].at(inputs)?, self.gimbal[1].at(inputs)?];
        for (k, sch) in &self.deflection {
            if let Some(d) = c.deflection.get_mut(*k) {
                *d = sch.at(inputs)?;
            }
        }
        c.moment_b = Vec3::new(
            self.moment_b[0].at(inputs)?,
            self.moment_b[1].at(inputs)?,
            self.moment_b[2].at(inputs)?,
        );
        if let Some([r, p, y]) = &self.euler {
            c.euler = Some(EulerAngles::new(
                r.at(inputs)?,
                p.at(inputs)?,
                y.at(inputs)?,
            ));
        }
        for (k, sch) in &self.rcs_duty {
            if let Some(d) = c.rcs_duty.get_mut(*k) {
                *d = sch.at(inputs)?;
            }
        }
        c.hold = self.hold;
        c.hold_aero_angles = self.hold_aero_angles;
        if let Some(CustomLaw(f)) = &self.custom {
            f(inputs, &mut c);
        }
        Ok(c)
    }
}

/// A quantity an end event watches.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum EventSignal {
    /// Time since the phase start (s).
    PhaseTime,
    /// Time since the mission start (s).
    Time,
    /// Altitude above the ellipsoid (m).
    Altitude,
    /// Earth-relative speed (m/s).
    Speed,
    /// Propellant in the burning tank (kg).
    Propellant,
    /// Any output signal, by its index in [`signal_names`] (e.g. `mach`, `qbar_Pa`,
    /// `pitch_deg`): evaluated through the model, as the outputs are.
    Signal(usize),
}

/// What happens when an end event fires.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum EndAction {
    /// Start the next phase (or stop with [`Status::Completed`] after the last).
    NextPhase,
    /// Stop the run with [`Status::Stopped`].
    Stop,
    /// Separate: the stages the next phase does not list fly on as the body of branch
    /// `branch` (its own phases), with the branch's separation Δv; this body goes on with its
    /// next phase.
    Separate {
        /// Index into [`Mission::branches`].
        branch: usize,
    },
}

/// A body that separates from the main body and flies its own phases.
#[derive(Clone, Debug)]
pub struct Branch {
    /// Name (output file `history_<name>.csv`).
    pub name: String,
    /// Velocity added to the separated body at separation, in the body axes of the stack (m/s).
    pub separation_dv_b: Vec3<Body>,
    /// Its phases.
    pub phases: Vec<Phase>,
}

/// An end event: `signal − threshold` crossing zero in `direction`.
#[derive(Clone, Debug)]
pub struct EndEvent {
    /// Name (for the summary).
    pub name: String,
    /// Watched quantity.
    pub signal: EventSignal,
    /// Threshold (SI).
    pub threshold: f64,
    /// Crossing direction.
    pub direction: Direction,
    /// Action.
    pub action: EndAction,
}

/// Integrator choice.
#[derive(Clone, Debug)]
pub enum IntegratorChoice {
    /// Fixed-step RK4 (s).
    Rk4 {
        /// Step (s).
        step_s: f64,
    },
    /// Fixed-step Adams–Bashforth 4 or Adams–Bashforth–Moulton 4 (PECE), started by RK4
    /// (`sim::integrate::Adams`).
    Adams {
        /// AB4 or ABM4.
        method: crate::sim::integrate::AdamsMethod,
        /// Step (s).
        step_s: f64,
    },
    /// Adaptive embedded pair with dense output.
    Adaptive {
        /// Dormand–Prince 5(4) or DOP853.
        method: AdaptiveMethod,
        /// Relative tolerance (all states).
        rtol: f64,
        /// Absolute tolerances per state group.
        atol: StateTolerances,
        /// Largest step (s).
        max_step_s: f64,
    },
}

/// The adaptive pairs a case can choose.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum AdaptiveMethod {
    /// Dormand–Prince 5(4).
    Dopri5,
    /// Dormand–Prince 8(5,3) (DOP853).
    Dop853,
}

/// Absolute tolerances per state group, each in the group's unit.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct StateTolerances {
    /// CG position r_E (m).
    pub position_m: f64,
    /// Velocity v_N (m/s).
    pub velocity_m_s: f64,
    /// Quaternion components (−), 6-DOF.
    pub quaternion: f64,
    /// Body rates (rad/s), 6-DOF.
    pub rate_rad_s: f64,
    /// Propellant mass (kg).
    pub mass_kg: f64,
}

impl StateTolerances {
    /// The same value for every group.
    pub fn uniform(a: f64) -> Self {
        Self {
            position_m: a,
            velocity_m_s: a,
            quaternion: a,
            rate_rad_s: a,
            mass_kg: a,
        }
    }

    /// The per-component vector for an `N`-state model (7: 3-DOF, 14: 6-DOF).
    fn vector<const N: usize>(&self) -> SVector<f64, N> {
        let mut v = SVector::<f64, N>::repeat(self.mass_kg);
        for i in 0..3.min(N) {
            v[i] = self.position_m;
        }
        for i in 3..6.min(N) {
            v[i] = self.velocity_m_s;
        }
        if N == 14 {
            for i in 6..10 {
                v[i] = self.quaternion;
            }
            for i in 10..13 {
                v[i] = self.rate_rad_s;
            }
        }
        v
    }
}

/// One phase.
#[derive(Clone, Debug)]
pub struct Phase {
    /// Name.
    pub name: String,
    /// Body configuration.
    pub body: BodyConfig,
    /// Controls.
    pub controls: ControlLaw,
    /// End events (at least one; at most [`MAX_EVENTS`] − 1, one slot is ground impact).
    pub ends: Vec<EndEvent>,
    /// Integrator.
    pub integrator: IntegratorChoice,
}

/// Initial state of the body.
#[derive(Copy, Clone, Debug)]
pub struct InitialState {
    /// CG position in ECEF (m).
    pub r_e: Vec3<crate::math::frames::Ecef>,
    /// Earth-relative velocity in NED (m/s).
    pub v_n: Vec3<Ned>,
    /// Attitude T_BN.
    pub q_bn: Quat<Ned, Body>,
    /// Body rates relative to inertial space, in B (rad/s).
    pub omega_bi_b: Vec3<Body>,
    /// Propellant in the first phase's burning tank (kg).
    pub m_prop_kg: f64,
}

impl InitialState {
    /// The 3-DOF state vector `[r_E, v_N, m_prop]` (layout of [`ThreeDof`]).
    pub fn state_3dof(&self) -> SVector<f64, 7> {
        let (r, v) = (&self.r_e, &self.v_n);
        SVector::from([r.x(), r.y(), r.z(), v.x(), v.y(), v.z(), self.m_prop_kg])
    }

    /// The 6-DOF state vector `[r_E, v_N, q_BN, ω_BI^B, m_prop]` (layout of [`SixDof`]).
    pub fn state_6dof(&self) -> SVector<f64, 14> {
        let (r, v, w) = (&self.r_e, &self.v_n, &self.omega_bi_b);
        let q = self.q_bn.components();
        SVector::from([
            r.x(),
            r.y(),
            r.z(),
            v.x(),
            v.y(),
            v.z(),
            q[0],
            q[1],
            q[2],
            q[3],
            w.x(),
            w.y(),
            w.z(),
            self.m_prop_kg,
        ])
    }

    /// The 6-DOF state vector with Euler angles `[r_E, v_N, Φ, Θ, Ψ, ω_BI^B, m_prop]`
    /// (layout of [`SixDofEuler`]).
    pub fn state_6dof_euler(&self) -> SVector<f64, 13> {
        let (r, v, w) = (&self.r_e, &self.v_n, &self.omega_bi_b);
        let e = EulerAngles::from_quat(&self.q_bn);
        SVector::from([
            r.x(),
            r.y(),
            r.z(),
            v.x(),
            v.y(),
            v.z(),
            e.roll,
            e.pitch,
            e.yaw,
            w.x(),
            w.y(),
            w.z(),
            self.m_prop_kg,
        ])
    }
}

/// A complete mission.
#[derive(Clone, Debug)]
pub struct Mission {
    /// Name.
    pub name: String,
    /// Model.
    pub dof: Dof,
    /// Environment.
    pub env: Environment,
    /// Initial state.
    pub initial: InitialState,
    /// Phases in order.
    pub phases: Vec<Phase>,
    /// Bodies that separate from the main body.
    pub branches: Vec<Branch>,
    /// Output sampling interval (s), independent of the integration step.
    pub output_step_s: f64,
    /// Signals recorded in the rows and written to the CSV histories (`None`: all); checked
    /// against the catalogue. With a selection only these are computed: the rows' other
    /// columns (built-in and component signals) are NaN.
    pub output_signals: Option<Vec<String>>,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// The last phase ended by a `NextPhase` event.
    Completed,
    /// A `Stop` event fired.
    Stopped {
        /// Event name.
        event: String,
    },
    /// The altitude fell through zero.
    GroundImpact,
    /// The run failed; everything up to `t` was kept.
    Failed {
        /// Last good time (s).
        t: f64,
        /// What happened.
        reason: String,
    },
}

/// One event occurrence.
#[derive(Clone, Debug, PartialEq)]
pub struct EventRecord {
    /// Phase name.
    pub phase: String,
    /// Event name.
    pub event: String,
    /// Mission time (s).
    pub t: f64,
}

/// The result of a run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Signal names (with units), column order of `rows`.
    pub catalogue: Catalogue,
    /// Sampled outputs (NaN in the columns `Mission::output_signals` leaves out).
    pub rows: Rows,
    /// Events that fired.
    pub events: Vec<EventRecord>,
    /// Final status.
    pub status: Status,
    /// Final time (s).
    pub t_final: f64,
    /// Accepted integration steps.
    pub steps: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
    /// Histories of the separated bodies, by branch name.
    pub branches: Vec<(String, RunResult)>,
}

/// Output signal ids.
struct Signals {
    ids: Vec<SignalId>,
    /// Whether `ids` are `0, 1, …` (the catalogue registers [`SIGNALS`] first): a row's
    /// built-in signals are then copied as one block.
    ids_leading: bool,
    /// `delta_<surface>_deg`: surface name and id (the aerodynamic components' signals), of
    /// those recorded.
    surfaces: Vec<(String, SignalId)>,
    /// `<tank>_propellant_kg`: tank name and id (the tanks' signals), of those recorded.
    tanks: Vec<(String, SignalId)>,
    /// The built-in signals recorded and what computing them takes.
    plan: SignalPlan,
}

/// Which built-in signals ([`SIGNALS`]) an evaluation computes, and the work that takes: the
/// groups of the model's evaluation they read ([`OutputNeeds`]) and whether the Euler angles
/// are formed. Made once per run (for the rows, from `Mission::output_signals`) and per
/// event on a catalogue signal; the signals outside it are NaN.
#[derive(Clone, Debug, PartialEq)]
struct SignalPlan {
    /// Indices into [`SIGNALS`] of the signals computed (`None`: all).
    selected: Option<Vec<usize>>,
    /// The evaluation's output groups they read.
    needs: OutputNeeds,
    /// Whether they include a 3-2-1 Euler angle (`roll_deg`, `pitch_deg`, `yaw_deg`).
    euler: bool,
}

impl SignalPlan {
    /// Every signal.
    fn all() -> Self {
        Self {
            selected: None,
            needs: OutputNeeds::ALL,
            euler: true,
        }
    }

    /// The signals of `indices` (into [`SIGNALS`]; others ignored).
    fn of(indices: impl IntoIterator<Item = usize>) -> Self {
        let mut selected: Vec<usize> = indices.into_iter().filter(|k| *k < SIGNALS.len()).collect();
        selected.sort_unstable();
        selected.dedup();
        let mut needs = OutputNeeds::NONE;
        let mut euler = false;
        for &k in &selected {
            let (n, e) = signal_needs(SIGNALS[k]);
            needs = needs.union(n);
            euler |= e;
        }
        Self {
            selected: Some(selected),
            needs,
            euler,
        }
    }

    /// The plan of the built-in signals among `names` (`None`: all).
    fn of_names(names: Option<&[String]>) -> Self {
        match names {
            None => Self::all(),
            Some(names) => Self::of(names.iter().filter_map(|n| signal_index(n))),
        }
    }
}

/// What the built-in signal `name` reads beyond the state and the quantities every
/// evaluation has (altitude, mass, forces, wind, gimbal): the groups of the model's
/// evaluation, and whether the Euler angles. One arm per signal that needs anything, in
/// [`SIGNALS`] order (the rest read only what is always there).
fn signal_needs(name: &str) -> (OutputNeeds, bool) {
    let n = OutputNeeds::NONE;
    match name {
        "latitude_deg" | "longitude_deg" => (OutputNeeds { lat_lon: true, ..n }, false),
        "speed_m_s" | "flight_path_angle_deg" | "heading_deg" => (
            OutputNeeds {
                flight_path: true,
                ..n
            },
            false,
        ),
        "airspeed_m_s" => (
            OutputNeeds {
                airspeed: true,
                ..n
            },
            false,
        ),
        "mach" | "qbar_Pa" => (
            OutputNeeds {
                airspeed: true,
                air: true,
                ..n
            },
            false,
        ),
        "alpha_deg" | "beta_deg" => (
            OutputNeeds {
                aero_angles: true,
                ..n
            },
            false,
        ),
        "roll_deg" | "pitch_deg" | "yaw_deg" => (n, true),
        "density_kg_m3" | "speed_of_sound_m_s" => (OutputNeeds { air: true, ..n }, false),
        _ => (n, false),
    }
}

const SIGNALS: [&str; 40] = [
    "time_s",
    "phase_index",
    "ecef_x_m",
    "ecef_y_m",
    "ecef_z_m",
    "latitude_deg",
    "longitude_deg",
    "altitude_m",
    "v_north_m_s",
    "v_east_m_s",
    "v_down_m_s",
    "speed_m_s",
    "flight_path_angle_deg",
    "heading_deg",
    "airspeed_m_s",
    "mach",
    "qbar_Pa",
    "alpha_deg",
    "beta_deg",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "p_deg_s",
    "q_deg_s",
    "r_deg_s",
    "mass_kg",
    "propellant_kg",
    "thrust_N",
    "gravitation_m_s2",
    "density_kg_m3",
    "speed_of_sound_m_s",
    "CD",
    "CL",
    "CY",
    "gimbal_pitch_deg",
    "gimbal_yaw_deg",
    "wind_north_m_s",
    "wind_east_m_s",
    "wind_down_m_s",
    "rcs_mass_flow_kg_s",
];

fn catalogue(mission: &Mission) -> (Catalogue, Signals) {
    let mut c = Catalogue::new();
    let ids: Vec<SignalId> = SIGNALS
        .iter()
        .map(|n| c.register(n).unwrap_or(SignalId(usize::MAX)))
        .collect();
    // Component signals: every surface of every aerodynamic database flown, every tank.
    let mut surfaces: Vec<(String, SignalId)> = Vec::new();
    let mut tanks: Vec<(String, SignalId)> = Vec::new();
    let recorded = |name: &str| {
        mission
            .output_signals
            .as_ref()
            .is_none_or(|sel| sel.iter().any(|s| s == name))
    };
    for p in mission
        .phases
        .iter()
        .chain(mission.branches.iter().flat_map(|b| b.phases.iter()))
    {
        for st in &p.body.stages {
            if let Some(crate::vehicle::aero::AeroModel::BuildUp(db)) = &st.aero {
                for surf in &db.surfaces {
                    if !surfaces.iter().any(|(n, _)| n == &surf.name)
                        && let Ok(id) = c.register(&format!("delta_{}_deg", surf.name))
                    {
                        surfaces.push((surf.name.clone(), id));
                    }
                }
            }
            for t in &st.tanks {
                if !tanks.iter().any(|(n, _)| n == &t.tank.name)
                    && let Ok(id) = c.register(&format!("{}_propellant_kg", t.tank.name))
                {
                    tanks.push((t.tank.name.clone(), id));
                }
            }
        }
    }
    let ids_leading = ids.iter().enumerate().all(|(k, id)| id.0 == k);
    // Registered for every component (the columns exist), recorded only when selected.
    let names = c.names();
    surfaces.retain(|(_, id)| recorded(&names[id.0]));
    tanks.retain(|(_, id)| recorded(&names[id.0]));
    let plan = SignalPlan::of_names(mission.output_signals.as_deref());
    (
        c,
        Signals {
            ids,
            ids_leading,
            surfaces,
            tanks,
            plan,
        },
    )
}

/// Errors of one derivative call inside the runner.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    /// Dynamics failed.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// A control schedule was queried out of its range.
    #[error("control schedule: {0}")]
    Controls(#[from] crate::math::table::TableError),
}

/// A phase's ODE system: a model, its control law and the held turbulence sample.
struct Sys<'a, M, const N: usize> {
    model: &'a M,
    law: &'a ControlLaw,
    t_phase0: f64,
    /// Turbulence velocity held over the current step (N, m/s), shared with the runner.
    gust_n: &'a std::cell::Cell<Vec3<Ned>>,
    /// The controls when every schedule is a constant and there is no custom law: then they
    /// depend on time only through `burn_time_s` (= phase time), set per evaluation (with
    /// the held gust and RCS duty cycles); and the law's own duty cycles.
    constant: Option<(Controls, [f64; MAX_RCS_THRUSTERS])>,
    /// Altitude of the last evaluation, for the event functions.
    alt_cache: &'a AltitudeCache,
    /// RCS duty cycles held over the current step by the RCS attitude hold (replacing the
    /// law's), shared with the runner.
    rcs_held: &'a std::cell::Cell<Option<[f64; MAX_RCS_THRUSTERS]>>,
    /// Whether the phase flies the RCS attitude hold, the only case in which `rcs_held` is
    /// ever set (so that the other phases do not copy it per evaluation).
    rcs_hold: bool,
    /// The time of the next output row (NaN: none announced). A derivative evaluated at this
    /// time makes the full evaluation (whose derivative is bitwise that of the integrator's
    /// `rates`) and keeps it in `row_stash`: an integrator whose last evaluation of a step is
    /// at the step's end (the Adams methods) then hands the row its evaluation, and the row
    /// costs no second evaluation of the model.
    row_t: f64,
    /// The evaluation made at `row_t` (of the output groups the rows need), with the time
    /// and state it was made at.
    row_stash: Option<(f64, SVector<f64, N>, Evaluation)>,
    /// The output groups of the evaluation at `row_t` (those of the rows' [`SignalPlan`]).
    row_needs: OutputNeeds,
}

impl<'a, M, const N: usize> Sys<'a, M, N> {
    fn new(
        model: &'a M,
        law: &'a ControlLaw,
        t_phase0: f64,
        gust_n: &'a std::cell::Cell<Vec3<Ned>>,
        alt_cache: &'a AltitudeCache,
        rcs_held: &'a std::cell::Cell<Option<[f64; MAX_RCS_THRUSTERS]>>,
        row_needs: OutputNeeds,
    ) -> Self {
        let all_constant =
            law.custom.is_none() && law.schedules().all(|s| matches!(s, Schedule::Constant(_)));
        let nan = ScheduleInputs {
            t_phase: f64::NAN,
            t: f64::NAN,
            altitude: f64::NAN,
            speed: f64::NAN,
            mach: f64::NAN,
        };
        let constant = if all_constant {
            law.controls(&nan).ok().map(|c| (c, c.rcs_duty))
        } else {
            None
        };
        Self {
            model,
            law,
            t_phase0,
            gust_n,
            constant,
            alt_cache,
            rcs_held,
            rcs_hold: law.hold == AttitudeHold::Rcs,
            row_t: f64::NAN,
            row_stash: None,
            row_needs,
        }
    }

    /// The evaluation kept for a row at `(t, x)` (see `row_t`), if one was made there; read
    /// in place (not moved out of the stash), and handed out once: the stash is spent by
    /// the call either way (its time becomes NaN, which matches no time).
    fn take_row_evaluation(&mut self, t: f64, x: &SVector<f64, N>) -> Option<&Evaluation> {
        let (ts, xs, ev) = self.row_stash.as_mut()?;
        let same = ts.to_bits() == t.to_bits() && super::integrate::same_bits(xs, x);
        *ts = f64::NAN;
        same.then_some(&*ev)
    }
}

impl<const N: usize, M: Model<N>> OdeSystem<N> for Sys<'_, M, N> {
    type Error = StepError;
    #[inline(always)]
    fn derivative(&mut self, t: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, StepError> {
        let scheduled;
        let c = match &mut self.constant {
            // Updated in place (no copy of the controls per evaluation): only these fields vary.
            Some((c, law_duty)) => {
                c.burn_time_s = t - self.t_phase0;
                c.gust_n = self.gust_n.get();
                if self.rcs_hold {
                    c.rcs_duty = self.rcs_held.get().unwrap_or(*law_duty);
                }
                &*c
            }
            None => {
                let mut c =
                    self.law
                        .controls_at(self.model.env(), t, t - self.t_phase0, x.as_slice())?;
                c.gust_n = self.gust_n.get();
                if self.rcs_hold
                    && let Some(d) = self.rcs_held.get()
                {
                    c.rcs_duty = d;
                }
                scheduled = c;
                &scheduled
            }
        };
        if t.to_bits() == self.row_t.to_bits() {
            let (dx, ev) = self.model.evaluate_outputs(t, x, c, self.row_needs)?;
            self.alt_cache.set(x.as_slice(), ev.alt);
            self.row_stash = Some((t, *x, ev));
            return Ok(dx);
        }
        let (dx, alt) = self.model.rates(t, x, c)?;
        self.alt_cache.set(x.as_slice(), alt);
        Ok(dx)
    }
}

impl Model<13> for SixDofEuler {
    fn evaluate(
        &self,
        t: f64,
        x: &SVector<f64, 13>,
        c: &Controls,
    ) -> Result<(SVector<f64, 13>, Evaluation), DynamicsError> {
        SixDofEuler::evaluate(self, t, x, c)
    }
    fn hold_deflections(
        &self,
        t: f64,
        x: &SVector<f64, 13>,
        c: &Controls,
    ) -> Result<Option<[f64; MAX_SURFACES]>, DynamicsError> {
        SixDofEuler::hold_deflections(self, t, x, c)
    }
    fn euler(&self, x: &SVector<f64, 13>, _ev: &Evaluation) -> EulerAngles {
        EulerAngles::new(x[6], x[7], x[8])
    }
    fn body_rates(x: &SVector<f64, 13>) -> Vec3<Body> {
        Vec3::new(x[9], x[10], x[11])
    }
    fn propellant(x: &SVector<f64, 13>) -> f64 {
        x[12]
    }
    fn set_propellant(x: &mut SVector<f64, 13>, m: f64) {
        x[12] = m;
    }
    fn normalize(_x: &mut SVector<f64, 13>) {}
    fn env(&self) -> &Environment {
        &self.0.env
    }
}

/// Common view of the models (3-DOF, 6-DOF quaternion, 6-DOF Euler) for the runner.
trait Model<const N: usize> {
    fn evaluate(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        c: &Controls,
    ) -> Result<(SVector<f64, N>, Evaluation), DynamicsError>;
    /// As `evaluate` (bitwise the same derivative and the same values computed), with the
    /// output groups outside `needs` allowed to be NaN (`SixDof::evaluate_outputs`); by
    /// default all are computed.
    fn evaluate_outputs(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        c: &Controls,
        _needs: OutputNeeds,
    ) -> Result<(SVector<f64, N>, Evaluation), DynamicsError> {
        self.evaluate(t, x, c)
    }
    /// The derivative for the integrator (bitwise that of `evaluate`) and the geodetic
    /// altitude (m) of the evaluation: all the integrator needs, so the evaluation record
    /// (`SixDof::evaluate_rates`) is not moved out of the model.
    fn rates(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        c: &Controls,
    ) -> Result<(SVector<f64, N>, f64), DynamicsError> {
        self.evaluate(t, x, c).map(|(dx, ev)| (dx, ev.alt))
    }
    /// The moment the attitude hold asks of an RCS (`SixDof::hold_moment_request`); `None`
    /// for models without rotational dynamics or without a commanded attitude.
    fn hold_moment_request(
        &self,
        _t: f64,
        _x: &SVector<f64, N>,
        _c: &Controls,
    ) -> Result<Option<Vec3<Body>>, DynamicsError> {
        Ok(None)
    }
    /// The surface deflections the surface attitude hold steers (`SixDof::hold_deflections`);
    /// `None` where the commanded ones are flown.
    fn hold_deflections(
        &self,
        _t: f64,
        _x: &SVector<f64, N>,
        _c: &Controls,
    ) -> Result<Option<[f64; MAX_SURFACES]>, DynamicsError> {
        Ok(None)
    }
    /// The 3-2-1 Euler angles of T_BN.
    fn euler(&self, x: &SVector<f64, N>, ev: &Evaluation) -> EulerAngles;
    /// The inertial body rates (rad/s; NaN where they are not states).
    fn body_rates(x: &SVector<f64, N>) -> Vec3<Body>;
    fn propellant(x: &SVector<f64, N>) -> f64;
    fn set_propellant(x: &mut SVector<f64, N>, m: f64);
    fn normalize(x: &mut SVector<f64, N>);
    fn env(&self) -> &Environment;
}

impl Model<7> for ThreeDof {
    fn evaluate(
        &self,
        t: f64,
        x: &SVector<f64, 7>,
        c: &Controls,
    ) -> Result<(SVector<f64, 7>, Evaluation), DynamicsError> {
        ThreeDof::evaluate(self, t, x, c)
    }
    fn rates(
        &self,
        t: f64,
        x: &SVector<f64, 7>,
        c: &Controls,
    ) -> Result<(SVector<f64, 7>, f64), DynamicsError> {
        ThreeDof::evaluate_rates(self, t, x, c).map(|(dx, ev)| (dx, ev.alt))
    }
    fn euler(&self, _x: &SVector<f64, 7>, ev: &Evaluation) -> EulerAngles {
        // The imposed attitude.
        EulerAngles::from_rotation(&ev.t_bn)
    }
    fn body_rates(_x: &SVector<f64, 7>) -> Vec3<Body> {
        // Rates are not states of the point-mass model.
        Vec3::new(f64::NAN, f64::NAN, f64::NAN)
    }
    fn propellant(x: &SVector<f64, 7>) -> f64 {
        x[6]
    }
    fn set_propellant(x: &mut SVector<f64, 7>, m: f64) {
        x[6] = m;
    }
    fn normalize(_x: &mut SVector<f64, 7>) {}
    fn env(&self) -> &Environment {
        &self.env
    }
}

impl Model<14> for SixDof {
    fn evaluate(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        c: &Controls,
    ) -> Result<(SVector<f64, 14>, Evaluation), DynamicsError> {
        SixDof::evaluate(self, t, x, c)
    }
    fn evaluate_outputs(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        c: &Controls,
        needs: OutputNeeds,
    ) -> Result<(SVector<f64, 14>, Evaluation), DynamicsError> {
        SixDof::evaluate_outputs(self, t, x, c, needs)
    }
    fn rates(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        c: &Controls,
    ) -> Result<(SVector<f64, 14>, f64), DynamicsError> {
        SixDof::rates_with_altitude(self, t, x, c)
    }
    fn hold_moment_request(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        c: &Controls,
    ) -> Result<Option<Vec3<Body>>, DynamicsError> {
        SixDof::hold_moment_request(self, t, x, c)
    }
    fn hold_deflections(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        c: &Controls,
    ) -> Result<Option<[f64; MAX_SURFACES]>, DynamicsError> {
        SixDof::hold_deflections(self, t, x, c)
    }
    fn euler(&self, x: &SVector<f64, 14>, _ev: &Evaluation) -> EulerAngles {
        let q = Quat::<Ned, Body>::from_components_unchecked([x[6], x[7], x[8], x[9]]);
        EulerAngles::from_quat(&q)
    }
    fn body_rates(x: &SVector<f64, 14>) -> Vec3<Body> {
        Vec3::new(x[10], x[11], x[12])
    }
    fn propellant(x: &SVector<f64, 14>) -> f64 {
        x[13]
    }
    fn set_propellant(x: &mut SVector<f64, 14>, m: f64) {
        x[13] = m;
    }
    fn normalize(x: &mut SVector<f64, 14>) {
        // Projection onto |q| = 1 (eq. 17) after each accepted step.
        let n = (x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]).sqrt();
        if n > 0.0 && n.is_finite() {
            for i in 6..10 {
                x[i] /= n;
            }
        }
    }
    fn env(&self) -> &Environment {
        &self.env
    }
}

#[inline(always)]
fn event_value(
    signal: EventSignal,
    t: f64,
    t_phase0: f64,
    x: &[f64],
    env: &Environment,
    prop_index: usize,
    alt_cache: &AltitudeCache,
) -> f64 {
    match signal {
        EventSignal::PhaseTime => t - t_phase0,
        EventSignal::Time => t,
        EventSignal::Altitude => {
            let r_e = Vec3::<crate::math::frames::Ecef>::new(x[0], x[1], x[2]);
            alt_cache.get(&r_e).unwrap_or_else(|| {
                crate::world::ellipsoid::GeodeticFix::altitude(&r_e, &env.ellipsoid)
            })
        }
        EventSignal::Speed => Vec3::<Ned>::new(x[3], x[4], x[5]).norm(),
        EventSignal::Propellant => x[prop_index],
        // Evaluated by the caller through the model.
        EventSignal::Signal(_) => f64::NAN,
    }
}

/// The geodetic altitude of the last derivative evaluation, keyed by the bits of its ECEF
/// position: the event functions (ground impact) are evaluated at the step end, where the
/// integrators have just evaluated the derivative, so the conversion is not repeated. Exact:
/// a hit only for bitwise the same position, and `GeodeticFix::altitude` gives bitwise the
/// altitude of `GeodeticFix::from_ecef` (tested in val_geodesy).
#[derive(Default)]
struct AltitudeCache(std::cell::Cell<Option<([u64; 3], f64)>>);

impl AltitudeCache {
    fn key(r_e: &Vec3<crate::math::frames::Ecef>) -> [u64; 3] {
        [r_e.x().to_bits(), r_e.y().to_bits(), r_e.z().to_bits()]
    }
    #[inline(always)]
    fn get(&self, r_e: &Vec3<crate::math::frames::Ecef>) -> Option<f64> {
        self.0
            .get()
            .and_then(|(k, alt)| (k == Self::key(r_e)).then_some(alt))
    }
    fn set(&self, x: &[f64], alt: f64) {
        let r_e = Vec3::<crate::math::frames::Ecef>::new(x[0], x[1], x[2]);
        self.0.set(Some((Self::key(&r_e), alt)));
    }
}

/// Index of an output signal by name (for events on any signal).
pub fn signal_index(name: &str) -> Option<usize> {
    SIGNALS.iter().position(|n| *n == name)
}

/// Names of all output signals, in column order.
pub fn signal_names() -> &'static [&'static str] {
    &SIGNALS
}

/// The output signals of `plan` at `(t, x)` in [`SIGNALS`] order (the others may be NaN): one
/// evaluation of the model, shared by the outputs and by events on any signal.
#[allow(clippy::too_many_arguments)]
fn signal_values<const N: usize, M: Model<N>>(
    m: &M,
    law: &ControlLaw,
    t: f64,
    t_phase0: f64,
    phase: usize,
    x: &SVector<f64, N>,
    gust_n: Vec3<Ned>,
    rcs_duty: Option<[f64; MAX_RCS_THRUSTERS]>,
    plan: &SignalPlan,
) -> Result<[f64; SIGNALS.len()], StepError> {
    let mut c = law.controls_at(m.env(), t, t - t_phase0, x.as_slice())?;
    c.gust_n = gust_n;
    if let Some(d) = rcs_duty {
        c.rcs_duty = d;
    }
    let (_, ev) = m.evaluate_outputs(t, x, &c, plan.needs)?;
    Ok(signals_of_evaluation(m, t, phase, x, &ev, plan.euler))
}

/// The output signals of an evaluation `ev` of the model at `(t, x)` (see [`signal_values`]);
/// the Euler angles only with `euler` (else NaN), the others from what `ev` holds.
#[inline]
fn signals_of_evaluation<const N: usize, M: Model<N>>(
    m: &M,
    t: f64,
    phase: usize,
    x: &SVector<f64, N>,
    ev: &Evaluation,
    euler: bool,
) -> [f64; SIGNALS.len()] {
    let e = if euler {
        m.euler(x, ev)
    } else {
        EulerAngles::new(f64::NAN, f64::NAN, f64::NAN)
    };
    let w = M::body_rates(x);
    [
        t,
        phase as f64,
        x[0],
        x[1],
        x[2],
        ev.lat.to_degrees(),
        ev.lon.to_degrees(),
        ev.alt,
        x[3],
        x[4],
        x[5],
        ev.flight_path.speed,
        ev.flight_path.gamma.to_degrees(),
        ev.flight_path.chi.to_degrees(),
        ev.aero_angles.airspeed,
        ev.mach,
        ev.qbar,
        ev.aero_angles.alpha.to_degrees(),
        ev.aero_angles.beta.to_degrees(),
        e.roll.to_degrees(),
        e.pitch.to_degrees(),
        e.yaw.to_degrees(),
        w.x().to_degrees(),
        w.y().to_degrees(),
        w.z().to_degrees(),
        ev.mass,
        M::propellant(x),
        ev.thrust_b.norm(),
        ev.gravitation_n.norm(),
        ev.atmosphere.density,
        ev.atmosphere.speed_of_sound,
        ev.coefficients[0],
        ev.coefficients[2],
        ev.coefficients[1],
        ev.gimbal[0].to_degrees(),
        ev.gimbal[1].to_degrees(),
        ev.wind_n.x(),
        ev.wind_n.y(),
        ev.wind_n.z(),
        ev.rcs_mass_flow,
    ]
}

/// What the component signals of a row need besides the state: the phase's body, the tank
/// loads carried across phases and the name of the burning tank.
struct RowContext<'a> {
    body: &'a BodyConfig,
    loads: &'a [(String, f64)],
    burning: Option<&'a str>,
    /// The held turbulence sample.
    gust_n: Vec3<Ned>,
    /// RCS duty cycles held by the RCS attitude hold over the current step.
    rcs_duty: Option<[f64; MAX_RCS_THRUSTERS]>,
}

/// Appends the row at `(t, x)` to `rows` (nothing on an error): the signals of `sig.plan`, the
/// other built-in columns NaN; `evaluated`, the evaluation already made there, must hold the
/// plan's output groups.
fn write_row<const N: usize, M: Model<N>>(
    rows: &mut Rows,
    m: &M,
    sig: &Signals,
    law: &ControlLaw,
    t: f64,
    t_phase0: f64,
    phase: usize,
    x: &SVector<f64, N>,
    ctx: &RowContext<'_>,
    evaluated: Option<&Evaluation>,
) -> Result<(), StepError> {
    let v = match evaluated {
        Some(ev) => signals_of_evaluation(m, t, phase, x, ev, sig.plan.euler),
        None => signal_values(
            m,
            law,
            t,
            t_phase0,
            phase,
            x,
            ctx.gust_n,
            ctx.rcs_duty,
            &sig.plan,
        )?,
    };
    let mut r = match &sig.plan.selected {
        None if sig.ids_leading => rows.push_leading(&v),
        None => {
            let mut r = rows.push();
            for (id, val) in sig.ids.iter().zip(&v) {
                r.set(*id, *val);
            }
            r
        }
        Some(selected) => {
            let mut r = rows.push();
            for &k in selected {
                r.set(sig.ids[k], v[k]);
            }
            r
        }
    };
    if !sig.surfaces.is_empty()
        && let Err(e) = surface_columns(m, sig, law, t, t_phase0, x, ctx, &mut r)
    {
        rows.pop();
        return Err(e);
    }
    for (name, id) in &sig.tanks {
        let attached = ctx
            .body
            .stages
            .iter()
            .any(|s| s.tanks.iter().any(|t| &t.tank.name == name));
        let v = if !attached {
            f64::NAN
        } else if ctx.burning == Some(name.as_str()) {
            M::propellant(x)
        } else {
            ctx.loads
                .iter()
                .find(|(n, _)| n == name)
                .map_or(f64::NAN, |(_, m)| *m)
        };
        r.set(*id, v);
    }
    Ok(())
}

/// The surface deflections of a row as flown (commanded, or steered by the surface attitude
/// hold; limited by the surface's stops); NaN for surfaces of databases not flying in this
/// phase.
#[allow(clippy::too_many_arguments)]
fn surface_columns<const N: usize, M: Model<N>>(
    m: &M,
    sig: &Signals,
    law: &ControlLaw,
    t: f64,
    t_phase0: f64,
    x: &SVector<f64, N>,
    ctx: &RowContext<'_>,
    r: &mut RowMut<'_>,
) -> Result<(), StepError> {
    let mut c = law.controls_at(m.env(), t, t - t_phase0, x.as_slice())?;
    if c.hold == AttitudeHold::Surfaces {
        c.gust_n = ctx.gust_n;
        if let Some(d) = ctx.rcs_duty {
            c.rcs_duty = d;
        }
        if let Some(d) = m.hold_deflections(t, x, &c)? {
            c.deflection = d;
        }
    }
    let db = ctx
        .body
        .aero_stage
        .and_then(|k| ctx.body.stages.get(k))
        .and_then(|s| match &s.aero {
            Some(crate::vehicle::aero::AeroModel::BuildUp(db)) => Some(db),
            _ => None,
        });
    for (name, id) in &sig.surfaces {
        let v = db
            .and_then(|db| {
                db.surface_index(name)
                    .map(|k| db.surfaces[k].limit(c.deflection[k]).to_degrees())
            })
            .unwrap_or(f64::NAN);
        r.set(*id, v);
    }
    Ok(())
}

/// The integrator of a phase (static dispatch over the methods a case file can choose).
enum AnyIntegrator<const N: usize> {
    Rk4(Rk4<N>),
    Adams(Adams<N>),
    Dopri5(Box<Dopri5<N>>),
    Dop853(Box<Dop853<N>>),
}

/// Dense output of [`AnyIntegrator`]. Copied per step by the integrator interface; the DOP853
/// variant's size (its 8 interpolation vectors) is what a DOP853 step carries anyway.
#[derive(Copy, Clone, Debug)]
#[allow(clippy::large_enum_variant)]
enum AnyDense<const N: usize> {
    Rk4(HermiteDense<N>),
    Adams(AdamsDense<N>),
    Dopri5(Dopri5Dense<N>),
    Dop853(Dop853Dense<N>),
}

impl<const N: usize> DenseOutput<N> for AnyDense<N> {
    fn t0(&self) -> f64 {
        match self {
            AnyDense::Rk4(d) => d.t0(),
            AnyDense::Adams(d) => d.t0(),
            AnyDense::Dopri5(d) => d.t0(),
            AnyDense::Dop853(d) => d.t0(),
        }
    }
    fn t1(&self) -> f64 {
        match self {
            AnyDense::Rk4(d) => d.t1(),
            AnyDense::Adams(d) => d.t1(),
            AnyDense::Dopri5(d) => d.t1(),
            AnyDense::Dop853(d) => d.t1(),
        }
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        match self {
            AnyDense::Rk4(d) => d.eval(t),
            AnyDense::Adams(d) => d.eval(t),
            AnyDense::Dopri5(d) => d.eval(t),
            AnyDense::Dop853(d) => d.eval(t),
        }
    }
}

fn remap<const N: usize, D>(
    s: Step<N, D>,
    f: impl FnOnce(D) -> AnyDense<N>,
) -> Step<N, AnyDense<N>> {
    Step {
        t0: s.t0,
        h: s.h,
        t1: s.t1,
        x0: s.x0,
        x1: s.x1,
        dense: f(s.dense),
    }
}

impl<const N: usize> Integrator<N> for AnyIntegrator<N> {
    type Dense = AnyDense<N>;
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &SVector<f64, N>,
        t_end: f64,
    ) -> Result<Step<N, AnyDense<N>>, IntegrateError<S::Error, N>> {
        match self {
            AnyIntegrator::Rk4(i) => i.step(sys, t, x, t_end).map(|s| remap(s, AnyDense::Rk4)),
            AnyIntegrator::Adams(i) => i.step(sys, t, x, t_end).map(|s| remap(s, AnyDense::Adams)),
            AnyIntegrator::Dopri5(i) => {
                i.step(sys, t, x, t_end).map(|s| remap(s, AnyDense::Dopri5))
            }
            AnyIntegrator::Dop853(i) => {
                i.step(sys, t, x, t_end).map(|s| remap(s, AnyDense::Dop853))
            }
        }
    }
    fn reset(&mut self) {
        match self {
            AnyIntegrator::Rk4(i) => i.reset(),
            AnyIntegrator::Adams(i) => i.reset(),
            AnyIntegrator::Dopri5(i) => i.reset(),
            AnyIntegrator::Dop853(i) => i.reset(),
        }
    }
    fn stats(&self) -> Stats {
        match self {
            AnyIntegrator::Rk4(i) => i.stats(),
            AnyIntegrator::Adams(i) => i.stats(),
            AnyIntegrator::Dopri5(i) => i.stats(),
            AnyIntegrator::Dop853(i) => i.stats(),
        }
    }
    fn projected(&mut self, t: f64, x: &SVector<f64, N>) {
        if let AnyIntegrator::Adams(i) = self {
            i.projected(t, x);
        }
    }
}

impl<const N: usize> AnyIntegrator<N> {
    fn new(choice: &IntegratorChoice) -> Result<Self, String> {
        match choice {
            IntegratorChoice::Rk4 { step_s } => Rk4::new(*step_s)
                .map(AnyIntegrator::Rk4)
                .map_err(|e| e.to_string()),
            IntegratorChoice::Adams { method, step_s } => Adams::new(*method, *step_s)
                .map(AnyIntegrator::Adams)
                .map_err(|e| e.to_string()),
            IntegratorChoice::Adaptive {
                method,
                rtol,
                atol,
                max_step_s,
            } => {
                let mut s = AdaptiveSettings::<N>::new(atol.vector::<N>(), SVector::repeat(*rtol));
                s.h_max = *max_step_s;
                match method {
                    AdaptiveMethod::Dopri5 => Dopri5::new(s)
                        .map(|i| AnyIntegrator::Dopri5(Box::new(i)))
                        .map_err(|e| e.to_string()),
                    AdaptiveMethod::Dop853 => Dop853::new(s)
                        .map(|i| AnyIntegrator::Dop853(Box::new(i)))
                        .map_err(|e| e.to_string()),
                }
            }
        }
    }
}

fn run_error_text<const N: usize>(e: RunError<StepError, N>) -> String {
    match e {
        RunError::Integrate(IntegrateError::Model { t_eval, source, .. }) => {
            format!("model error at t = {t_eval} s: {source}")
        }
        other => other.to_string(),
    }
}

/// Integrates to `t1` or the first event like [`integrate_to_event`], one step at a time with
/// sample-and-hold inputs updated between steps:
/// - the Dryden turbulence (if `dryden`): after each accepted step the gust is advanced by the
///   step's flown distance (exact discretization, see `env::wind::dryden`), resolved from wind
///   axes to N at the new state, and held over the next step;
/// - the RCS attitude hold (if `rcs`): before each step the hold's moment request
///   ([`SixDof::hold_moment_request`]) is allocated to the thrusters with the least propellant
///   ([`Rcs::ideal_allocation`]); a request beyond their authority is scaled down (same
///   direction, halving up to [`RCS_SATURATION_HALVINGS`] times, then zero); the duty cycles
///   fᵢ/Fᵢ are held over the step.
///
/// The integrator is reset after each step so that no derivative from the old inputs is
/// reused (a multistep method then runs as its RK4 start). Returns the outcome with accepted
/// steps and evaluations.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn advance_per_step<
    const N: usize,
    M: Model<N>,
    S: OdeSystem<N, Error = StepError>,
    G: FnMut(f64, &SVector<f64, N>, &mut [f64; MAX_EVENTS]),
>(
    integ: &mut AnyIntegrator<N>,
    sys: &mut S,
    detector: &mut EventDetector<N, MAX_EVENTS>,
    g: &mut G,
    mut dryden: Option<&mut crate::env::wind::DrydenTurbulence>,
    rcs: Option<(
        &Rcs,
        &BodyConfig,
        &std::cell::Cell<Option<[f64; MAX_RCS_THRUSTERS]>>,
    )>,
    gust: &std::cell::Cell<Vec3<Ned>>,
    model: &M,
    law: &ControlLaw,
    t_phase0: f64,
    t: f64,
    x: &SVector<f64, N>,
    t1: f64,
) -> Result<(Outcome<N, MAX_EVENTS>, u64, u64), String> {
    let (mut tt, mut xx) = (t, *x);
    let (mut steps, mut evals) = (0, 0);
    while tt < t1 {
        if let Some((thrusters, body, held)) = rcs {
            let mut c = law
                .controls_at(model.env(), tt, tt - t_phase0, xx.as_slice())
                .map_err(|e| e.to_string())?;
            c.gust_n = gust.get();
            held.set(Some(rcs_hold_duties(model, thrusters, body, tt, &xx, &c)?));
        }
        let step = integ
            .step(sys, tt, &xx, t1)
            .map_err(|e| run_error_text(RunError::Integrate(e)))?;
        let st = integ.stats();
        steps += st.accepted;
        evals += st.evaluations;
        integ.reset();
        if let Some(hit) = detector.locate(&step, g).map_err(|e| e.to_string())? {
            return Ok((Outcome::Event(hit), steps, evals));
        }
        tt = step.t1;
        xx = step.x1;
        if let Some(dryden) = dryden.as_deref_mut() {
            let mut c = law
                .controls_at(model.env(), tt, tt - t_phase0, xx.as_slice())
                .map_err(|e| e.to_string())?;
            c.gust_n = gust.get();
            let (_, ev) = model.evaluate(tt, &xx, &c).map_err(|e| e.to_string())?;
            let gust_w = dryden
                .step(step.h, ev.aero_angles.airspeed, ev.alt)
                .map_err(|e| format!("turbulence: {e}"))?;
            let t_bw =
                crate::kinematics::transforms::t_bw(ev.aero_angles.alpha, ev.aero_angles.beta);
            gust.set(ev.t_bn.transpose() * (t_bw * gust_w));
        }
    }
    Ok((Outcome::Reached { t: tt, x: xx }, steps, evals))
}

/// Most halvings of an RCS moment request beyond the thrusters' authority before the hold
/// gives up for the step (2⁻²⁰ ≈ 1e-6 of the request).
pub const RCS_SATURATION_HALVINGS: usize = 20;

/// Duty cycles of the RCS attitude hold at `(t, x)` (see [`advance_per_step`]).
fn rcs_hold_duties<const N: usize, M: Model<N>>(
    model: &M,
    thrusters: &Rcs,
    body: &BodyConfig,
    t: f64,
    x: &SVector<f64, N>,
    c: &Controls,
) -> Result<[f64; MAX_RCS_THRUSTERS], String> {
    let mut duty = [0.0; MAX_RCS_THRUSTERS];
    let Some(request) = model
        .hold_moment_request(t, x, c)
        .map_err(|e| e.to_string())?
    else {
        return Ok(duty);
    };
    let cg = body
        .mass_properties(M::propellant(x))
        .map_err(|e| e.to_string())?
        .cg_b;
    let mut k = 1.0;
    for _ in 0..=RCS_SATURATION_HALVINGS {
        match thrusters.ideal_allocation(&(request * k), &cg) {
            Ok(a) => {
                for ((d, f), th) in duty.iter_mut().zip(&a.thrust_n).zip(&thrusters.thrusters) {
                    *d = (f / th.thrust_n).clamp(0.0, 1.0);
                }
                return Ok(duty);
            }
            Err(crate::vehicle::propulsion::PropulsionError::MomentInfeasible(..)) => k *= 0.5,
            Err(e) => return Err(format!("RCS attitude hold: {e}")),
        }
    }
    Ok(duty)
}

/// Propellant loads by tank name, carried across phases.
fn tank_loads(mission: &Mission) -> Vec<(String, f64)> {
    let mut v: Vec<(String, f64)> = Vec::new();
    for p in mission
        .phases
        .iter()
        .chain(mission.branches.iter().flat_map(|b| b.phases.iter()))
    {
        for (s, st) in p.body.stages.iter().enumerate() {
            for (t, tk) in st.tanks.iter().enumerate() {
                if !v.iter().any(|(n, _)| n == &tk.tank.name) {
                    v.push((tk.tank.name.clone(), p.body.loads_kg[s][t]));
                }
            }
        }
    }
    v
}

fn body_with_loads(phase: &Phase, loads: &[(String, f64)]) -> BodyConfig {
    let mut b = phase.body.clone();
    for (s, st) in b.stages.iter().enumerate() {
        for (t, tk) in st.tanks.iter().enumerate() {
            if let Some((_, m)) = loads.iter().find(|(n, _)| n == &tk.tank.name) {
                b.loads_kg[s][t] = *m;
            }
        }
    }
    b
}

/// A separation recorded during a flight: where the branch starts.
struct Separation<const N: usize> {
    branch: usize,
    t: f64,
    x: SVector<f64, N>,
    t_bn: crate::math::Rotation<Ned, Body>,
    loads: Vec<(String, f64)>,
}

/// Most rows reserved up front from [`expected_rows`] (a longer run grows its rows).
const MAX_RESERVED_ROWS: usize = 1 << 16;

/// The number of output rows a flight from `t0` through `phases` is expected to write, for
/// reserving the rows at once (no growth of the history while flying): that of the earliest
/// mission-time end event (`time_s`) of the phases, else of the sum over the phases of their
/// earliest phase-time end event when every phase has one; 0 (nothing reserved) otherwise.
/// Only a capacity hint: events that end the flight earlier or later change no result.
fn expected_rows(phases: &[Phase], t0: f64, h_out: f64) -> usize {
    let earliest = |phase: &Phase, signal: EventSignal| {
        phase
            .ends
            .iter()
            .filter(|e| e.signal == signal)
            .map(|e| e.threshold)
            .reduce(f64::min)
    };
    let t_end = phases
        .iter()
        .filter_map(|p| earliest(p, EventSignal::Time))
        .reduce(f64::min)
        .or_else(|| {
            phases
                .iter()
                .map(|p| earliest(p, EventSignal::PhaseTime))
                .sum::<Option<f64>>()
                .map(|d| t0 + d)
        });
    match t_end {
        Some(t_end) if h_out > 0.0 && t_end.is_finite() && t_end > t0 => {
            let n = ((t_end - t0) / h_out).ceil() + 2.0;
            if n < MAX_RESERVED_ROWS as f64 {
                n as usize
            } else {
                MAX_RESERVED_ROWS
            }
        }
        _ => 0,
    }
}

fn run_model<const N: usize, M>(
    mission: &Mission,
    phases: &[Phase],
    t0: f64,
    x0: SVector<f64, N>,
    loads0: Vec<(String, f64)>,
    make_model: &impl Fn(BodyConfig) -> M,
    progress: &mut dyn FnMut(f64),
) -> (RunResult, Vec<Separation<N>>)
where
    M: Model<N>,
{
    let (cat, sig) = catalogue(mission);
    let mut rows = Rows::with_capacity(cat.len(), expected_rows(phases, t0, mission.output_step_s));
    let mut events = Vec::new();
    let mut separations = Vec::new();
    let mut x = x0;
    let mut t = t0;
    let mut steps = 0;
    let mut evaluations = 0;
    let h_out = mission.output_step_s;
    // First sample at the first multiple of the output step at or after t0.
    let mut n_out: u64 = (t0 / h_out - 1e-9).ceil().max(0.0) as u64;
    let mut status = Status::Completed;
    // The turbulence sample held over the current step (zero without turbulence), shared by
    // the ODE system, the event functions and the outputs.
    let gust = std::cell::Cell::new(Vec3::<Ned>::zeros());
    // The RCS duty cycles held over the current step by the RCS attitude hold (`None`: the
    // law's own).
    let rcs_held = std::cell::Cell::new(None::<[f64; MAX_RCS_THRUSTERS]>);
    // One turbulence generator per flying body: the main body uses the configured seed, a
    // separated body the seed plus its start time's bits (reproducible, independent).
    let mut dryden = mission.env.turbulence.as_ref().map(|(params, seed)| {
        crate::env::wind::DrydenTurbulence::new(*params, seed.wrapping_add(t0.to_bits()))
    });
    let mut loads = loads0;
    let env = &mission.env;
    let prop_index = N - 1;
    'phases: for (pi, phase) in phases.iter().enumerate() {
        let body = body_with_loads(phase, &loads);
        let burning_name = body
            .burning
            .map(|(s, k)| body.stages[s].tanks[k].tank.name.clone());
        // The burning tank's propellant state starts from its current load (without a burning
        // tank the propellant state is not used by the dynamics; 0 keeps it inert).
        let m0 = burning_name
            .as_ref()
            .and_then(|n| loads.iter().find(|(m, _)| m == n).map(|(_, v)| *v))
            .unwrap_or(0.0);
        M::set_propellant(&mut x, m0);
        let body_ctx = body.clone();
        let model = make_model(body);
        let t_phase0 = t;
        rcs_held.set(None);
        // Records one output row (and reports progress); a failure is the run's status.
        let mut record = |rows: &mut Rows,
                          model: &M,
                          ctx: &RowContext<'_>,
                          t: f64,
                          t_phase0: f64,
                          pi: usize,
                          x: &SVector<f64, N>,
                          evaluated: Option<&Evaluation>|
         -> Result<(), String> {
            write_row(
                rows,
                model,
                &sig,
                &phase.controls,
                t,
                t_phase0,
                pi,
                x,
                ctx,
                evaluated,
            )
            .map_err(|e| e.to_string())?;
            progress(t);
            Ok(())
        };
        if pi > 0 || t0 > 0.0 {
            // A row at the start of the phase: the state the phase starts from (mass jumps at
            // staging show as two rows at the same time).
            let ctx = RowContext {
                body: &body_ctx,
                loads: &loads,
                burning: burning_name.as_deref(),
                gust_n: gust.get(),
                rcs_duty: rcs_held.get(),
            };
            if let Err(reason) = record(&mut rows, &model, &ctx, t, t_phase0, pi, &x, None) {
                status = Status::Failed { t, reason };
                break 'phases;
            }
        }
        let mut integ = match AnyIntegrator::<N>::new(&phase.integrator) {
            Ok(i) => i,
            Err(reason) => {
                status = Status::Failed { t, reason };
                break;
            }
        };
        let mut directions = [Direction::Off; MAX_EVENTS];
        for (k, e) in phase.ends.iter().enumerate().take(MAX_EVENTS - 1) {
            directions[k] = e.direction;
        }
        directions[MAX_EVENTS - 1] = Direction::Falling; // ground impact
        let mut detector = EventDetector::<N, MAX_EVENTS>::new(directions);
        let alt_cache = AltitudeCache::default();
        // The phase's events as (signal, threshold), the slots they fill.
        let watched: Vec<(EventSignal, f64)> = phase
            .ends
            .iter()
            .take(MAX_EVENTS - 1)
            .map(|e| (e.signal, e.threshold))
            .collect();
        // The plan of each catalogue signal an event watches (that signal alone).
        let event_plans: Vec<(usize, SignalPlan)> = watched
            .iter()
            .filter_map(|(s, _)| match s {
                EventSignal::Signal(i) => Some((*i, SignalPlan::of([*i]))),
                _ => None,
            })
            .collect();
        let mut g = |tt: f64, xx: &SVector<f64, N>, out: &mut [f64; MAX_EVENTS]| {
            // Only the phase's events; the other slots are off (their values stay 0).
            for (slot, &(signal, threshold)) in out.iter_mut().zip(&watched) {
                *slot = match signal {
                    EventSignal::Signal(i) => {
                        // A failed evaluation gives NaN, which stops the run with a named
                        // event error rather than missing the event.
                        let plan = event_plans.iter().find(|(j, _)| *j == i).map(|(_, p)| p);
                        plan.and_then(|plan| {
                            signal_values(
                                &model,
                                &phase.controls,
                                tt,
                                t_phase0,
                                pi,
                                xx,
                                gust.get(),
                                rcs_held.get(),
                                plan,
                            )
                            .ok()
                        })
                        .map_or(f64::NAN, |v| v[i] - threshold)
                    }
                    s => {
                        event_value(s, tt, t_phase0, xx.as_slice(), env, prop_index, &alt_cache)
                            - threshold
                    }
                };
            }
            out[MAX_EVENTS - 1] = event_value(
                EventSignal::Altitude,
                tt,
                t_phase0,
                xx.as_slice(),
                env,
                prop_index,
                &alt_cache,
            );
        };
        let mut sys = Sys::new(
            &model,
            &phase.controls,
            t_phase0,
            &gust,
            &alt_cache,
            &rcs_held,
            sig.plan.needs,
        );
        // The state an integration reached before its renormalization (for the row there).
        let mut row_pre: Option<SVector<f64, N>> = None;
        // The RCS attitude hold: the attached stages' thrusters, in duty-cycle order.
        let rcs_hold = (phase.controls.hold == AttitudeHold::Rcs).then(|| Rcs {
            thrusters: body_ctx
                .stages
                .iter()
                .filter_map(|s| s.rcs.as_ref())
                .flat_map(|r| r.thrusters.iter().cloned())
                .collect(),
            tank: None,
        });
        loop {
            // Samples at k·h_out (exact times: the integration below stops at each of them).
            let t_sample = n_out as f64 * h_out;
            if t_sample <= t + 1e-9 * h_out {
                let ctx = RowContext {
                    body: &body_ctx,
                    loads: &loads,
                    burning: burning_name.as_deref(),
                    gust_n: gust.get(),
                    rcs_duty: rcs_held.get(),
                };
                // The integrator's own evaluation at this time and state, when it made one
                // (`Sys::row_t`): the row is then the state before the quaternion's
                // renormalization below, which changes it by round-off only.
                let (x_row, evaluated) = match row_pre
                    .take()
                    .and_then(|xp| sys.take_row_evaluation(t, &xp).map(|ev| (xp, ev)))
                {
                    Some((xp, ev)) => (xp, Some(ev)),
                    None => (x, None),
                };
                if let Err(reason) =
                    record(&mut rows, &model, &ctx, t, t_phase0, pi, &x_row, evaluated)
                {
                    status = Status::Failed { t, reason };
                    break 'phases;
                }
                n_out += 1;
                continue;
            }
            let outcome = match (dryden.as_mut(), rcs_hold.as_ref()) {
                (None, None) => {
                    let before = integ.stats();
                    // Dispatched once per call, so the step loop runs on the concrete method
                    // (its own dense output, not the largest variant of `AnyDense`, is what
                    // each step carries).
                    macro_rules! fly {
                        ($i:expr) => {
                            integrate_to_event($i, &mut sys, &mut detector, &mut g, t, &x, t_sample)
                        };
                    }
                    let o = match &mut integ {
                        AnyIntegrator::Rk4(i) => fly!(i),
                        AnyIntegrator::Adams(i) => {
                            // The last evaluation of the step that reaches the sample is at
                            // its end: keep it for the row.
                            sys.row_t = t_sample;
                            let o = integrate_to_event_adams(
                                i,
                                &mut sys,
                                &mut detector,
                                &mut g,
                                t,
                                &x,
                                t_sample,
                            );
                            sys.row_t = f64::NAN;
                            o
                        }
                        AnyIntegrator::Dopri5(i) => fly!(&mut **i),
                        AnyIntegrator::Dop853(i) => fly!(&mut **i),
                    };
                    let after = integ.stats();
                    steps += after.accepted - before.accepted;
                    evaluations += after.evaluations - before.evaluations;
                    o.map_err(run_error_text)
                }
                (turb, hold) => advance_per_step(
                    &mut integ,
                    &mut sys,
                    &mut detector,
                    &mut g,
                    turb,
                    hold.map(|r| (r, &body_ctx, &rcs_held)),
                    &gust,
                    &model,
                    &phase.controls,
                    t_phase0,
                    t,
                    &x,
                    t_sample,
                )
                .map(|(o, st, ev)| {
                    steps += st;
                    evaluations += ev;
                    o
                }),
            };
            match outcome {
                Ok(Outcome::Reached { t: t1, x: x1 }) => {
                    t = t1;
                    x = x1;
                    row_pre = Some(x1);
                    M::normalize(&mut x);
                    // Not a discontinuity: a multistep method keeps its history, and the
                    // event functions are re-evaluated at the normalized state now (while the
                    // altitude cache holds this position).
                    integ.projected(t, &x);
                    if let Err(e) = detector.refresh(t, &x, &mut g) {
                        status = Status::Failed {
                            t,
                            reason: e.to_string(),
                        };
                        break 'phases;
                    }
                }
                Ok(Outcome::Event(hit)) => {
                    t = hit.t;
                    x = hit.x;
                    M::normalize(&mut x);
                    let ctx = RowContext {
                        body: &body_ctx,
                        loads: &loads,
                        burning: burning_name.as_deref(),
                        gust_n: gust.get(),
                        rcs_duty: rcs_held.get(),
                    };
                    if let Err(reason) = record(&mut rows, &model, &ctx, t, t_phase0, pi, &x, None)
                    {
                        status = Status::Failed { t, reason };
                        break 'phases;
                    }
                    if let Some(n) = &burning_name
                        && let Some(slot) = loads.iter_mut().find(|(m, _)| m == n)
                    {
                        slot.1 = M::propellant(&x).max(0.0);
                    }
                    if hit.index == MAX_EVENTS - 1 {
                        events.push(EventRecord {
                            phase: phase.name.clone(),
                            event: "ground_impact".into(),
                            t,
                        });
                        status = Status::GroundImpact;
                        break 'phases;
                    }
                    let e = &phase.ends[hit.index];
                    events.push(EventRecord {
                        phase: phase.name.clone(),
                        event: e.name.clone(),
                        t,
                    });
                    match e.action {
                        EndAction::Stop => {
                            status = Status::Stopped {
                                event: e.name.clone(),
                            };
                            break 'phases;
                        }
                        EndAction::NextPhase => continue 'phases,
                        EndAction::Separate { branch } => {
                            let t_bn = match phase
                                .controls
                                .controls_at(Model::env(&model), t, t - t_phase0, x.as_slice())
                                .map_err(StepError::from)
                                .and_then(|c| Ok(model.evaluate(t, &x, &c)?))
                            {
                                Ok((_, ev)) => ev.t_bn,
                                Err(err) => {
                                    status = Status::Failed {
                                        t,
                                        reason: err.to_string(),
                                    };
                                    break 'phases;
                                }
                            };
                            separations.push(Separation {
                                branch,
                                t,
                                x,
                                t_bn,
                                loads: loads.clone(),
                            });
                            continue 'phases;
                        }
                    }
                }
                Err(reason) => {
                    status = Status::Failed { t, reason };
                    break 'phases;
                }
            }
        }
    }
    (
        RunResult {
            catalogue: cat,
            rows,
            events,
            status,
            t_final: t,
            steps,
            evaluations,
            branches: Vec::new(),
        },
        separations,
    )
}

fn run_with_branches<const N: usize, M>(
    mission: &Mission,
    x0: SVector<f64, N>,
    make_model: impl Fn(BodyConfig) -> M,
    add_dv: impl Fn(&mut SVector<f64, N>, Vec3<Ned>),
    progress: &mut dyn FnMut(f64),
) -> RunResult
where
    M: Model<N>,
{
    let (mut main, seps) = run_model::<N, M>(
        mission,
        &mission.phases,
        0.0,
        x0,
        tank_loads(mission),
        &make_model,
        progress,
    );
    for sep in seps {
        let Some(b) = mission.branches.get(sep.branch) else {
            continue;
        };
        let mut x = sep.x;
        add_dv(&mut x, sep.t_bn.transpose() * b.separation_dv_b);
        let (r, _) = run_model::<N, M>(
            mission,
            &b.phases,
            sep.t,
            x,
            sep.loads,
            &make_model,
            progress,
        );
        main.branches.push((b.name.clone(), r));
    }
    main
}

/// Adds a separation Δv (resolved in N) to the NED velocity states.
fn add_dv<const N: usize>(x: &mut SVector<f64, N>, dv: Vec3<Ned>) {
    x[3] += dv.x();
    x[4] += dv.y();
    x[5] += dv.z();
}

/// Runs a mission and returns its outputs and status (never panics; failures are a status,
/// with every sample computed up to the failure kept).
pub fn run(mission: &Mission) -> RunResult {
    run_with_progress(mission, &mut |_| {})
}

/// [`run`] with a progress hook: `progress(t)` is called with the mission time (s) of each
/// output row as it is recorded (regular samples, phase starts, events), first for the main
/// body, then for each separated body in turn (so `t` restarts at each separation time). The
/// hook only observes; the results are identical to [`run`]'s.
pub fn run_with_progress(mission: &Mission, progress: &mut dyn FnMut(f64)) -> RunResult {
    let i = &mission.initial;
    match mission.dof {
        Dof::Three => {
            let x0 = i.state_3dof();
            run_with_branches::<7, ThreeDof>(
                mission,
                x0,
                |body| ThreeDof {
                    env: mission.env.clone(),
                    body,
                },
                add_dv,
                progress,
            )
        }
        Dof::SixEuler => {
            let x0 = i.state_6dof_euler();
            run_with_branches::<13, SixDofEuler>(
                mission,
                x0,
                |body| {
                    SixDofEuler(SixDof {
                        env: mission.env.clone(),
                        body,
                    })
                },
                add_dv,
                progress,
            )
        }
        Dof::Six => {
            let x0 = i.state_6dof();
            run_with_branches::<14, SixDof>(
                mission,
                x0,
                |body| SixDof {
                    env: mission.env.clone(),
                    body,
                },
                add_dv,
                progress,
            )
        }
    }
}

impl RunResult {
    /// Writes the sampled time history as CSV with unit-suffixed column names.
    pub fn write_csv(&self, path: &std::path::Path) -> Result<(), csv::Error> {
        self.write_csv_columns(path, None)
    }

    /// Writes only the signals named in `columns` (in that order), or all with `None`. Names
    /// are checked when the case is loaded ([`crate::sim::case`]); an unknown name here is
    /// written as a NaN column.
    pub fn write_csv_columns(
        &self,
        path: &std::path::Path,
        columns: Option<&[String]>,
    ) -> Result<(), csv::Error> {
        let mut w = csv::Writer::from_path(path)?;
        match columns {
            None => {
                w.write_record(self.catalogue.names())?;
                for r in self.rows.iter() {
                    w.write_record(r.iter().map(|v| format!("{v:.15e}")))?;
                }
            }
            Some(cols) => {
                let ids: Vec<Option<SignalId>> =
                    cols.iter().map(|c| self.catalogue.id(c).ok()).collect();
                w.write_record(cols)?;
                for r in self.rows.iter() {
                    w.write_record(ids.iter().map(|id| {
                        let v = id.and_then(|i| r.get(i.0)).copied();
                        format!("{:.15e}", v.unwrap_or(f64::NAN))
                    }))?;
                }
            }
        }
        w.flush()?;
        Ok(())
    }

    /// Column of signal `name` over all rows.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let id = self.catalogue.id(name).ok()?;
        Some(self.rows.column(id))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    /// The evaluation a derivative call keeps for an announced row (`Sys::row_t`) is the full
    /// evaluation at that time and state: the row built from it is bitwise the row of a fresh
    /// evaluation, its derivative is bitwise the lean path's, and it is handed out once, only
    /// for the same time and state.
    #[test]
    fn val_row_evaluation_kept_by_the_derivative_is_the_rows_own() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/jsbsim-ball.toml");
        let m = crate::sim::case::load_case(&path).unwrap();
        let model = SixDof {
            env: m.env.clone(),
            body: m.phases[0].body.clone(),
        };
        let law = &m.phases[0].controls;
        let gust = std::cell::Cell::new(Vec3::<Ned>::new(0.0, 0.0, 0.0));
        let alt_cache = AltitudeCache::default();
        let rcs = std::cell::Cell::new(None);
        let mut sys = Sys::new(&model, law, 0.0, &gust, &alt_cache, &rcs, OutputNeeds::ALL);
        let mut x = m.initial.state_6dof();
        x[3] += 3.0;
        x[11] += 0.02;
        let t = 0.5;
        let lean = sys.derivative(t, &x).unwrap();
        assert!(sys.row_stash.is_none(), "no row announced: nothing kept");
        sys.row_t = t;
        sys.derivative(0.25, &x).unwrap();
        assert!(sys.row_stash.is_none(), "another time: nothing kept");
        let full = sys.derivative(t, &x).unwrap();
        assert_eq!(lean, full);
        let mut x2 = x;
        x2[0] += 1.0;
        assert!(sys.take_row_evaluation(t, &x2).is_none(), "another state");
        sys.derivative(t, &x).unwrap();
        assert!(
            sys.take_row_evaluation(0.5000001, &x).is_none(),
            "another time"
        );
        sys.derivative(t, &x).unwrap();
        let ev = *sys.take_row_evaluation(t, &x).unwrap();
        assert!(sys.take_row_evaluation(t, &x).is_none(), "handed out once");
        let kept = signals_of_evaluation(&model, t, 0, &x, &ev, true);
        let all = SignalPlan::all();
        let fresh = signal_values(&model, law, t, 0.0, 0, &x, gust.get(), None, &all).unwrap();
        for (k, (a, b)) in kept.iter().zip(&fresh).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "{}: {a} vs {b}", SIGNALS[k]);
        }
    }
}

#[cfg(test)]
mod selection_tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::sim::integrate::AdamsMethod;

    fn example(name: &str) -> Mission {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(name);
        crate::sim::case::load_case(&path).unwrap()
    }

    /// Every fixed-step phase (main body and branches) flown with `integrator`.
    fn with_integrator(mut m: Mission, integrator: IntegratorChoice) -> Mission {
        for p in m
            .phases
            .iter_mut()
            .chain(m.branches.iter_mut().flat_map(|b| b.phases.iter_mut()))
        {
            if !matches!(p.integrator, IntegratorChoice::Adaptive { .. }) {
                p.integrator = integrator.clone();
            }
        }
        m
    }

    /// `sel`'s columns of `r` are bitwise those of `full`, the other columns NaN in every row;
    /// the same run (time, events, steps), branches included.
    fn assert_selected_columns(full: &RunResult, r: &RunResult, sel: &[String], what: &str) {
        assert_eq!(r.status, full.status, "{what}");
        assert_eq!(r.t_final.to_bits(), full.t_final.to_bits(), "{what}");
        assert_eq!(r.events, full.events, "{what}");
        assert_eq!(r.steps, full.steps, "{what}");
        assert_eq!(r.catalogue, full.catalogue, "{what}");
        assert_eq!(r.rows.len(), full.rows.len(), "{what}");
        for name in full.catalogue.names() {
            let (a, b) = (full.column(name).unwrap(), r.column(name).unwrap());
            if sel.contains(name) {
                for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                    assert_eq!(
                        x.to_bits(),
                        y.to_bits(),
                        "{what}: {name} row {k}: {x} vs {y}"
                    );
                }
            } else {
                assert!(b.iter().all(|v| v.is_nan()), "{what}: {name} not selected");
            }
        }
        assert_eq!(r.branches.len(), full.branches.len(), "{what}");
        for ((n, fb), (_, rb)) in full.branches.iter().zip(&r.branches) {
            assert_selected_columns(fb, rb, sel, &format!("{what}, branch {n}"));
        }
    }

    /// A run that records a selection of signals (`Mission::output_signals`) computes only
    /// those (`SignalPlan`), and its rows hold bitwise the full run's values in the selected
    /// columns: each signal of the catalogue alone, and the JSBSim benchmark's selection, in
    /// the two benchmark cases (6-DOF; AB4, whose rows read the integrator's evaluation, and
    /// RK4, whose rows make their own), the winged cone (6-DOF, surfaces hold, ended by an
    /// event on Mach) and the two-stage launcher (3-DOF, tanks, a separated branch).
    #[test]
    fn selected_signals_are_the_full_rows_columns() {
        let ab4 = IntegratorChoice::Adams {
            method: AdamsMethod::Ab4,
            step_s: 0.02,
        };
        let rk4 = IntegratorChoice::Rk4 { step_s: 0.02 };
        let missions = [
            (
                "ball AB4",
                with_integrator(example("jsbsim-ball.toml"), ab4.clone()),
            ),
            (
                "ball RK4",
                with_integrator(example("jsbsim-ball.toml"), rk4.clone()),
            ),
            (
                "brick AB4",
                with_integrator(example("nesc/atmos_02_tumbling_brick.toml"), ab4),
            ),
            (
                "brick RK4",
                with_integrator(example("nesc/atmos_02_tumbling_brick.toml"), rk4),
            ),
            ("winged cone", example("winged-cone-glide.toml")),
            ("two-stage", example("two-stage-to-orbit.toml")),
        ];
        let bench: Vec<String> = [
            "time_s",
            "roll_deg",
            "pitch_deg",
            "yaw_deg",
            "altitude_m",
            "latitude_deg",
            "longitude_deg",
        ]
        .map(String::from)
        .to_vec();
        // Each built-in signal must be finite somewhere in some full run, so that no
        // comparison below is only NaN against NaN.
        let mut finite = [false; SIGNALS.len()];
        for (what, m) in missions {
            let mut m = m;
            m.output_signals = None;
            let full = run(&m);
            assert!(matches!(full.status, Status::Stopped { .. }), "{what}");
            for (k, name) in SIGNALS.iter().enumerate() {
                finite[k] |= full.column(name).unwrap().iter().any(|v| v.is_finite());
            }
            let mut selections: Vec<Vec<String>> = full
                .catalogue
                .names()
                .iter()
                .map(|n| vec![n.clone()])
                .collect();
            selections.push(bench.clone());
            for sel in selections {
                m.output_signals = Some(sel.clone());
                let r = run(&m);
                assert_selected_columns(&full, &r, &sel, &format!("{what}, {sel:?}"));
            }
        }
        for (k, f) in finite.iter().enumerate() {
            assert!(f, "{} is NaN in every run", SIGNALS[k]);
        }
    }
}
