//! Variable structure position and force control on the transformed model, Theorem 2
//! and Corollary 3 (eq. 35-47, 64-66).

use nalgebra::{SMatrix, SVector};

use super::force_loop::{ForceFilter, ForceLoop, SamplingError};
use super::gains::{self, non_negative, positive};
use super::step::{self, Signal, StepError};
use super::trajectory::ReferenceSample;
use crate::{Real, TransformedPlant};

/// Which sliding surface [`TVsc::t_vsc`] uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u8)]
pub enum Surface {
    /// `S = (x2' − x2d') + C (x2 − x2d)`, eq. (64)-(66), as in the paper's Example.
    #[default]
    Proportional = 0,
    /// `S = (x2' − x2d') + 2C (x2 − x2d) + C² ∫(x2 − x2d)`, eq. (43)-(47), which
    /// removes steady-state error from friction and disturbances.
    Integral = 1,
}

impl Surface {
    /// 0 for [`Surface::Proportional`], 1 for [`Surface::Integral`]: the generated law
    /// blends the two surfaces with this weight, exactly and without a branch.
    #[inline(always)]
    pub fn weight<R: Real>(self) -> R {
        R::from_f64(f64::from(self as u8))
    }
}

/// The gains and switching bounds of [`TVsc::t_vsc`].
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// use vsc::nalgebra::{Matrix1, Vector1};
/// use vsc::{SamplingError, Surface, TVscGains};
///
/// // The paper's gains with the integral surface of eq. (43) and a tenth of its G_f.
/// let gains = TVscGains {
///     surface: Surface::Integral,
///     g_f: Matrix1::new(10.0),
///     ..TVscGains::<f64, 1, 1>::paper_example()
/// };
/// assert!(gains.validate().is_ok());
/// let negative = TVscGains { w_hat: Vector1::new(-1.0), ..gains };
/// assert!(matches!(negative.validate(), Err(SamplingError::Gain { gain: "Ŵ", .. })));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TVscGains<R: Real, const M: usize, const P: usize> {
    /// The sliding surface slopes C = diag(c_i > 0) of eq. (43) or (64).
    pub c: SVector<R, P>,
    /// The boundary layer floor ε1 > 0 of eq. (29) (or 0, with ε2 = 0, for `sgn`).
    /// Sampled, [`TVscController`] raises it to the floor that keeps the discrete layer
    /// stable, about `κ h Ŵ / 1.8` ([`TVscController::with_model_error`]).
    pub epsilon1: R,
    /// The boundary layer growth ε2 ≥ 0: ε_i = max(ε1, ε2 |x2_i − x2d_i|).
    /// `epsilon1 = epsilon2 = 0` gives the pure `sgn` law of eq. (45) (see
    /// [`BOUNDARY_LAYER_FLOOR`](super::BOUNDARY_LAYER_FLOOR)).
    pub epsilon2: R,
    /// The switching bounds Ŵ_i > |W_i| of eq. (38)-(39) (and Corollary 3).
    pub w_hat: SVector<R, P>,
    /// The force feedback gain G_f (m x m, symmetric, non-negative definite), eq. (35).
    ///
    /// In continuous time any such G_f works. Sampled, the force reading passes
    /// through the filter `λf ← λf + a (λm − λf)` of [`TVscController`], and the loop is
    /// stable iff `0 < a (1 + g) < 2` for every eigenvalue g of G_f; the default
    /// (deadbeat) `a = 1/(1 + G_f)` meets it for every G_f at every rate. Fed back raw
    /// (`a = 1`), G_f must stay below 1 (`docs/MATH.md`, "The digital force loop").
    pub g_f: SMatrix<R, M, M>,
    /// The sliding surface.
    pub surface: Surface,
}

impl<R: Real> TVscGains<R, 1, 1> {
    /// The paper's Example: C = 5, ε1 = 0.01, ε2 = 1, Ŵ = 16, G_f = 100, the
    /// proportional surface of eq. (64).
    pub fn paper_example() -> Self {
        Self {
            c: SVector::from([R::from_f64(5.0)]),
            epsilon1: R::from_f64(0.01),
            epsilon2: R::from_f64(1.0),
            w_hat: SVector::from([R::from_f64(16.0)]),
            g_f: SMatrix::from([[R::from_f64(100.0)]]),
            surface: Surface::Proportional,
        }
    }
}

impl<R: Real, const M: usize, const P: usize> TVscGains<R, M, P> {
    /// Checks the gains as [`TVscController`] does when it is built: every value
    /// finite, C > 0, ε1 ≥ 0, `0 ≤ ε2 < c_i` for every slope (the paper's condition
    /// under eq. 29), Ŵ ≥ 0.
    ///
    /// # Errors
    ///
    /// [`SamplingError::Gain`] naming the first gain at fault and its condition, or
    /// [`SamplingError::LayerGrowth`].
    pub fn validate(&self) -> Result<(), SamplingError> {
        gains::entries("C", &self.c, positive, gains::POSITIVE_SLOPE)?;
        gains::scalar("ε1", self.epsilon1, non_negative, gains::LAYER_FLOOR)?;
        gains::scalar("ε2", self.epsilon2, non_negative, gains::LAYER_GROWTH)?;
        gains::layer_below_slopes(self.epsilon2, &self.c)?;
        gains::entries("Ŵ", &self.w_hat, non_negative, gains::SWITCHING_BOUND)?;
        gains::entries("G_f", &self.g_f, gains::any, gains::FINITE)
    }
}

/// Bounds on the nominal model's error over the operating box, which size the
/// boundary layer of a sampled [`TVscController`] (`docs/MATH.md`, "The sampled
/// boundary layer"). The default, `(1, 0)`, is the exact model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelErrorBounds<R> {
    /// κ ≥ the largest eigenvalue of `(E2 M̄ E2ᵀ)⁻¹ (E2 M̄⁰ E2ᵀ)`: how many times
    /// lighter than the model the true free coordinates may be. 10 for the paper's box
    /// α, β ∈ [0.1, 2] (`(4 q2² + 1) / (4 α q2² + β)`).
    pub mass_ratio: R,
    /// b ≥ `|(E2 M̄⁰ E2ᵀ)⁻¹ ∂(E2 F̄⁰)/∂x2'|` in 1/s: the velocity feedback the held
    /// input carries through the model's bias. For the paper's plant
    /// `(8 q2 q2' − 80 q2²) / (4 q2² + 1)`, at most 88/5 = 17.6 for |q2|, |q2'| ≤ 1.
    pub bias_velocity_gain: R,
}

impl<R: Real> Default for ModelErrorBounds<R> {
    fn default() -> Self {
        Self {
            mass_ratio: R::from_f64(1.0),
            bias_velocity_gain: R::from_f64(0.0),
        }
    }
}

/// Theorem 2 / Corollary 3: variable structure position and force control of the
/// transformed model, generated by `vsc::plant!` for plants with `tangent`.
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # use vsc_derive::plant;
/// # plant! {
/// #     /// A bead of mass m on the wire y = x² under gravity; x is its free coordinate.
/// #     pub struct Bead {
/// #         coordinates: [x, y],
/// #         velocities: [dx, dy],
/// #         parameters: { m: 1.0 },
/// #         inertia: [[m, 0.0], [0.0, m]],
/// #         bias: [0.0, 9.81 * m],
/// #         constraint: [y - x.powi(2)],
/// #         tangent: [x],
/// #     }
/// # }
/// use vsc::nalgebra::{Vector1, Vector2};
/// use vsc::{ReferenceSample, TVsc, TVscGains};
///
/// let bead = Bead::<f64>::default();
/// let reference = ReferenceSample {
///     position: Vector1::new(0.5),
///     velocity: Vector1::new(0.0),
///     acceleration: Vector1::new(0.0),
///     force: Vector1::new(3.0),
/// };
/// let (q, qd) = (Vector2::new(0.4, 0.16), Vector2::zeros());
/// let lambda = Vector1::new(2.5); // the measured contact force
/// let u = bead.t_vsc(&q, &qd, &lambda, &reference, &Vector1::zeros(), &TVscGains::paper_example());
/// assert!(u.iter().all(|x| x.is_finite()));
/// ```
#[diagnostic::on_unimplemented(
    message = "`{Self}` has no T-VSC law for these sizes",
    label = "no `t_vsc` for this plant",
    note = "a plant gets T-VSC (Theorem 2, eq. 35 and 47) from the `tangent` field of its `plant!` declaration: \
            if it has none, add `tangent: [X2_1, ...]`, one expression of the coordinates \
            per free coordinate (n − m of them); if it has one, check the sizes: N \
            coordinates, M constraints and P = N − M tangent entries"
)]
pub trait TVsc<R: Real, const N: usize, const M: usize, const P: usize>:
    TransformedPlant<R, N, M, P>
{
    /// `u = Dᵀ (Tᵀ u)` with `Tᵀ u = E1ᵀ G_f (λ − λ_d) − E1ᵀ λ_d + F̄⁰ + M̄⁰ E2ᵀ u_N`
    /// (eq. 35, using `Tᵀ Jᵀ = E1ᵀ`) and `u_N` of eq. (47) for the integral surface
    /// or eq. (66) for the proportional one: `u_N = x2d'' − k C e' − ι C² e − Ŵ ∘ sat(S/ε)`
    /// with `e = x2 − x2d`, `(k, ι) = (1, 0)` or `(2, 1)`, and
    /// `S = e' + k C e + ι C² ∫e`. `integral` is ∫(x2 − x2d) dt (ignored by the
    /// proportional surface); `lambda` the measured contact force.
    fn t_vsc(
        &self,
        q: &SVector<R, N>,
        qd: &SVector<R, N>,
        lambda: &SVector<R, M>,
        reference: &ReferenceSample<R, P, M>,
        integral: &SVector<R, P>,
        gains: &TVscGains<R, M, P>,
    ) -> SVector<R, N>;

    /// The force sensitivity `B = ∂u/∂λ` of [`TVsc::t_vsc`] (`u` is affine in λ,
    /// `u = u0 + B λ`), for solving the algebraic loop with the plant.
    fn t_vsc_force_sensitivity(
        &self,
        q: &SVector<R, N>,
        qd: &SVector<R, N>,
        lambda: &SVector<R, M>,
        reference: &ReferenceSample<R, P, M>,
        integral: &SVector<R, P>,
        gains: &TVscGains<R, M, P>,
    ) -> SMatrix<R, N, M>;
}

/// A Theorem 2 / Corollary 3 controller running every `period` seconds: the nominal
/// plant, the gains, the force filter of the digital force loop, and the integral of
/// the tracking error for the integral surface.
///
/// The README's "Running on a digital controller" shows one in a 1 kHz loop.
///
/// # Example
///
/// ```
/// # extern crate vsc_runtime as vsc;
/// # use vsc_derive::plant;
/// # plant! {
/// #     /// A bead of mass m on the wire y = x² under gravity; x is its free coordinate.
/// #     pub struct Bead {
/// #         coordinates: [x, y],
/// #         velocities: [dx, dy],
/// #         parameters: { m: 1.0 },
/// #         inertia: [[m, 0.0], [0.0, m]],
/// #         bias: [0.0, 9.81 * m],
/// #         constraint: [y - x.powi(2)],
/// #         tangent: [x],
/// #     }
/// # }
/// use vsc::nalgebra::{Vector1, Vector2};
/// use vsc::{PaperTrajectory, TVscController, TVscGains, Trajectory};
///
/// let mut controller = TVscController::new(Bead::<f64>::default(), TVscGains::paper_example(), 0.001)?;
/// let (q, qd, lambda) = (Vector2::new(-1.0, 1.0), Vector2::zeros(), Vector1::new(2.8));
/// // Once per period: read the sensors, step, apply u.
/// let u = controller.try_step(&q, &qd, &lambda, &PaperTrajectory.sample(0.0))?;
/// assert!(u.iter().all(|x| x.is_finite()));
/// // A NaN reading is refused, and the controller's state is left as it was.
/// let bad = Vector2::new(f64::NAN, 1.0);
/// assert!(controller.try_step(&bad, &qd, &lambda, &PaperTrajectory.sample(0.001)).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TVscController<Pl, R: Real, const M: usize, const P: usize> {
    /// The nominal model.
    pub plant: Pl,
    /// Gains and switching bounds.
    pub gains: TVscGains<R, M, P>,
    /// ∫(x2 − x2d) dt so far.
    pub integral: SVector<R, P>,
    period: R,
    force: ForceLoop<R, M>,
    layer_floor: R,
}

impl<Pl, R: Real, const M: usize, const P: usize> TVscController<Pl, R, M, P> {
    /// A controller of `plant` with `gains`, run every `period` seconds, with the
    /// deadbeat force filter ([`ForceFilter::Deadbeat`]); its integral at zero.
    ///
    /// # Errors
    ///
    /// [`SamplingError`] if a gain breaks [`TVscGains::validate`], `period` is not
    /// positive and finite, G_f breaks the rule
    /// of the digital force loop (G_f symmetric with every eigenvalue above −1), or the
    /// rate is so slow that even the exact model's boundary layer cannot be stable
    /// (`h k C ≥ 1.8`, [`SamplingError::ModelError`]).
    pub fn new(plant: Pl, gains: TVscGains<R, M, P>, period: R) -> Result<Self, SamplingError> {
        Self::with_force_filter(plant, gains, period, ForceFilter::Deadbeat)
    }

    /// A controller as [`TVscController::new`], with the force filter `filter`.
    ///
    /// # Errors
    ///
    /// [`SamplingError`] if a gain breaks [`TVscGains::validate`], `period` is not
    /// positive and finite, `filter` and G_f break `0 < a (1 + g) < 2` for an
    /// eigenvalue g of G_f, or `h k C ≥ 1.8` ([`SamplingError::ModelError`]).
    pub fn with_force_filter(
        plant: Pl,
        gains: TVscGains<R, M, P>,
        period: R,
        filter: ForceFilter<R>,
    ) -> Result<Self, SamplingError> {
        gains.validate()?;
        Ok(Self {
            force: ForceLoop::new(filter, &gains.g_f, period)?,
            layer_floor: sampled_layer_floor(&gains, period, 1.0, 0.0).ok_or(
                SamplingError::ModelError {
                    mass_ratio: 1.0,
                    bias_velocity_gain: 0.0,
                },
            )?,
            plant,
            gains,
            integral: SVector::from([R::from_f64(0.0); P]),
            period,
        })
    }

    /// The controller with its boundary layer sized for the nominal model's error
    /// `bounds` (`docs/MATH.md`, "The sampled boundary layer"). Inside the layer the
    /// held input feeds the velocity error back with the gain
    /// `κ (Ŵ/ε + k C + b)` (k = 1 for the proportional surface, 2 for the integral
    /// one; κ and b of [`ModelErrorBounds`]), and the sampled loop is stable iff h
    /// times that gain is below 2; the controller keeps it at most 1.8 by raising ε1 to
    /// `κ h Ŵ / (1.8 − κ h (k C + b))` (the largest over the coordinates) where the
    /// gains' ε1 is thinner.
    ///
    /// # Errors
    ///
    /// [`SamplingError::ModelError`] if a bound is negative or not finite, κ is not
    /// positive, or `κ h (k C + b) ≥ 1.8`: then no boundary layer keeps the sampled
    /// surface stable, and the rate must rise or C fall.
    pub fn with_model_error(mut self, bounds: ModelErrorBounds<R>) -> Result<Self, SamplingError> {
        let (kappa, b) = (
            bounds.mass_ratio.to_f64(),
            bounds.bias_velocity_gain.to_f64(),
        );
        let error = SamplingError::ModelError {
            mass_ratio: kappa,
            bias_velocity_gain: b,
        };
        if !(kappa > 0.0 && kappa.is_finite() && b >= 0.0 && b.is_finite()) {
            return Err(error);
        }
        self.layer_floor = sampled_layer_floor(&self.gains, self.period, kappa, b).ok_or(error)?;
        Ok(self)
    }

    /// The boundary layer floor ε1 the sampled law uses: the gains' ε1, or the floor of
    /// [`TVscController::with_model_error`] (by default for the exact model) if that is
    /// wider.
    pub fn boundary_layer(&self) -> R {
        self.gains.epsilon1.max(self.layer_floor)
    }

    /// The sampling period in seconds.
    pub fn period(&self) -> R {
        self.period
    }

    /// The force filter, with the filtered force λf the last step fed back.
    pub fn force_loop(&self) -> &ForceLoop<R, M> {
        &self.force
    }

    /// The control input to hold for the next period, from the measured `q`, `q'`,
    /// the force reading `lambda` and the reference sample: `t_vsc` with the filtered
    /// force λf and the sampled boundary layer ([`TVscController::boundary_layer`]).
    /// Then advances the integral of `x2 − x2d` by one period (explicit Euler, so `u`
    /// uses the integral up to the start of the step).
    ///
    /// # Errors
    ///
    /// [`StepError`] if a reading, the reference or the integral is NaN or infinite,
    /// or the law is not finite at them (a singular model or chart at `q`). The
    /// controller is then left as it was: the force filter and the integral keep their
    /// values, so one bad reading does not spoil the steps after it.
    pub fn try_step<const N: usize>(
        &mut self,
        q: &SVector<R, N>,
        qd: &SVector<R, N>,
        lambda: &SVector<R, M>,
        reference: &ReferenceSample<R, P, M>,
    ) -> Result<SVector<R, N>, StepError>
    where
        Pl: TVsc<R, N, M, P>,
    {
        step::readings(q, qd, Some(lambda), reference)?;
        step::finite(Signal::Integral, &self.integral)?;
        let mut force = self.force;
        let filtered = force.update(lambda);
        let gains = TVscGains {
            epsilon1: self.boundary_layer(),
            ..self.gains
        };
        let u = self
            .plant
            .t_vsc(q, qd, &filtered, reference, &self.integral, &gains);
        let u = step::finite_input(u)?;
        let (x2, _) = self.plant.chart(q, qd);
        let error = x2.zip_map(&reference.position, |x, xd| x - xd);
        let h = self.period;
        let integral = self.integral.zip_map(&error, |i, e| i + e * h);
        step::finite(Signal::Integral, &integral)?;
        self.force = force;
        self.integral = integral;
        Ok(u)
    }

    /// [`TVscController::try_step`] for a caller that handles a non-finite input
    /// itself: a refused step returns NaN in every entry (never a finite input) and
    /// leaves the controller as it was.
    pub fn step<const N: usize>(
        &mut self,
        q: &SVector<R, N>,
        qd: &SVector<R, N>,
        lambda: &SVector<R, M>,
        reference: &ReferenceSample<R, P, M>,
    ) -> SVector<R, N>
    where
        Pl: TVsc<R, N, M, P>,
    {
        self.try_step(q, qd, lambda, reference)
            .unwrap_or_else(|_| step::refused())
    }
}

/// The thinnest boundary layer whose sampled surface stays stable with a 10 % margin
/// for a model with the errors κ = `mass_ratio` and b = `bias_velocity_gain` of
/// [`ModelErrorBounds`]: inside the layer the held input feeds the velocity error back
/// with the gain `κ (Ŵ/ε + k C + b)`, `k = 1 + ι` (2 for the integral surface), and
/// the sampled double integrator is stable iff h times it is below 2; so
/// `ε ≥ κ h Ŵ / (1.8 − κ h (k C + b))` for every coordinate. `None` if no layer can
/// meet it: the rate is too slow for C and b at this κ.
fn sampled_layer_floor<R: Real, const M: usize, const P: usize>(
    gains: &TVscGains<R, M, P>,
    period: R,
    mass_ratio: f64,
    bias_velocity_gain: f64,
) -> Option<R> {
    let h = period.to_f64();
    let k = 1.0 + gains.surface.weight::<f64>();
    let mut floor = 0.0f64;
    for (w, c) in gains.w_hat.iter().zip(gains.c.iter()) {
        let margin = 1.8 - mass_ratio * h * (k * c.to_f64() + bias_velocity_gain);
        if margin.is_nan() || margin <= 0.0 {
            return None;
        }
        floor = floor.max(mass_ratio * h * libm::fabs(w.to_f64()) / margin);
    }
    Some(R::from_f64(floor))
}
