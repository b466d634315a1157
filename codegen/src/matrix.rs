//! Small vectors and matrices of expressions: 3-vectors, 3x3 and 6x3 matrices, skew,
//! cross products and the 3x3 inverse by adjugate. Every entry is a node of one graph;
//! structural zeros stay constant zeros, so the simplifying constructors drop the terms
//! they multiply (this is how the sparsity of J2A is exploited without special cases).

use crate::dag::{Graph, NodeId};

pub type Vec3 = [NodeId; 3];
pub type Mat3 = [[NodeId; 3]; 3];
/// Six rows (force part, torque part), three columns (z, beta, gamma).
pub type Mat6x3 = [[NodeId; 3]; 6];

pub fn vec3(g: &mut Graph, v: [f64; 3]) -> Vec3 {
    [g.c(v[0]), g.c(v[1]), g.c(v[2])]
}

pub fn add(g: &mut Graph, a: Vec3, b: Vec3) -> Vec3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

pub fn sub(g: &mut Graph, a: Vec3, b: Vec3) -> Vec3 {
    [g.sub(a[0], b[0]), g.sub(a[1], b[1]), g.sub(a[2], b[2])]
}

pub fn scale(g: &mut Graph, k: NodeId, a: Vec3) -> Vec3 {
    [g.mul(k, a[0]), g.mul(k, a[1]), g.mul(k, a[2])]
}

pub fn neg(g: &mut Graph, a: Vec3) -> Vec3 {
    [g.neg(a[0]), g.neg(a[1]), g.neg(a[2])]
}

pub fn dot(g: &mut Graph, a: Vec3, b: Vec3) -> NodeId {
    let x = g.mul(a[0], b[0]);
    let y = g.mul(a[1], b[1]);
    let z = g.mul(a[2], b[2]);
    let xy = g.add(x, y);
    g.add(xy, z)
}

pub fn cross(g: &mut Graph, a: Vec3, b: Vec3) -> Vec3 {
    let e = |g: &mut Graph, i: usize, j: usize| {
        let p = g.mul(a[i], b[j]);
        let q = g.mul(a[j], b[i]);
        g.sub(p, q)
    };
    [e(g, 1, 2), e(g, 2, 0), e(g, 0, 1)]
}

/// `skew(v) x = v x x`.
pub fn skew(g: &mut Graph, v: Vec3) -> Mat3 {
    let z = g.c(0.0);
    let n = neg(g, v);
    [[z, n[2], v[1]], [v[2], z, n[0]], [n[1], v[0], z]]
}

pub fn mat_vec(g: &mut Graph, m: &Mat3, v: Vec3) -> Vec3 {
    [dot(g, m[0], v), dot(g, m[1], v), dot(g, m[2], v)]
}

pub fn transpose(m: &Mat3) -> Mat3 {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

pub fn mat_mul(g: &mut Graph, a: &Mat3, b: &Mat3) -> Mat3 {
    let bt = transpose(b);
    let mut m = *a;
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = dot(g, a[i], bt[j]);
        }
    }
    m
}

/// `m v` for a 6x3 matrix.
pub fn mat6x3_vec(g: &mut Graph, m: &Mat6x3, v: Vec3) -> [NodeId; 6] {
    let mut r = [v[0]; 6];
    for (ri, row) in r.iter_mut().zip(m) {
        *ri = dot(g, *row, v);
    }
    r
}

/// `m^T w` for a 6x3 matrix and a 6-vector.
pub fn mat6x3_tvec(g: &mut Graph, m: &Mat6x3, w: [NodeId; 6]) -> Vec3 {
    let mut r = [w[0]; 3];
    for (j, rj) in r.iter_mut().enumerate() {
        let mut acc = g.c(0.0);
        for k in 0..6 {
            let p = g.mul(m[k][j], w[k]);
            acc = g.add(acc, p);
        }
        *rj = acc;
    }
    r
}

/// The cofactor matrix: `cof[i][j] = (-1)^(i+j) minor(i, j)`, so `adj = cof^T`.
#[allow(clippy::needless_range_loop)] // the indices are the mathematics here
pub fn cofactor(g: &mut Graph, m: &Mat3) -> Mat3 {
    let mut c = *m;
    for i in 0..3 {
        for j in 0..3 {
            let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
            let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
            // The cyclic index order makes the sign come out of the 2x2 determinant.
            let p = g.mul(m[r0][c0], m[r1][c1]);
            let q = g.mul(m[r0][c1], m[r1][c0]);
            c[i][j] = g.sub(p, q);
        }
    }
    c
}

/// `det m`, expanded along the first row with the cofactors `cof`.
pub fn det_from_cofactor(g: &mut Graph, m: &Mat3, cof: &Mat3) -> NodeId {
    dot(g, m[0], cof[0])
}

/// `m^-1 = adj(m) / det m` with a single division; returns `(inverse, det)`.
pub fn inverse_adjugate(g: &mut Graph, m: &Mat3) -> (Mat3, NodeId) {
    let cof = cofactor(g, m);
    let det = det_from_cofactor(g, m, &cof);
    let inv_det = g.recip(det);
    let adj = transpose(&cof);
    let mut inv = adj;
    for i in 0..3 {
        for j in 0..3 {
            inv[i][j] = g.mul(adj[i][j], inv_det);
        }
    }
    (inv, det)
}

/// `m = L U` without pivoting (for a definite m, whose pivots are nonzero), kept in the form
/// that applies `-m^-1` with no negation: the multipliers negated (`-l21, -l31, -l32`), U's
/// off-diagonal entries, and `-1 / u_kk` (each reciprocal of `-u_kk` formed from u_kk's own
/// terms, [`Graph::negated`]). 18 operations, 3 of them divisions, where `adj(m) (-1/det m)`
/// takes 42; a solve ([`neg_lu_solve`]) costs what a product with the inverse does.
pub struct NegLu {
    neg_l: [NodeId; 3],
    u: [NodeId; 3],
    neg_inv_diag: [NodeId; 3],
    /// `(-u11, u22, u33)`: `det m = -(-u11) u22 u33`.
    pub neg_u11_u22_u33: [NodeId; 3],
}

pub fn neg_lu(g: &mut Graph, m: &Mat3) -> NegLu {
    let neg_recip = |g: &mut Graph, x: NodeId| {
        let n = g.negated(x);
        (n, g.recip(n))
    };
    let (u12, u13) = (m[0][1], m[0][2]);
    let (nu11, n1) = neg_recip(g, m[0][0]);
    let nl21 = g.mul(m[1][0], n1);
    let nl31 = g.mul(m[2][0], n1);
    let a = g.mul(nl21, u12);
    let u22 = g.add(m[1][1], a);
    let b = g.mul(nl21, u13);
    let u23 = g.add(m[1][2], b);
    let c = g.mul(nl31, u12);
    let t = g.add(m[2][1], c);
    let (_, n2) = neg_recip(g, u22);
    let nl32 = g.mul(t, n2);
    let d = g.mul(nl31, u13);
    let e = g.mul(nl32, u23);
    let de = g.add(d, e);
    let u33 = g.add(m[2][2], de);
    let (_, n3) = neg_recip(g, u33);
    NegLu { neg_l: [nl21, nl31, nl32], u: [u12, u13, u23], neg_inv_diag: [n1, n2, n3], neg_u11_u22_u33: [nu11, u22, u33] }
}

/// `-m^-1 b` from [`neg_lu`]: `y = L^-1 b`, then `-U^-1 y` by back substitution with the
/// negated reciprocals (15 operations).
pub fn neg_lu_solve(g: &mut Graph, lu: &NegLu, b: Vec3) -> Vec3 {
    let [nl21, nl31, nl32] = lu.neg_l;
    let [u12, u13, u23] = lu.u;
    let [n1, n2, n3] = lu.neg_inv_diag;
    let y1 = b[0];
    let p = g.mul(nl21, y1);
    let y2 = g.add(b[1], p);
    let p = g.mul(nl31, y1);
    let q = g.mul(nl32, y2);
    let pq = g.add(p, q);
    let y3 = g.add(b[2], pq);
    let x3 = g.mul(y3, n3);
    let p = g.mul(u23, x3);
    let s2 = g.add(y2, p);
    let x2 = g.mul(s2, n2);
    let p = g.mul(u12, x2);
    let q = g.mul(u13, x3);
    let pq = g.add(p, q);
    let s1 = g.add(y1, pq);
    let x1 = g.mul(s1, n1);
    [x1, x2, x3]
}
