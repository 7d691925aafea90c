//! The guideway: a Bernoulli-Euler beam by modal superposition (report §2, Eqs. 4-16 and 25-28).
//!
//! Two layouts are modelled. A *guideway unit* is what repeats along the line:
//! - `SingleSpan`: one simply supported span of length L (unit length L);
//! - `TwoSpan`: two equal continuous spans, pinned at 0, L and 2L (unit length 2L).
//!
//! Mode shapes are written in the dimensionless coordinate ξ = x/L and normalised by their
//! modal mass, which is *computed* by quadrature (not assumed), so that
//! `∫ m ψ_m ψ_n dx = δ_mn` over the unit and every modal equation reads
//! `q̈_n + 2ζ ω_n q̇_n + ω_n² q_n = ψ_n(x_F) F(t)`.

use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};

mod chain;
mod fe;
mod fe_modes;
mod spread;
mod statics;
mod table;

use chain::HermiteSite;
pub use chain::{
    ELEMENTS_PER_HALF_WAVE, HermiteShape, MAX_CHAIN_SPANS, MAX_ELEMENTS_PER_SPAN,
    MIN_ELEMENTS_PER_SPAN, SpanChain,
};
pub use spread::SpreadGrid;
pub use statics::{simply_supported_influence, two_span_static_deflection_m};
pub use table::ModeTable;

use crate::error::{Result, invalid, require_in, require_positive};

/// The largest number of modes a guideway may carry.
pub const MAX_MODES: usize = 50;

/// The span arrangement of one guideway unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Layout {
    /// One simply supported span.
    SingleSpan,
    /// Two equal continuous spans (pinned at 0, L, 2L).
    TwoSpan,
}

impl Layout {
    /// Number of spans in one guideway unit.
    pub fn spans(self) -> usize {
        match self {
            Layout::SingleSpan => 1,
            Layout::TwoSpan => 2,
        }
    }
}

/// One simply supported span or two equal continuous spans, by their analytic modes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    /// The span arrangement.
    pub layout: Layout,
    /// One span's length L.
    pub span_m: f64,
    /// Beam mass per unit length m.
    pub mass_kg_per_m: f64,
    /// Bending stiffness EI.
    pub bending_stiffness_n_m2: f64,
    /// Modal damping ratio ζ_n, the same for every mode.
    pub damping_ratio: f64,
    /// Number of modes n kept in the expansion (1 to 50).
    pub modes: usize,
}

impl Beam {
    /// Builds a beam from its first natural frequency instead of EI (ω_1 = π²/L² √(EI/m)).
    pub fn from_first_frequency(
        layout: Layout,
        span_m: f64,
        mass_kg_per_m: f64,
        first_frequency_hz: f64,
        damping_ratio: f64,
        modes: usize,
    ) -> Result<Self> {
        require_positive("first_frequency_hz", first_frequency_hz)?;
        require_positive("span_m", span_m)?;
        require_positive("mass_kg_per_m", mass_kg_per_m)?;
        let omega1 = 2.0 * std::f64::consts::PI * first_frequency_hz;
        let c = omega1 * span_m * span_m / (std::f64::consts::PI * std::f64::consts::PI);
        let g = Beam {
            layout,
            span_m,
            mass_kg_per_m,
            bending_stiffness_n_m2: mass_kg_per_m * c * c,
            damping_ratio,
            modes,
        };
        g.validate()?;
        Ok(g)
    }

    /// The reference beam that gives absolute values to a problem stated by the report's
    /// dimensionless groups: one span of 25 m, 4000 kg/m, first frequency 5 Hz, ζ_n 2 %.
    /// Ratio outputs do not depend on it (the groups fix them).
    pub fn dimensionless_reference(layout: Layout, modes: usize) -> Result<Self> {
        Beam::from_first_frequency(layout, 25.0, 4000.0, 5.0, 0.02, modes)
    }

    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<()> {
        require_positive("span_m", self.span_m)?;
        require_positive("mass_kg_per_m", self.mass_kg_per_m)?;
        require_positive("bending_stiffness_N_m2", self.bending_stiffness_n_m2)?;
        validate_modal(self.damping_ratio, self.modes)
    }

    /// √(EI/m), m²/s.
    fn flexural_speed(&self) -> f64 {
        (self.bending_stiffness_n_m2 / self.mass_kg_per_m).sqrt()
    }

    /// ω_1 = π²/L² √(EI/m) (Eq. 6). The same for both layouts: the two-span beam's first
    /// mode is the antisymmetric sin(πx/L).
    pub fn first_omega_rad_s(&self) -> f64 {
        let pi = std::f64::consts::PI;
        pi * pi / (self.span_m * self.span_m) * self.flexural_speed()
    }

    /// f_1 in Hz.
    pub fn first_frequency_hz(&self) -> f64 {
        self.first_omega_rad_s() / (2.0 * std::f64::consts::PI)
    }

    /// Critical speed v_c = 2 f_1 L (Eq. 7).
    pub fn critical_speed_m_s(&self) -> f64 {
        2.0 * self.first_frequency_hz() * self.span_m
    }

    /// v_r = v / v_c.
    pub fn speed_ratio(&self, speed_m_s: f64) -> f64 {
        speed_m_s / self.critical_speed_m_s()
    }

    /// v = v_r · v_c.
    pub fn speed_from_ratio(&self, speed_ratio: f64) -> f64 {
        speed_ratio * self.critical_speed_m_s()
    }

    /// The length of one repeating unit: L or 2L.
    pub fn unit_length_m(&self) -> f64 {
        self.span_m * self.layout.spans() as f64
    }

    /// Static midspan deflection under a point load at midspan of a simply supported span,
    /// P L³ / 48 EI; the reference of the moving-force ratio u.
    pub fn static_midspan_deflection_m(&self, force_n: f64) -> f64 {
        force_n * self.span_m.powi(3) / (48.0 * self.bending_stiffness_n_m2)
    }

    /// y_m = 2 W / (m L ω_1²) (Eq. 30), the reference of the vehicle-model ratio Y.
    pub fn report_reference_deflection_m(&self, weight_n: f64) -> f64 {
        2.0 * weight_n / (self.mass_kg_per_m * self.span_m * self.first_omega_rad_s().powi(2))
    }

    /// The mass-normalised modal basis of this guideway.
    pub fn modal_basis(&self) -> Result<ModalBasis> {
        self.validate()?;
        let l = self.span_m;
        let norms = dimensionless_modal_integrals(self.layout);
        let modes = (1..=self.modes)
            .map(|n| {
                let shape = ModeShape::of(self.layout, n);
                // Modal mass M_n = m L ∫ φ_n(ξ)² dξ over the unit; ψ_n = φ_n / √M_n.
                let modal_mass = self.mass_kg_per_m * l * norms[n - 1];
                let lambda = shape.lambda();
                Mode {
                    shape,
                    amplitude: 1.0 / modal_mass.sqrt(),
                    omega_rad_s: lambda * lambda / (l * l) * self.flexural_speed(),
                    damping_ratio: self.damping_ratio,
                }
            })
            .collect::<Vec<Mode>>();
        // max_x Σ ψ_n(x)²: ψ_n² = φ_n² / (m L ∫φ_n²) and amplitude_1² = 1 / (m L ∫φ_1²).
        let max_psi_squared = match modes.first() {
            Some(first) => {
                let per_ml = first.amplitude * first.amplitude * norms[0];
                max_shape_sum(self.layout)[modes.len() - 1] * per_ml
            }
            None => 0.0,
        };
        Ok(ModalBasis {
            spans_m: vec![l; self.layout.spans()],
            span_m: l,
            modes,
            max_psi_squared,
        })
    }
}

/// Checks what every flexible guideway shares: the modal damping ratio and the modes kept.
pub(crate) fn validate_modal(damping_ratio: f64, modes: usize) -> Result<()> {
    require_in("damping_ratio", damping_ratio, 0.0, 1.0)?;
    if modes == 0 || modes > MAX_MODES {
        return Err(invalid(
            "modes",
            modes,
            &format!("a whole number from 1 to {MAX_MODES}"),
        ));
    }
    Ok(())
}

/// A rigid guideway: it does not deflect, and carries only its running surface's profile.
/// `span_m` is the length over which a per-span profile repeats and the unit of a steady
/// state (the joint pitch of the line).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rigid {
    /// The joint pitch, m.
    pub span_m: f64,
}

/// The guideway: what carries the vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Guideway {
    /// One span or two equal continuous spans, by their analytic modes (ANL-92/19 §2).
    Beam(Beam),
    /// A rigid guideway: the limit of a beam as EI → ∞.
    Rigid(Rigid),
    /// A chain of spans by finite elements (any spans, continuous or not, elastic bearings).
    Chain(SpanChain),
}

impl From<SpanChain> for Guideway {
    fn from(c: SpanChain) -> Self {
        Guideway::Chain(c)
    }
}

impl From<Rigid> for Guideway {
    fn from(r: Rigid) -> Self {
        Guideway::Rigid(r)
    }
}

impl From<Beam> for Guideway {
    fn from(b: Beam) -> Self {
        Guideway::Beam(b)
    }
}

impl Guideway {
    /// The beam, if the guideway is one.
    pub fn beam(&self) -> Option<&Beam> {
        match self {
            Guideway::Beam(b) => Some(b),
            _ => None,
        }
    }

    /// The span chain, if the guideway is one.
    pub fn chain(&self) -> Option<&SpanChain> {
        match self {
            Guideway::Chain(c) => Some(c),
            _ => None,
        }
    }

    /// Whether the guideway deflects (a beam or a chain; not the rigid guideway).
    pub fn is_flexible(&self) -> bool {
        !matches!(self, Guideway::Rigid(_))
    }

    /// The beam, to change, if the guideway is one.
    pub fn beam_mut(&mut self) -> Option<&mut Beam> {
        match self {
            Guideway::Beam(b) => Some(b),
            _ => None,
        }
    }

    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<()> {
        match self {
            Guideway::Beam(b) => b.validate(),
            Guideway::Rigid(r) => require_positive("span_m", r.span_m),
            Guideway::Chain(c) => c.validate(),
        }
    }

    /// One span's length L (the first span; a rigid guideway's joint pitch).
    pub fn span_m(&self) -> f64 {
        match self {
            Guideway::Beam(b) => b.span_m,
            Guideway::Rigid(r) => r.span_m,
            Guideway::Chain(c) => c.spans_m.first().copied().unwrap_or(f64::NAN),
        }
    }

    /// The number of spans in a repeating unit.
    pub fn spans(&self) -> usize {
        match self {
            Guideway::Beam(b) => b.layout.spans(),
            Guideway::Rigid(_) => 1,
            Guideway::Chain(c) => c.spans_m.len(),
        }
    }

    /// The length of one repeating unit.
    pub fn unit_length_m(&self) -> f64 {
        match self {
            Guideway::Beam(b) => b.unit_length_m(),
            Guideway::Rigid(r) => r.span_m,
            Guideway::Chain(c) => c.unit_length_m(),
        }
    }

    /// Modes kept (none on a rigid guideway).
    pub fn modes(&self) -> usize {
        match self {
            Guideway::Beam(b) => b.modes,
            Guideway::Rigid(_) => 0,
            Guideway::Chain(c) => c.modes,
        }
    }

    /// ω_1, rad/s (none on a rigid guideway).
    pub fn first_omega_rad_s(&self) -> Option<f64> {
        self.beam().map(Beam::first_omega_rad_s)
    }

    /// f_1, Hz.
    pub fn first_frequency_hz(&self) -> Option<f64> {
        self.beam().map(Beam::first_frequency_hz)
    }

    /// v_c = 2 f_1 L, m/s (none on a rigid guideway: nothing resonates with the spans).
    pub fn critical_speed_m_s(&self) -> Option<f64> {
        self.beam().map(Beam::critical_speed_m_s)
    }

    /// v_r = v / v_c.
    pub fn speed_ratio(&self, speed_m_s: f64) -> Option<f64> {
        self.beam().map(|b| b.speed_ratio(speed_m_s))
    }

    /// v = v_r · v_c (a rigid guideway has no v_c: NaN).
    pub fn speed_from_ratio(&self, speed_ratio: f64) -> f64 {
        self.beam()
            .map_or(f64::NAN, |b| b.speed_from_ratio(speed_ratio))
    }

    /// The beam's mass per metre.
    pub fn mass_kg_per_m(&self) -> Option<f64> {
        self.beam().map(|b| b.mass_kg_per_m)
    }

    /// P L³/48EI, the moving-force ratio's reference.
    pub fn static_midspan_deflection_m(&self, force_n: f64) -> Option<f64> {
        self.beam().map(|b| b.static_midspan_deflection_m(force_n))
    }

    /// y_m = 2 W/(m L ω_1²) (Eq. 30).
    pub fn report_reference_deflection_m(&self, weight_n: f64) -> Option<f64> {
        self.beam()
            .map(|b| b.report_reference_deflection_m(weight_n))
    }

    /// The modal basis (none for a rigid guideway: no modes).
    pub fn modal_basis(&self) -> Result<ModalBasis> {
        match self {
            Guideway::Beam(b) => b.modal_basis(),
            Guideway::Rigid(r) => {
                self.validate()?;
                Ok(ModalBasis::rigid(r.span_m))
            }
            Guideway::Chain(c) => c.modal_basis(),
        }
    }
}

/// The shape of one mode in ξ = x/L.
#[derive(Clone, Debug, PartialEq)]
pub enum ModeShape {
    /// φ = sin(λ ξ) over the whole unit. Single span: λ = nπ. Two span, odd n: λ = (n+1)π/2
    /// (Eq. 9); these antisymmetric modes are the single-span modes of each span.
    Sine {
        /// λ.
        lambda: f64,
    },
    /// The symmetric two-span mode (Eq. 10): in each span the clamped-pinned shape
    /// φ = sin(kσ) − (sin k / sinh k) sinh(kσ), σ = ξ on the first span and 2 − ξ on the
    /// second, with tan k = tanh k (Eq. 11).
    ClampedPinned {
        /// The root k of tan k = tanh k.
        k: f64,
    },
    /// A finite-element mode of a span chain: the Hermite interpolation of its eigenvector.
    Hermite(Arc<HermiteShape>),
}

impl ModeShape {
    /// The n-th (1-based) mode of a layout, in order of frequency.
    pub fn of(layout: Layout, n: usize) -> Self {
        let pi = std::f64::consts::PI;
        match layout {
            Layout::SingleSpan => ModeShape::Sine {
                lambda: n as f64 * pi,
            },
            Layout::TwoSpan if n % 2 == 1 => ModeShape::Sine {
                lambda: (n + 1) as f64 * pi / 2.0,
            },
            Layout::TwoSpan => ModeShape::ClampedPinned {
                k: clamped_pinned_root(n / 2),
            },
        }
    }

    /// The eigenvalue λ_n, with ω_n = λ_n²/L² √(EI/m) (Eq. 15).
    pub fn lambda(&self) -> f64 {
        match *self {
            ModeShape::Sine { lambda } => lambda,
            ModeShape::ClampedPinned { k } => k,
            ModeShape::Hermite(ref h) => h.lambda,
        }
    }

    /// φ(ξ), φ'(ξ) = dφ/dξ and φ''(ξ), evaluated directly (reference implementation; the
    /// time-stepping uses `ModeTable`).
    pub fn eval(&self, xi: f64) -> (f64, f64, f64) {
        match *self {
            ModeShape::Sine { lambda } => {
                let (s, c) = (lambda * xi).sin_cos();
                (s, lambda * c, -lambda * lambda * s)
            }
            ModeShape::ClampedPinned { k } => {
                let (sigma, dsigma) = if xi <= 1.0 {
                    (xi, 1.0)
                } else {
                    (2.0 - xi, -1.0)
                };
                let h = HyperbolicRatio::new(k, sigma);
                let (s, c) = (k * sigma).sin_cos();
                let sk = k.sin();
                (
                    s - sk * h.sinh,
                    dsigma * k * (c - sk * h.cosh),
                    -k * k * (s + sk * h.sinh),
                )
            }
            ModeShape::Hermite(ref h) => h.eval(xi),
        }
    }

    /// ∫₀^ξ φ dξ', exactly (the mean of a mode over a spread load is a difference of two).
    pub fn integral(&self, xi: f64) -> f64 {
        match *self {
            ModeShape::Sine { lambda } => (1.0 - (lambda * xi).cos()) / lambda,
            ModeShape::ClampedPinned { k } => {
                // On the first span ∫ sin kσ − (sin k/sinh k) sinh kσ; the second span is the
                // mirror image (the mode is symmetric about the middle support).
                let first = |s: f64| {
                    let h = HyperbolicRatio::new(k, s);
                    let h0 = HyperbolicRatio::new(k, 0.0);
                    ((1.0 - (k * s).cos()) - k.sin() * (h.cosh - h0.cosh)) / k
                };
                if xi <= 1.0 {
                    first(xi)
                } else {
                    2.0 * first(1.0) - first((2.0 - xi).max(0.0))
                }
            }
            ModeShape::Hermite(ref h) => h.integral(xi),
        }
    }
}

/// sinh(kσ)/sinh(k) and cosh(kσ)/sinh(k), computed without overflow for large k.
struct HyperbolicRatio {
    sinh: f64,
    cosh: f64,
}

impl HyperbolicRatio {
    fn new(k: f64, sigma: f64) -> Self {
        let ep = (k * (sigma - 1.0)).exp();
        let em = (-k * (sigma + 1.0)).exp();
        let d = 1.0 - (-2.0 * k).exp();
        HyperbolicRatio {
            sinh: (ep - em) / d,
            cosh: (ep + em) / d,
        }
    }
}

/// The j-th positive root (j ≥ 1) of tan k = tanh k (Eq. 11): 3.9266, 7.0686, 10.2102, …
/// The report prints the first as 3.39, an OCR error (tan 3.39 ≈ 0.25, tanh 3.39 ≈ 0.998).
pub fn clamped_pinned_root(j: usize) -> f64 {
    // Roots lie just below (j + 1/4)π, where tanh k → 1. Newton on
    // g(k) = sin k − cos k · tanh k, which has the same roots and no poles.
    let mut k = (j as f64 + 0.25) * std::f64::consts::PI;
    for _ in 0..50 {
        let (s, c) = k.sin_cos();
        let t = k.tanh();
        let g = s - c * t;
        let dg = c + s * t - c * (1.0 - t * t);
        let step = g / dg;
        k -= step;
        if step.abs() < 1e-15 * k {
            break;
        }
    }
    k
}

/// ∫ φ_n(ξ)² dξ over the unit for n = 1..=MAX_MODES, by composite Gauss–Legendre quadrature.
/// Computed once per layout and cached; it does not depend on L, m or EI.
fn dimensionless_modal_integrals(layout: Layout) -> &'static [f64] {
    static SINGLE: OnceLock<Vec<f64>> = OnceLock::new();
    static TWO: OnceLock<Vec<f64>> = OnceLock::new();
    let cell = match layout {
        Layout::SingleSpan => &SINGLE,
        Layout::TwoSpan => &TWO,
    };
    cell.get_or_init(|| {
        (1..=MAX_MODES)
            .map(|n| {
                let shape = ModeShape::of(layout, n);
                integrate_unit(layout, |xi| shape.eval(xi).0.powi(2))
            })
            .collect()
    })
}

/// max over the unit of Σ_{n≤N} φ_n(ξ)² / ∫φ_n², for N = 1..MAX_MODES: times 1/(m L) it is the
/// largest Σψ_n(x)² the contact meets, the gain of the suspension's coupling into the modes.
/// Sampled on 2000 points a span (the peaks of the sum are broad: the sampling error is below
/// (λ_N Δξ)²/8 ≈ 3e-3 relative at N = 50), computed once per layout.
fn max_shape_sum(layout: Layout) -> &'static [f64] {
    static SINGLE: OnceLock<Vec<f64>> = OnceLock::new();
    static TWO: OnceLock<Vec<f64>> = OnceLock::new();
    let cell = match layout {
        Layout::SingleSpan => &SINGLE,
        Layout::TwoSpan => &TWO,
    };
    cell.get_or_init(|| {
        let norms = dimensionless_modal_integrals(layout);
        let shapes: Vec<ModeShape> = (1..=MAX_MODES).map(|n| ModeShape::of(layout, n)).collect();
        let points = 2000 * layout.spans();
        let mut best = vec![0.0f64; MAX_MODES];
        for i in 0..=points {
            let xi = i as f64 / 2000.0;
            let mut sum = 0.0;
            for (n, (shape, norm)) in shapes.iter().zip(norms).enumerate() {
                sum += shape.eval(xi).0.powi(2) / norm;
                best[n] = best[n].max(sum);
            }
        }
        best
    })
}

/// Integrates f(ξ) over the unit [0, spans] with 5-point Gauss–Legendre on 400 panels per
/// span: exact to rounding for the squared mode shapes up to λ ≈ 160 (50 modes).
pub fn integrate_unit(layout: Layout, f: impl Fn(f64) -> f64) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683,
        0.538_469_310_105_683,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
        0.236_926_885_056_189,
    ];
    let panels = 400 * layout.spans();
    let h = layout.spans() as f64 / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let mid = (p as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W.iter()) {
            sum += w * f(mid + 0.5 * h * x);
        }
    }
    0.5 * h * sum
}

/// One mass-normalised mode: ψ(x) = amplitude · φ(x/L).
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// The shape in ξ = x/L.
    pub shape: ModeShape,
    /// 1/√M_n, kg^-1/2.
    pub amplitude: f64,
    /// ω_n.
    pub omega_rad_s: f64,
    /// ζ_n.
    pub damping_ratio: f64,
}

/// The modal basis of a guideway unit.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalBasis {
    /// The lengths of the unit's spans, in order (a per-span profile restarts at each).
    pub spans_m: Vec<f64>,
    /// The first span's length L: the length that makes the mode shapes' ξ = x/L.
    pub span_m: f64,
    /// The modes, in order of frequency.
    pub modes: Vec<Mode>,
    /// max_x Σ_n ψ_n(x)² over the unit: the gain of the suspension's coupling into the modes.
    pub max_psi_squared: f64,
}

impl ModalBasis {
    /// The number of modes.
    pub fn len(&self) -> usize {
        self.modes.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// The length of one repeating unit, the sum of its spans.
    pub fn unit_length_m(&self) -> f64 {
        self.spans_m.iter().sum()
    }

    /// Where each span starts and ends along the unit, m.
    pub fn span_bounds_m(&self) -> Vec<(f64, f64)> {
        let mut start = 0.0;
        self.spans_m
            .iter()
            .map(|l| {
                let b = (start, start + l);
                start += l;
                b
            })
            .collect()
    }

    /// Each span's midspan, m from the unit's start.
    pub fn midspans_m(&self) -> Vec<f64> {
        self.span_bounds_m()
            .iter()
            .map(|(a, b)| 0.5 * (a + b))
            .collect()
    }

    /// Whether all spans have the same length (a per-span profile then repeats on a grid
    /// whose nodes fall on every support).
    pub fn equal_spans(&self) -> bool {
        self.spans_m.iter().all(|l| *l == self.span_m)
    }

    /// The number of spans in the unit.
    pub fn spans(&self) -> usize {
        self.spans_m.len()
    }

    /// max_x Σ_n ψ_n(x)² over the unit (sampled; see `max_shape_sum`).
    pub fn max_psi_squared_sum(&self) -> f64 {
        self.max_psi_squared
    }

    /// A rigid guideway's basis: no modes, spans of `span_m`.
    pub fn rigid(span_m: f64) -> Self {
        ModalBasis {
            spans_m: vec![span_m],
            span_m,
            modes: Vec::new(),
            max_psi_squared: 0.0,
        }
    }

    /// ψ_n(x) for every mode, into `out`.
    pub fn shapes_at(&self, x_m: f64, out: &mut [f64]) {
        let xi = x_m / self.span_m;
        self.shapes_with(xi, self.hermite_site(xi).as_ref(), out);
    }

    /// `shapes_at` at ξ, with its site on the grid where there is one.
    fn shapes_with(&self, xi: f64, site: Option<&HermiteSite>, out: &mut [f64]) {
        for (o, m) in out.iter_mut().zip(&self.modes) {
            *o = m.amplitude * Self::eval(m, xi, site).0;
        }
    }

    /// ∫₀^x ψ_n dx' for every mode, into `out`, m·kg^-1/2.
    pub fn integrals_at(&self, x_m: f64, out: &mut [f64]) {
        let xi = x_m / self.span_m;
        self.integrals_with(xi, self.hermite_site(xi).as_ref(), out);
    }

    /// `integrals_at` at ξ, with its site on the grid where there is one.
    fn integrals_with(&self, xi: f64, site: Option<&HermiteSite>, out: &mut [f64]) {
        for (o, m) in out.iter_mut().zip(&self.modes) {
            let integral = match (&m.shape, site) {
                (ModeShape::Hermite(h), Some(s)) => h.integral_at(s),
                (shape, _) => shape.integral(xi),
            };
            *o = m.amplitude * self.span_m * integral;
        }
    }

    /// dψ_n/dx at x for every mode, into `out`, kg^-1/2 per m.
    pub fn slopes_at(&self, x_m: f64, out: &mut [f64]) {
        let xi = x_m / self.span_m;
        let site = self.hermite_site(xi);
        for (o, m) in out.iter_mut().zip(&self.modes) {
            *o = m.amplitude * Self::eval(m, xi, site.as_ref()).1 / self.span_m;
        }
    }

    /// Where ξ falls on the finite-element grid, when every mode is a Hermite shape on one
    /// grid (a chain's): located once for all the modes, not once a mode. The values are the
    /// same as each shape's own `eval` and `integral`, which locate it the same way.
    fn hermite_site(&self, xi: f64) -> Option<HermiteSite> {
        let ModeShape::Hermite(first) = &self.modes.first()?.shape else {
            return None;
        };
        self.modes
            .iter()
            .all(|m| matches!(&m.shape, ModeShape::Hermite(h) if h.shares_grid(first)))
            .then(|| first.site(xi))
    }

    /// φ, φ' and φ'' of mode `m` at ξ, at `site` when there is one.
    fn eval(m: &Mode, xi: f64, site: Option<&HermiteSite>) -> (f64, f64, f64) {
        match (&m.shape, site) {
            (ModeShape::Hermite(h), Some(s)) => h.eval_at(s),
            (shape, _) => shape.eval(xi),
        }
    }

    /// The modes laid out on their one finite-element grid (a chain's), to evaluate every
    /// mode at once under a spread load (`SpreadGrid::spread_shapes`); None for other shapes.
    pub fn spread_grid(&self) -> Option<SpreadGrid> {
        SpreadGrid::new(self)
    }

    /// Each mode's mean ψ̄_n over a load spread uniformly over [front − ℓ, front] (ψ = 0 off
    /// the unit; for ℓ = 0, ψ_n(front) on the unit), from the shapes' exact antiderivatives;
    /// and, when `rate` is given, dψ̄_n/d(front), which times the speed is the rate at which
    /// the load meets the mode. `lo` and `hi` are scratch, one value a mode.
    pub fn spread_shapes(
        &self,
        front_m: f64,
        length_m: f64,
        mean: &mut [f64],
        rate: Option<&mut [f64]>,
        lo: &mut [f64],
        hi: &mut [f64],
    ) {
        let unit = self.unit_length_m();
        let (x0, x1) = match Extent::of(front_m, length_m, unit) {
            Extent::Off => return zero_shapes(mean, rate),
            Extent::Point => {
                self.shapes_at(front_m, mean);
                if let Some(r) = rate {
                    self.slopes_at(front_m, r);
                }
                return;
            }
            Extent::Over { x0_m, x1_m } => (x0_m, x1_m),
        };
        // Each end located on the grid once, for its integrals and its shapes alike.
        let (xi0, xi1) = (x0 / self.span_m, x1 / self.span_m);
        let (site0, site1) = (self.hermite_site(xi0), self.hermite_site(xi1));
        self.integrals_with(xi0, site0.as_ref(), lo);
        self.integrals_with(xi1, site1.as_ref(), hi);
        for ((o, a0), a1) in mean.iter_mut().zip(lo.iter()).zip(hi.iter()) {
            *o = (a1 - a0) / length_m;
        }
        if let Some(r) = rate {
            // d/d(front) of (1/ℓ)∫_{x0}^{x1} ψ: only the ends that move with the load count.
            let (front_moves, rear_moves) = (front_m <= unit, front_m - length_m >= 0.0);
            if front_moves {
                self.shapes_with(xi1, site1.as_ref(), hi);
            } else {
                hi.fill(0.0);
            }
            if rear_moves {
                self.shapes_with(xi0, site0.as_ref(), lo);
            } else {
                lo.fill(0.0);
            }
            for ((o, a0), a1) in r.iter_mut().zip(lo.iter()).zip(hi.iter()) {
                *o = (a1 - a0) / length_m;
            }
        }
    }

    /// Deflection Σ ψ_n(x) q_n at x.
    pub fn deflection_at(&self, x_m: f64, q: &[f64]) -> f64 {
        let xi = x_m / self.span_m;
        self.modes
            .iter()
            .zip(q)
            .map(|(m, qn)| m.amplitude * m.shape.eval(xi).0 * qn)
            .sum()
    }

    /// The static deflection at x under a unit point load at a, from the truncated modal
    /// expansion: Σ ψ_n(x) ψ_n(a) / ω_n².
    pub fn static_influence(&self, x_m: f64, a_m: f64) -> f64 {
        let (xi, ai) = (x_m / self.span_m, a_m / self.span_m);
        self.modes
            .iter()
            .map(|m| {
                m.amplitude * m.amplitude * m.shape.eval(xi).0 * m.shape.eval(ai).0
                    / (m.omega_rad_s * m.omega_rad_s)
            })
            .sum()
    }
}

/// Where a load spread uniformly over [front − ℓ, front] meets a unit [0, U]: the cases both
/// `ModalBasis::spread_shapes` and `SpreadGrid::spread_shapes` take apart.
enum Extent {
    /// Off the unit, or a point load (ℓ = 0) off it: every mean and rate is zero.
    Off,
    /// A point load on the unit (its front in [0, U]).
    Point,
    /// A spread load over [x0, x1] of the unit, x0 < x1.
    Over {
        /// The part's start, m.
        x0_m: f64,
        /// The part's end, m.
        x1_m: f64,
    },
}

impl Extent {
    /// The load with its front at `front_m`, `length_m` long, on a unit `unit_m` long.
    fn of(front_m: f64, length_m: f64, unit_m: f64) -> Self {
        if length_m == 0.0 {
            return match (0.0..=unit_m).contains(&front_m) {
                true => Extent::Point,
                false => Extent::Off,
            };
        }
        let (x0_m, x1_m) = ((front_m - length_m).max(0.0), front_m.min(unit_m));
        if x1_m <= x0_m {
            return Extent::Off;
        }
        Extent::Over { x0_m, x1_m }
    }
}

/// The means and, if asked, the rates of a load off the unit: zero.
fn zero_shapes(mean: &mut [f64], rate: Option<&mut [f64]>) {
    mean.fill(0.0);
    if let Some(r) = rate {
        r.fill(0.0);
    }
}
