//! The problem format's tables and their keys (docs/problem-format.md): what `check_keys`
//! allows, and the keys of each vehicle model.

/// The `[guideway]` keys: the layout and span, then the girder's (a beam's alone).
const GUIDEWAY_KEYS: &[&str] = &[
    "layout",
    "span_m",
    "weight_kN_per_m",
    "mass_kg_per_m",
    "first_frequency_hz",
    "bending_stiffness_N_m2",
    "damping_ratio",
    "modes",
    "spans_m",
    "continuous",
    "bearing_stiffness_N_per_m",
    "elements_per_span",
];

/// The keys only a finite-element chain (`layout = "spans"`) takes.
pub(crate) const CHAIN_ONLY_KEYS: &[&str] = &[
    "spans_m",
    "continuous",
    "bearing_stiffness_N_per_m",
    "elements_per_span",
];

/// The keys that describe a girder, which a rigid guideway does not have.
pub(crate) const GIRDER_KEYS: &[&str] = GUIDEWAY_KEYS.split_at(2).1;

/// The keys of `[irregularity] kind = "sine"`.
pub(crate) const SINE_KEYS: &[&str] = &["depth_m", "depth_ratio", "length_ratio", "wavenumber_k"];
/// The keys of `[irregularity] kind = "psd"`.
pub(crate) const PSD_KEYS: &[&str] = &[
    "spectrum",
    "coefficient",
    "exponent",
    "wavelength_min_m",
    "wavelength_max_m",
    "seed",
    "realisations",
];
/// Every key a table may hold.
pub(crate) fn schema(table: &str) -> Vec<&'static str> {
    let keys: &[&str] = match table {
        "" => &[
            "name",
            "guideway",
            "vehicle",
            "irregularity",
            "analysis",
            "alignment",
            "dimensionless",
            "design",
        ],
        "design" => &[
            "objective",
            "speeds_kmh",
            "coupling",
            "method",
            "starts",
            "seed",
            "max_iterations",
            "variables",
            "constraints",
            "linear",
            "case",
        ],
        "design.variables" => &["key", "min", "max", "source"],
        "design.objective" => &["minimize", "maximize", "case"],
        "design.constraints" => &["quantity", "max", "case", "source"],
        "design.case" => &[
            "name",
            "regime",
            "speeds_kmh",
            "units",
            "line_length_m",
            "irregularity",
            "alignment",
        ],
        "design.linear" => &["terms", "max", "source"],
        "guideway" => GUIDEWAY_KEYS,
        // The union of the three models' keys (each model refuses the others').
        "vehicle" => {
            return [
                &["model", "levitation"][..],
                TWO_STAGE_KEYS,
                SPRUNG_KEYS,
                FORCE_KEYS,
                MAGLEV_ONLY_KEYS,
            ]
            .concat();
        }
        "vehicle.levitation" => return [&["model"][..], MAXWELL_KEYS].concat(),
        "irregularity" => return [&["kind"][..], SINE_KEYS, PSD_KEYS, &["file"]].concat(),
        "alignment" => &["curve"],
        "alignment.curve" => &["start_m", "length_m", "radius_m", "kind"],
        "analysis" => &[
            "coupling",
            "regime",
            "units",
            "line_length_m",
            "contact_velocity",
            "speeds_kmh",
            "speeds_m_s",
            "speed_ratios",
            "sweep",
            "time_histories",
            "max_omega_dt",
            "integrator",
            "report_speed_kmh",
            "speed_axis",
        ],
        "analysis.sweep" => &["ratio_from", "ratio_to", "kmh_from", "kmh_to", "points"],
        "dimensionless" => &[
            "mass_ratio",
            "primary_secondary_mass_ratio",
            "frequency_ratio",
            "suspension_frequency_ratio",
            "primary_damping_ratio",
            "secondary_damping_ratio",
            "guideway_damping_ratio",
        ],
        _ => &[],
    };
    keys.to_vec()
}

pub(crate) const TWO_STAGE_KEYS: &[&str] = &[
    "primary_mass_kg",
    "secondary_mass_kg",
    "primary_frequency_hz",
    "primary_stiffness_N_per_m",
    "primary_damping_ratio",
    "primary_damping_Ns_per_m",
    "secondary_frequency_hz",
    "secondary_stiffness_N_per_m",
    "secondary_damping_ratio",
    "secondary_damping_Ns_per_m",
];
/// The keys only `model = "maglev-train"` takes; it shares the two-stage vehicle's
/// frequency, stiffness and damping keys (per frame and per support).
pub(crate) const MAGLEV_ONLY_KEYS: &[&str] = &[
    "cars",
    "car_length_m",
    "frames_per_car",
    "frame_positions_m",
    "secondary_positions_m",
    "magnet_length_m",
    "frame_mass_kg",
    "cabin_mass_kg",
    "cabin_pitch_inertia_kg_m2",
];
/// The passive primary stage's keys, which another levitation model does not take.
pub(crate) const PRIMARY_STAGE_KEYS: &[&str] = &[
    "primary_frequency_hz",
    "primary_stiffness_N_per_m",
    "primary_damping_ratio",
    "primary_damping_Ns_per_m",
];
/// The levitation models of `[vehicle.levitation]`.
pub(crate) const LEVITATION_MODELS: &[&str] = &["passive", "maxwell"];
/// The keys of `[vehicle.levitation] model = "maxwell"`.
pub(crate) const MAXWELL_KEYS: &[&str] = &[
    "parallel_stiffness_N_per_m",
    "series_stiffness_N_per_m",
    "series_damping_Ns_per_m",
];
/// The two-stage vehicle's masses, which the maglev train states per frame and cabin instead.
pub(crate) const TWO_STAGE_MASS_KEYS: &[&str] = TWO_STAGE_KEYS.split_at(2).0;
pub(crate) const SPRUNG_KEYS: &[&str] = &[
    "mass_kg",
    "stiffness_N_per_m",
    "frequency_hz",
    "damping_Ns_per_m",
    "damping_ratio",
];
pub(crate) const FORCE_KEYS: &[&str] = &[
    "force_N",
    "pulsating_ratio",
    "pulsating_frequency_ratio",
    "pulsating_frequency_hz",
    "pulsating_frequency_rad_s",
    "forces_N",
    "offsets_m",
    "load_length_m",
];

/// The keys of a single (possibly pulsating) moving force, which a train of forces does not take.
pub(crate) const SINGLE_FORCE_KEYS: &[&str] = FORCE_KEYS.split_at(5).0;

/// The range a real system could have, for every physical number of a problem file:
/// (lowest, highest, unit). A value beyond it is refused (exit 2) with the range; the ranges
/// are listed in docs/problem-format.md. They are wide (a real line lies well inside) and exist
/// to catch typing errors and values that no guideway or vehicle has, such as 1e9 km/h.
pub(crate) fn range(key: &str) -> Option<(f64, f64, &'static str)> {
    Some(match key {
        "guideway.span_m" | "guideway.spans_m" => (1.0, 200.0, "m"),
        "guideway.bearing_stiffness_N_per_m" => (1.0e5, 1.0e13, "N/m"),
        "guideway.weight_kN_per_m" => (0.1, 10_000.0, "kN/m"),
        "guideway.mass_kg_per_m" => (10.0, 1.0e6, "kg/m"),
        "guideway.first_frequency_hz" => (0.1, 1000.0, "Hz"),
        "guideway.bending_stiffness_N_m2" => (1.0e3, 1.0e14, "N·m²"),
        "vehicle.primary_mass_kg" | "vehicle.secondary_mass_kg" | "vehicle.mass_kg" => {
            (1.0, 1.0e7, "kg")
        }
        "vehicle.primary_frequency_hz"
        | "vehicle.secondary_frequency_hz"
        | "vehicle.frequency_hz" => (0.01, 1000.0, "Hz"),
        "vehicle.primary_stiffness_N_per_m"
        | "vehicle.secondary_stiffness_N_per_m"
        | "vehicle.stiffness_N_per_m" => (1.0, 1.0e12, "N/m"),
        "vehicle.primary_damping_Ns_per_m"
        | "vehicle.secondary_damping_Ns_per_m"
        | "vehicle.damping_Ns_per_m" => (0.0, 1.0e10, "N·s/m"),
        "vehicle.levitation.parallel_stiffness_N_per_m"
        | "vehicle.levitation.series_stiffness_N_per_m" => (1.0, 1.0e12, "N/m"),
        "vehicle.levitation.series_damping_Ns_per_m" => (1.0e-3, 1.0e10, "N·s/m"),
        "vehicle.force_N" | "vehicle.forces_N" => (1.0, 1.0e9, "N"),
        "vehicle.frame_mass_kg" | "vehicle.cabin_mass_kg" => (1.0, 1.0e6, "kg"),
        "vehicle.cabin_pitch_inertia_kg_m2" => (1.0, 1.0e9, "kg·m²"),
        "vehicle.car_length_m" => (1.0, 100.0, "m"),
        "vehicle.frame_positions_m" | "vehicle.secondary_positions_m" => (0.0, 100.0, "m"),
        "vehicle.magnet_length_m" => (0.0, 100.0, "m"),
        "vehicle.offsets_m" => (0.0, 10_000.0, "m"),
        "vehicle.load_length_m" => (0.0, 1000.0, "m"),
        "vehicle.pulsating_ratio" => (0.0, 10.0, "(p1/p0)"),
        "vehicle.pulsating_frequency_ratio" => (0.0, 1000.0, "(Ω/ω_1)"),
        "vehicle.pulsating_frequency_hz" => (0.0, 10_000.0, "Hz"),
        "vehicle.pulsating_frequency_rad_s" => (0.0, 62_832.0, "rad/s"),
        "irregularity.depth_m" => (-1.0, 1.0, "m"),
        "irregularity.depth_ratio" => (-1000.0, 1000.0, "(d/y_m)"),
        "irregularity.length_ratio" => (0.01, 1000.0, "(half-waves a span)"),
        "irregularity.wavenumber_k" => (0.01, 1000.0, "(k, Eq. 45)"),
        "irregularity.wavelength_min_m" => (0.05, 1000.0, "m"),
        "irregularity.wavelength_max_m" => (0.1, 10_000.0, "m"),
        "irregularity.coefficient" => (1.0e-15, 1.0e-2, "m³/rad (S at Ω = 1 rad/m)"),
        "irregularity.exponent" => (0.0, 6.0, "(S ∝ Ω^−exponent)"),
        "alignment.curve.start_m" => (0.0, 1.0e5, "m"),
        "alignment.curve.length_m" => (1.0, 1.0e5, "m"),
        "alignment.curve.radius_m" => (100.0, 1.0e7, "m"),
        "analysis.line_length_m" | "line_length_m" => (10.0, MAX_LINE_LENGTH_M, "m"),
        "analysis.speeds_kmh"
        | "analysis.report_speed_kmh"
        | "analysis.sweep.kmh_from"
        | "analysis.sweep.kmh_to"
        | "design.speeds_kmh"
        | "speeds_kmh" => (1.0, 2000.0, "km/h"),
        "analysis.speeds_m_s" => (0.25, 560.0, "m/s"),
        "analysis.speed_ratios" | "analysis.sweep.ratio_from" | "analysis.sweep.ratio_to" => {
            (0.001, MAX_SPEED_RATIO, "(v/v_c)")
        }
        "dimensionless.mass_ratio" => (1.0e-4, 10.0, "(ε)"),
        "dimensionless.primary_secondary_mass_ratio" => (1.0e-3, 1000.0, "(γ_m)"),
        "dimensionless.frequency_ratio" => (0.01, 100.0, "(Ω)"),
        "dimensionless.suspension_frequency_ratio" => (1.0e-3, 100.0, "(γ_f)"),
        _ => return None,
    })
}

/// The largest speed over the critical speed v_c = 2 f_1 L: beyond it the beam hardly moves
/// while the load passes, and the report's model (no aerodynamics, no wave effects) has no
/// meaning left.
pub(crate) const MAX_SPEED_RATIO: f64 = 3.0;

/// The most speeds of a design study or of one of its load cases (every evaluation of a
/// design runs each).
pub(crate) const MAX_DESIGN_SPEEDS: usize = 50;

/// The longest line a line run may cover, m: 100 km, whose roughness realisation on a grid
/// of λ_min/16 (1 m waves) holds 1.6 million points, and its records some 50 MB.
pub(crate) const MAX_LINE_LENGTH_M: f64 = 1.0e5;

/// The most speeds a study may have (a list or a sweep): each is a case of the summary.
pub(crate) const MAX_SPEEDS: usize = 10_000;
