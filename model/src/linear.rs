//! The linearization of MODEL.md section 13: the inverse-dynamics Jacobians and the
//! state-space matrices A, B of the force-driven forward dynamics.

/// Number of values in [`InverseJacobians::to_array`].
pub const N_JACOBIANS: usize = 27;

/// `dF/dq`, `dF/dqd` and `M = dF/dqdd` at one state: rows F1..F3, columns z, beta, gamma
/// (or their rates).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InverseJacobians<T = f64> {
    pub df_dq: [[T; 3]; 3],
    pub df_dqd: [[T; 3]; 3],
    pub mass_matrix: [[T; 3]; 3],
}

fn flat9<T: Copy>(m: &[[T; 3]; 3]) -> [T; 9] {
    [m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]]
}

fn mat3<T: Copy>(a: &[T]) -> [[T; 3]; 3] {
    [[a[0], a[1], a[2]], [a[3], a[4], a[5]], [a[6], a[7], a[8]]]
}

impl<T: Copy> InverseJacobians<T> {
    /// Flat layout: dF/dq, dF/dqd, M, each row-major.
    pub fn to_array(&self) -> [T; N_JACOBIANS] {
        let mut out = [self.df_dq[0][0]; N_JACOBIANS];
        out[..9].copy_from_slice(&flat9(&self.df_dq));
        out[9..18].copy_from_slice(&flat9(&self.df_dqd));
        out[18..].copy_from_slice(&flat9(&self.mass_matrix));
        out
    }

    pub fn from_array(a: &[T; N_JACOBIANS]) -> InverseJacobians<T> {
        InverseJacobians { df_dq: mat3(&a[..9]), df_dqd: mat3(&a[9..18]), mass_matrix: mat3(&a[18..]) }
    }
}

/// Names of [`InverseJacobians::to_array`] (`dF1_dz`, ..., `M33`).
pub fn jacobian_names() -> [String; N_JACOBIANS] {
    let q = ["z", "beta", "gamma"];
    std::array::from_fn(|k| {
        let (block, i, j) = (k / 9, (k % 9) / 3 + 1, k % 3);
        match block {
            0 => format!("dF{i}_d{}", q[j]),
            1 => format!("dF{i}_d{}d", q[j]),
            _ => format!("M{i}{}", j + 1),
        }
    })
}

/// Number of values in [`Linearization::to_array`].
pub const N_LINEARIZATION: usize = 36 + 18;

/// `xdot = f(x, u)` with `x = (q, qd)`, `u = F`: `A = df/dx` (6x6) and `B = df/du` (6x3),
/// exact (MODEL.md section 13).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Linearization<T = f64> {
    pub a: [[T; 6]; 6],
    pub b: [[T; 3]; 6],
}

impl<T: Copy> Linearization<T> {
    /// Flat layout: A row-major, then B row-major.
    pub fn to_array(&self) -> [T; N_LINEARIZATION] {
        let mut out = [self.a[0][0]; N_LINEARIZATION];
        for r in 0..6 {
            out[6 * r..6 * r + 6].copy_from_slice(&self.a[r]);
            out[36 + 3 * r..36 + 3 * r + 3].copy_from_slice(&self.b[r]);
        }
        out
    }

    pub fn from_array(v: &[T; N_LINEARIZATION]) -> Linearization<T> {
        Linearization {
            a: std::array::from_fn(|r| std::array::from_fn(|c| v[6 * r + c])),
            b: std::array::from_fn(|r| std::array::from_fn(|c| v[36 + 3 * r + c])),
        }
    }
}

/// Names of [`Linearization::to_array`] (`A11`, ..., `A66`, `B11`, ..., `B63`).
pub fn linearization_names() -> [String; N_LINEARIZATION] {
    std::array::from_fn(|k| if k < 36 { format!("A{}{}", k / 6 + 1, k % 6 + 1) } else { format!("B{}{}", (k - 36) / 3 + 1, (k - 36) % 3 + 1) })
}
