//! Interpolating splines through sampled positions, for trajectories given as positions only
//! (`rpsgen solve --derive`). The velocities and accelerations are the exact derivatives of
//! the spline at its knots: nothing is differenced.
//!
//! - `cubic`: the cubic spline, C2, with not-a-knot ends: the third derivative is also
//!   continuous at the second knot from either end.
//! - `quintic`: the quintic spline, C4, with not-a-knot ends: the fifth derivative is also
//!   continuous at the second and third knots from either end (the first and last three
//!   intervals are one quintic each).
//!
//! Why not natural ends (`y'' = 0`, or `y''' = y'''' = 0`): they force the end accelerations
//! (or jerks) of every motion to zero. On the paper trajectory, whose gamma starts with an
//! acceleration of -0.03 rad/s^2, the natural cubic spline's forces are off by 2.8e-2 of the
//! largest force at t = 0 whatever the step (measured, `cli/tests/motion_plans.rs`); the
//! not-a-knot ends converge at the spline's order everywhere.
//!
//! Both are the unique interpolants of their degree and smoothness with those end
//! conditions; they are found by one banded linear solve over all knots.

/// Which spline `--derive` fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Derive {
    /// Cubic spline (C2, not-a-knot ends).
    Cubic,
    /// Quintic spline (C4, not-a-knot ends).
    Quintic,
}

impl Derive {
    /// The fewest knots the spline is defined on.
    pub fn min_knots(self) -> usize {
        match self {
            Derive::Cubic => 4,
            Derive::Quintic => 6,
        }
    }
}

/// First and second derivatives of the spline through `(t[i], y[i])` at every knot.
/// `t` must be strictly increasing and hold at least [`Derive::min_knots`] values.
pub fn derivatives(kind: Derive, t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(t.len(), y.len());
    assert!(t.len() >= kind.min_knots(), "too few knots");
    match kind {
        Derive::Cubic => cubic(t, y),
        Derive::Quintic => quintic(t, y),
    }
}

/// The not-a-knot cubic spline: second derivatives `m` from the C2 conditions at interior
/// knots and the continuity of the third derivative at knots 1 and n-2, then the slopes.
fn cubic(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut band = Banded::new(n, 2, 2);
    let mut rhs = vec![0.0; n];
    // (m1 - m0) / h0 = (m2 - m1) / h1, and likewise at the other end.
    band.add(0, 0, -h[1]);
    band.add(0, 1, h[0] + h[1]);
    band.add(0, 2, -h[0]);
    for i in 1..n - 1 {
        band.add(i, i - 1, h[i - 1]);
        band.add(i, i, 2.0 * (h[i - 1] + h[i]));
        band.add(i, i + 1, h[i]);
        rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    band.add(n - 1, n - 3, -h[n - 2]);
    band.add(n - 1, n - 2, h[n - 3] + h[n - 2]);
    band.add(n - 1, n - 1, -h[n - 3]);
    let m = band.solve(rhs);
    let mut d = vec![0.0; n];
    for i in 0..n - 1 {
        d[i] = slope[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0;
    }
    d[n - 1] = slope[n - 2] + h[n - 2] * (m[n - 2] + 2.0 * m[n - 1]) / 6.0;
    (d, m)
}

/// A linear form in the unknowns of one interval's two knots, `[d0, s0, d1, s1]` (scaled,
/// see `quintic`), plus a constant.
#[derive(Clone, Copy)]
struct Form([f64; 5]);

impl Form {
    fn comb(terms: &[(f64, Form)]) -> Form {
        let mut out = [0.0; 5];
        for (c, f) in terms {
            for k in 0..5 {
                out[k] += c * f.0[k];
            }
        }
        Form(out)
    }
}

/// The third and fourth derivatives (in the interval's own variable tau = (t - t0) / h) at
/// both ends of the quintic Hermite piece with values `y0, y1` and scaled unknowns, and its
/// (constant) fifth derivative. With `D = h d`, `S = h^2 s` (`d`, `s` the first and second
/// derivatives in t) the piece is `Y0 + D0 tau + S0 tau^2 / 2 + a3 tau^3 + a4 tau^4 + a5 tau^5`.
fn quintic_ends(y0: f64, y1: f64, r: f64) -> [Form; 5] {
    // The unknowns are scaled by the mean step hbar: U = hbar d, V = hbar^2 s; so D = r U and
    // S = r^2 V with r = h / hbar.
    let d0 = Form([r, 0.0, 0.0, 0.0, 0.0]);
    let s0 = Form([0.0, r * r, 0.0, 0.0, 0.0]);
    let d1 = Form([0.0, 0.0, r, 0.0, 0.0]);
    let s1 = Form([0.0, 0.0, 0.0, r * r, 0.0]);
    let dy = Form([0.0, 0.0, 0.0, 0.0, y1 - y0]);
    let r0 = Form::comb(&[(1.0, dy), (-1.0, d0), (-0.5, s0)]);
    let r1 = Form::comb(&[(1.0, d1), (-1.0, d0), (-1.0, s0)]);
    let r2 = Form::comb(&[(1.0, s1), (-1.0, s0)]);
    let a3 = Form::comb(&[(10.0, r0), (-4.0, r1), (0.5, r2)]);
    let a4 = Form::comb(&[(-15.0, r0), (7.0, r1), (-1.0, r2)]);
    let a5 = Form::comb(&[(6.0, r0), (-3.0, r1), (0.5, r2)]);
    [
        Form::comb(&[(6.0, a3)]),
        Form::comb(&[(24.0, a4)]),
        Form::comb(&[(6.0, a3), (24.0, a4), (60.0, a5)]),
        Form::comb(&[(24.0, a4), (120.0, a5)]),
        Form::comb(&[(120.0, a5)]),
    ]
}

/// The not-a-knot quintic spline: unknowns the first and second derivatives at every knot
/// (scaled by the mean step), equations the continuity of the third and fourth derivatives
/// at interior knots and of the fifth at knots 1, 2, n-3 and n-2.
fn quintic(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len();
    let hbar = (t[n - 1] - t[0]) / (n - 1) as f64;
    let mut band = Banded::new(2 * n, 6, 7);
    let mut rhs = vec![0.0; 2 * n];
    // Equation `row` := sum over the interval's forms `coef * form` = 0, where the interval
    // starts at knot j.
    let put = |band: &mut Banded, rhs: &mut [f64], row: usize, parts: &[(usize, f64, Form)]| {
        for &(j, c, f) in parts {
            for (k, col) in [2 * j, 2 * j + 1, 2 * j + 2, 2 * j + 3].into_iter().enumerate() {
                band.add(row, col, c * f.0[k]);
            }
            rhs[row] -= c * f.0[4];
        }
    };
    let ends: Vec<[Form; 5]> =
        (0..n - 1).map(|j| quintic_ends(y[j], y[j + 1], (t[j + 1] - t[j]) / hbar)).collect();
    let ratio = |j: usize| (t[j + 1] - t[j]) / hbar;
    // Start: y^(5) continuous at knots 1 and 2 (P5 / r^5 equal on both sides).
    let p5 = |j: usize| (j, 1.0 / ratio(j).powi(5), ends[j][4]);
    let minus = |(j, c, f): (usize, f64, Form)| (j, -c, f);
    put(&mut band, &mut rhs, 0, &[p5(0), minus(p5(1))]);
    put(&mut band, &mut rhs, 1, &[p5(1), minus(p5(2))]);
    // Interior knot i: P3_1(left) / rL^3 = P3_0(right) / rR^3 and likewise P4 with the
    // fourth powers (derivatives in t are P / h^k).
    for i in 1..n - 1 {
        let (rl, rr) = (ratio(i - 1), ratio(i));
        put(&mut band, &mut rhs, 2 * i, &[(i - 1, 1.0 / rl.powi(3), ends[i - 1][2]), (i, -1.0 / rr.powi(3), ends[i][0])]);
        put(&mut band, &mut rhs, 2 * i + 1, &[(i - 1, 1.0 / rl.powi(4), ends[i - 1][3]), (i, -1.0 / rr.powi(4), ends[i][1])]);
    }
    // End: y^(5) continuous at knots n-3 and n-2.
    put(&mut band, &mut rhs, 2 * n - 2, &[p5(n - 4), minus(p5(n - 3))]);
    put(&mut band, &mut rhs, 2 * n - 1, &[p5(n - 3), minus(p5(n - 2))]);
    let x = band.solve(rhs);
    let d = (0..n).map(|i| x[2 * i] / hbar).collect();
    let s = (0..n).map(|i| x[2 * i + 1] / (hbar * hbar)).collect();
    (d, s)
}

/// A square banded matrix with `kl` sub- and `ku` super-diagonals, solved by Gaussian
/// elimination with partial pivoting (the fill-in widens the upper band to `kl + ku`).
struct Banded {
    n: usize,
    kl: usize,
    /// Row i holds columns i - kl ..= i + kl + ku at offsets 0 ..= 2 kl + ku.
    rows: Vec<f64>,
    width: usize,
}

impl Banded {
    fn new(n: usize, kl: usize, ku: usize) -> Banded {
        let width = 2 * kl + ku + 1;
        Banded { n, kl, rows: vec![0.0; n * width], width }
    }

    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.rows[i * self.width + (j + self.kl - i)]
    }

    fn add(&mut self, i: usize, j: usize, v: f64) {
        *self.at(i, j) += v;
    }

    fn solve(mut self, mut b: Vec<f64>) -> Vec<f64> {
        let (n, kl, w) = (self.n, self.kl, self.width);
        let last_col = |i: usize| (i + w - kl - 1).min(n - 1);
        for k in 0..n {
            // Pivot among rows k ..= k + kl.
            let lo = (k + kl).min(n - 1);
            let p = (k..=lo).max_by(|&a, &c| self.at(a, k).abs().total_cmp(&self.at(c, k).abs())).unwrap();
            if p != k {
                for j in k..=last_col(k) {
                    let (a, c) = (*self.at(k, j), *self.at(p, j));
                    *self.at(k, j) = c;
                    *self.at(p, j) = a;
                }
                b.swap(k, p);
            }
            let piv = *self.at(k, k);
            for i in k + 1..=lo {
                let f = *self.at(i, k) / piv;
                if f == 0.0 {
                    continue;
                }
                for j in k..=last_col(k) {
                    let v = *self.at(k, j);
                    *self.at(i, j) -= f * v;
                }
                b[i] -= f * b[k];
            }
        }
        let mut x = vec![0.0; n];
        for k in (0..n).rev() {
            let mut s = b[k];
            for j in k + 1..=last_col(k) {
                s -= *self.at(k, j) * x[j];
            }
            x[k] = s / *self.at(k, k);
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A polynomial of the spline's degree whose end derivatives satisfy the natural end
    /// conditions is reproduced exactly, on uneven knots.
    #[test]
    fn reproduces_polynomials_it_contains() {
        let t: Vec<f64> = (0..12).map(|i| i as f64 * 0.3 + 0.01 * ((i * 7) % 5) as f64).collect();
        // A line has zero second (and higher) derivatives: both splines reproduce it.
        for kind in [Derive::Cubic, Derive::Quintic] {
            let y: Vec<f64> = t.iter().map(|t| 2.0 - 0.5 * t).collect();
            let (d, s) = derivatives(kind, &t, &y);
            for i in 0..t.len() {
                assert!((d[i] + 0.5).abs() < 1e-12 && s[i].abs() < 1e-11, "{kind:?} knot {i}: {} {}", d[i], s[i]);
            }
        }
    }

    /// On a smooth function the derivatives converge, and faster for the quintic.
    #[test]
    fn converges_on_a_sine() {
        let err = |kind: Derive, n: usize| {
            let t: Vec<f64> = (0..n).map(|i| 10.0 * i as f64 / (n - 1) as f64).collect();
            let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
            let (d, s) = derivatives(kind, &t, &y);
            // Away from the ends, where the natural conditions do not hold for sin.
            let inner = n / 4..3 * n / 4;
            inner.map(|i| (d[i] - t[i].cos()).abs().max((s[i] + t[i].sin()).abs())).fold(0.0, f64::max)
        };
        let (c1, c2) = (err(Derive::Cubic, 101), err(Derive::Cubic, 201));
        let (q1, q2) = (err(Derive::Quintic, 101), err(Derive::Quintic, 201));
        assert!(c1 < 1e-3 && (c1 / c2).log2() > 1.8, "cubic {c1:e} {c2:e}");
        assert!(q1 < 1e-6 && (q1 / q2).log2() > 3.5, "quintic {q1:e} {q2:e}");
    }
}
