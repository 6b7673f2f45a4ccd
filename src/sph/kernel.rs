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
//! use sph1d::sph::kernel::{CubicSpline, Kernel};
//! assert!((CubicSpline.value(0.0, 1.0) - 2.0 / 3.0).abs() < 1e-15);
//! assert_eq!(CubicSpline.value(2.0, 1.0), 0.0);
//! ```

use crate::lanes::Real;

/// A 1D smoothing kernel with support radius $2h$, written in the dimensionless
/// $q = r/h$: $W(r, h) = w(q)/h$ and $\partial W/\partial r = w'(q)/h^2$.
///
/// Loops over pairs compute $1/h$ once per particle and evaluate
/// $w(r \cdot h^{-1})\,h^{-1}$: no division per pair. The support test is $r < 2h$ on
/// the distances themselves, so the particle that sets $2h_i$ (the $k$-th nearest, at
/// $r = 2h_i$ exactly) lies outside the support whatever the rounding of $r h^{-1}$.
///
/// $w$ and $w'$ are generic over [`Real`], so that the pair loops evaluate them on one
/// slot or on a chunk of eight with the same formula.
pub trait Kernel: Copy + Send + Sync {
    /// $w(q) = h\,W(qh, h)$, exactly zero for $q \ge 2$.
    fn w<R: Real>(&self, q: R) -> R;
    /// $w'(q) = h^2\,\partial_r W(qh, h)$ (non-positive), exactly zero for $q \ge 2$.
    fn dw<R: Real>(&self, q: R) -> R;

    /// $W(r, h)$ given `inverse_h` $= 1/h$.
    #[inline(always)]
    fn value_at(&self, r: f64, h: f64, inverse_h: f64) -> f64 {
        if r < SUPPORT * h {
            self.w(r * inverse_h) * inverse_h
        } else {
            0.0
        }
    }

    /// $\partial W/\partial r$ given `inverse_h` $= 1/h$.
    #[inline(always)]
    fn derivative_at(&self, r: f64, h: f64, inverse_h: f64) -> f64 {
        if r < SUPPORT * h {
            self.dw(r * inverse_h) * (inverse_h * inverse_h)
        } else {
            0.0
        }
    }

    /// $W(r, h)$ for $r \ge 0$.
    #[inline]
    fn value(&self, r: f64, h: f64) -> f64 {
        self.value_at(r, h, 1.0 / h)
    }

    /// $\partial W / \partial r$ for $r \ge 0$ (non-positive).
    #[inline]
    fn derivative(&self, r: f64, h: f64) -> f64 {
        self.derivative_at(r, h, 1.0 / h)
    }

    /// $h^2\,\partial W/\partial h$ at fixed $r$, as a function of $q = r/h$: from
    /// $W = w(r/h)/h$, $\partial W/\partial h = -(w(q) + q\,w'(q))/h^2$ in 1D.
    #[inline(always)]
    fn dw_dh<R: Real>(&self, q: R) -> R {
        -(self.w(q) + q * self.dw(q))
    }
}

/// Support radius in units of $h$, shared by every kernel.
pub const SUPPORT: f64 = 2.0;

/// The M4 cubic spline: $w(q) = \tfrac23 - q^2 + \tfrac12 q^3$ on $[0, 1)$ and
/// $\tfrac16 (2 - q)^3$ on $[1, 2)$, evaluated in truncated-power form,
/// $w = \tfrac16 (2 - q)_+^3 - \tfrac23 (1 - q)_+^3$ and
/// $w' = 2 (1 - q)_+^2 - \tfrac12 (2 - q)_+^2$, with no branch on $q$.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    #[inline(always)]
    fn w<R: Real>(&self, q: R) -> R {
        let t = (R::splat(2.0) - q).positive_part();
        let s = (R::splat(1.0) - q).positive_part();
        (t * t * t - R::splat(4.0) * (s * s * s)) * R::splat(1.0 / 6.0)
    }

    #[inline(always)]
    fn dw<R: Real>(&self, q: R) -> R {
        let t = (R::splat(2.0) - q).positive_part();
        let s = (R::splat(1.0) - q).positive_part();
        R::splat(2.0) * (s * s) - R::splat(0.5) * (t * t)
    }
}

impl CubicSpline {
    /// The cumulative spline $S(\xi) = \int_{-\infty}^{\xi} W(s, 1)\,ds$: 0 for
    /// $\xi \le -2$, 1 for $\xi \ge 2$, $S(-\xi) = 1 - S(\xi)$, and for $\xi \ge 0$
    /// $$S(\xi) = 1 - \tfrac1{24}\big[(2 - \xi)_+^4 - 4 (1 - \xi)_+^4\big],$$
    /// which is $\tfrac12$ at 0 exactly. It joins two states smoothly over
    /// $\xi \in [-2, 2]$ ([`crate::particles`], `interface_width`).
    pub fn cumulative(xi: f64) -> f64 {
        let t = (2.0 - xi.abs()).max(0.0);
        let s = (1.0 - xi.abs()).max(0.0);
        let tail = (t * t * t * t - 4.0 * (s * s * s * s)) / 24.0;
        if xi >= 0.0 {
            1.0 - tail
        } else {
            tail
        }
    }

    /// The excess of [`CubicSpline::cumulative`] over the unit step $H$,
    /// $E(\xi) = \int_{-\infty}^{\xi} (S - H)\,ds
    /// = \tfrac1{120}\big[(2 - |\xi|)_+^5 - 4 (1 - |\xi|)_+^5\big]$: even, zero for
    /// $|\xi| \ge 2$, $\tfrac{7}{30}$ at 0, and $\int (S - H)\,d\xi = 0$, so a smoothed
    /// jump moves no mass past its support.
    pub fn cumulative_excess(xi: f64) -> f64 {
        let t = (2.0 - xi.abs()).max(0.0);
        let s = (1.0 - xi.abs()).max(0.0);
        (t * t * t * t * t - 4.0 * (s * s * s * s * s)) / 120.0
    }
}

/// The M6 quintic spline, rescaled to support $2h$: with $s = \tfrac32 q$,
/// $w = \tfrac1{80}[(3 - s)_+^5 - 6(2 - s)_+^5 + 15(1 - s)_+^5]$.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuinticSpline;

impl QuinticSpline {
    /// $(3 - s)_+^n - 6(2 - s)_+^n + 15(1 - s)_+^n$ for $n$ = 4 (`FIFTH` false) or 5.
    #[inline(always)]
    fn bracket<const FIFTH: bool, R: Real>(q: R) -> R {
        /// $(a - s)_+^n$ (a function, not a closure, so that it is always inlined).
        #[inline(always)]
        fn power<const FIFTH: bool, R: Real>(a: f64, s: R) -> R {
            let t = (R::splat(a) - s).positive_part();
            let t2 = t * t;
            if FIFTH {
                t2 * t2 * t
            } else {
                t2 * t2
            }
        }
        let s = R::splat(1.5) * q;
        let p = |a: f64| power::<FIFTH, R>(a, s);
        p(3.0) - R::splat(6.0) * p(2.0) + R::splat(15.0) * p(1.0)
    }
}

impl Kernel for QuinticSpline {
    #[inline(always)]
    fn w<R: Real>(&self, q: R) -> R {
        Self::bracket::<true, R>(q) * R::splat(1.0 / 80.0)
    }

    #[inline(always)]
    fn dw<R: Real>(&self, q: R) -> R {
        // d/dq of the fifth powers is -5 * 3/2 times the fourth powers.
        Self::bracket::<false, R>(q) * R::splat(-7.5 / 80.0)
    }
}

/// The Wendland C2 kernel in 1D, support $2h$: with $Q = q/2$,
/// $w = \tfrac58 (1 - Q)_+^3 (1 + 3Q)$.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    #[inline(always)]
    fn w<R: Real>(&self, q: R) -> R {
        let big_q = R::splat(0.5) * q;
        let t = (R::splat(1.0) - big_q).positive_part();
        R::splat(0.625) * t * t * t * (R::splat(1.0) + R::splat(3.0) * big_q)
    }

    #[inline(always)]
    fn dw<R: Real>(&self, q: R) -> R {
        let big_q = R::splat(0.5) * q;
        let t = (R::splat(1.0) - big_q).positive_part();
        R::splat(-3.75) * big_q * t * t
    }
}

/// The Wendland C4 kernel in 1D, support $2h$: with $Q = q/2$,
/// $w = \tfrac34 (1 - Q)_+^5 (1 + 5Q + 8Q^2)$.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC4;

impl Kernel for WendlandC4 {
    #[inline(always)]
    fn w<R: Real>(&self, q: R) -> R {
        let big_q = R::splat(0.5) * q;
        let t = (R::splat(1.0) - big_q).positive_part();
        let t2 = t * t;
        let polynomial = R::splat(1.0) + big_q * (R::splat(5.0) + R::splat(8.0) * big_q);
        R::splat(0.75) * t2 * t2 * t * polynomial
    }

    #[inline(always)]
    fn dw<R: Real>(&self, q: R) -> R {
        let big_q = R::splat(0.5) * q;
        let t = (R::splat(1.0) - big_q).positive_part();
        let t2 = t * t;
        R::splat(-5.25) * big_q * t2 * t2 * (R::splat(1.0) + R::splat(4.0) * big_q)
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

    fn dw_dh_matches_finite_differences<K: Kernel>(kernel: K, name: &str) {
        let h = 0.37;
        for i in 0..80 {
            let r = i as f64 * 0.01;
            let d = 1e-6 * h;
            let fd = (kernel.value(r, h + d) - kernel.value(r, h - d)) / (2.0 * d);
            let exact = kernel.dw_dh(r / h) / (h * h);
            assert!(
                (fd - exact).abs() < 1e-6 * (1.0 + exact.abs()),
                "{name}, r = {r}: {fd} vs {exact}"
            );
        }
    }

    #[test]
    fn every_kernel_has_the_right_h_derivative() {
        dw_dh_matches_finite_differences(CubicSpline, "cubic spline");
        dw_dh_matches_finite_differences(QuinticSpline, "quintic spline");
        dw_dh_matches_finite_differences(WendlandC2, "Wendland C2");
        dw_dh_matches_finite_differences(WendlandC4, "Wendland C4");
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
    fn the_cumulative_spline_is_a_smooth_step_whose_slope_is_the_kernel() {
        let step = CubicSpline::cumulative;
        for xi in [-2.0, -2.5, -1e300, f64::NEG_INFINITY] {
            assert_eq!(step(xi), 0.0, "{xi}");
        }
        for xi in [2.0, 2.5, 1e300, f64::INFINITY] {
            assert_eq!(step(xi), 1.0, "{xi}");
        }
        assert_eq!(step(0.0), 0.5);
        let d = 1e-6;
        let mut last = 0.0;
        for i in -2100..=2100 {
            let xi = i as f64 * 1e-3;
            let value = step(xi);
            assert!(value >= last, "S decreases at {xi}");
            last = value;
            assert!(
                (value + step(-xi) - 1.0).abs() < 1e-15,
                "S is not odd about 1/2"
            );
            let slope = (step(xi + d) - step(xi - d)) / (2.0 * d);
            let kernel = CubicSpline.value(xi.abs(), 1.0);
            assert!(
                (slope - kernel).abs() < 1e-8,
                "{xi}: S' {slope}, W {kernel}"
            );
            // The excess over the step has S - H as its slope.
            let excess = CubicSpline::cumulative_excess;
            let slope = (excess(xi + d) - excess(xi - d)) / (2.0 * d);
            let jump = if xi >= 0.0 { 1.0 } else { 0.0 };
            if xi.abs() > 2.0 * d {
                assert!((slope - (value - jump)).abs() < 1e-8, "{xi}: E' {slope}");
            }
        }
        assert_eq!(CubicSpline::cumulative_excess(2.0), 0.0);
        assert!((CubicSpline::cumulative_excess(0.0) - 7.0 / 30.0).abs() < 1e-16);
        // The excess is the integral of S - H from -2: zero again at 2.
        let n = 400_000;
        let total: f64 = (0..n)
            .map(|i| {
                let xi = -2.0 + (i as f64 + 0.5) * 4.0 / n as f64;
                step(xi) - if xi >= 0.0 { 1.0 } else { 0.0 }
            })
            .sum::<f64>()
            * (4.0 / n as f64);
        assert!(total.abs() < 1e-12, "{total}");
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
