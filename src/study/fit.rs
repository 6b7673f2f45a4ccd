//! The least-squares power law through measured points, the one fit behind `sph1d
//! scaling`'s exponents ($t \propto N^p$) and a sweep's convergence orders
//! ($L_1 \propto N^{-p}$).
//!
//! With $X_i = \ln x_i$ and $Y_i = \ln y_i$, the straight line $Y = \ln c + p X$ that
//! minimises $\sum_i (Y_i - \ln c - p X_i)^2$ has
//! $$p = \frac{\sum_i (X_i - \bar X)(Y_i - \bar Y)}{\sum_i (X_i - \bar X)^2}, \qquad
//! \ln c = \bar Y - p \bar X,$$
//! so $y \approx c\,x^p$. Only points with finite, positive $x$ and $y$ take part; at
//! least two distinct $x$ are needed.
//!
//! ```
//! use sph1d::study::fit::power_law;
//! let fit = power_law(&[(1e3, 2.0e-3), (1e4, 2.0e-1), (1e5, 2.0e1)]).unwrap();
//! assert!((fit.exponent - 2.0).abs() < 1e-12);
//! assert!((fit.at(1e6) / 2.0e3 - 1.0).abs() < 1e-9);
//! ```

/// $y = c\,x^p$.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw {
    /// The exponent $p$.
    pub exponent: f64,
    /// The prefactor $c$.
    pub prefactor: f64,
}

impl PowerLaw {
    /// $c\,x^p$.
    pub fn at(&self, x: f64) -> f64 {
        self.prefactor * x.powf(self.exponent)
    }
}

/// The least-squares fit of $\ln y$ against $\ln x$ over the finite positive points, or
/// `None` when fewer than two distinct $x$ remain.
pub fn power_law(points: &[(f64, f64)]) -> Option<PowerLaw> {
    let usable = |v: f64| v.is_finite() && v > 0.0;
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|&&(x, y)| usable(x) && usable(y))
        .map(|&(x, y)| (x.ln(), y.ln()))
        .collect();
    let m = logs.len() as f64;
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / m;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / m;
    let (mut covariance, mut variance) = (0.0, 0.0);
    for &(x, y) in &logs {
        covariance += (x - mean_x) * (y - mean_y);
        variance += (x - mean_x) * (x - mean_x);
    }
    if logs.len() < 2 || variance <= 0.0 || variance.is_nan() {
        return None;
    }
    let exponent = covariance / variance;
    Some(PowerLaw {
        exponent,
        prefactor: (mean_y - exponent * mean_x).exp(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_the_slope_and_ignores_what_cannot_be_logged() {
        // y = 3 x^-1 with one point off the line: the slope is pulled, not kept.
        let exact: Vec<(f64, f64)> = [400.0, 800.0, 1600.0]
            .iter()
            .map(|&n| (n, 3.0 / n))
            .collect();
        let fit = power_law(&exact).unwrap();
        assert!((fit.exponent + 1.0).abs() < 1e-12, "{fit:?}");
        assert!((fit.prefactor - 3.0).abs() < 1e-9, "{fit:?}");
        let mut noisy = exact.clone();
        noisy[2].1 *= 2.0;
        assert!(power_law(&noisy).unwrap().exponent > -0.6);
        let mut with_junk = exact.clone();
        with_junk.extend([(0.0, 1.0), (100.0, 0.0), (f64::NAN, 1.0), (10.0, -1.0)]);
        assert_eq!(power_law(&with_junk), Some(fit));
        assert_eq!(power_law(&exact[..1]), None);
        assert_eq!(power_law(&[(5.0, 1.0), (5.0, 2.0)]), None);
        assert_eq!(power_law(&[]), None);
    }
}
