//! Pennation at constant thickness (SPEC §7): the fibre keeps the height
//! `h = l_opt sin φ0` of its parallelogram, so `sin φ = h / l_m`.

/// The pennation geometry of one MTU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pennation {
    height: f64,
}

/// The pennation at one fibre length `l_m`, with the derivatives the equilibrium needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PennationState {
    /// `sin φ` (clamped to `[0, 1]`).
    pub sin: f64,
    /// `cos φ`.
    pub cos: f64,
    /// `∂ cos φ / ∂ l_m`.
    pub dcos: f64,
    /// `l_m cos φ`, the fibre's length along the tendon.
    pub along: f64,
    /// `∂ (l_m cos φ) / ∂ l_m`.
    pub dalong: f64,
}

impl Pennation {
    /// From `l_opt` and `φ0`.
    pub fn new(optimal_fiber_length: f64, pennation_angle_at_optimal: f64) -> Self {
        Pennation {
            height: optimal_fiber_length * pennation_angle_at_optimal.sin(),
        }
    }

    /// The constant height `h = l_opt sin φ0`, m.
    pub fn height(&self) -> f64 {
        self.height
    }

    /// `sin φ`, `cos φ` and `∂cos φ/∂l_m` at fibre length `l`. As CEINMS
    /// (`PennationAngle::compute`): `φ = 0` without pennation, `φ = π/2` (cos 0) when
    /// `l ≤ h`.
    #[inline]
    pub fn at(&self, l: f64) -> PennationState {
        let h = self.height;
        if h <= 0.0 {
            return PennationState {
                sin: 0.0,
                cos: 1.0,
                dcos: 0.0,
                along: l,
                dalong: 1.0,
            };
        }
        if l <= h {
            return PennationState {
                sin: 1.0,
                cos: 0.0,
                dcos: 0.0,
                along: 0.0,
                dalong: 0.0,
            };
        }
        let inv_l = 1.0 / l;
        // l cos φ = √((l − h)(l + h)): no cancellation as l → h.
        let along = ((l - h) * (l + h)).sqrt();
        let inv_along = 1.0 / along;
        let sin = h * inv_l;
        PennationState {
            sin,
            cos: along * inv_l,
            dcos: sin * sin * inv_along,
            along,
            dalong: l * inv_along,
        }
    }

    /// The pennation angle `φ = asin(h / l)`, rad (π/2 when `l ≤ h`).
    #[inline]
    pub fn angle(&self, l: f64) -> f64 {
        self.at(l).sin.asin()
    }

    /// Fibre length with a rigid tendon: `√(h² + (l_mt − l_ts)²)` (CEINMS `StiffTendon`).
    #[inline]
    pub fn rigid_fiber_length(&self, mtu_length: f64, tendon_slack_length: f64) -> f64 {
        let along = mtu_length - tendon_slack_length;
        (self.height * self.height + along * along).sqrt()
    }

    /// The shortest fibre whose pennation does not exceed `max_angle`: `h / sin φ_max`.
    pub fn shortest_fiber(&self, max_angle: f64) -> f64 {
        self.height / max_angle.sin()
    }
}

/// How far (in `sin(φ − φ_anchor)`) [`AngleAnchor::angle`] sums its series instead of
/// calling `asin`: the first omitted term, `63 d¹¹/2816`, is then below 5e-21 rad.
const ANCHOR_REACH: f64 = 0.02;

/// A pennation angle with its sine and cosine, from which the angles near it follow without
/// `asin`: `φ = φ_a + asin(sin φ cos φ_a − cos φ sin φ_a)`, the small `asin` by its series.
/// Consecutive frames of one MTU change its pennation by far less than [`ANCHOR_REACH`], so a
/// streaming MTU calls `asin` only when its angle has drifted that far from the anchor (then
/// the anchor moves there). The result is `asin(sin φ)` to within a few ulps, and the error
/// does not accumulate: each angle is one series away from an `asin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AngleAnchor {
    angle: f64,
    sin: f64,
    cos: f64,
}

impl Default for AngleAnchor {
    /// The angle 0.
    fn default() -> Self {
        AngleAnchor {
            angle: 0.0,
            sin: 0.0,
            cos: 1.0,
        }
    }
}

impl AngleAnchor {
    /// The angle in `[0, π/2]` whose sine and cosine are `sin` and `cos`.
    #[inline]
    pub(crate) fn angle(&mut self, sin: f64, cos: f64) -> f64 {
        let d = sin * self.cos - cos * self.sin;
        if d.abs() <= ANCHOR_REACH {
            // asin d = d + d³/6 + 3d⁵/40 + 5d⁷/112 + 35d⁹/1152 + …
            let d2 = d * d;
            let series =
                d2 * (1.0 / 6.0 + d2 * (3.0 / 40.0 + d2 * (5.0 / 112.0 + d2 * (35.0 / 1152.0))));
            self.angle + (d + d * series)
        } else {
            let angle = sin.asin();
            *self = AngleAnchor { angle, sin, cos };
            angle
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_thickness() {
        let p = Pennation::new(0.1, 0.3);
        let h = 0.1 * 0.3_f64.sin();
        assert!((p.angle(0.1) - 0.3).abs() < 1e-15);
        for l in [0.05, 0.1, 0.17] {
            let s = p.at(l);
            assert!((l * s.sin - h).abs() < 1e-16);
            assert!((s.sin * s.sin + s.cos * s.cos - 1.0).abs() < 1e-15);
            assert!((s.along - l * s.cos).abs() < 1e-17);
            let fa = (p.at(l + 1e-7).along - p.at(l - 1e-7).along) / 2e-7;
            assert!((s.dalong - fa).abs() < 1e-6 * fa);
            let d = 1e-7;
            let fd = (p.at(l + d).cos - p.at(l - d).cos) / (2.0 * d);
            assert!((s.dcos - fd).abs() < 1e-6 * fd.abs());
        }
        assert_eq!(p.at(h * 0.5).cos, 0.0);
        assert_eq!(Pennation::new(0.1, 0.0).at(0.02).cos, 1.0);
        // Rigid tendon: l cos φ = l_mt − l_ts.
        let l = p.rigid_fiber_length(0.4, 0.32);
        assert!((l * p.at(l).cos - 0.08).abs() < 1e-16);
        assert!((p.shortest_fiber(std::f64::consts::FRAC_PI_2) - h).abs() < 1e-18);
    }

    #[test]
    fn anchored_angles_are_asin() {
        let p = Pennation::new(0.1, 0.4);
        let mut anchor = AngleAnchor::default();
        let mut calls = 0;
        // A slow sweep (as frames of one MTU) and jumps, both ways, down to φ = π/2.
        let sweep = (0..4000).map(|i| 0.06 + 0.1 * (i as f64 * 1e-3).sin().abs());
        let jumps = [0.2, 0.04, 0.1, 0.039, 0.3, 0.0389418342308650];
        for l in sweep.chain(jumps) {
            let s = p.at(l);
            let before = anchor;
            let angle = anchor.angle(s.sin, s.cos);
            calls += usize::from(anchor != before);
            let exact = s.sin.asin();
            assert!(
                (angle - exact).abs() <= 4.0 * f64::EPSILON * exact,
                "{l}: {angle} {exact}"
            );
        }
        // About one `asin` per 0.02 rad travelled (1.3 rad here), and one per jump.
        assert!(calls < 80, "{calls}");
    }
}
