//! The paper's controllers as digital controllers (docs/MATH.md, "The digital force
//! loop"): stable at the paper's gains from 250 Hz to 10 kHz over the parameter box,
//! divergent when the rule is broken, converging to the continuous loop with the rate,
//! robust to one period of delay, to sensor noise and to actuator saturation; and the
//! compliant contact approaching the rigid one.

#[allow(dead_code, reason = "each test crate uses part of the shared plants")]
mod common;

use common::plants::PaperPlant;
use vsc::nalgebra::{Vector1, Vector2};
use vsc::sim::{
    Compliance, Contact, CtcLaw, Law, Mode, Options, Reading, Run, SampledLaw, SensorNoise,
    TVscLaw, simulate,
};
use vsc::{
    CtcGains, ForceFilter, ModelErrorBounds, PaperTrajectory, SamplingError, TVsc, TVscController,
    TVscGains, Trajectory,
};

fn paper_start() -> (Vector2<f64>, Vector2<f64>) {
    (Vector2::new(1.0, -1.0), Vector2::new(-1.0, 0.5))
}

fn truth(alpha: f64, beta: f64, gamma: f64) -> PaperPlant {
    PaperPlant { alpha, beta, gamma }
}

/// The paper's T-VSC with the nominal model, its boundary layer sized for the model
/// itself (mass ratio 1).
fn vsc(force_filter: ForceFilter<f64>) -> TVscLaw<PaperPlant, PaperTrajectory, 1, 1> {
    TVscLaw {
        plant: PaperPlant::default(),
        gains: TVscGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter,
        model_error: ModelErrorBounds::default(),
    }
}

/// The model's error over the paper's box α, β ∈ [0.1, 2], |q2|, |q2'| ≤ 1: the true
/// free-coordinate mass `4 α q2² + β` is at least 1/10 of the nominal, and the nominal
/// bias feeds the velocity back with a gain of at most 88/5 (docs/MATH.md, "The
/// sampled boundary layer").
const BOX_MODEL_ERROR: ModelErrorBounds<f64> = ModelErrorBounds {
    mass_ratio: 10.0,
    bias_velocity_gain: 88.0 / 5.0,
};

/// [`vsc`] with the boundary layer sized for the whole box.
fn vsc_for_the_box() -> TVscLaw<PaperPlant, PaperTrajectory, 1, 1> {
    TVscLaw {
        model_error: BOX_MODEL_ERROR,
        ..vsc(ForceFilter::Deadbeat)
    }
}

fn ctc(force_filter: ForceFilter<f64>) -> CtcLaw<PaperPlant, PaperTrajectory, 1, 1> {
    CtcLaw {
        plant: PaperPlant::default(),
        gains: CtcGains::paper_example(),
        trajectory: PaperTrajectory,
        force_filter,
    }
}

/// Runs `law` on `plant` from the paper's start over [0, `t_end`] at `rate` Hz
/// (`None`: continuous), samples every `max(1 ms, period)`, with `tweak` applied.
fn run(
    plant: &PaperPlant,
    law: &impl Law<2, 1>,
    rate: Option<f64>,
    t_end: f64,
    tweak: impl FnOnce(&mut Options<2>),
) -> Run<2, 1> {
    let (q0, qd0) = paper_start();
    let mut options = Options {
        t_end,
        mode: rate.map_or(Mode::Continuous, |rate| Mode::Sampled { rate }),
        output_step: rate.map_or(1e-3, |rate| (1.0 / rate).max(1e-3)),
        ..Options::default()
    };
    tweak(&mut options);
    simulate(plant, law, &q0, &qd0, &options).expect("a valid run")
}

/// max |q2 − q2d| and max |λ − λd| over the samples with t ≥ `from`.
fn errors(run: &Run<2, 1>, from: f64) -> (f64, f64) {
    run.samples
        .iter()
        .filter(|s| s.t >= from)
        .fold((0.0, 0.0), |(e2, ef), s| {
            let r = <PaperTrajectory as Trajectory<f64, 1, 1>>::sample(&PaperTrajectory, s.t);
            (
                f64::max(e2, (s.q[1] - r.position[0]).abs()),
                f64::max(ef, (s.lambda[0] - r.force[0]).abs()),
            )
        })
}

#[test]
fn the_papers_gains_are_stable_sampled_over_the_parameter_box() {
    // A 3³ grid of [0.1, 2]³ at 250 Hz and 1 kHz, the whole Example (t ∈ [0, 4]).
    let values = [0.1, 1.05, 2.0];
    for rate in [250.0, 1000.0] {
        let (mut vsc_worst, mut vsc_late, mut ctc_worst) = ((0.0f64, 0.0f64), 0.0f64, 0.0f64);
        for alpha in values {
            for beta in values {
                for gamma in values {
                    let plant = truth(alpha, beta, gamma);
                    let at = format!("{rate} Hz at ({alpha}, {beta}, {gamma})");
                    let vsc = run(&plant, &vsc_for_the_box(), Some(rate), 4.0, |_| {});
                    assert!(vsc.divergence.is_none(), "VSC, {at}: {:?}", vsc.divergence);
                    let (e2, ef) = errors(&vsc, 0.0);
                    vsc_worst = (vsc_worst.0.max(e2), vsc_worst.1.max(ef));
                    vsc_late = vsc_late.max(errors(&vsc, 0.1).1);
                    // CTC's position loop diverges on part of the box in continuous
                    // time too (the paper's point); where it does not, sampling must
                    // not make it.
                    let ctc = ctc(ForceFilter::Deadbeat);
                    if run(&plant, &ctc, None, 4.0, |_| {}).divergence.is_none() {
                        let sampled = run(&plant, &ctc, Some(rate), 4.0, |_| {});
                        assert!(
                            sampled.divergence.is_none(),
                            "CTC, {at}: {:?}",
                            sampled.divergence
                        );
                        ctc_worst = ctc_worst.max(errors(&sampled, 0.0).1);
                    }
                }
            }
        }
        println!(
            "{rate} Hz: VSC worst (q2, λ) errors {vsc_worst:?}, λ after 0.1 s {vsc_late}; CTC \
             worst λ error {ctc_worst}"
        );
        // The force loop holds λ near λd everywhere once the first periods are over
        // (they carry the start's large S into the force through the bias error) ...
        assert!(
            vsc_late < 0.5,
            "{rate} Hz: VSC's max |λ − λd| (t ≥ 0.1) = {vsc_late}"
        );
        assert!(
            vsc_worst.1 < 10.0,
            "{rate} Hz: VSC's max |λ − λd| = {}",
            vsc_worst.1
        );
        // ... and at 1 kHz VSC tracks the whole box (at 250 Hz the layer it needs is
        // 0.7 wide, so it tracks to about 0.085).
        let tracking = if rate == 1000.0 { 0.01 } else { 0.1 };
        assert!(
            vsc_worst.0 < tracking,
            "{rate} Hz: VSC's max |q2 − q2d| = {}",
            vsc_worst.0
        );
        // CTC's force error follows its tracking error, as in the continuous loop.
        assert!(
            ctc_worst < 200.0,
            "{rate} Hz: CTC's max |λ − λd| = {ctc_worst}"
        );
    }
}

#[test]
fn every_rate_from_250_hz_to_10_khz_is_stable_at_the_papers_corner() {
    let plant = truth(2.0, 2.0, 2.0);
    for rate in [250.0, 500.0, 2000.0, 5000.0, 10_000.0] {
        let r = run(&plant, &vsc(ForceFilter::Deadbeat), Some(rate), 1.0, |_| {});
        assert!(r.divergence.is_none(), "{rate} Hz: {:?}", r.divergence);
        let (e2, ef) = errors(&r, 0.0);
        println!("{rate} Hz: max |q2 − q2d| {e2:.3e}, max |λ − λd| {ef:.3e}");
        assert!(e2 < 0.01 && ef < 0.5, "{rate} Hz: {e2}, {ef}");
    }
}

#[test]
fn vsc_at_1_khz_stays_within_15_percent_of_the_continuous_loop() {
    let plant = truth(2.0, 2.0, 2.0);
    let continuous = errors(
        &run(&plant, &vsc(ForceFilter::Deadbeat), None, 4.0, |_| {}),
        0.0,
    );
    let sampled = errors(
        &run(
            &plant,
            &vsc(ForceFilter::Deadbeat),
            Some(1000.0),
            4.0,
            |_| {},
        ),
        0.0,
    );
    println!("continuous {continuous:?}, 1 kHz {sampled:?}");
    assert!(
        sampled.0 <= 1.15 * continuous.0,
        "{sampled:?} vs {continuous:?}"
    );
    assert!(
        sampled.1 <= 1.15 * continuous.1,
        "{sampled:?} vs {continuous:?}"
    );
    assert!(sampled.1 <= 0.2, "max |λ − λd| = {}", sampled.1);
    // CTC still loses tracking, as in the paper.
    let ctc = run(
        &plant,
        &ctc(ForceFilter::Deadbeat),
        Some(1000.0),
        4.0,
        |_| {},
    );
    assert!(
        errors(&ctc, 0.0).0 > 0.5,
        "CTC tracks at 1 kHz: {:?}",
        errors(&ctc, 0.0)
    );
}

/// The paper's T-VSC fed the reading through `λf ← λf + a (λm − λf)` with any `a`,
/// bypassing the controller's check of the rule.
struct UncheckedFilter {
    coefficient: f64,
}

/// The digital controller of [`UncheckedFilter`].
struct UncheckedVsc {
    coefficient: f64,
    filtered: Option<f64>,
    plant: PaperPlant,
}

impl SampledLaw<2, 1> for UncheckedVsc {
    fn step(&mut self, t: f64, reading: &Reading<2, 1>) -> Vector2<f64> {
        let measured = reading.lambda[0];
        let previous = self.filtered.unwrap_or(measured);
        let filtered = previous + self.coefficient * (measured - previous);
        self.filtered = Some(filtered);
        let reference = PaperTrajectory.sample(t);
        let gains = TVscGains::paper_example();
        self.plant.t_vsc(
            &reading.q,
            &reading.qd,
            &Vector1::new(filtered),
            &reference,
            &Vector1::zeros(),
            &gains,
        )
    }
}

impl Law<2, 1> for UncheckedFilter {
    type Sampled = UncheckedVsc;

    fn affine(
        &self,
        t: f64,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        internal: &[f64],
    ) -> (Vector2<f64>, vsc::nalgebra::Matrix2x1<f64>) {
        vsc(ForceFilter::Deadbeat).affine(t, q, qd, internal)
    }

    fn sampled(&self, _period: f64) -> Result<UncheckedVsc, vsc::sim::InvalidRun> {
        Ok(UncheckedVsc {
            coefficient: self.coefficient,
            filtered: None,
            plant: PaperPlant::default(),
        })
    }
}

#[test]
fn breaking_the_rule_diverges_and_the_controller_refuses_it() {
    let plant = truth(2.0, 2.0, 2.0);
    let g_f = 100.0;
    // a (1 + G_f) = 1.9: stable (an oscillating, decaying force error); 2.1 and the raw
    // reading (a = 1, a (1 + G_f) = 101): divergent, at any rate.
    for rate in [1000.0, 10_000.0] {
        let stable = UncheckedFilter {
            coefficient: 1.9 / (1.0 + g_f),
        };
        let r = run(&plant, &stable, Some(rate), 1.0, |_| {});
        assert!(
            r.divergence.is_none(),
            "{rate} Hz, a (1 + G_f) = 1.9: {:?}",
            r.divergence
        );
        for coefficient in [2.1 / (1.0 + g_f), 1.0] {
            let r = run(
                &plant,
                &UncheckedFilter { coefficient },
                Some(rate),
                1.0,
                |_| {},
            );
            let divergence = r.divergence.unwrap_or_else(|| {
                panic!(
                    "{rate} Hz, a (1 + G_f) = {}: no divergence",
                    coefficient * 101.0
                )
            });
            println!("{rate} Hz, a = {coefficient}: {divergence}");
            assert!(divergence.t < 0.5, "{divergence}");
        }
    }
    // The controller types refuse the raw reading at G_f = 100, and say why.
    let error = TVscController::with_force_filter(
        PaperPlant::<f64>::default(),
        TVscGains::paper_example(),
        1e-3,
        ForceFilter::Coefficient(1.0),
    )
    .unwrap_err();
    assert_eq!(
        error,
        SamplingError::UnstableForceLoop {
            coefficient: 1.0,
            largest_gain: g_f
        }
    );
    assert_eq!(
        error.to_string(),
        "the sampled force loop λf ← λf + a (λm − λf) is stable iff 0 < a (1 + g) < 2 for \
         every eigenvalue g of G_f; here a = 1 and g = 100 give a (1 + g) = 101: use \
         ForceFilter::Deadbeat (a = 1/(1 + G_f) = 0.009900990099009901), or a coefficient \
         below 2/(1 + g) = 0.019801980198019802"
    );
    // ... and so does the simulator, before it starts.
    let (q0, qd0) = paper_start();
    let options = Options {
        mode: Mode::Sampled { rate: 1000.0 },
        ..Options::default()
    };
    let refused = simulate(
        &plant,
        &vsc(ForceFilter::Coefficient(1.0)),
        &q0,
        &qd0,
        &options,
    )
    .unwrap_err();
    assert_eq!(refused.0, error.to_string());
}

#[test]
fn the_sampled_loop_converges_to_the_continuous_loop_in_proportion_to_the_period() {
    let plant = truth(2.0, 2.0, 2.0);
    let t_end = 1.0;
    let continuous = run(&plant, &vsc(ForceFilter::Deadbeat), None, t_end, |_| {});
    let distance = |rate: f64| {
        let sampled = run(
            &plant,
            &vsc(ForceFilter::Deadbeat),
            Some(rate),
            t_end,
            |_| {},
        );
        assert!(
            sampled.divergence.is_none(),
            "{rate} Hz: {:?}",
            sampled.divergence
        );
        assert_eq!(sampled.samples.len(), continuous.samples.len());
        sampled
            .samples
            .iter()
            .zip(&continuous.samples)
            .map(|(s, c)| (s.q - c.q).amax())
            .fold(0.0, f64::max)
    };
    let distances: Vec<f64> = [1000.0, 2000.0, 4000.0, 8000.0]
        .into_iter()
        .map(distance)
        .collect();
    println!("max |q − q_continuous| at 1, 2, 4, 8 kHz: {distances:?}");
    for pair in distances.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (1.6..2.5).contains(&ratio),
            "halving the period divides the distance by {ratio}, not about 2: {distances:?}"
        );
    }
}

#[test]
fn one_period_of_measurement_delay_is_stable_and_the_delay_filter_damps_it() {
    let plant = truth(2.0, 2.0, 2.0);
    let delayed = |filter| {
        let r = run(&plant, &vsc(filter), Some(1000.0), 2.0, |o| o.delay = 1);
        assert!(r.divergence.is_none(), "{filter:?}: {:?}", r.divergence);
        r
    };
    let (deadbeat, tuned) = (
        delayed(ForceFilter::Deadbeat),
        delayed(ForceFilter::OneSampleDelay),
    );
    let (e_deadbeat, e_tuned) = (errors(&deadbeat, 0.2), errors(&tuned, 0.2));
    println!("one period late: deadbeat {e_deadbeat:?}, delay-tuned {e_tuned:?}");
    assert!(e_tuned.0 < 0.01 && e_deadbeat.0 < 0.01);
    assert!(e_tuned.1 < 0.5, "{e_tuned:?}");
    // The delay rule is a G_f < 1: just inside it holds, just outside it diverges.
    let g_f = 100.0;
    let inside = run(
        &plant,
        &UncheckedFilter {
            coefficient: 0.8 / g_f,
        },
        Some(1000.0),
        2.0,
        |o| o.delay = 1,
    );
    assert!(inside.divergence.is_none(), "{:?}", inside.divergence);
    let outside = run(
        &plant,
        &UncheckedFilter {
            coefficient: 1.2 / g_f,
        },
        Some(1000.0),
        2.0,
        |o| o.delay = 1,
    );
    assert!(
        outside.divergence.is_some(),
        "a G_f = 1.2 with one period of delay"
    );
}

#[test]
fn sensor_noise_grows_the_force_error_but_keeps_it_bounded() {
    let plant = truth(2.0, 2.0, 2.0);
    let rms_force_error = |sigma: f64| {
        let r = run(
            &plant,
            &vsc(ForceFilter::Deadbeat),
            Some(1000.0),
            2.0,
            |o| {
                o.noise = SensorNoise {
                    q: sigma * 1e-3,
                    qd: sigma * 1e-2,
                    lambda: sigma,
                    seed: 7,
                }
            },
        );
        assert!(r.divergence.is_none(), "σ = {sigma}: {:?}", r.divergence);
        let (sum, n) = r
            .samples
            .iter()
            .filter(|s| s.t > 0.5)
            .fold((0.0, 0), |(sum, n), s| {
                (sum + (s.lambda[0] - 3.0).powi(2), n + 1)
            });
        (sum / f64::from(n)).sqrt()
    };
    let levels = [0.0, 0.01, 0.1, 1.0];
    let rms: Vec<f64> = levels.iter().map(|&s| rms_force_error(s)).collect();
    println!("RMS |λ − λd| (t > 0.5) at σ_λ = {levels:?}: {rms:?}");
    for pair in rms.windows(2) {
        assert!(pair[1] > pair[0], "{rms:?}");
    }
    // Bounded: the deadbeat loop passes the reading's noise at gain G_f/(1 + G_f) < 1
    // (plus the noiseless error), it does not amplify it.
    assert!(rms[3] < 1.0 * levels[3] + 2.0 * rms[0], "{rms:?}");
    // Reproducible: the same seed gives the same run.
    assert_eq!(rms_force_error(0.1), rms[2]);
}

#[test]
fn saturated_actuators_give_no_nan_and_report_how_long_they_saturated() {
    let plant = truth(2.0, 2.0, 2.0);
    // The paper's VSC asks for |u1| up to 28 and |u2| up to 86, at the start. With
    // |u2| ≤ 80 the open-loop unstable plant (its bias is a negative damping) runs away:
    // a divergence is reported, with finite samples up to it.
    let run_with = |limits: Vector2<f64>| {
        run(
            &plant,
            &vsc(ForceFilter::Deadbeat),
            Some(1000.0),
            4.0,
            |o| {
                o.actuator_limits = Some(limits);
            },
        )
    };
    let lost = run_with(Vector2::new(30.0, 80.0));
    assert!(
        lost.divergence.is_some(),
        "the plant cannot be held with |u2| ≤ 80"
    );
    assert!(lost.saturated[1] > 0.5, "{}", lost.saturated);
    assert!(
        lost.samples
            .iter()
            .all(|s| s.u.iter().chain(&s.lambda).all(|x| x.is_finite()))
    );
    // With |u2| ≤ 84 it saturates for a while at the start and recovers.
    let limits = Vector2::new(30.0, 84.0);
    let r = run_with(limits);
    assert!(r.divergence.is_none(), "{:?}", r.divergence);
    assert_eq!(r.samples.len(), 4001);
    for s in &r.samples {
        assert!(
            s.q.iter()
                .chain(&s.qd)
                .chain(&s.lambda)
                .chain(&s.u)
                .all(|x| x.is_finite())
        );
        assert!(
            s.u[0].abs() <= limits[0] && s.u[1].abs() <= limits[1],
            "t = {}: {}",
            s.t,
            s.u
        );
    }
    let clipped = |i: usize| {
        r.samples
            .iter()
            .filter(|s| s.u_commanded[i].abs() > limits[i])
            .count() as f64
            * 1e-3
    };
    println!(
        "saturated for {} s (u1) and {} s (u2)",
        r.saturated[0], r.saturated[1]
    );
    assert!(r.saturated[1] > 0.0, "u2 saturates");
    // Every period is recorded here, so the report is the count of clipped samples
    // (the last sample's period is not simulated).
    for i in 0..2 {
        assert!(
            (r.saturated[i] - clipped(i)).abs() <= 1.5e-3,
            "{i}: {} vs {}",
            r.saturated[i],
            clipped(i)
        );
    }
    // Continuous mode refuses actuator limits rather than ignoring them.
    let (q0, qd0) = paper_start();
    let options = Options {
        actuator_limits: Some(limits),
        ..Options::default()
    };
    assert!(simulate(&plant, &vsc(ForceFilter::Deadbeat), &q0, &qd0, &options).is_err());
}

#[test]
fn a_stiffening_compliant_contact_approaches_the_rigid_one() {
    let plant = truth(2.0, 2.0, 2.0);
    let t_end = 1.0;
    let rigid = run(&plant, &vsc(ForceFilter::Deadbeat), None, t_end, |_| {});
    // Damping ratio 1 for a held input at the effective constraint mass 0.4 = 1/A at
    // q2 = ±1 (A = 1/α + 4 q2²/β ≤ 2.5; ζ ≈ 0.45 at q2 = 0); the continuous loop's force
    // feedback scales it by √(1 + G_f).
    let distance = |stiffness: f64| {
        let contact = Contact::Compliant(Compliance::with_damping_ratio(stiffness, 1.0, 0.4));
        let r = run(&plant, &vsc(ForceFilter::Deadbeat), None, t_end, |o| {
            o.contact = contact
        });
        assert!(
            r.divergence.is_none(),
            "k = {stiffness}: {:?}",
            r.divergence
        );
        // After the contact's own transient (it starts unloaded on the surface).
        let force = r
            .samples
            .iter()
            .zip(&rigid.samples)
            .filter(|(s, _)| s.t >= 0.2)
            .map(|(s, c)| (s.lambda - c.lambda).amax())
            .fold(0.0, f64::max);
        let position = r
            .samples
            .iter()
            .zip(&rigid.samples)
            .map(|(s, c)| (s.q - c.q).amax())
            .fold(0.0, f64::max);
        (force, position)
    };
    let stiffnesses = [1e4, 1e5, 1e6];
    let distances: Vec<(f64, f64)> = stiffnesses.iter().map(|&k| distance(k)).collect();
    println!(
        "compliant vs rigid (max |Δλ| for t ≥ 0.2, max |Δq|) at k = {stiffnesses:?}: {distances:?}"
    );
    // φ settles at −λ/k: the position error falls like 1/k ...
    for pair in distances.windows(2) {
        let ratio = pair[0].1 / pair[1].1;
        assert!((8.0..12.5).contains(&ratio), "{distances:?}");
    }
    // ... and once the contact's transient is over the force is the rigid one.
    assert!(distances.iter().all(|d| d.0 < 1e-4), "{distances:?}");
}

#[test]
fn the_sampled_boundary_layer_follows_the_rule_and_refuses_what_no_layer_can_meet() {
    let gains = TVscGains::paper_example();
    let controller = |period| TVscController::new(PaperPlant::<f64>::default(), gains, period);
    // The exact model at 1 kHz: κ h Ŵ / (1.8 − κ h C) = 0.0089 is thinner than the
    // paper's ε1 = 0.01, which stands; at 250 Hz the floor 0.0356 replaces it.
    assert_eq!(controller(1e-3).unwrap().boundary_layer(), 0.01);
    let at_250: f64 = controller(4e-3).unwrap().boundary_layer();
    assert!(
        (at_250 - 4e-3 * 16.0 / (1.8 - 4e-3 * 5.0)).abs() < 1e-15,
        "{at_250}"
    );
    // The paper's box at 1 kHz: 10 · 1e-3 · 16 / (1.8 − 10 · 1e-3 · (5 + 17.6)).
    let boxed = controller(1e-3)
        .unwrap()
        .with_model_error(BOX_MODEL_ERROR)
        .unwrap();
    let expected = 10.0 * 1e-3 * 16.0 / (1.8 - 10.0 * 1e-3 * (5.0 + 88.0 / 5.0));
    assert!((boxed.boundary_layer() - expected).abs() < 1e-15);
    // A model ten times worse at 250 Hz: κ h (C + b) = 9 ≥ 1.8, no layer helps.
    let hopeless = ModelErrorBounds {
        mass_ratio: 100.0,
        bias_velocity_gain: 17.6,
    };
    let error = controller(4e-3)
        .unwrap()
        .with_model_error(hopeless)
        .unwrap_err();
    assert_eq!(
        error,
        SamplingError::ModelError {
            mass_ratio: 100.0,
            bias_velocity_gain: 17.6
        }
    );
    let message = error.to_string();
    assert!(
        message.contains("stable iff h κ (Ŵ/ε + k C + b) < 2"),
        "{message}"
    );
    assert!(message.contains("raise the rate or lower C"), "{message}");
    assert!(controller(f64::NAN).is_err());
}

#[test]
fn a_delay_longer_than_the_run_is_refused_not_an_overflow() {
    let (q0, qd0) = paper_start();
    for delay in [11, usize::MAX] {
        let options = Options {
            mode: Mode::Sampled { rate: 1000.0 },
            t_end: 0.01,
            delay,
            ..Options::default()
        };
        let error = simulate(
            &truth(2.0, 2.0, 2.0),
            &vsc(ForceFilter::Deadbeat),
            &q0,
            &qd0,
            &options,
        )
        .unwrap_err();
        assert!(
            error.0.contains("longer than the run (10 periods"),
            "{}",
            error.0
        );
    }
}
