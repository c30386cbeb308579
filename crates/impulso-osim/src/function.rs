//! OpenSim's one-argument functions, evaluated with their first derivative.
//!
//! The classes and what OpenSim 4.6 computes with them (read from `OpenSim/Common/*.cpp`):
//!
//! * `Constant`: `value`.
//! * `LinearFunction`: `coefficients = [slope, intercept]`, `slope·x + intercept`.
//! * `PolynomialFunction`: `coefficients` in order of decreasing power (SimTK's
//!   `Function::Polynomial`).
//! * `SimmSpline`: an interpolating cubic spline with the Forsythe–Malcolm–Moler end
//!   conditions ([`EndCondition::ForsytheMalcolmMoler`]); outside the knots it continues along
//!   the tangent at the end knot (value `y₀ + b₀·(x − x₀)`, slope `b₀`), never the end cubic.
//!   With two knots it is the straight line through them.
//! * `NaturalCubicSpline`: despite its name, OpenSim's source computes it with exactly the same
//!   algorithm as `SimmSpline` (same end conditions, same linear extrapolation), and OpenSim 4.6
//!   reads the class as a `SimmSpline` (checked: identical lengths); Impulso does the same.
//! * `PiecewiseLinearFunction`: straight segments between the knots, continued beyond them with
//!   the slope of the end segments.
//! * `MultiplierFunction`: `scale · function(x)` (OpenSim's scaling tool writes these).

use impulso_core::spline::{CubicSpline, EndCondition, Extrapolation};
use roxmltree::Node;

use crate::error::Result;
use crate::xml::{Source, child, elements, name_of, tag};

/// The function classes Impulso reads.
pub(crate) const FUNCTION_CLASSES: [&str; 7] = [
    "Constant",
    "LinearFunction",
    "PolynomialFunction",
    "SimmSpline",
    "NaturalCubicSpline",
    "PiecewiseLinearFunction",
    "MultiplierFunction",
];

/// A function of one variable.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Function {
    /// A constant.
    Constant(f64),
    /// `slope·x + intercept`.
    Linear {
        /// Slope.
        slope: f64,
        /// Value at zero.
        intercept: f64,
    },
    /// Coefficients in order of decreasing power.
    Polynomial(Vec<f64>),
    /// A cubic spline extrapolated linearly (`SimmSpline`, `NaturalCubicSpline`).
    Spline(CubicSpline),
    /// Straight segments, extrapolated with the end slopes.
    PiecewiseLinear {
        /// Knots, strictly increasing.
        x: Vec<f64>,
        /// Values at the knots.
        y: Vec<f64>,
    },
    /// `scale · inner(x)`.
    Multiplier {
        /// The factor.
        scale: f64,
        /// The scaled function.
        inner: Box<Function>,
    },
}

impl Function {
    /// Value and first derivative at `x`.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        match self {
            Function::Constant(value) => (*value, 0.0),
            Function::Linear { slope, intercept } => (slope * x + intercept, *slope),
            Function::Polynomial(coefficients) => {
                let (mut value, mut slope) = (0.0, 0.0);
                for &c in coefficients {
                    slope = slope * x + value;
                    value = value * x + c;
                }
                (value, slope)
            }
            Function::Spline(spline) => spline.eval_with_derivative(x),
            Function::PiecewiseLinear { x: knots, y } => {
                let n = knots.len();
                // Segment i with knots[i] <= x < knots[i+1], clamped to the end segments.
                let i = knots
                    .partition_point(|&k| k <= x)
                    .saturating_sub(1)
                    .min(n - 2);
                let slope = (y[i + 1] - y[i]) / (knots[i + 1] - knots[i]);
                (y[i] + slope * (x - knots[i]), slope)
            }
            Function::Multiplier { scale, inner } => {
                let (value, slope) = inner.eval(x);
                (scale * value, scale * slope)
            }
        }
    }

    /// True when the function does not depend on its argument.
    pub fn is_constant(&self) -> bool {
        match self {
            Function::Constant(_) => true,
            Function::Linear { slope, .. } => *slope == 0.0,
            Function::Polynomial(c) => c.len() <= 1,
            Function::Spline(s) => {
                let y = s.values();
                y.iter().all(|v| *v == y[0])
            }
            Function::PiecewiseLinear { y, .. } => y.iter().all(|v| *v == y[0]),
            Function::Multiplier { scale, inner } => *scale == 0.0 || inner.is_constant(),
        }
    }

    /// The same function, a [`Function::Constant`] when it does not depend on its argument
    /// (a two-knot spline with equal values, a zero slope, …), so that it costs nothing.
    pub fn simplified(self) -> Function {
        if self.is_constant() {
            Function::Constant(self.eval(0.0).0)
        } else {
            self
        }
    }

    /// The `LinearFunction` slope, when this is one (OpenSim decides a coordinate's motion
    /// type from it).
    pub fn linear_slope(&self) -> Option<f64> {
        match self {
            Function::Linear { slope, .. } => Some(*slope),
            _ => None,
        }
    }
}

/// Reads the function held by the property `property` of `parent`, written either as
/// `<property><Class>…</Class></property>` (OpenSim 3, and the inner function of a
/// `MultiplierFunction`) or as `<Class name="property">…</Class>` (OpenSim 4).
/// `None` when the property is absent or empty. `what` names the owner in errors.
pub(crate) fn function_property(
    src: &Source<'_, '_>,
    parent: Node<'_, '_>,
    property: &str,
    what: &str,
) -> Result<Option<Function>> {
    let node = match child(parent, property) {
        Some(wrapper) => match elements(wrapper).next() {
            Some(inner) => inner,
            None => return Ok(None),
        },
        None => match elements(parent).find(|c| name_of(*c) == property) {
            Some(node) => node,
            None => return Ok(None),
        },
    };
    parse_function(src, node, what).map(|f| Some(f.simplified()))
}

/// Reads one function element.
pub(crate) fn parse_function(
    src: &Source<'_, '_>,
    node: Node<'_, '_>,
    what: &str,
) -> Result<Function> {
    let class = tag(node);
    let knots = |src: &Source<'_, '_>| -> Result<(Vec<f64>, Vec<f64>)> {
        let x = match child(node, "x") {
            Some(n) => src.numbers(n, what)?,
            None => Vec::new(),
        };
        let y = match child(node, "y") {
            Some(n) => src.numbers(n, what)?,
            None => Vec::new(),
        };
        if x.len() != y.len() || x.len() < 2 {
            return Err(src.error(
                node,
                format!(
                    "{what}: a {class} needs as many <x> as <y> values, at least 2 (found {} and {})",
                    x.len(),
                    y.len()
                ),
            ));
        }
        if let Some(i) = (1..x.len()).find(|&i| x[i] <= x[i - 1]) {
            return Err(src.error(
                node,
                format!(
                    "{what}: the <x> values of a {class} must increase, but x[{i}] = {} follows {}",
                    x[i],
                    x[i - 1]
                ),
            ));
        }
        Ok((x, y))
    };
    match class {
        "Constant" => Ok(Function::Constant(
            src.number_child(node, "value", what, 0.0)?,
        )),
        "LinearFunction" => {
            let [slope, intercept] = src.fixed_child(node, "coefficients", what, [1.0, 0.0])?;
            Ok(Function::Linear { slope, intercept })
        }
        "PolynomialFunction" => {
            let coefficients = match child(node, "coefficients") {
                Some(n) => src.numbers(n, what)?,
                None => vec![1.0, 0.0],
            };
            Ok(Function::Polynomial(coefficients))
        }
        "SimmSpline" | "NaturalCubicSpline" => {
            let (x, y) = knots(src)?;
            let spline = CubicSpline::new(&x, &y, EndCondition::ForsytheMalcolmMoler)
                .map_err(|e| src.error(node, format!("{what}: {e}")))?
                .with_extrapolation(Extrapolation::Linear);
            Ok(Function::Spline(spline))
        }
        "PiecewiseLinearFunction" => {
            let (x, y) = knots(src)?;
            Ok(Function::PiecewiseLinear { x, y })
        }
        "MultiplierFunction" => {
            let scale = src.number_child(node, "scale", what, 1.0)?;
            let inner = function_property(src, node, "function", what)?.ok_or_else(|| {
                src.error(
                    node,
                    format!("{what}: a MultiplierFunction without its <function>"),
                )
            })?;
            Ok(Function::Multiplier {
                scale,
                inner: Box::new(inner),
            })
        }
        other => Err(src.error(
            node,
            format!(
                "{what}: function type '{other}' is not supported (supported: {})",
                FUNCTION_CLASSES.join(", ")
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use roxmltree::Document;
    use std::path::Path;

    fn parse(xml: &str) -> Result<Function> {
        let doc = Document::parse(xml).unwrap();
        let src = Source::new(&doc, Path::new("f.osim"));
        parse_function(&src, doc.root_element(), "test")
    }

    #[test]
    fn simm_spline_is_fmm_inside_and_linear_outside() {
        let f = parse("<SimmSpline><x>0 0.7 1.1 2 3.5 4</x><y>0 0.644 0.891 0.909 -0.351 -0.757</y></SimmSpline>")
            .unwrap();
        let Function::Spline(s) = &f else { panic!() };
        let (b, _, _) = s.coefficients();
        let (v0, d0) = f.eval(0.0);
        assert_eq!(v0, 0.0);
        // Below the first knot: the tangent line at x0.
        let (v, d) = f.eval(-0.5);
        assert_relative_eq!(d, b[0], epsilon = 1e-15);
        assert_relative_eq!(v, -0.5 * b[0], epsilon = 1e-15);
        assert_relative_eq!(d, d0, epsilon = 1e-12);
        // Above the last knot: the tangent at x_n, continuous in value and slope.
        let (v4, d4) = f.eval(4.0);
        let (v5, d5) = f.eval(5.0);
        assert_relative_eq!(d5, d4, epsilon = 1e-12);
        assert_relative_eq!(v5, v4 + d4, epsilon = 1e-12);
    }

    #[test]
    fn two_knot_spline_is_a_line() {
        let f =
            parse("<SimmSpline><x>-2.0944 0.1745</x><y>0.0014 0.0014</y></SimmSpline>").unwrap();
        assert_eq!(f.eval(-5.0), (0.0014, 0.0));
        assert!(f.is_constant());
        let f = parse("<SimmSpline><x>0 2</x><y>1 5</y></SimmSpline>").unwrap();
        assert_relative_eq!(f.eval(3.0).0, 7.0, epsilon = 1e-12);
        assert_relative_eq!(f.eval(0.5).1, 2.0, epsilon = 1e-12);
    }

    #[test]
    fn other_classes() {
        let f =
            parse("<LinearFunction><coefficients>2 -1</coefficients></LinearFunction>").unwrap();
        assert_eq!(f.eval(3.0), (5.0, 2.0));
        assert_eq!(f.linear_slope(), Some(2.0));
        let f =
            parse("<PolynomialFunction><coefficients>1 0 -2</coefficients></PolynomialFunction>")
                .unwrap();
        assert_eq!(f.eval(3.0), (7.0, 6.0));
        let f =
            parse("<PiecewiseLinearFunction><x>0 1 3</x><y>0 2 3</y></PiecewiseLinearFunction>")
                .unwrap();
        assert_eq!(f.eval(0.5), (1.0, 2.0));
        assert_eq!(f.eval(2.0), (2.5, 0.5));
        assert_eq!(f.eval(-1.0), (-2.0, 2.0));
        assert_eq!(f.eval(5.0), (4.0, 0.5));
        let f = parse(
            "<MultiplierFunction><function><LinearFunction><coefficients>1 0</coefficients>\
             </LinearFunction></function><scale>1.5</scale></MultiplierFunction>",
        )
        .unwrap();
        assert_eq!(f.eval(2.0), (3.0, 1.5));
        assert_eq!(
            parse("<Constant><value>0.25</value></Constant>")
                .unwrap()
                .eval(9.0),
            (0.25, 0.0)
        );
    }

    #[test]
    fn bad_functions_are_located_errors() {
        let e = parse("<GCVSpline><x>0 1</x></GCVSpline>")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f.osim:1:1:") && e.contains("'GCVSpline' is not supported"),
            "{e}"
        );
        let e = parse("<SimmSpline><x>0 1 1</x><y>0 1 2</y></SimmSpline>")
            .unwrap_err()
            .to_string();
        assert!(e.contains("must increase"), "{e}");
        let e = parse("<SimmSpline><x>0 1</x><y>0</y></SimmSpline>")
            .unwrap_err()
            .to_string();
        assert!(e.contains("as many <x> as <y>"), "{e}");
    }
}
