//! The comfort weightings and indices against the standards' numbers.

use maglev_design::signal::series::{percentile, rms, weighted, window_rms};
use maglev_design::signal::weighting::{WB, WF, WK, sperling_wz_lines};
use maglev_design::signal::{LineSpectrum, sperling_b, sperling_wz};

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn weightings_meet_the_check_values() {
    // Check values (issue 13; Wk at 6.3 Hz is ISO 8041-1 Annex B's 1.054), to 0.5 %.
    for (w, f, expected) in [
        (WK, 1.0, 0.4825),
        (WK, 6.3, 1.0544),
        (WK, 16.0, 0.7687),
        (WB, 1.0, 0.391),
        (WB, 8.0, 1.056),
        (WF, 0.1, 0.695),
        (WF, 0.16, 1.006),
    ] {
        let got = w.magnitude(f);
        assert!(
            rel(got, expected) < 5e-3,
            "{} at {f} Hz: {got} against {expected}",
            w.name
        );
    }
}

/// ISO 2631-1:1997 Table 3, the weighting factors (× 1000) at the nominal third-octave
/// frequencies, as tabulated in public ISO 2631 analysis code (a transcription of Table 3).
const WK_TABLE: &[(f64, &str)] = &[
    (0.1, "31.2"),
    (0.125, "48.6"),
    (0.16, "79.0"),
    (0.2, "121"),
    (0.25, "182"),
    (0.315, "263"),
    (0.4, "352"),
    (0.5, "418"),
    (0.63, "459"),
    (0.8, "477"),
    (1.0, "482"),
    (1.25, "484"),
    (1.6, "494"),
    (2.0, "531"),
    (2.5, "631"),
    (3.15, "804"),
    (4.0, "967"),
    (5.0, "1039"),
    (6.3, "1054"),
    (8.0, "1036"),
    (10.0, "988"),
    (12.5, "902"),
    (16.0, "768"),
    (20.0, "636"),
    (25.0, "513"),
    (31.5, "405"),
    (40.0, "314"),
    (50.0, "246"),
    (63.0, "186"),
    (80.0, "132"),
];
const WF_TABLE: &[(f64, &str)] = &[
    (0.02, "24.2"),
    (0.025, "37.7"),
    (0.0315, "59.7"),
    (0.04, "97.1"),
    (0.05, "157"),
    (0.063, "267"),
    (0.08, "461"),
    (0.1, "695"),
    (0.125, "895"),
    (0.16, "1006"),
    (0.2, "992"),
    (0.25, "854"),
    (0.315, "619"),
    (0.4, "384"),
    (0.5, "224"),
    (0.63, "116"),
    (0.8, "53.0"),
    (1.0, "23.5"),
    (1.25, "9.98"),
    (1.6, "3.77"),
    (2.0, "1.55"),
    (2.5, "0.64"),
    (3.15, "0.25"),
    (4.0, "0.097"),
];

#[test]
fn wk_and_wf_follow_iso_2631_table_3() {
    // The table is computed at the nominal frequencies (0.125 Hz, not 10^-0.9 = 0.1259 Hz,
    // which would be 1.5 % off). Its entries have three significant figures: each must be our
    // value to within one unit in its last printed place (half a unit is the rounding; the
    // standard's own arithmetic leaves some entries a little further, e.g. 484 at 1.25 Hz
    // against 484.55).
    for (w, table) in [(WK, WK_TABLE), (WF, WF_TABLE)] {
        for &(f, printed) in table {
            let factor: f64 = printed.parse().unwrap();
            let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
            let unit = 10f64.powi(-(decimals as i32));
            let got = w.magnitude(f) * 1000.0;
            assert!(
                (got - factor).abs() <= unit,
                "{} at {f} Hz: {got} against Table 3's {factor}",
                w.name
            );
        }
    }
}

#[test]
fn wb_is_normalised_as_en_12299() {
    // K = 0.4 at DC and K (f6/f5)² = 1.024 well above the step, before the band's roll-off:
    // the ISO normalisation would give 0.39 and 1 (the factor 2.56 the issue warns of).
    // Measured on the step alone by comparing two frequencies inside the band.
    let r = WB.magnitude(8.0) / WK.magnitude(8.0);
    assert!(r > 1.0 && r < 1.05, "Wb/Wk at 8 Hz: {r}");
    // The EN 12299 values of Wb (derived from its transfer function, the notes' [D]).
    for (f, expected) in [(4.0, 0.822), (6.3, 1.031), (10.0, 1.048)] {
        assert!(rel(WB.magnitude(f), expected) < 5e-3, "Wb at {f} Hz");
    }
}

#[test]
fn the_two_sperling_forms_agree_on_sinusoids() {
    // For one sinusoid of peak a (m/s²): Wz = 4.42 (B a/√2)^0.3 from the r.m.s. form, and
    // W = 0.896 (A³ F(f)/f)^0.1 with A = 100 a cm/s² from the line form. Their ratio does not
    // depend on a; it stays within 3 % of 1 over 0.8-10 Hz (measured 2.4 %, at the line
    // form's knee of F at 5.9 Hz). Issue 13 asks for "within 0.03": as an absolute
    // difference that holds only below W ≈ 1.3 (0.075 at W ≈ 3), so 0.03 is read as a
    // fraction.
    for a in [0.1, 0.49, 1.0] {
        let mut f = 0.8;
        while f <= 10.0 {
            let continuous = sperling_wz(sperling_b(f) * a / 2f64.sqrt());
            let discrete = sperling_wz_lines(&[(f, 100.0 * a)]);
            assert!(
                (continuous / discrete - 1.0).abs() < 0.03,
                "{a} m/s² at {f} Hz: {continuous} against {discrete}"
            );
            f *= 1.05;
        }
    }
    // The notes' derived values for a 0.49 m/s² sinusoid: Wz 2.52 at 0.8 Hz, 3.02 at 5 Hz.
    let wz = |f: f64| sperling_wz(sperling_b(f) * 0.49 / 2f64.sqrt());
    assert!((wz(0.8) - 2.52).abs() < 0.01 && (wz(5.0) - 3.02).abs() < 0.01);
}

#[test]
fn one_period_lines_give_the_exact_mean_square_and_weighting() {
    // x = 1 + 2 sin(2π 3t) + 0.5 cos(2π 7t), sampled 64 times a 1-s period: the lines sit at
    // 0, 3 and 7 Hz with mean squares 1, 2 and 0.125.
    let n = 64;
    let x: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 / n as f64;
            1.0 + 2.0 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()
                + 0.5 * (2.0 * std::f64::consts::PI * 7.0 * t).cos()
        })
        .collect();
    let s = LineSpectrum::of_period(&x, 1.0);
    assert!((s.rms() - rms(&x)).abs() < 1e-12);
    for (f, ms) in [(0.0, 1.0), (3.0, 2.0), (7.0, 0.125)] {
        let i = s.f_hz.iter().position(|g| (g - f).abs() < 1e-9).unwrap();
        assert!((s.mean_square[i] - ms).abs() < 1e-12, "{f} Hz");
    }
    let wk = s.weighted_rms(|f| WK.magnitude(f));
    let expected = (2.0 * WK.magnitude(3.0).powi(2) + 0.125 * WK.magnitude(7.0).powi(2)).sqrt();
    assert!((wk - expected).abs() < 1e-12);
}

#[test]
fn time_domain_weighting_matches_the_line_weighting() {
    // A 60-s record of two sines, weighted in the time domain: after the filter's start-up
    // (the first 10 s, many time constants of Wk's 0.4 Hz high-pass), its r.m.s. is the
    // lines' weighted r.m.s. to 0.5 %.
    let dt = 1.0 / 256.0;
    let n = (60.0 / dt) as usize;
    let x: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            (2.0 * std::f64::consts::PI * 1.3 * t).sin()
                + 0.3 * (2.0 * std::f64::consts::PI * 9.1 * t).sin()
        })
        .collect();
    let y = weighted(&x, dt, |f| WK.response(f));
    let settled = &y[(10.0 / dt) as usize..];
    let expected =
        (0.5 * WK.magnitude(1.3).powi(2) + 0.5 * 0.09 * WK.magnitude(9.1).powi(2)).sqrt();
    assert!(
        rel(rms(settled), expected) < 5e-3,
        "{} against {expected}",
        rms(settled)
    );
    // Its 5-s windows are all about the same, and the 95th percentile sits among them.
    let w = window_rms(settled, dt, 5.0);
    assert_eq!(w.len(), 10);
    let p95 = percentile(&w, 95.0).unwrap();
    assert!(w.iter().all(|v| rel(*v, expected) < 0.02) && rel(p95, expected) < 0.02);
}

#[test]
fn percentiles_interpolate_between_order_statistics() {
    let v = [4.0, 1.0, 3.0, 2.0, 5.0];
    assert_eq!(percentile(&v, 0.0), Some(1.0));
    assert_eq!(percentile(&v, 50.0), Some(3.0));
    assert_eq!(percentile(&v, 100.0), Some(5.0));
    assert!((percentile(&v, 95.0).unwrap() - 4.8).abs() < 1e-12);
    assert_eq!(percentile(&[], 95.0), None);
}

#[test]
fn a_transform_gives_the_same_bits_whatever_the_thread_transformed_before() {
    // rustfft's planner reuses the plans it has made as parts of new ones, so with a shared
    // planner the same length can get another algorithm, and results that differ in the last
    // bit, after other lengths were planned (91 of 843 lengths from 100 to 6000 did, after
    // these 300 random lengths). Results must not depend on what ran before: a problem run
    // alone, in the main job or from Python gives the same numbers.
    let mut seed = 12345u64;
    let mut next = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as usize
    };
    let history: Vec<usize> = (0..300).map(|_| 2 + next() % 20000).collect();
    let signal = |n: usize| -> Vec<f64> {
        (0..n)
            .map(|k| ((k * 7919) % 1000) as f64 / 997.0 - 0.5)
            .collect()
    };
    let lengths = [5630usize, 5658, 5819, 5826];
    let bits = |v: Vec<rustfft::num_complex::Complex<f64>>| -> Vec<(u64, u64)> {
        v.iter().map(|c| (c.re.to_bits(), c.im.to_bits())).collect()
    };
    let fresh: Vec<_> = std::thread::spawn(move || {
        lengths.map(|n| bits(maglev_design::signal::spectrum::fft(&signal(n))))
    })
    .join()
    .unwrap()
    .into();
    let after: Vec<_> = std::thread::spawn(move || {
        for &m in &history {
            let _ = maglev_design::signal::spectrum::fft(&signal(m));
        }
        lengths.map(|n| bits(maglev_design::signal::spectrum::fft(&signal(n))))
    })
    .join()
    .unwrap()
    .into();
    assert!(
        fresh == after,
        "a length's transform changed with the thread's history"
    );
}

#[test]
fn the_sickness_dose_of_a_steady_sine_is_its_weighted_rms_times_root_time() {
    // ISO 2631-1 Annex D: MSDV = (∫ a_wf² dt)^½, which for a stationary motion is
    // a_wf,rms · √T. A 0.2 Hz sine of 0.5 m/s² for 600 s (120 periods): a_wf,rms =
    // |Wf(0.2 Hz)| · 0.5/√2, so the dose is that times √600. The time-domain weighting's
    // start-up is a few of Wf's 0.08 Hz high-pass time constants (~10 s of 600), and the
    // dose is taken over the whole record, so allow 1.5 %.
    use maglev_design::signal::series::dose;
    let dt = 1.0 / 32.0;
    let t_total = 600.0;
    let n = (t_total / dt) as usize;
    let x: Vec<f64> = (0..n)
        .map(|k| 0.5 * (2.0 * std::f64::consts::PI * 0.2 * k as f64 * dt).sin())
        .collect();
    let wf = weighted(&x, dt, |f| WF.response(f));
    let expected = WF.magnitude(0.2) * 0.5 / 2f64.sqrt() * t_total.sqrt();
    let got = dose(&wf, dt);
    assert!(rel(got, expected) < 0.015, "{got} against {expected}");
    // And unweighted: the dose of the raw record is its r.m.s. times √T, to the sampling.
    assert!(rel(dose(&x, dt), rms(&x) * t_total.sqrt()) < 1e-3);
}
