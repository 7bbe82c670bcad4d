//! Geopotential layer machinery shared by US76 (below 86 km) and ISO 2533 (ISA).
//!
//! In each layer b the molecular-scale temperature is linear in geopotential height H,
//! T_M = T_M,b + L_b (H − H_b) (US76 eq. 23), and hydrostatics with constant M₀ gives the
//! pressure (US76 eqs. 33a/33b):
//! - L_b ≠ 0: p = p_b [T_M,b / T_M]^{g₀ M₀ / (R* L_b)},
//! - L_b = 0: p = p_b exp(−g₀ M₀ (H − H_b) / (R* T_M,b)),
//!
//! with the specific gas constant R*/M₀ of the standard in use (US76: 8314.32/28.9644 =
//! 287.05307 J/(kg·K); ISO 2533: 287.05287 J/(kg·K) as adopted).
//!
//! The base temperatures and pressures are not typed in: they follow from the sea-level values
//! and the lapse rates by the same formulas, evaluated once at construction (the standard
//! computes its Table 4 the same way; the tests compare against Table 4).

use crate::math::Scalar;

/// One layer: base geopotential height, base molecular temperature, lapse rate, base pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Layer {
    /// Base geopotential height H_b, m′.
    pub h_base: f64,
    /// Base molecular-scale temperature T_M,b, K.
    pub t_base: f64,
    /// Lapse rate L_b, K/m′.
    pub lapse: f64,
    /// Base pressure p_b, Pa.
    pub p_base: f64,
}

/// A stack of `N` layers with linear molecular temperature in geopotential height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LayerTable<const N: usize> {
    layers: [Layer; N],
    /// Per layer, the constant of its pressure law with the hydrostatic constant g₀/R (R the
    /// specific gas constant, g₀M₀/R* in US76), formed once: −g₀/(R T_M,b) (1/m′) for an
    /// isothermal layer, the exponent g₀/(R L_b) otherwise (the same quotients [`Self::eval`]
    /// would form per call, so the same values).
    pressure_constant: [f64; N],
}

impl<const N: usize> LayerTable<N> {
    /// Builds the table from `(H_b [m′], L_b [K/m′])` per layer, with `T_M = t0` and `p = p0`
    /// at `H = 0` (which must lie in the first layer, whose base may be at or below 0), for the
    /// hydrostatic constant `g0_over_r` = g₀/R (K/m′).
    pub(crate) fn new(bases: [(f64, f64); N], t0: f64, p0: f64, g0_over_r: f64) -> Self {
        let mut layers = [Layer {
            h_base: 0.0,
            t_base: t0,
            lapse: 0.0,
            p_base: p0,
        }; N];
        // First layer: base values from the sea-level point by the layer's own formula.
        let (h_first, l_first) = bases[0];
        let (t_first, p_first) = Self::state_in(g0_over_r, t0, p0, 0.0, l_first, h_first);
        layers[0] = Layer {
            h_base: h_first,
            t_base: t_first,
            lapse: l_first,
            p_base: p_first,
        };
        for b in 1..N {
            let prev = layers[b - 1];
            let (h_b, l_b) = bases[b];
            let (t_b, p_b) = Self::state_in(
                g0_over_r,
                prev.t_base,
                prev.p_base,
                prev.h_base,
                prev.lapse,
                h_b,
            );
            layers[b] = Layer {
                h_base: h_b,
                t_base: t_b,
                lapse: l_b,
                p_base: p_b,
            };
        }
        let pressure_constant = layers.map(|l| {
            if l.lapse == 0.0 {
                -g0_over_r / l.t_base
            } else {
                g0_over_r / l.lapse
            }
        });
        Self {
            layers,
            pressure_constant,
        }
    }

    /// The layers (base values as computed).
    pub(crate) fn layers(&self) -> &[Layer; N] {
        &self.layers
    }

    /// T_M and p at geopotential height `h` within a layer of base `(t_b, p_b, h_b)` and lapse
    /// `l` (f64, for construction).
    fn state_in(g0_over_r: f64, t_b: f64, p_b: f64, h_b: f64, l: f64, h: f64) -> (f64, f64) {
        let dh = h - h_b;
        if l == 0.0 {
            (t_b, p_b * (-g0_over_r * dh / t_b).exp())
        } else {
            let t = t_b + l * dh;
            (t, p_b * (t_b / t).powf(g0_over_r / l))
        }
    }

    /// Molecular-scale temperature T_M (K) and pressure p (Pa) at geopotential height `h` (m′).
    /// Below the first base the first layer is extended; above the last base the last layer is
    /// extended (the caller enforces the range).
    #[inline]
    pub(crate) fn eval<S: Scalar>(&self, h: S) -> (S, S) {
        let hv = h.value();
        let mut b = 0;
        for (k, l) in self.layers.iter().enumerate().skip(1) {
            if hv >= l.h_base {
                b = k;
            } else {
                break;
            }
        }
        let layer = &self.layers[b];
        let c = self.pressure_constant[b];
        let dh = h - layer.h_base;
        if layer.lapse == 0.0 {
            let p = (dh * c).exp() * layer.p_base;
            (S::c(layer.t_base), p)
        } else {
            let t = dh * layer.lapse + layer.t_base;
            let p = (t.recip() * layer.t_base).powf(c) * layer.p_base;
            (t, p)
        }
    }
}
