//! Surface fits against closed forms and an independent least-squares computation.

use csea_fit::crossover::{Plane, YVar, analyse};
use csea_fit::{PolyModel, fit};
use faer::Mat;
use ndarray::Array2;

/// A pseudo-random but fixed scatter of points over the Fig. 5 domain (a linear congruential
/// sequence, so the test data is the same on every machine).
fn scatter(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut s: u64 = 12345;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| (5.0 * next(), 0.001 + 0.099 * next())).unzip()
}

/// A surface that is exactly a poly23 polynomial is recovered to 1e-10 with R² = 1.
#[test]
fn an_exact_poly23_surface_is_recovered() {
    let (x, y) = scatter(400);
    // z = 3 − 0.2x + 5y + 0.01x² − 0.7xy + 20y² + 0.03x²y − 4xy² + 90y³ (original units)
    let truth = [3.0, -0.2, 5.0, 0.01, -0.7, 20.0, 0.03, -4.0, 90.0];
    let terms = PolyModel::parse("poly23").unwrap().terms();
    let f = |x: f64, y: f64| {
        truth
            .iter()
            .zip(&terms)
            .map(|(c, &(a, b))| c * x.powi(a as i32) * y.powi(b as i32))
            .sum::<f64>()
    };
    let z: Vec<f64> = x.iter().zip(&y).map(|(&a, &b)| f(a, b)).collect();
    let fitted = fit(PolyModel::parse("poly23").unwrap(), &x, &y, &z).unwrap();
    for (c, t) in fitted.coefficients.iter().zip(truth) {
        assert!(
            (c.original - t).abs() <= 1e-10 * t.abs().max(1.0),
            "{}: {} vs {t}",
            c.name,
            c.original
        );
    }
    assert!((fitted.gof.r2 - 1.0).abs() < 1e-12, "{}", fitted.gof.r2);
    assert!(fitted.gof.sse < 1e-20);
    for (&a, &b) in x.iter().zip(&y).take(20) {
        assert!((fitted.eval(a, b) - f(a, b)).abs() < 1e-10);
        assert!((fitted.eval_original(a, b) - f(a, b)).abs() < 1e-9);
    }
}

/// Coefficients and goodness of fit equal an independent computation on the same data: the
/// minimum-norm least-squares solution from faer's thin SVD (not the QR the library uses), with
/// the normalisation and GoF formulas written out here.
#[test]
fn coefficients_and_gof_equal_an_independent_svd_solution() {
    let (x, y) = scatter(300);
    let z: Vec<f64> = x
        .iter()
        .zip(&y)
        .map(|(&a, &b)| (3.0 + 0.3 * a).sqrt() * (1.0 - 2.0 * b).exp() + (7.0 * a * b).sin())
        .collect();
    for model in ["poly23", "poly33", "poly12"] {
        let m = PolyModel::parse(model).unwrap();
        let got = fit(m, &x, &y, &z).unwrap();
        let n = x.len();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / n as f64;
        let std = |v: &[f64], mu: f64| {
            (v.iter().map(|a| (a - mu).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        };
        let (mx, my) = (mean(&x), mean(&y));
        let (sx, sy) = (std(&x, mx), std(&y, my));
        let terms = m.terms();
        let a = Mat::<f64>::from_fn(n, terms.len(), |r, c| {
            ((x[r] - mx) / sx).powi(terms[c].0 as i32) * ((y[r] - my) / sy).powi(terms[c].1 as i32)
        });
        let svd = a.thin_svd().unwrap();
        let (u, s, v) = (svd.U(), svd.S(), svd.V());
        let k = terms.len();
        let beta: Vec<f64> = (0..k)
            .map(|i| {
                (0..k)
                    .map(|j| {
                        let utz: f64 = (0..n).map(|r| u[(r, j)] * z[r]).sum();
                        v[(i, j)] * utz / s[j]
                    })
                    .sum()
            })
            .collect();
        for (c, b) in got.coefficients.iter().zip(&beta) {
            assert!(
                (c.normalized - b).abs() <= 1e-9 * b.abs().max(1e-3),
                "{model} {}: {} vs {b}",
                c.name,
                c.normalized
            );
        }
        let sse: f64 =
            (0..n).map(|r| (z[r] - (0..k).map(|c| a[(r, c)] * beta[c]).sum::<f64>()).powi(2)).sum();
        let zm = mean(&z);
        let sst: f64 = z.iter().map(|v| (v - zm).powi(2)).sum();
        let dfe = (n - k) as f64;
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(got.gof.sse, sse) < 1e-9, "{model} sse");
        assert!(rel(got.gof.r2, 1.0 - sse / sst) < 1e-9);
        assert!(rel(got.gof.adj_r2, 1.0 - (sse / dfe) / (sst / (n - 1) as f64)) < 1e-9);
        assert!(rel(got.gof.rmse, (sse / dfe).sqrt()) < 1e-9);
        assert_eq!(got.gof.dfe, n - k);
    }
}

#[test]
fn too_few_points_is_an_error() {
    let e = fit(PolyModel::parse("poly23").unwrap(), &[0.0; 9], &[0.0; 9], &[0.0; 9]).unwrap_err();
    assert!(e.to_string().contains("9 points") && e.to_string().contains("9 terms"), "{e}");
}

/// A synthetic Fig. 5 field whose Δ changes sign exactly on log10 m2 = −1 − (2/3)·km (the
/// paper's line): both methods find that line.
#[test]
fn the_crossover_of_a_known_field_is_the_known_line() {
    let km: Vec<f64> = (0..40).map(|i| 5.0 * i as f64 / 39.0).collect();
    let m2: Vec<f64> = (0..40).map(|j| 10f64.powf(-3.0 + 2.0 * j as f64 / 39.0)).collect();
    let (mut cvt, mut sea) = (Vec::new(), Vec::new());
    for &m in &m2 {
        for &k in &km {
            let d = m.log10() + 1.0 + (2.0 / 3.0) * k; // > 0 top-right of the paper's line
            sea.push(3.5 + 0.1 * k);
            cvt.push(3.5 + 0.1 * k + 0.05 * d);
        }
    }
    let shape = (m2.len(), km.len());
    let (a, b) =
        (Array2::from_shape_vec(shape, cvt).unwrap(), Array2::from_shape_vec(shape, sea).unwrap());
    let plane = Plane { x: &km, y: &m2, a: a.view(), b: b.view(), log_x: false, log_y: true };
    let a = analyse(&plane, PolyModel::parse("poly23").unwrap(), YVar::Log10M2, true).unwrap();
    for c in [&a.from_grid, &a.from_fit] {
        let l = c.summary.log10_m2.unwrap();
        assert!(
            (l.slope + 2.0 / 3.0).abs() < 1e-6 && (l.intercept + 1.0).abs() < 1e-6,
            "{}: {l:?}",
            c.method
        );
    }
    assert!((a.from_grid.csea_wins_share - a.paper.as_ref().unwrap().csea_wins_share).abs() < 0.02);
    assert!(a.paper_vs_grid_log10_distance.unwrap() < 1e-6);
}

/// A plane too large for one block: the streaming fit equals the whole-matrix fit to rounding
/// (coefficients, SSE, R², adjusted R², RMSE within 1e-10 relative), SSE and R² equal an
/// independent least-squares solution (thin SVD of the whole design matrix) to 1e-9, and the
/// result does not depend on the number of threads, bit for bit.
#[test]
fn the_streaming_fit_of_a_large_plane_equals_the_whole_matrix_fit() {
    let (nx, ny) = (600, 400);
    let xs: Vec<f64> = (0..nx).map(|i| 5.0 * i as f64 / (nx - 1) as f64).collect();
    let ys: Vec<f64> =
        (0..ny).map(|j| 10f64.powf(-3.0 + 2.0 * j as f64 / (ny - 1) as f64)).collect();
    let z = Array2::from_shape_fn((ny, nx), |(j, i)| {
        let (a, b) = (xs[i], ys[j].log10());
        // Leave some points out, as strokes that did not lift off.
        if (i * 7 + j * 3) % 97 == 0 {
            f64::NAN
        } else {
            (3.0 + 0.3 * a).sqrt() * (0.4 * b).exp() + (1.3 * a * b).sin()
        }
    });
    let g = |v: f64| v.log10();
    let model = PolyModel::parse("poly23").unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| csea_fit::fit_plane(model, &xs, &ys, z.view(), g).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(format!("{one:?}"), format!("{two:?}"), "thread count changes the fit");
    let (mut px, mut py, mut pz) = (vec![], vec![], vec![]);
    for ((j, i), &v) in z.indexed_iter() {
        if !v.is_nan() {
            px.push(xs[i]);
            py.push(g(ys[j]));
            pz.push(v);
        }
    }
    assert!(pz.len() > 1 << 17, "several blocks");
    let whole = fit(model, &px, &py, &pz).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    for (a, b) in one.coefficients.iter().zip(&whole.coefficients) {
        assert!(
            rel(a.normalized, b.normalized) < 1e-10,
            "{}: {} vs {}",
            a.name,
            a.normalized,
            b.normalized
        );
    }
    for (a, b) in [
        (one.gof.sse, whole.gof.sse),
        (one.gof.r2, whole.gof.r2),
        (one.gof.adj_r2, whole.gof.adj_r2),
        (one.gof.rmse, whole.gof.rmse),
    ] {
        assert!(rel(a, b) < 1e-10, "{a} vs {b}");
    }
    assert_eq!((one.n, one.gof.dfe), (whole.n, whole.gof.dfe));
    // Independent: the least-squares solution by the SVD of the whole design matrix.
    let n = px.len();
    let terms = model.terms();
    let a = Mat::<f64>::from_fn(n, terms.len(), |r, c| {
        ((px[r] - one.x_mean) / one.x_std).powi(terms[c].0 as i32)
            * ((py[r] - one.y_mean) / one.y_std).powi(terms[c].1 as i32)
    });
    let svd = a.thin_svd().unwrap();
    let (u, s) = (svd.U(), svd.S());
    // SSE = |z|² − Σ (uᵢ·z)² over the singular vectors; SST about the mean.
    let zz: f64 = pz.iter().map(|v| v * v).sum();
    let proj: f64 = (0..terms.len())
        .filter(|&j| s[j] > 1e-12 * s[0])
        .map(|j| (0..n).map(|r| u[(r, j)] * pz[r]).sum::<f64>().powi(2))
        .sum();
    let sse = zz - proj;
    let zm = pz.iter().sum::<f64>() / n as f64;
    let sst: f64 = pz.iter().map(|v| (v - zm).powi(2)).sum();
    assert!(rel(one.gof.sse, sse) < 1e-9, "SSE {} vs {sse}", one.gof.sse);
    assert!(rel(one.gof.r2, 1.0 - sse / sst) < 1e-9);
}
