//! Smoothing kernels of compact support $2h$ in one dimension.
//!
//! The M4 cubic spline, with $q = r/h$ and normalisation $\sigma = 2/(3h)$:
//! $$W(r, h) = \sigma \begin{cases} 1 - \tfrac32 q^2 + \tfrac34 q^3 & 0 \le q < 1 \\
//! \tfrac14 (2 - q)^3 & 1 \le q < 2 \\ 0 & q \ge 2 \end{cases}$$
//! so that $\int W\,dx = 1$, and its radial derivative
//! $$\frac{\partial W}{\partial r} = \frac{\sigma}{h} \begin{cases} -3q + \tfrac94 q^2 & 0 \le q < 1 \\
//! -\tfrac34 (2 - q)^2 & 1 \le q < 2 \\ 0 & q \ge 2. \end{cases}$$
//!
//! ```
//! use sph1d::kernel::{CubicSpline, Kernel};
//! assert!((CubicSpline.value(0.0, 1.0) - 2.0 / 3.0).abs() < 1e-15);
//! assert_eq!(CubicSpline.value(2.0, 1.0), 0.0);
//! ```

/// A 1D smoothing kernel with support radius $2h$.
pub trait Kernel: Copy + Send + Sync {
    /// $W(r, h)$ for $r \ge 0$.
    fn value(&self, r: f64, h: f64) -> f64;
    /// $\partial W / \partial r$ for $r \ge 0$ (non-positive).
    fn derivative(&self, r: f64, h: f64) -> f64;
}

/// Support radius in units of $h$, shared by every kernel.
pub const SUPPORT: f64 = 2.0;

/// The M4 cubic spline.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    #[inline]
    fn value(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let sigma = 2.0 / (3.0 * h);
        if q < 1.0 {
            sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            sigma * 0.25 * t * t * t
        } else {
            0.0
        }
    }

    #[inline]
    fn derivative(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        let sigma = 2.0 / (3.0 * h * h);
        if q < 1.0 {
            sigma * (-3.0 * q + 2.25 * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -sigma * 0.75 * t * t
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Midpoint rule of `f` over [-2h, 2h].
    fn integral(f: impl Fn(f64) -> f64, h: f64) -> f64 {
        let n = 200_000;
        let dx = 4.0 * h / n as f64;
        (0..n)
            .map(|i| f(-2.0 * h + (i as f64 + 0.5) * dx) * dx)
            .sum()
    }

    #[test]
    fn cubic_spline_integrates_to_one() {
        for h in [0.01, 0.3, 2.0] {
            let total = integral(|x| CubicSpline.value(x.abs(), h), h);
            assert!((total - 1.0).abs() < 1e-9, "h = {h}: {total}");
        }
    }

    #[test]
    fn cubic_spline_vanishes_beyond_support_and_is_continuous() {
        let h = 0.7;
        for r in [2.0 * h, 2.0 * h + 1e-12, 5.0 * h] {
            assert_eq!(CubicSpline.value(r, h), 0.0);
            assert_eq!(CubicSpline.derivative(r, h), 0.0);
        }
        let eps = 1e-9;
        for r in [h, 2.0 * h] {
            let jump = CubicSpline.value(r - eps, h) - CubicSpline.value(r + eps, h);
            assert!(jump.abs() < 1e-8, "W jumps at r = {r}");
        }
    }

    #[test]
    fn derivative_matches_finite_differences() {
        let h = 0.37;
        for i in 1..80 {
            let r = i as f64 * 0.01;
            let d = 1e-6;
            let fd = (CubicSpline.value(r + d, h) - CubicSpline.value(r - d, h)) / (2.0 * d);
            let exact = CubicSpline.derivative(r, h);
            assert!((fd - exact).abs() < 1e-6, "r = {r}: {fd} vs {exact}");
        }
    }
}
