//! Wood as the sander sees it: local surface stiffness, abrasive friction and Preston
//! coefficient, varying across the growth rings (earlywood/latewood bands).
//!
//! Model: a face-grain bowl blank whose tree's pith is a straight horizontal line near
//! the bowl. The growth rings are cylinders around it; at a point at distance `ρ`
//! from the pith the ring phase is `φ = frac(ρ / w)` (w = ring width). Within a ring
//! the wood passes gradually from earlywood to latewood (smooth rise of width 0.1 ring
//! centred at `1 − f_L`, f_L = latewood fraction) and drops abruptly back to earlywood
//! at the ring boundary (smooth fall over the last 3 % of the ring). With the latewood
//! indicator `b(φ) ∈ [0, 1]` and hardness ratio `η` (≈ 5, issue 4), relative hardness is
//! `h = 1 + (η − 1)·b`, and
//!
//! ```text
//! wood stiffness     k_w = k_w,E · h                (N/mm³, Winkler modulus of the surface layer)
//! abrasive friction  μ   = μ_E + (μ_L − μ_E)·b
//! Preston coeff.     k_P = k_P,E / h                (mm²/N; harder wood is removed slower)
//! ```

use nalgebra::{Point3, Vector3};

/// Width of the earlywood → latewood rise, ring units.
const INDICATOR_RISE: f64 = 0.1;
/// Width of the latewood → earlywood fall at the ring's end, ring units.
const INDICATOR_FALL: f64 = 0.03;

/// Local wood properties at a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WoodProperties {
    /// Winkler (foundation) modulus of the wood's surface layer: contact pressure per
    /// unit indentation, N/mm³ (MPa per mm).
    pub stiffness: f64,
    /// Coulomb friction coefficient of the abrasive on this wood, dimensionless.
    pub friction: f64,
    /// Preston coefficient `k` of `dh/dt = k·p·v`, mm²/N (= mm per (MPa · mm)).
    pub preston: f64,
    /// Hardness relative to earlywood (1 = earlywood, η = latewood).
    pub relative_hardness: f64,
}

impl WoodProperties {
    /// Earlywood: transverse modulus ≈ 400 MPa over a ≈ 10 mm affected layer → 40 N/mm³;
    /// μ = 0.8 (grit bites soft wood); Preston k = 4·10⁻⁴ mm²/N (≈ 12 mm³/s removed at
    /// 10 N and 2 m/s sliding, the order of a hand finish sander).
    pub const EARLYWOOD: Self = Self {
        stiffness: 40.0,
        friction: 0.8,
        preston: 4.0e-4,
        relative_hardness: 1.0,
    };

    /// Latewood for a hardness ratio of 5: stiffness ×5, μ = 0.6, Preston k ÷5.
    pub const LATEWOOD: Self = Self {
        stiffness: 200.0,
        friction: 0.6,
        preston: 0.8e-4,
        relative_hardness: 5.0,
    };

    /// Ring-averaged properties for a latewood fraction of 0.35 (used by the nominal
    /// bowl): hardness 2.4, stiffness 96 N/mm³, μ = 0.73, Preston 2.88·10⁻⁴ mm²/N.
    pub const MEAN: Self = Self {
        stiffness: 96.0,
        friction: 0.73,
        preston: 2.88e-4,
        relative_hardness: 2.4,
    };
}

/// The growth-ring structure of the wood, in the bowl frame.
#[derive(Clone, Debug, PartialEq)]
pub struct WoodGrain {
    /// A point on the pith line, mm, bowl frame.
    pub pith_point: Point3<f64>,
    /// Unit direction of the pith line, bowl frame.
    pub pith_direction: Vector3<f64>,
    /// Growth-ring width `w`, mm.
    pub ring_width: f64,
    /// Latewood fraction of each ring `f_L`, in (0, 1).
    pub latewood_fraction: f64,
    /// Earlywood properties (relative hardness 1).
    pub earlywood: WoodProperties,
    /// Latewood properties (relative hardness η).
    pub latewood: WoodProperties,
}

impl WoodGrain {
    /// Wood of uniform properties everywhere (e.g. for closed-form tests).
    pub fn uniform(props: WoodProperties) -> Self {
        Self {
            pith_point: Point3::origin(),
            pith_direction: Vector3::x(),
            ring_width: 1.0,
            latewood_fraction: 0.5,
            earlywood: props,
            latewood: props,
        }
    }

    /// Latewood indicator `b(φ)` ∈ [0, 1] at ring phase `φ ∈ [0, 1)`.
    #[inline]
    pub fn latewood_indicator(&self, phase: f64) -> f64 {
        let start = 1.0 - self.latewood_fraction;
        let up = smoothstep((phase - (start - 0.5 * INDICATOR_RISE)) * (1.0 / INDICATOR_RISE));
        let down = smoothstep((phase - (1.0 - INDICATOR_FALL)) * (1.0 / INDICATOR_FALL));
        up * (1.0 - down)
    }

    /// Wood properties at `p` (bowl frame, mm). Allocation-free, one square root.
    #[inline]
    pub fn at(&self, p: &Point3<f64>) -> WoodProperties {
        let d = p - self.pith_point;
        let along = d.dot(&self.pith_direction);
        let rho2 = (d.norm_squared() - along * along).max(0.0);
        let x = rho2.sqrt() * (1.0 / self.ring_width);
        // x ≥ 0, so truncation is floor (and avoids a libm call).
        self.properties(self.latewood_indicator(x - (x as u64) as f64))
    }

    /// The properties at latewood indicator `b`.
    #[inline]
    fn properties(&self, b: f64) -> WoodProperties {
        let (e, l) = (&self.earlywood, &self.latewood);
        let h = e.relative_hardness + (l.relative_hardness - e.relative_hardness) * b;
        let hr = h * (1.0 / e.relative_hardness);
        WoodProperties {
            stiffness: e.stiffness * hr,
            friction: e.friction + (l.friction - e.friction) * b,
            preston: e.preston / hr,
            relative_hardness: h,
        }
    }
}

/// A pad cell's footprint on the surface, for averaging what varies across it: two
/// in-plane unit axes (bowl frame), the mean offset of the footprint's points from the
/// query point along them, mm, and their covariance `(rr, rt, tt)`, mm².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// The footprint's axes, bowl frame, unit.
    pub axes: [Vector3<f64>; 2],
    /// Mean offset from the query point along `axes`, mm.
    pub mean: (f64, f64),
    /// Covariance of the offsets along `axes`, `(rr, rt, tt)`, mm².
    pub covariance: (f64, f64, f64),
}

impl WoodGrain {
    /// `∫₀ˣ b(frac t) dt` for `x ≥ 0` (ring units): whole rings times the ring's mean
    /// `f_L − FALL/2`, plus the part ring from the smoothstep ramps' antiderivative (the
    /// rise and the fall do not overlap for a latewood fraction of at least 0.08).
    #[inline(always)]
    fn indicator_integral(&self, x: f64) -> f64 {
        let (a0, a1) = (
            1.0 - self.latewood_fraction - 0.5 * INDICATOR_RISE,
            1.0 - INDICATOR_FALL,
        );
        let whole = x.floor();
        let phi = x - whole;
        whole * (self.latewood_fraction - 0.5 * INDICATOR_FALL)
            + INDICATOR_RISE * smoothstep_integral((phi - a0) * (1.0 / INDICATOR_RISE))
            - INDICATOR_FALL * smoothstep_integral((phi - a1) * (1.0 / INDICATOR_FALL))
    }

    /// Wood properties averaged over a pad cell's footprint around `p` (bowl frame, mm):
    /// the latewood indicator's mean `b̄` over the ring phases the footprint spans (the
    /// phase `ρ/w` is linear across it, `∇(ρ/w) = ρ̂/w`; its spread is taken as uniform
    /// with the footprint's variance, offset by the footprint's mean), then the two
    /// woods' mixture in that proportion (stiffness, friction and Preston coefficient
    /// each `(1 − b̄)·early + b̄·late`). Point sampling a cell wider than a ring aliases
    /// the bands: on 2–5 mm rings the friction force of 13 mm cells was then up to 20 %
    /// off, and 3.5 % with this average (test `partial_contact_and_sampling_convergence`).
    #[inline(always)]
    pub fn mean_over(&self, p: &Point3<f64>, f: &Footprint) -> WoodProperties {
        let d = p - self.pith_point;
        let along = d.dot(&self.pith_direction);
        let perp = d - self.pith_direction * along;
        let rho2 = perp.norm_squared();
        if self.latewood_fraction < 0.08 || rho2 <= 0.0 {
            return self.at(p);
        }
        // One square root and one division: x = ρ/w and ∇x = perp/(ρw).
        let rho = rho2.sqrt();
        let inv = 1.0 / (rho * self.ring_width);
        let x = rho2 * inv;
        let (gr, gt) = (perp.dot(&f.axes[0]) * inv, perp.dot(&f.axes[1]) * inv);
        let (crr, crt, ctt) = f.covariance;
        let var = gr * gr * crr + 2.0 * gr * gt * crt + gt * gt * ctt;
        let centre = (x + gr * f.mean.0 + gt * f.mean.1).max(0.0);
        let half = (3.0 * var).sqrt().min(centre);
        let b = if half < 1e-6 {
            self.latewood_indicator(centre - centre.floor())
        } else {
            (self.indicator_integral(centre + half) - self.indicator_integral(centre - half))
                / (2.0 * half)
        };
        // The footprint is a mixture of the two woods (the bands' ramps are a few per
        // cent of a ring) in the proportion `b`: its mean of each property is the
        // mixture's, which for the Preston coefficient (∝ 1/h) is not the value at the
        // mean hardness — that would read 40 % less removal at a latewood share of 0.35.
        let (e, l) = (&self.earlywood, &self.latewood);
        let late_preston = e.preston * (e.relative_hardness / l.relative_hardness);
        WoodProperties {
            preston: e.preston + (late_preston - e.preston) * b,
            ..self.properties(b)
        }
    }
}

/// `∫₀ᵘ smoothstep`, with smoothstep 0 below 0 and 1 above 1.
#[inline]
fn smoothstep_integral(u: f64) -> f64 {
    if u <= 0.0 {
        0.0
    } else if u >= 1.0 {
        u - 0.5
    } else {
        u * u * u * (1.0 - 0.5 * u)
    }
}

/// `3x² − 2x³` on [0, 1], clamped outside.
#[inline]
fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grain() -> WoodGrain {
        WoodGrain {
            pith_point: Point3::new(0.0, 0.0, 300.0),
            pith_direction: Vector3::x(),
            ring_width: 3.0,
            latewood_fraction: 0.35,
            earlywood: WoodProperties::EARLYWOOD,
            latewood: WoodProperties::LATEWOOD,
        }
    }

    /// Property: the bands alternate with the ring width, spanning the hardness ratio ≈ 5
    /// between earlywood and latewood, and their average matches `WoodProperties::MEAN`.
    #[test]
    fn bands_span_the_hardness_ratio() {
        let g = grain();
        let (mut lo, mut hi, mut sum) = (f64::INFINITY, 0.0f64, 0.0);
        let n = 30_000;
        for i in 0..n {
            let z = 300.0 - 30.0 * i as f64 / n as f64; // 10 rings, straight down
            let w = g.at(&Point3::new(5.0, 0.0, z));
            lo = lo.min(w.relative_hardness);
            hi = hi.max(w.relative_hardness);
            sum += w.relative_hardness;
        }
        assert!((hi / lo - 5.0).abs() < 1e-9, "ratio {}", hi / lo);
        let mean = sum / n as f64;
        assert!(
            (mean - WoodProperties::MEAN.relative_hardness).abs() < 0.1,
            "mean {mean}"
        );
        // Along the pith direction nothing changes.
        let a = g.at(&Point3::new(-50.0, 7.0, 100.0));
        let b = g.at(&Point3::new(80.0, 7.0, 100.0));
        assert_eq!(a, b);
    }

    /// The ring integral's derivative is the indicator (central differences away from
    /// the ramps' ends, over several rings), and a whole ring integrates to `f_L − FALL/2`.
    #[test]
    fn indicator_integral_is_the_antiderivative() {
        let g = grain();
        let e = 1e-6;
        for i in 0..4000 {
            let x = 0.0173 + i as f64 * 1.3e-3;
            let fd = (g.indicator_integral(x + e) - g.indicator_integral(x - e)) / (2.0 * e);
            let b = g.latewood_indicator(x - x.floor());
            assert!((fd - b).abs() < 1e-6, "x {x}: {fd} against {b}");
        }
        let ring = g.indicator_integral(3.0) - g.indicator_integral(2.0);
        assert!((ring - (g.latewood_fraction - 0.5 * INDICATOR_FALL)).abs() < 1e-12);
    }

    /// The footprint average: a point footprint reads the point's wood; one spanning
    /// many rings reads the ring average; and it equals a direct average over the
    /// uniform spread it stands for.
    #[test]
    fn footprint_average_spans_the_rings() {
        let g = grain();
        let p = Point3::new(5.0, 0.0, 200.0);
        let across = Vector3::z(); // the ring phase's gradient direction there
        let foot = |var: f64, mean: f64| Footprint {
            axes: [across, Vector3::y()],
            mean: (mean, 0.0),
            covariance: (var, 0.0, 1.0),
        };
        assert_eq!(g.mean_over(&p, &foot(0.0, 0.0)), g.at(&p));
        let wide = g.mean_over(&p, &foot(900.0, 0.0));
        let b_mean = g.latewood_fraction - 0.5 * INDICATOR_FALL;
        let h = 1.0 + (5.0 - 1.0) * b_mean;
        assert!((wide.relative_hardness - h).abs() < 0.05, "{wide:?}");
        // 2 mm of standard deviation, offset 1 mm: the direct average over ±√3·2 mm.
        let half = 3f64.sqrt() * 2.0;
        let n = 20_000;
        let direct = |property: fn(&WoodProperties) -> f64| {
            (0..n)
                .map(|i| {
                    let u = -half + (i as f64 + 0.5) / n as f64 * 2.0 * half;
                    property(&g.at(&(p + across * (1.0 + u))))
                })
                .sum::<f64>()
                / n as f64
        };
        let averaged = g.mean_over(&p, &foot(4.0, 1.0));
        let (direct_friction, averaged_friction) = (direct(|w| w.friction), averaged.friction);
        assert!(
            (averaged_friction - direct_friction).abs() < 1e-4,
            "{averaged_friction} against {direct_friction}"
        );
        // The Preston coefficient is the mixture's, not the one at the mean hardness:
        // within the ramps' share of the direct average.
        let (direct, averaged) = (direct(|w| w.preston), averaged.preston);
        assert!(
            (averaged - direct).abs() < 0.03 * direct,
            "{averaged} against {direct}"
        );
    }

    /// Property: uniform wood is uniform.
    #[test]
    fn uniform_wood() {
        let g = WoodGrain::uniform(WoodProperties::MEAN);
        for i in 0..100 {
            assert_eq!(
                g.at(&Point3::new(i as f64, 0.3 * i as f64, 7.0)),
                WoodProperties::MEAN
            );
        }
    }
}
