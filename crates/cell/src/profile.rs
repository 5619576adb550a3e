//! The bowl's meridian profile: a flat disc at the bottom joined to a quarter-ellipse
//! wall (thesis Fig. 3.12), closed by the rim's top face and the outer wall, and the
//! exact 2-D closest point and signed distance to it.
//!
//! Frame: the bowl frame has its origin at the centre of the inside bottom (the
//! flat's centre), z up along the bowl's axis. The profile lives in the meridian
//! half-plane `(r, z)`, `r ≥ 0`. With `a = d_f/2` (flat radius), `R = D/2` (rim
//! radius), `A = R − a` and depth `H`, the inner surface is
//!
//! ```text
//! z(r) = 0                                   for 0 ≤ r ≤ a         (flat)
//! z(r) = H − H·√(1 − ((r − a)/A)²)           for a ≤ r ≤ R         (wall)
//! r(z) = a + A·√(1 − ((H − z)/H)²)           for 0 ≤ z ≤ H
//! ```
//!
//! i.e. the wall is the quadrant of the ellipse centred at `(a, H)` with semi-axes `A`
//! (radial) and `H` (axial): horizontal tangent where it meets the flat, vertical at
//! the rim. The solid wood lies below the inner surface, inside the outer radius
//! `R + w` (w = rim width) and below the rim plane `z = H`; everything else is air.
//! The signed distance is positive in the air (inside the bowl), negative in the wood.
//! Units: mm.

use crate::error::{CellError, finite, in_range, positive};

/// Rim width (radial width of the rim's top face, and so the modelled wall thickness
/// near the rim) used unless set, mm. Chosen thicker than a real bowl's 10–15 mm on
/// purpose: contact "penetration" stands for the pad foam's compression, which reaches
/// several mm under an edge-loaded pad, and a penalty contact needs the solid to be more
/// than twice as thick as any penetration, or a deeply pressed point would find the
/// outer surface closer and be pushed the wrong way.
pub const DEFAULT_RIM_WIDTH: f64 = 30.0;

/// The dimensions that define a bowl (thesis Fig. 3.12), mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BowlDimensions {
    /// Inside diameter at the rim `D`, mm (thesis: 370 ± 8).
    pub rim_diameter: f64,
    /// Inside depth `H` from the flat to the rim plane, mm (thesis: 148 ± 5).
    pub depth: f64,
    /// Diameter of the flat at the bottom `d_f`, mm (thesis: 72 ± 3).
    pub flat_diameter: f64,
    /// Radial width of the rim's top face (the wall thickness there), mm.
    pub rim_width: f64,
}

impl BowlDimensions {
    /// The thesis's nominal bowl: D = 370 mm, H = 148 mm, d_f = 72 mm.
    pub const NOMINAL: Self = Self {
        rim_diameter: 370.0,
        depth: 148.0,
        flat_diameter: 72.0,
        rim_width: DEFAULT_RIM_WIDTH,
    };

    /// Tolerances the thesis gives on (D, H, d_f), mm.
    pub const THESIS_TOLERANCES: (f64, f64, f64) = (8.0, 5.0, 3.0);

    /// Validated dimensions with the default rim width.
    ///
    /// Errors name the value and the allowed range: rim diameter in (0, 5000] mm,
    /// depth in (0, 2000] mm, flat diameter in [0, rim diameter) mm, all finite.
    pub fn new(rim_diameter: f64, depth: f64, flat_diameter: f64) -> Result<Self, CellError> {
        Self {
            rim_diameter,
            depth,
            flat_diameter,
            rim_width: DEFAULT_RIM_WIDTH,
        }
        .validated()
    }

    /// The same dimensions with another rim width (must be > 0 mm).
    pub fn with_rim_width(self, rim_width: f64) -> Result<Self, CellError> {
        Self { rim_width, ..self }.validated()
    }

    /// Checks every field; returns the dimensions unchanged when they are valid.
    pub fn validated(self) -> Result<Self, CellError> {
        finite("rim diameter (mm)", self.rim_diameter)?;
        finite("depth (mm)", self.depth)?;
        finite("flat diameter (mm)", self.flat_diameter)?;
        in_range(
            "rim diameter (mm)",
            self.rim_diameter,
            f64::MIN_POSITIVE,
            5000.0,
            "mm",
        )?;
        in_range("depth (mm)", self.depth, f64::MIN_POSITIVE, 2000.0, "mm")?;
        if self.flat_diameter < 0.0 {
            return Err(CellError::OutOfRange {
                name: "flat diameter (mm)",
                value: self.flat_diameter,
                allowed: format!("in [0, {}) mm", self.rim_diameter),
            });
        }
        if self.flat_diameter >= self.rim_diameter {
            return Err(CellError::FlatWiderThanRim {
                flat_diameter: self.flat_diameter,
                rim_diameter: self.rim_diameter,
            });
        }
        positive("rim width (mm)", self.rim_width, "mm")?;
        Ok(self)
    }
}

impl Default for BowlDimensions {
    fn default() -> Self {
        Self::NOMINAL
    }
}

/// Which piece of the profile a closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ProfileSegment {
    /// The flat disc at the bottom, `z = 0`, `r ≤ a`.
    Flat,
    /// The quarter-ellipse inner wall.
    Wall,
    /// The rim's top face, `z = H`, `R ≤ r ≤ R + w`.
    RimTop,
    /// The outer wall, `r = R + w`, `z ≤ H` (modelled as a cylinder).
    OuterWall,
}

/// The closest point of the profile to a point of the meridian half-plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileFoot {
    /// Radius of the closest point, mm.
    pub r: f64,
    /// Height of the closest point, mm.
    pub z: f64,
    /// Radial component of the outward (wood → air) unit normal there.
    pub normal_r: f64,
    /// Axial component of the outward (wood → air) unit normal there.
    pub normal_z: f64,
    /// Signed distance of the query point, mm: positive in the air, negative in the wood.
    pub signed_distance: f64,
    /// The piece the closest point lies on.
    pub segment: ProfileSegment,
}

/// The meridian profile of a bowl, with precomputed constants for fast queries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BowlProfile {
    dims: BowlDimensions,
    /// Flat radius `a`, mm.
    a: f64,
    /// Rim radius `R`, mm.
    rim: f64,
    /// Radial semi-axis of the wall `A = R − a`, mm.
    semi_r: f64,
    /// Depth `H`, mm (axial semi-axis).
    depth: f64,
    /// Outer radius `R + w`, mm.
    outer: f64,
    /// `1/A`, 1/mm.
    inv_semi_r: f64,
    /// `1/H`, 1/mm.
    inv_depth: f64,
}

impl BowlProfile {
    /// The profile of validated dimensions.
    pub fn new(dims: BowlDimensions) -> Result<Self, CellError> {
        let dims = dims.validated()?;
        let a = 0.5 * dims.flat_diameter;
        let rim = 0.5 * dims.rim_diameter;
        Ok(Self {
            dims,
            a,
            rim,
            semi_r: rim - a,
            depth: dims.depth,
            outer: rim + dims.rim_width,
            inv_semi_r: 1.0 / (rim - a),
            inv_depth: 1.0 / dims.depth,
        })
    }

    /// The dimensions this profile was built from.
    pub fn dimensions(&self) -> &BowlDimensions {
        &self.dims
    }

    /// Flat radius `a = d_f/2`, mm.
    pub fn flat_radius(&self) -> f64 {
        self.a
    }

    /// Rim radius `R = D/2`, mm.
    pub fn rim_radius(&self) -> f64 {
        self.rim
    }

    /// Depth `H`, mm.
    pub fn depth(&self) -> f64 {
        self.depth
    }

    /// Outer radius at the rim `R + w`, mm.
    pub fn outer_radius(&self) -> f64 {
        self.outer
    }

    /// Radial semi-axis of the wall ellipse `A = R − a`, mm.
    pub fn wall_semi_axis(&self) -> f64 {
        self.semi_r
    }

    /// Height of the inner surface at radius `r`, mm: `z(r)` of the module docs, or
    /// `None` when `r` is outside `[0, R]` or not finite.
    pub fn height_at_radius(&self, r: f64) -> Option<f64> {
        if !(0.0..=self.rim).contains(&r) {
            return None;
        }
        Some(self.inner_height(r))
    }

    /// Radius of the inner wall at height `z`, mm: `r(z)` of the module docs, or `None`
    /// when `z` is outside `[0, H]` or not finite. At `z = 0` this is the flat's edge.
    pub fn radius_at_height(&self, z: f64) -> Option<f64> {
        if !(0.0..=self.depth).contains(&z) {
            return None;
        }
        let v = (self.depth - z) / self.depth;
        Some(self.a + self.semi_r * (1.0 - v * v).max(0.0).sqrt())
    }

    /// Inner-surface height for `0 ≤ r ≤ R` (no range check).
    #[inline]
    fn inner_height(&self, r: f64) -> f64 {
        if r <= self.a {
            0.0
        } else {
            let u = ((r - self.a) * self.inv_semi_r).min(1.0);
            self.depth - self.depth * (1.0 - u * u).max(0.0).sqrt()
        }
    }

    /// Curvature of the meridian at the wall foot point `(r, z)`, 1/mm (positive: the
    /// cavity is concave there): `κ = A·H/(A² cos² t + H² sin² t)^{3/2}` for the ellipse
    /// `(a + A sin t, H − H cos t)`, with `(sin t, cos t)` taken from the scaled foot
    /// coordinates `((r − a)/A, (H − z)/H)`.
    pub fn wall_curvature(&self, r: f64, z: f64) -> f64 {
        let s = ((r - self.a) * self.inv_semi_r).clamp(0.0, 1.0);
        let c = ((self.depth - z) * self.inv_depth).clamp(0.0, 1.0);
        let n2 = s * s + c * c;
        if n2 <= 0.0 {
            return 0.0;
        }
        let (ea, eh) = (self.semi_r, self.depth);
        let q = (ea * ea * c * c + eh * eh * s * s) / n2;
        ea * eh / (q * q.sqrt())
    }

    /// An upper bound of the inner surface's principal curvatures, 1/mm: the wall
    /// ellipse's largest `max(A/H², H/A²)` and the hoop curvature `|n_r|/r ≤ 1/a` above
    /// the flat's edge (for a bowl without a flat the hoop curvature at the pole equals
    /// the meridian's). The rim's corner is a kink and is not bounded by this.
    pub fn curvature_bound(&self) -> f64 {
        let (ea, eh) = (self.semi_r, self.depth);
        let ellipse = (ea / (eh * eh)).max(eh / (ea * ea));
        if self.a > 0.0 {
            ellipse.max(1.0 / self.a)
        } else {
            ellipse
        }
    }

    /// Point on the wall at ellipse parameter `t ∈ [0, π/2]`, `(r, z)` in mm.
    pub fn wall_point(&self, t: f64) -> (f64, f64) {
        let (s, c) = t.sin_cos();
        (self.a + self.semi_r * s, self.depth - self.depth * c)
    }

    /// True when `(r, z)` lies in the air (inside the bowl's cavity or outside the solid).
    #[inline]
    pub fn is_air(&self, r: f64, z: f64) -> bool {
        if z > self.depth || r > self.outer {
            true
        } else if r > self.rim {
            false
        } else {
            z > self.inner_height(r)
        }
    }

    /// Closest point of the profile to `(r, z)` (r ≥ 0), with the outward normal and the
    /// signed distance. Exact (to ~1e-12 mm) for every point on the wood side and for
    /// points in the air closer to the wall than its smallest radius of curvature
    /// `min(A², H²)/max(A, H)`; allocation-free, no trigonometric calls.
    ///
    /// Method: the distance to each of the four pieces, minimum taken. The flat, rim top
    /// and outer wall are segments; the wall's foot point is found by Newton's method on
    /// `(P(t) − q)·P'(t) = 0`, started from the scaled-radial guess
    /// `(sin t, cos t) ∝ ((r − a)/A, (H − z)/H)` (exact for a circle), with (sin t, cos t)
    /// updated by rotation so no trigonometry is needed.
    pub fn closest(&self, r: f64, z: f64) -> ProfileFoot {
        // Over the flat's interior, nearer the flat than the wall's box (r ≥ a), the rim
        // top (z = H) and the outer wall (r = R + w): the foot is (r, 0), the same answer
        // the general case below gives, without it (a pad on the bottom lives here).
        let az = z.abs();
        if r <= self.a && az <= self.a - r && az < self.depth - az && az < self.outer - r {
            return ProfileFoot {
                r,
                z: 0.0,
                normal_r: 0.0,
                normal_z: 1.0,
                signed_distance: if z > 0.0 { az } else { -az },
                segment: ProfileSegment::Flat,
            };
        }
        let air = self.is_air(r, z);
        // Flat segment z = 0, 0 ≤ r ≤ a.
        let fr = r.min(self.a);
        let mut best_d2 = (r - fr) * (r - fr) + z * z;
        let mut best = (fr, 0.0, 0.0, 1.0, ProfileSegment::Flat);
        // Wall ellipse. It lies in the box a ≤ r ≤ R, 0 ≤ z ≤ H, so its distance is at
        // least the distance to that box; when the flat is already no farther, the wall
        // cannot win (ties go to the flat) and its Newton iteration is skipped: this is
        // the common case of a pad pressing on the bottom.
        let box_r = (self.a - r).max(r - self.rim).max(0.0);
        let box_z = (-z).max(z - self.depth).max(0.0);
        if best_d2 > box_r * box_r + box_z * box_z {
            let (wr, wz, wnr, wnz) = self.closest_on_wall(r, z);
            let d2 = (r - wr) * (r - wr) + (z - wz) * (z - wz);
            if d2 < best_d2 {
                best_d2 = d2;
                best = (wr, wz, wnr, wnz, ProfileSegment::Wall);
            }
        }
        // Rim top z = H, R ≤ r ≤ R + w.
        let tr = r.clamp(self.rim, self.outer);
        let d2 = (r - tr) * (r - tr) + (z - self.depth) * (z - self.depth);
        if d2 < best_d2 {
            best_d2 = d2;
            best = (tr, self.depth, 0.0, 1.0, ProfileSegment::RimTop);
        }
        // Outer wall r = R + w, z ≤ H.
        let oz = z.min(self.depth);
        let d2 = (r - self.outer) * (r - self.outer) + (z - oz) * (z - oz);
        if d2 < best_d2 {
            best_d2 = d2;
            best = (self.outer, oz, 1.0, 0.0, ProfileSegment::OuterWall);
        }
        let d = best_d2.sqrt();
        let (pr, pz, mut nr, mut nz, segment) = best;
        // Off the piece's interior (at a corner) the normal is the direction to the point.
        if d > 1e-9 {
            let (dr, dz) = ((r - pr) / d, (z - pz) / d);
            let sign = if air { 1.0 } else { -1.0 };
            if (dr * nr + dz * nz) * sign < 1.0 - 1e-9 {
                nr = sign * dr;
                nz = sign * dz;
            }
        }
        ProfileFoot {
            r: pr,
            z: pz,
            normal_r: nr,
            normal_z: nz,
            signed_distance: if air { d } else { -d },
            segment,
        }
    }

    /// Foot point on the wall quadrant and its outward normal: `(r, z, n_r, n_z)`.
    #[inline]
    fn closest_on_wall(&self, r: f64, z: f64) -> (f64, f64, f64, f64) {
        let (ea, eh) = (self.semi_r, self.depth);
        let (ia, ih) = (self.inv_semi_r, self.inv_depth);
        let u = r - self.a;
        let w = z - self.depth;
        // Initial guess (sin t, cos t) from the scaled coordinates, clamped to the quadrant.
        let mut s = (u * ia).max(0.0);
        let mut c = (-w * ih).max(0.0);
        let n2 = s * s + c * c;
        if n2 > 1e-300 {
            let inv = 1.0 / n2.sqrt();
            s *= inv;
            c *= inv;
        } else {
            s = std::f64::consts::FRAC_1_SQRT_2;
            c = s;
        }
        for _ in 0..12 {
            let (pu, pw) = (ea * s, -eh * c);
            let (du, dw) = (pu - u, pw - w);
            let (tu, tw) = (ea * c, eh * s);
            let g1 = du * tu + dw * tw;
            let tt = tu * tu + tw * tw;
            let mut g2 = tt - du * pu - dw * pw;
            if g2 <= 0.1 * tt {
                g2 = tt;
            }
            let dt = (-g1 / g2).clamp(-0.5, 0.5);
            // Rotate (s, c) by dt; cos/sin of the small step by Taylor series (to dt⁷/dt⁸,
            // exact to rounding for |dt| < 1e-2, renormalised anyway).
            let dt2 = dt * dt;
            let sd = dt
                * (1.0
                    - dt2 * (1.0 / 6.0) * (1.0 - dt2 * (1.0 / 20.0) * (1.0 - dt2 * (1.0 / 42.0))));
            let cd = 1.0 - dt2 * 0.5 * (1.0 - dt2 * (1.0 / 12.0) * (1.0 - dt2 * (1.0 / 30.0)));
            let (ns, nc) = (s * cd + c * sd, c * cd - s * sd);
            let (ns, nc) = if ns < 0.0 {
                (0.0, 1.0)
            } else if nc < 0.0 {
                (1.0, 0.0)
            } else if dt.abs() < 1e-2 {
                // The series rotation keeps the norm to ~1e-24: nothing to renormalise.
                (ns, nc)
            } else {
                let inv = 1.0 / (ns * ns + nc * nc).sqrt();
                (ns * inv, nc * inv)
            };
            // Pinned at an end of the quadrant (the foot is the flat's edge or the rim):
            // every further step would clamp to the same point.
            if ns == s && nc == c {
                break;
            }
            s = ns;
            c = nc;
            // Quadratic convergence: the error left after a step of 1e-4 rad is ~1e-8 rad,
            // ≈ 1e-6 mm along the wall, which moves the distance by ~1e-14 mm (the
            // distance is stationary in the foot's position) and the normal by 1e-8 rad.
            if dt.abs() < 1e-4 {
                break;
            }
        }
        let (pr, pz) = (self.a + ea * s, self.depth - eh * c);
        // Outward normal of the inner surface (into the cavity): −∇ of the ellipse's
        // implicit function, i.e. −(u/A², w/H²) normalised, = (−s/A, c/H) normalised.
        let (gr, gz) = (-s * ia, c * ih);
        let inv = 1.0 / (gr * gr + gz * gz).sqrt();
        (pr, pz, gr * inv, gz * inv)
    }

    /// [`Self::closest`] of `L` points at once, `(r_j, z_j)` (r ≥ 0), lane by lane the
    /// same pieces and formulas written without branches, so that the lanes' long
    /// chains of square roots and divisions overlap (and vectorise): every lane computes
    /// every piece and keeps the nearest (ties as in [`Self::closest`]), the wall's
    /// Newton iteration runs a fixed [`Self::LANE_NEWTON_STEPS`] steps (renormalising
    /// (sin t, cos t) after each to first order). A lane whose wall foot matters (the
    /// flat is farther than the wall's box) and whose last Newton step was not below
    /// [`Self::closest`]'s own 1e-4 rad stopping step, nor pinned at a quadrant end, is
    /// answered by [`Self::closest`] instead. Every lane thus meets the scalar query's
    /// stopping rule: distance within 1e-12 mm of it, foot and normal within its own
    /// Newton tolerance (not bit for bit: the step counts and renormalisations round
    /// differently; tested).
    pub fn closest_lanes<const L: usize>(&self, r: &[f64; L], z: &[f64; L]) -> [ProfileFoot; L] {
        // Every stage is a loop over the lanes on f64 arrays with selects only (flags
        // and piece codes as f64 too), which the compiler turns into packed arithmetic.
        const FLAT: f64 = 0.0;
        const WALL: f64 = 1.0;
        const RIM_TOP: f64 = 2.0;
        const OUTER_WALL: f64 = 3.0;
        let (a, rim, depth, outer) = (self.a, self.rim, self.depth, self.outer);
        let (ea, eh) = (self.semi_r, self.depth);
        let (ia, ih) = (self.inv_semi_r, self.inv_depth);
        // Air (+1) or wood (−1): Self::is_air, with the inner height's sqrt in every lane.
        let mut sign = [0.0; L];
        for j in 0..L {
            let u = ((r[j] - a) * ia).clamp(0.0, 1.0);
            let inner = if r[j] <= a {
                0.0
            } else {
                depth - depth * (1.0 - u * u).max(0.0).sqrt()
            };
            let air = z[j] > depth || r[j] > outer || (r[j] <= rim && z[j] > inner);
            sign[j] = if air { 1.0 } else { -1.0 };
        }
        // Wall foot by Newton from the scaled-radial guess (Self::closest_on_wall).
        let mut sn = [0.0; L];
        let mut cn = [0.0; L];
        for j in 0..L {
            let s0 = ((r[j] - a) * ia).max(0.0);
            let c0 = ((depth - z[j]) * ih).max(0.0);
            let n2 = s0 * s0 + c0 * c0;
            let inv = 1.0 / n2.sqrt();
            let ok = n2 > 1e-300;
            sn[j] = if ok {
                s0 * inv
            } else {
                std::f64::consts::FRAC_1_SQRT_2
            };
            cn[j] = if ok {
                c0 * inv
            } else {
                std::f64::consts::FRAC_1_SQRT_2
            };
        }
        let mut converged = [0.0; L];
        for _ in 0..Self::LANE_NEWTON_STEPS {
            for j in 0..L {
                let (s, c) = (sn[j], cn[j]);
                let (u, w) = (r[j] - a, z[j] - depth);
                let (pu, pw) = (ea * s, -eh * c);
                let (du, dw) = (pu - u, pw - w);
                let (tu, tw) = (ea * c, eh * s);
                let g1 = du * tu + dw * tw;
                let tt = tu * tu + tw * tw;
                let g2 = tt - du * pu - dw * pw;
                let g2 = if g2 <= 0.1 * tt { tt } else { g2 };
                let dt = (-g1 / g2).clamp(-0.5, 0.5);
                let dt2 = dt * dt;
                let sd = dt
                    * (1.0
                        - dt2
                            * (1.0 / 6.0)
                            * (1.0 - dt2 * (1.0 / 20.0) * (1.0 - dt2 * (1.0 / 42.0))));
                let cd = 1.0 - dt2 * 0.5 * (1.0 - dt2 * (1.0 / 12.0) * (1.0 - dt2 * (1.0 / 30.0)));
                let (ns, nc) = (s * cd + c * sd, c * cd - s * sd);
                // The series rotation keeps |(s, c)| = 1 within ~1e-8 (|dt| ≤ 0.5); one
                // Newton step of 1/√x from 1 restores it to rounding, with no sqrt or
                // division: 1/√(1 + ε) = 1 − ε/2 + O(ε²).
                let inv = 1.5 - 0.5 * (ns * ns + nc * nc);
                let (ns, nc) = (ns * inv, nc * inv);
                let ns2 = if ns < 0.0 {
                    0.0
                } else if nc < 0.0 {
                    1.0
                } else {
                    ns
                };
                let nc2 = if ns < 0.0 {
                    1.0
                } else if nc < 0.0 {
                    0.0
                } else {
                    nc
                };
                let pinned = ns2 == s && nc2 == c;
                converged[j] = if dt.abs() < 1e-4 || pinned { 1.0 } else { 0.0 };
                sn[j] = ns2;
                cn[j] = nc2;
            }
        }
        // The nearest piece (ties as in Self::closest), its foot and normal.
        let (mut pr, mut pz, mut nr, mut nz, mut seg, mut best_d2) =
            ([0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L], [0.0; L]);
        let mut fallback = [0.0; L];
        for j in 0..L {
            let (r, z) = (r[j], z[j]);
            // Flat, z = 0, 0 ≤ r ≤ a.
            let fr = r.min(a);
            let mut bd2 = (r - fr) * (r - fr) + z * z;
            let mut b = (fr, 0.0, 0.0, 1.0, FLAT);
            // The wall: its distance is never below its box's, so taking it only when the
            // flat is farther than the box and the wall strictly nearer than the flat is
            // the scalar query's choice. Such a lane needs a converged foot.
            let box_r = (a - r).max(r - rim).max(0.0);
            let box_z = (-z).max(z - depth).max(0.0);
            let wall_matters = bd2 > box_r * box_r + box_z * box_z;
            fallback[j] = if wall_matters && converged[j] == 0.0 {
                1.0
            } else {
                0.0
            };
            let (s, c) = (sn[j], cn[j]);
            let (wr, wz) = (a + ea * s, depth - eh * c);
            let (gr, gz) = (-s * ia, c * ih);
            let inv = 1.0 / (gr * gr + gz * gz).sqrt();
            let d2 = (r - wr) * (r - wr) + (z - wz) * (z - wz);
            if wall_matters && d2 < bd2 {
                bd2 = d2;
                b = (wr, wz, gr * inv, gz * inv, WALL);
            }
            // Rim top z = H, R ≤ r ≤ R + w.
            let tr = r.clamp(rim, outer);
            let d2 = (r - tr) * (r - tr) + (z - depth) * (z - depth);
            if d2 < bd2 {
                bd2 = d2;
                b = (tr, depth, 0.0, 1.0, RIM_TOP);
            }
            // Outer wall r = R + w, z ≤ H.
            let oz = z.min(depth);
            let d2 = (r - outer) * (r - outer) + (z - oz) * (z - oz);
            if d2 < bd2 {
                bd2 = d2;
                b = (outer, oz, 1.0, 0.0, OUTER_WALL);
            }
            (pr[j], pz[j], nr[j], nz[j], seg[j], best_d2[j]) = (b.0, b.1, b.2, b.3, b.4, bd2);
        }
        // Off the piece's interior (at a corner) the normal is the direction to the point.
        let mut dist = [0.0; L];
        for j in 0..L {
            let d = best_d2[j].sqrt();
            let id = 1.0 / d;
            let (dr, dz) = ((r[j] - pr[j]) * id, (z[j] - pz[j]) * id);
            let flip = d > 1e-9 && (dr * nr[j] + dz * nz[j]) * sign[j] < 1.0 - 1e-9;
            nr[j] = if flip { sign[j] * dr } else { nr[j] };
            nz[j] = if flip { sign[j] * dz } else { nz[j] };
            dist[j] = sign[j] * d;
        }
        let mut out = [ProfileFoot {
            r: 0.0,
            z: 0.0,
            normal_r: 0.0,
            normal_z: 1.0,
            signed_distance: 0.0,
            segment: ProfileSegment::Flat,
        }; L];
        for j in 0..L {
            out[j] = if fallback[j] != 0.0 {
                self.closest(r[j], z[j])
            } else {
                ProfileFoot {
                    r: pr[j],
                    z: pz[j],
                    normal_r: nr[j],
                    normal_z: nz[j],
                    signed_distance: dist[j],
                    segment: match seg[j] {
                        FLAT => ProfileSegment::Flat,
                        WALL => ProfileSegment::Wall,
                        RIM_TOP => ProfileSegment::RimTop,
                        _ => ProfileSegment::OuterWall,
                    },
                }
            };
        }
        out
    }

    /// Newton steps [`Self::closest_lanes`] takes on the wall. The scaled-radial guess
    /// is exact on the ellipse and off by ~d·|A − H|/A² rad at a distance d, so within a
    /// pad's reach of the thesis's walls (A, H ≈ 150 mm, within ~10 % of each other) the
    /// first step leaves ~1e-5 rad and the second is below the 1e-4 rad stopping step
    /// (the bench scenes needed no fallback in 200 000 lanes); farther lanes fall back.
    pub const LANE_NEWTON_STEPS: usize = 2;

    /// Ellipse parameter `t ∈ [0, π/2]` of a wall point `(r, z)`:
    /// `atan2((r − a)/A, (H − z)/H)`, clamped (0 on the flat, π/2 at the rim).
    pub fn wall_parameter_of(&self, r: f64, z: f64) -> f64 {
        let s = ((r - self.a) / self.semi_r).max(0.0);
        let c = ((self.depth - z) / self.depth).max(0.0);
        if s == 0.0 && c == 0.0 {
            return std::f64::consts::FRAC_PI_2;
        }
        // arm's atan2 (a few ulp, no libm call): the removal map asks this per pad point.
        arm::math::atan2(s, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn nominal() -> BowlProfile {
        BowlProfile::new(BowlDimensions::NOMINAL).unwrap()
    }

    /// Property: the profile meets the flat with a horizontal tangent and the rim with a
    /// vertical one, at the dimensions given.
    #[test]
    fn profile_shape_matches_dimensions() {
        let p = nominal();
        assert_eq!(p.height_at_radius(0.0), Some(0.0));
        assert_eq!(p.height_at_radius(36.0), Some(0.0));
        assert_relative_eq!(p.height_at_radius(185.0).unwrap(), 148.0, epsilon = 1e-12);
        assert_relative_eq!(p.radius_at_height(148.0).unwrap(), 185.0, epsilon = 1e-12);
        assert_relative_eq!(p.radius_at_height(0.0).unwrap(), 36.0, epsilon = 1e-12);
        // Slope near the flat edge → 0, near the rim → ∞.
        let h = 1e-6;
        let slope0 = (p.height_at_radius(36.0 + h).unwrap() - 0.0) / h;
        assert!(slope0 < 1e-2);
        let slope1 = (148.0 - p.height_at_radius(185.0 - h).unwrap()) / h;
        assert!(slope1 > 100.0);
        assert_eq!(p.height_at_radius(200.0), None);
        assert_eq!(p.radius_at_height(f64::NAN), None);
        // r(z) and z(r) are inverse.
        for i in 1..100 {
            let z = 148.0 * i as f64 / 100.0;
            let r = p.radius_at_height(z).unwrap();
            assert_relative_eq!(p.height_at_radius(r).unwrap(), z, epsilon = 1e-9);
        }
    }

    /// Property: invalid geometry is rejected, and the message names the value.
    #[test]
    fn invalid_geometry_is_rejected_with_a_message() {
        let e = BowlDimensions::new(370.0, -5.0, 72.0).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("depth") && m.contains("-5"), "{m}");
        let e = BowlDimensions::new(370.0, 148.0, 400.0).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("flat diameter = 400") && m.contains("370"),
            "{m}"
        );
        let e = BowlDimensions::new(f64::NAN, 148.0, 72.0).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("rim diameter") && m.contains("NaN"), "{m}");
        let e = BowlDimensions::new(370.0, 148.0, -1.0).unwrap_err();
        assert!(e.to_string().contains("flat diameter"));
        assert!(BowlDimensions::NOMINAL.with_rim_width(0.0).is_err());
        assert!(BowlDimensions::new(370.0, 148.0, 0.0).is_ok());
    }

    /// Brute-force distance to a densely sampled profile (oracle for the tests).
    fn brute(p: &BowlProfile, r: f64, z: f64) -> f64 {
        let mut best = f64::INFINITY;
        let n = 20_000;
        for i in 0..=n {
            let f = i as f64 / n as f64;
            let pts = [
                (f * p.flat_radius(), 0.0),
                p.wall_point(f * std::f64::consts::FRAC_PI_2),
                (
                    p.rim_radius() + f * (p.outer_radius() - p.rim_radius()),
                    p.depth(),
                ),
                (p.outer_radius(), p.depth() - f * 400.0),
            ];
            for (pr, pz) in pts {
                best = best.min((r - pr).hypot(z - pz));
            }
        }
        best
    }

    /// Property: the lane-wise closest point agrees with the single one on every lane:
    /// same piece and distance within 1e-12 mm (the distance is stationary in the foot),
    /// foot within 1e-6 mm and normal within 1e-8 (the single query stops after a Newton
    /// step below 1e-4 rad, ≈ 1e-8 rad from the root, the lanes after a fixed count),
    /// over the wall's band, the flat, the flat's edge, the rim's corner and far inside
    /// the cavity (where the wall's Newton iteration may need the scalar fallback).
    #[test]
    fn lane_closest_matches_the_single_one() {
        let p = nominal();
        let mut rng = arm::rng::SplitMix64::new(5);
        let mut worst = [0.0f64; 3];
        for _ in 0..20_000 {
            let mut r = [0.0; 4];
            let mut z = [0.0; 4];
            for j in 0..4 {
                (r[j], z[j]) = match rng.next_f64() {
                    u if u < 0.5 => {
                        let (wr, wz) = p.wall_point(rng.uniform(0.0, std::f64::consts::FRAC_PI_2));
                        let f = p.closest(wr, wz);
                        let off = rng.uniform(-12.0, 12.0);
                        ((wr + off * f.normal_r).max(0.0), wz + off * f.normal_z)
                    }
                    u if u < 0.7 => (rng.uniform(0.0, 50.0), rng.uniform(-8.0, 8.0)),
                    u if u < 0.85 => (rng.uniform(170.0, 230.0), rng.uniform(130.0, 170.0)),
                    _ => (rng.uniform(0.0, 180.0), rng.uniform(-20.0, 160.0)),
                };
            }
            let lanes = p.closest_lanes(&r, &z);
            for j in 0..4 {
                let s = p.closest(r[j], z[j]);
                let l = lanes[j];
                assert_eq!(l.segment, s.segment, "({}, {})", r[j], z[j]);
                worst[0] = worst[0].max((l.signed_distance - s.signed_distance).abs());
                worst[1] = worst[1].max((l.r - s.r).hypot(l.z - s.z));
                worst[2] = worst[2].max((l.normal_r - s.normal_r).hypot(l.normal_z - s.normal_z));
            }
        }
        eprintln!("worst lane differences (distance, foot, normal) {worst:?}");
        assert!(
            worst[0] < 1e-12 && worst[1] < 1e-6 && worst[2] < 1e-8,
            "{worst:?}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Property: the closest point lies on the profile, is the closest (vs dense
        /// sampling), its normal is a unit vector, and the sign says air/wood.
        #[test]
        fn closest_point_is_on_profile_and_closest(
            t in 0.0f64..std::f64::consts::FRAC_PI_2, off in -60.0f64..60.0, along in -1.0f64..1.0
        ) {
            let p = nominal();
            // A point near the surface: a wall point pushed along its normal, or a
            // point over the flat or the rim.
            let (wr, wz) = p.wall_point(t);
            let foot0 = p.closest(wr, wz);
            let (r, z) = if along < -0.6 {
                ((along + 1.0) * 90.0, off)
            } else {
                ((wr + off * foot0.normal_r).max(0.0), wz + off * foot0.normal_z)
            };
            let f = p.closest(r, z);
            let exact = brute(&p, r, z);
            prop_assert!((f.signed_distance.abs() - exact).abs() < 1e-2 && f.signed_distance.abs() <= exact + 1e-9,
                "r {r} z {z}: {} vs {exact}", f.signed_distance);
            prop_assert!(((r - f.r).hypot(z - f.z) - f.signed_distance.abs()).abs() < 1e-9);
            prop_assert!((f.normal_r.hypot(f.normal_z) - 1.0).abs() < 1e-9);
            prop_assert_eq!(f.signed_distance > 0.0, p.is_air(r, z));
            // The closest point is on the surface: distance zero there.
            prop_assert!(p.closest(f.r, f.z).signed_distance.abs() < 1e-6);
        }
    }
}
