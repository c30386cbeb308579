//! The few complex-number operations the filter design needs (poles and zeros live in the
//! complex plane). Private: nothing outside the design code handles complex numbers.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A complex number `re + i·im`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const ZERO: Complex = Complex { re: 0.0, im: 0.0 };

    pub const fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }

    pub const fn real(re: f64) -> Self {
        Complex { re, im: 0.0 }
    }

    /// `e^{iθ}`.
    pub fn from_angle(theta: f64) -> Self {
        Complex::new(theta.cos(), theta.sin())
    }

    pub fn conj(self) -> Self {
        Complex::new(self.re, -self.im)
    }

    /// |z|, computed without overflow (as numpy's `abs`).
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }

    /// True when the imaginary part is exactly zero (numpy's `isreal`).
    pub fn is_real(self) -> bool {
        self.im == 0.0
    }

    pub fn scale(self, k: f64) -> Self {
        Complex::new(self.re * k, self.im * k)
    }

    /// The principal square root (non-negative real part), as C99 `csqrt`.
    pub fn sqrt(self) -> Self {
        if self.re == 0.0 && self.im == 0.0 {
            return Complex::new(0.0, self.im);
        }
        let r = self.abs();
        if self.re >= 0.0 {
            let t = (0.5 * (r + self.re)).sqrt();
            Complex::new(t, self.im / (2.0 * t))
        } else {
            let t = (0.5 * (r - self.re)).sqrt();
            Complex::new(self.im.abs() / (2.0 * t), t.copysign(self.im))
        }
    }
}

impl Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for Complex {
    type Output = Complex;
    /// As numpy's vectorised complex product on x86-64 (FMA: `re·re' − (im·im')` and
    /// `re·im' + (im·re')` each rounded once), so that products round as numpy's do.
    fn mul(self, o: Complex) -> Complex {
        Complex::new(
            self.re.mul_add(o.re, -(self.im * o.im)),
            self.re.mul_add(o.im, self.im * o.re),
        )
    }
}

impl Div for Complex {
    type Output = Complex;
    /// Smith's algorithm in numpy's form (scaled by a reciprocal), so that quotients round as
    /// numpy's do.
    fn div(self, o: Complex) -> Complex {
        if o.re.abs() >= o.im.abs() {
            let ratio = o.im / o.re;
            let scale = 1.0 / (o.re + o.im * ratio);
            Complex::new(
                (self.re + self.im * ratio) * scale,
                (self.im - self.re * ratio) * scale,
            )
        } else {
            let ratio = o.re / o.im;
            let scale = 1.0 / (o.im + o.re * ratio);
            Complex::new(
                (self.re * ratio + self.im) * scale,
                (self.im * ratio - self.re) * scale,
            )
        }
    }
}

impl Neg for Complex {
    type Output = Complex;
    fn neg(self) -> Complex {
        Complex::new(-self.re, -self.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic() {
        let a = Complex::new(1.0, 2.0);
        let b = Complex::new(-3.0, 0.5);
        let q = a / b;
        let back = q * b;
        assert!((back - a).abs() < 1e-15);
        let s = Complex::new(-4.0, 0.0).sqrt();
        assert_eq!(s, Complex::new(0.0, 2.0));
        let s = Complex::new(-4.0, -0.0).sqrt();
        assert_eq!(s, Complex::new(0.0, -2.0));
        let z = Complex::new(3.0, -4.0);
        let r = z.sqrt();
        assert!((r * r - z).abs() < 1e-14);
        assert_eq!(z.abs(), 5.0);
        assert_eq!(-z.conj(), Complex::new(-3.0, -4.0));
    }
}
