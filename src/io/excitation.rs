//! The excitation tables of a problem file: `[irregularity]` (the report's sine, random
//! roughness by its spectrum, a measured profile) and `[alignment]` (vertical curves), and
//! which regimes each needs.

use std::path::Path;
use std::sync::Arc;

use super::reader::{ProblemError, Reader, show};
use super::schema::{PSD_KEYS, SINE_KEYS};
use crate::physics::excitation::{
    Alignment, CurveKind, GERMAN_HIGH_A, GERMAN_LOW_A, Irregularity, MeasuredProfile, Roughness,
    SineIrregularity, Spectrum, VerticalCurve,
};
use crate::physics::vehicle::Vehicle;
use crate::physics::{POINT_MAGNET_ON_A_STEP, System};
use crate::study::Regime;

/// The default band, m (issue 13: 1 to 80 m, the band of the German spectra's usual use).
const DEFAULT_WAVELENGTHS_M: (f64, f64) = (1.0, 80.0);
/// The default number of realisations of a line run.
const DEFAULT_REALISATIONS: usize = 8;

/// `[irregularity]` of any kind, onto a system that has none.
pub(crate) fn read_irregularity(r: &Reader<'_>, system: System) -> Result<System, ProblemError> {
    let kind = r
        .choice("kind", &["sine", "psd", "profile"])?
        .ok_or_else(|| r.missing("kind", "\"sine\", \"psd\" or \"profile\""))?;
    if !system.vehicle.has_suspension() {
        return Err(r.invalid(
            "kind",
            format!("\"{kind}\""),
            "no irregularity with model \"moving-force\": a force has no suspension for it to excite",
        ));
    }
    match kind.as_str() {
        "sine" => read_sine(r, system),
        "psd" => Ok(system.with_roughness(read_psd(r)?)),
        _ => {
            let mut s = system;
            s.measured = Some(Arc::new(read_profile(r)?));
            Ok(s)
        }
    }
}

/// `kind = "psd"`: a spectrum over a band of wavelengths, with the seed of its realisations.
fn read_psd(r: &Reader<'_>) -> Result<Roughness, ProblemError> {
    r.forbid(SINE_KEYS, "only with kind = \"sine\"")?;
    r.forbid(&["file"], "only with kind = \"profile\"")?;
    let name = r
        .choice("spectrum", &["german-low", "german-high", "power-law"])?
        .ok_or_else(|| {
            r.missing(
                "spectrum",
                "\"german-low\", \"german-high\" or \"power-law\" (with coefficient and exponent)",
            )
        })?;
    let spectrum = match name.as_str() {
        "german-low" | "german-high" => {
            r.forbid(
                &["coefficient", "exponent"],
                "only with spectrum = \"power-law\" (the German spectra have published coefficients)",
            )?;
            Spectrum::German {
                a: if name == "german-low" {
                    GERMAN_LOW_A
                } else {
                    GERMAN_HIGH_A
                },
            }
        }
        _ => Spectrum::PowerLaw {
            coefficient: r.positive("coefficient")?.ok_or_else(|| {
                r.missing(
                    "coefficient",
                    "S = coefficient · Ω^(−exponent), m³/rad at Ω = 1 rad/m",
                )
            })?,
            exponent: r
                .number("exponent")?
                .ok_or_else(|| r.missing("exponent", "S = coefficient · Ω^(−exponent)"))?,
        },
    };
    let lo = r
        .positive("wavelength_min_m")?
        .unwrap_or(DEFAULT_WAVELENGTHS_M.0);
    let hi = r
        .positive("wavelength_max_m")?
        .unwrap_or(DEFAULT_WAVELENGTHS_M.1);
    if hi <= lo {
        return Err(r.invalid(
            "wavelength_max_m",
            hi,
            &format!("longer than wavelength_min_m ({lo} m)"),
        ));
    }
    let seed = match r.table.get("seed") {
        None => 0,
        Some(toml::Value::Integer(i)) if *i >= 0 => *i as u64,
        Some(v) => return Err(r.invalid("seed", show(v), "a whole number ≥ 0")),
    };
    Ok(Roughness {
        spectrum,
        wavelength_min_m: lo,
        wavelength_max_m: hi,
        seed,
        realisations: r
            .integer("realisations", 1, 1000)?
            .unwrap_or(DEFAULT_REALISATIONS),
    })
}

/// `kind = "profile"`: a CSV file of (x_m, y_m) rows, relative to the problem file's folder.
fn read_profile(r: &Reader<'_>) -> Result<MeasuredProfile, ProblemError> {
    r.forbid(SINE_KEYS, "only with kind = \"sine\"")?;
    r.forbid(PSD_KEYS, "only with kind = \"psd\"")?;
    let name = r.string("file")?.ok_or_else(|| {
        r.missing(
            "file",
            "a CSV file of x_m, y_m rows (relative to the problem file)",
        )
    })?;
    let dir = Path::new(r.file).parent().unwrap_or(Path::new(""));
    let path = dir.join(&name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        r.invalid(
            "file",
            format!("\"{name}\""),
            &format!("a readable CSV file ({}: {e})", path.display()),
        )
    })?;
    let points =
        parse_profile_csv(&text).map_err(|why| r.invalid("file", format!("\"{name}\""), &why))?;
    MeasuredProfile::new(&points)
        .map_err(|e| r.invalid("file", format!("\"{name}\""), &e.to_string()))
}

/// The rows of a profile CSV: two numeric columns x_m, y_m, an optional header naming them,
/// `#` comments and blank lines skipped; at most a million rows.
pub fn parse_profile_csv(text: &str) -> Result<Vec<(f64, f64)>, String> {
    const MAX_ROWS: usize = 1_000_000;
    let mut points = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() != 2 {
            return Err(format!(
                "two columns x_m, y_m on every row (row {} has {})",
                i + 1,
                cols.len()
            ));
        }
        match (cols[0].parse::<f64>(), cols[1].parse::<f64>()) {
            (Ok(x), Ok(y)) => points.push((x, y)),
            _ if points.is_empty() && cols == ["x_m", "y_m"] => {}
            _ => {
                return Err(format!(
                    "numbers on row {} (\"{line}\"); a header must read x_m, y_m",
                    i + 1
                ));
            }
        }
        if points.len() > MAX_ROWS {
            return Err(format!("at most {MAX_ROWS} rows"));
        }
    }
    Ok(points)
}

/// `[alignment]`: `curve`, a list of { start_m, length_m, radius_m, kind }.
pub(crate) fn read_alignment(r: &Reader<'_>) -> Result<Alignment, ProblemError> {
    r.check_keys("alignment")?;
    let list = match r.table.get("curve") {
        Some(toml::Value::Array(a)) if !a.is_empty() => a,
        Some(v) => {
            return Err(r.invalid(
                "curve",
                show(v),
                "a non-empty list of { start_m, length_m, radius_m, kind }",
            ));
        }
        None => return Err(r.missing("curve", "a list of { start_m, length_m, radius_m, kind }")),
    };
    let mut curves = Vec::new();
    for (i, v) in list.iter().enumerate() {
        let toml::Value::Table(t) = v else {
            return Err(r.invalid(
                &format!("curve[{i}]"),
                show(v),
                "{ start_m, length_m, radius_m, kind }",
            ));
        };
        let c = Reader {
            file: r.file,
            path: format!("{}.curve[{i}]", r.path),
            table: t,
        };
        c.check_keys("alignment.curve")?;
        let start = c.number("start_m")?.unwrap_or(0.0);
        if !(start.is_finite() && start >= 0.0) {
            return Err(c.invalid("start_m", start, "a finite number ≥ 0 (m along the line)"));
        }
        let kind = match c
            .choice("kind", &["sag", "crest"])?
            .ok_or_else(|| c.missing("kind", "\"sag\" or \"crest\""))?
            .as_str()
        {
            "sag" => CurveKind::Sag,
            _ => CurveKind::Crest,
        };
        curves.push(VerticalCurve {
            start_m: start,
            length_m: c
                .positive("length_m")?
                .ok_or_else(|| c.missing("length_m", "the curve's length along the line, m"))?,
            radius_m: c
                .positive("radius_m")?
                .ok_or_else(|| c.missing("radius_m", "the curve's radius, m"))?,
            kind,
        });
    }
    Ok(Alignment { curves })
}

/// Refuses an excitation the regime cannot carry: random roughness needs the spectral or the
/// line regime, a measured profile and vertical curves the line regime, and the spectral
/// regime needs random roughness.
pub(crate) fn check_regime_excitation(
    a: &Reader<'_>,
    regime: &Regime,
    system: &System,
) -> Result<(), ProblemError> {
    let name = format!("\"{}\"", regime.name());
    let needs_line = system.measured.is_some() || system.alignment.is_some();
    match regime {
        Regime::Steady | Regime::FromRest { .. } if system.roughness.is_some() => Err(a.invalid(
            "regime",
            name,
            "\"spectral\" or \"line\" with irregularity kind = \"psd\": random roughness does not repeat from unit to unit",
        )),
        Regime::Steady | Regime::FromRest { .. } | Regime::Spectral if needs_line => Err(a.invalid(
            "regime",
            name,
            "\"line\" with a measured profile or vertical curves: they run along the line",
        )),
        Regime::Line { .. }
            if system.irregularity.is_some()
                && matches!(system.vehicle, Vehicle::MaglevTrain(_)) =>
        {
            Err(a.invalid(
                "regime",
                name,
                "\"steady\" or \"from-rest\" with a per-span sine under a maglev train: its line \
                 run takes a line profile alone (roughness, a measured profile, curves)",
            ))
        }
        Regime::Spectral if system.roughness.is_none() => Err(a.invalid(
            "regime",
            name,
            "irregularity kind = \"psd\" with \"spectral\": it integrates over a roughness spectrum",
        )),
        _ => Ok(()),
    }
}

fn read_sine(r: &Reader<'_>, system: System) -> Result<System, ProblemError> {
    r.forbid(PSD_KEYS, "only with kind = \"psd\"")?;
    r.forbid(&["file"], "only with kind = \"profile\"")?;
    let beam_only = |k: &str| {
        r.invalid(
            k,
            "given",
            "a beam to refer to (a rigid guideway has no y_m or ω_1): give depth_m and length_ratio",
        )
    };
    let depth = match r.exactly_one(
        &["depth_m", "depth_ratio"],
        true,
        "the depth d, or r_d = d/y_m (Eq. 43)",
    )? {
        Some(0) => finite(r, "depth_m")?,
        _ => {
            let ym = system
                .reference_deflection_m()
                .ok_or_else(|| beam_only("depth_ratio"))?;
            finite(r, "depth_ratio")? * ym
        }
    };
    let rl = match r.exactly_one(
        &["length_ratio", "wavenumber_k"],
        true,
        "r_l, or k with kΩ = π r_l (Eq. 45)",
    )? {
        Some(0) => r.positive("length_ratio")?.unwrap_or(0.0),
        _ => {
            let k = r.positive("wavenumber_k")?.unwrap_or(0.0);
            // Ω = ω_1/ω_p, the vehicle's frequency ratio (for the sprung mass, ω = √(k/m)).
            // (a train's per frame against its share of the car, as its primary is defined).
            let omega_v = system.vehicle.primary_omega_rad_s().ok_or_else(|| {
                r.invalid(
                    "wavenumber_k",
                    k,
                    "a vehicle with a suspension (k is against its frequency): give length_ratio",
                )
            })?;
            let w1 = system
                .guideway
                .first_omega_rad_s()
                .ok_or_else(|| beam_only("wavenumber_k"))?;
            SineIrregularity::length_ratio_from_k(k, w1 / omega_v)
        }
    };
    let sine = SineIrregularity {
        depth_m: depth,
        length_ratio: rl,
    };
    if let Vehicle::MaglevTrain(t) = &system.vehicle
        && t.magnet_length_m == 0.0
        && sine.steps_at_joints(0.0)
    {
        let key = if r.has("length_ratio") {
            "length_ratio"
        } else {
            "wavenumber_k"
        };
        return Err(r.invalid(
            key,
            format!("{rl} half-waves a span"),
            POINT_MAGNET_ON_A_STEP,
        ));
    }
    Ok(system.with_irregularity(Arc::new(sine)))
}

fn finite(r: &Reader<'_>, k: &str) -> Result<f64, ProblemError> {
    match r.number(k)? {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(r.invalid(k, x, "a finite number")),
        None => Ok(0.0),
    }
}
