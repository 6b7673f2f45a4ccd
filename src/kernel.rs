//! Smoothing kernels of compact support $2h$ in one dimension.
//!
//! The M4 cubic spline, with $q = r/h$ and normalisation $\sigma = 2/(3h)$:
//! $$W(r, h) = \sigma \begin{cases} 1 - \tfrac32 q^2 + \tfrac34 q^3 & 0 \le q < 1 \\
//! \tfrac14 (2 - q)^3 & 1 \le q < 2 \\ 0 & q \ge 2 \end{cases}$$
//! so that $\int W\,dx = 1$, and its radial derivative
//! $$\frac{\partial W}{\partial r} = \frac{\sigma}{h} \begin{cases} -3q + \tfrac94 q^2 & 0 \le q < 1 \\
//! -\tfrac34 (2 - q)^2 & 1 \le q < 2 \\ 0 & q \ge 2. \end{cases}$$
//!
//! The other kernels are written with $H = 2h$ (support) and $q = r/H$:
//! - quintic spline M6, the usual support-$3h'$ form with $h' = H/3$:
//!   $W = \frac{1}{120 h'}\,[(3 - s)_+^5 - 6(2 - s)_+^5 + 15(1 - s)_+^5]$, $s = r/h'$;
//! - Wendland C2 (1D): $W = \frac{5}{4H}(1 - q)_+^3 (1 + 3q)$;
//! - Wendland C4 (1D): $W = \frac{3}{2H}(1 - q)_+^5 (1 + 5q + 8q^2)$;
//!
//! each normalised so that $\int W\,dx = 1$ (tested).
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
    #[inline]
    fn derivative(&self, r: f64, h: f64) -> f64 {
        self.derivative_scaled(r, h, self.derivative_scale(h))
    }
    /// The factor of $\partial W/\partial r$ that depends on $h$ alone (for the cubic
    /// spline $\sigma/h$), so that a loop over pairs can compute it once per particle.
    fn derivative_scale(&self, h: f64) -> f64;
    /// $\partial W / \partial r$ given `scale` $=$ [`Kernel::derivative_scale`]`(h)`;
    /// bitwise equal to [`Kernel::derivative`].
    fn derivative_scaled(&self, r: f64, h: f64, scale: f64) -> f64;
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
    fn derivative_scale(&self, h: f64) -> f64 {
        2.0 / (3.0 * h * h)
    }

    #[inline]
    fn derivative_scaled(&self, r: f64, h: f64, sigma: f64) -> f64 {
        let q = r / h;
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

/// The M6 quintic spline, rescaled to support $2h$.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuinticSpline;

impl Kernel for QuinticSpline {
    #[inline]
    fn value(&self, r: f64, h: f64) -> f64 {
        let h3 = SUPPORT * h / 3.0;
        let s = r / h3;
        let p = |a: f64| {
            let t = (a - s).max(0.0);
            let t2 = t * t;
            t2 * t2 * t
        };
        (p(3.0) - 6.0 * p(2.0) + 15.0 * p(1.0)) / (120.0 * h3)
    }

    #[inline]
    fn derivative_scale(&self, h: f64) -> f64 {
        let h3 = SUPPORT * h / 3.0;
        120.0 * h3 * h3
    }

    #[inline]
    fn derivative_scaled(&self, r: f64, h: f64, denominator: f64) -> f64 {
        let h3 = SUPPORT * h / 3.0;
        let s = r / h3;
        let p = |a: f64| {
            let t = (a - s).max(0.0);
            let t2 = t * t;
            t2 * t2
        };
        -5.0 * (p(3.0) - 6.0 * p(2.0) + 15.0 * p(1.0)) / denominator
    }
}

/// The Wendland C2 kernel in 1D, support $2h$.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    #[inline]
    fn value(&self, r: f64, h: f64) -> f64 {
        let support = SUPPORT * h;
        let q = r / support;
        if q >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - q;
        1.25 / support * t * t * t * (1.0 + 3.0 * q)
    }

    #[inline]
    fn derivative_scale(&self, h: f64) -> f64 {
        let support = SUPPORT * h;
        -15.0 / (support * support)
    }

    #[inline]
    fn derivative_scaled(&self, r: f64, h: f64, scale: f64) -> f64 {
        let support = SUPPORT * h;
        let q = r / support;
        if q >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - q;
        scale * q * t * t
    }
}

/// The Wendland C4 kernel in 1D, support $2h$.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC4;

impl Kernel for WendlandC4 {
    #[inline]
    fn value(&self, r: f64, h: f64) -> f64 {
        let support = SUPPORT * h;
        let q = r / support;
        if q >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - q;
        let t2 = t * t;
        1.5 / support * t2 * t2 * t * (1.0 + 5.0 * q + 8.0 * q * q)
    }

    #[inline]
    fn derivative_scale(&self, h: f64) -> f64 {
        let support = SUPPORT * h;
        -21.0 / (support * support)
    }

    #[inline]
    fn derivative_scaled(&self, r: f64, h: f64, scale: f64) -> f64 {
        let support = SUPPORT * h;
        let q = r / support;
        if q >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - q;
        let t2 = t * t;
        scale * q * t2 * t2 * (1.0 + 4.0 * q)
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

    fn integrates_to_one<K: Kernel>(kernel: K, name: &str) {
        for h in [0.01, 0.3, 2.0] {
            let total = integral(|x| kernel.value(x.abs(), h), h);
            assert!((total - 1.0).abs() < 1e-9, "{name}, h = {h}: {total}");
        }
    }

    fn vanishes_at_support_and_matches_derivative<K: Kernel>(kernel: K, name: &str) {
        let h = 0.37;
        for r in [2.0 * h, 2.0 * h + 1e-12, 5.0 * h] {
            assert_eq!(kernel.value(r, h), 0.0, "{name}");
            assert_eq!(kernel.derivative(r, h), 0.0, "{name}");
        }
        assert!(
            kernel.value(2.0 * h - 1e-6, h) < 1e-12,
            "{name} is not continuous at 2h"
        );
        for i in 1..74 {
            let r = i as f64 * 0.01;
            let d = 1e-6;
            let fd = (kernel.value(r + d, h) - kernel.value(r - d, h)) / (2.0 * d);
            let exact = kernel.derivative(r, h);
            assert!(
                (fd - exact).abs() < 1e-6,
                "{name}, r = {r}: {fd} vs {exact}"
            );
            assert!(exact <= 0.0, "{name} increases at r = {r}");
        }
    }

    #[test]
    fn every_kernel_integrates_to_one() {
        integrates_to_one(CubicSpline, "cubic spline");
        integrates_to_one(QuinticSpline, "quintic spline");
        integrates_to_one(WendlandC2, "Wendland C2");
        integrates_to_one(WendlandC4, "Wendland C4");
    }

    #[test]
    fn every_kernel_vanishes_at_its_support_and_has_the_right_derivative() {
        vanishes_at_support_and_matches_derivative(CubicSpline, "cubic spline");
        vanishes_at_support_and_matches_derivative(QuinticSpline, "quintic spline");
        vanishes_at_support_and_matches_derivative(WendlandC2, "Wendland C2");
        vanishes_at_support_and_matches_derivative(WendlandC4, "Wendland C4");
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
}
