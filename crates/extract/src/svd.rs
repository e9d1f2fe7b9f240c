//! The principal components of a pose matrix (paper §3.1: `M = U Λ V`, keep the first q).
//!
//! Two interchangeable backends compute the thin SVD: nalgebra (pure Rust, the default,
//! so `make demo` needs nothing but cargo) and, with the `lapack` cargo feature,
//! ndarray-linalg over the system OpenBLAS. Why nalgebra over faer: see
//! `docs/DECISIONS.md`. Both results are put in one canonical form so the backends agree:
//! components sorted by singular value, each singular vector's sign chosen so that its
//! largest-magnitude entry is positive.
//!
//! We segment the scores `U_q Λ_q` (= `M V_q`), not the bare `U_q` the paper names: the
//! same subspace, but each component weighted by its variance, in the matrix's own units,
//! and independent of the clip's length (columns of `U` have unit norm over the clip, so
//! their values shrink as clips grow).

use ndarray::{Array2, ArrayView2};

/// How many components to keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Components {
    /// Exactly this many (capped at the matrix rank bound).
    Count(usize),
    /// The fewest whose squared singular values reach this fraction of the total.
    Variance(f64),
}

/// The SVD backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// nalgebra's one-sided Jacobi/Golub–Kahan SVD (pure Rust).
    Nalgebra,
    /// LAPACK `gesdd` through ndarray-linalg (feature `lapack`).
    Lapack,
}

impl Backend {
    /// The backends this build has.
    pub fn available() -> &'static [Backend] {
        if cfg!(feature = "lapack") {
            &[Backend::Nalgebra, Backend::Lapack]
        } else {
            &[Backend::Nalgebra]
        }
    }
}

/// The principal-component scores.
#[derive(Debug, Clone)]
pub struct Principal {
    /// `frames × q` scores `M V_q`.
    pub scores: Array2<f64>,
    /// Fraction of the total variance the kept components explain.
    pub explained: f64,
}

/// Singular values (descending) and right singular vectors (`d × k`, as columns).
fn thin_svd(m: ArrayView2<f64>, backend: Backend) -> Result<(Vec<f64>, Array2<f64>), String> {
    match backend {
        Backend::Nalgebra => {
            let (n, d) = m.dim();
            let mat = nalgebra::DMatrix::from_fn(n, d, |r, c| m[[r, c]]);
            let svd =
                nalgebra::linalg::SVD::try_new(mat, false, true, 1e-12, 10_000).ok_or("the SVD did not converge")?;
            let vt = svd.v_t.ok_or("the SVD returned no V")?;
            let k = svd.singular_values.len();
            let v = Array2::from_shape_fn((d, k), |(r, c)| vt[(c, r)]);
            Ok((svd.singular_values.iter().copied().collect(), v))
        }
        Backend::Lapack => lapack_svd(m),
    }
}

#[cfg(feature = "lapack")]
fn lapack_svd(m: ArrayView2<f64>) -> Result<(Vec<f64>, Array2<f64>), String> {
    use ndarray_linalg::{JobSvd, SVDDC};
    let (_, s, vt) = m.to_owned().svddc(JobSvd::Some).map_err(|e| e.to_string())?;
    let vt = vt.ok_or("the SVD returned no V")?;
    Ok((s.to_vec(), vt.t().to_owned()))
}

#[cfg(not(feature = "lapack"))]
fn lapack_svd(_m: ArrayView2<f64>) -> Result<(Vec<f64>, Array2<f64>), String> {
    Err("this build has no LAPACK backend (build with --features lapack)".into())
}

/// The scores of the first components of `m` (`frames × dims`, already centred).
pub fn principal(m: ArrayView2<f64>, keep: Components, backend: Backend) -> Result<Principal, String> {
    let (n, d) = m.dim();
    if n == 0 || d == 0 {
        return Err("empty pose matrix".into());
    }
    let (sv, v) = thin_svd(m, backend)?;
    // Sort by singular value, descending (nalgebra does not promise an order).
    let mut order: Vec<usize> = (0..sv.len()).collect();
    order.sort_by(|&a, &b| sv[b].total_cmp(&sv[a]).then(a.cmp(&b)));
    let total: f64 = sv.iter().map(|s| s * s).sum();
    let q = match keep {
        Components::Count(c) => c.clamp(1, sv.len()),
        Components::Variance(frac) => {
            let mut acc = 0.0;
            let mut q = sv.len();
            for (i, &k) in order.iter().enumerate() {
                acc += sv[k] * sv[k];
                if acc >= frac * total {
                    q = i + 1;
                    break;
                }
            }
            q
        }
    };
    let explained = if total > 0.0 { order[..q].iter().map(|&k| sv[k] * sv[k]).sum::<f64>() / total } else { 1.0 };
    let mut basis = Array2::zeros((d, q));
    for (c, &k) in order[..q].iter().enumerate() {
        let col = v.column(k);
        // Canonical sign: the largest-magnitude entry positive (ties: the first).
        let mut best = 0;
        for r in 0..d {
            if col[r].abs() > col[best].abs() + 1e-12 {
                best = r;
            }
        }
        let sign = if col[best] < 0.0 { -1.0 } else { 1.0 };
        for r in 0..d {
            basis[[r, c]] = sign * col[r];
        }
    }
    Ok(Principal { scores: m.dot(&basis), explained })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_known_components() {
        // Two orthogonal directions with variances 9 and 1, plus nothing else.
        let n = 200;
        let m = Array2::from_shape_fn((n, 4), |(f, c)| {
            let t = f as f64 * 0.1;
            let (a, b) = (3.0 * t.sin(), t.cos());
            [a, b, a, 0.0][c] / if c == 0 || c == 2 { 2f64.sqrt() } else { 1.0 }
        });
        let p = principal(m.view(), Components::Variance(0.99), Backend::Nalgebra).unwrap();
        assert_eq!(p.scores.dim(), (n, 2));
        let p1 = principal(m.view(), Components::Count(1), Backend::Nalgebra).unwrap();
        assert!(p1.explained > 0.85 && p1.explained < 0.95, "{}", p1.explained);
    }

    #[test]
    fn backends_agree() {
        let m = Array2::from_shape_fn((120, 9), |(f, c)| ((f * (c + 1)) as f64 * 0.05).sin() * (c as f64 + 0.5));
        let base = principal(m.view(), Components::Count(5), Backend::Nalgebra).unwrap();
        for &b in Backend::available() {
            let other = principal(m.view(), Components::Count(5), b).unwrap();
            let diff = (&base.scores - &other.scores).iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(diff < 1e-8, "{b:?}: {diff}");
        }
    }
}
