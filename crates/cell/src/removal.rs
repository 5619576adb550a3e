//! Material removal by Preston's law, accumulated on a grid over the bowl's inner
//! surface, and the sanding-quality statistics of thesis §6.3's "objective measure".
//!
//! # Model
//!
//! Preston: the removal depth rate is `dh/dt = k·p·v` (k: Preston coefficient of the
//! local wood, mm²/N; p: contact pressure, N/mm²; v: sliding speed, mm/s). A pad point
//! standing for area `a` removes the volume `ΔV = k·p·v·a·Δt` (mm³) in a step; the grid
//! spreads it over the cells within a kernel of radius `2√(a/π)` (about the sample
//! spacing) with weights `(1 − d²/h²)²`, normalised so volume is conserved exactly and
//! the sparse pad samples leave no false gaps.
//!
//! # Grid
//!
//! Cells are indexed by meridian arc length `m` (from the centre along the inner
//! surface, mm) and azimuth θ in the bowl frame. Row `j` covers `m ∈ [jΔ, (j+1)Δ)`; it
//! has `max(6, ⌈2πr_j/Δ⌉)` cells in azimuth (r_j: the row's radius), so cells are about
//! Δ × Δ everywhere — a reduced grid without the pole's crowding. Areas are those of
//! the (true-dimension) surface of revolution; the out-of-round changes them by < 2 %.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::Point3;

use crate::bowl::{BowlSurface, meridian_of};
use crate::error::{CellError, in_range, non_negative};
use crate::profile::{BowlProfile, ProfileSegment};
use crate::sander::SanderContact;

/// Samples of the wall's meridian-length table.
const TABLE: usize = 512;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Row {
    /// First cell's index in the flat array.
    start: usize,
    /// Cells in azimuth.
    count: usize,
    /// Meridian coordinate of the row's centre, mm.
    centre: f64,
    /// Radius of the surface at the row centre, mm.
    radius: f64,
    /// Area of each cell, mm².
    cell_area: f64,
    /// Azimuthal pitch `2π/count`, rad.
    pitch: f64,
    /// `(sin, cos)` of half the pitch: steps `sin(Δθ/2)` from cell to cell by rotation.
    half_pitch: (f64, f64),
}

/// Most cells one deposit's kernel can cover before [`RemovalMap::deposit_volume`]
/// falls back from its one-pass weight buffer to two passes (a kernel of radius ≈ 2
/// cells covers ≈ 13; the sander's default covers ≈ 12 cells of 5 mm).
const KERNEL_CELLS: usize = 64;

/// Removal-depth statistics over the inner surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RemovalStats {
    /// Inner-surface area, mm².
    pub surface_area: f64,
    /// Fraction of the inner surface with any removal, 0–1.
    pub coverage: f64,
    /// Area-weighted mean removal depth over the covered cells, mm.
    pub mean_depth: f64,
    /// Area-weighted standard deviation of the depth over the covered cells, mm.
    pub depth_std_dev: f64,
    /// Largest depth, mm.
    pub max_depth: f64,
    /// Total removed volume, mm³.
    pub volume: f64,
}

/// Removal depth accumulated on a (meridian, azimuth) grid over a bowl's inner surface.
#[derive(Clone, Debug, PartialEq)]
pub struct RemovalMap {
    profile: BowlProfile,
    cell_size: f64,
    length: f64,
    rows: Vec<Row>,
    depth: Vec<f64>,
    /// Wall arc length at t = i·(π/2)/(TABLE − 1), from the flat's edge, mm.
    arc: Vec<f64>,
}

impl RemovalMap {
    /// An empty map over `bowl`'s inner surface with cells of about `cell_size` mm
    /// (0.5–50 mm). Allocates the grid once.
    pub fn new<S: BowlSurface + ?Sized>(bowl: &S, cell_size: f64) -> Result<Self, CellError> {
        in_range("removal cell size (mm)", cell_size, 0.5, 50.0, "mm")?;
        let profile = *bowl.profile();
        let a = profile.flat_radius();
        let arc: Vec<f64> = (0..TABLE)
            .map(|i| {
                meridian_of(
                    &profile,
                    ProfileSegment::Wall,
                    0.0,
                    FRAC_PI_2 * i as f64 / (TABLE - 1) as f64,
                ) - a
            })
            .collect();
        let length = a + arc[TABLE - 1];
        let n_rows = (length / cell_size).ceil() as usize;
        let mut rows = Vec::with_capacity(n_rows);
        let mut start = 0;
        for j in 0..n_rows {
            let lo = j as f64 * cell_size;
            let hi = ((j + 1) as f64 * cell_size).min(length);
            let centre = 0.5 * (lo + hi);
            let radius = radius_at_meridian(&profile, &arc, centre);
            let count = ((TAU * radius / cell_size).ceil() as usize).max(6);
            // Exact ring area between lo and hi: ∫ 2π r dm, by Simpson's rule.
            let (r0, r1) = (
                radius_at_meridian(&profile, &arc, lo),
                radius_at_meridian(&profile, &arc, hi),
            );
            let ring = TAU * (hi - lo) * (r0 + 4.0 * radius + r1) / 6.0;
            let pitch = TAU / count as f64;
            rows.push(Row {
                start,
                count,
                centre,
                radius,
                cell_area: ring / count as f64,
                pitch,
                half_pitch: (0.5 * pitch).sin_cos(),
            });
            start += count;
        }
        Ok(Self {
            profile,
            cell_size,
            length,
            rows,
            depth: vec![0.0; start],
            arc,
        })
    }

    /// Meridian length of the inner surface, mm.
    pub fn meridian_length(&self) -> f64 {
        self.length
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.depth.len()
    }

    /// Clears all removal.
    pub fn clear(&mut self) {
        self.depth.iter_mut().for_each(|d| *d = 0.0);
    }

    /// Meridian coordinate of a surface point from its profile piece and profile foot
    /// point `(r, z)` (as in [`crate::SurfaceSample`]); `None` off the inner surface
    /// (rim top, outer wall).
    pub fn meridian(&self, segment: ProfileSegment, profile_r: f64, profile_z: f64) -> Option<f64> {
        match segment {
            ProfileSegment::Flat => Some(profile_r.min(self.profile.flat_radius())),
            ProfileSegment::Wall => {
                let wall_parameter = self.profile.wall_parameter_of(profile_r, profile_z);
                let x = (wall_parameter / FRAC_PI_2).clamp(0.0, 1.0) * (TABLE - 1) as f64;
                let i = (x as usize).min(TABLE - 2);
                let f = x - i as f64;
                Some(self.profile.flat_radius() + self.arc[i] + f * (self.arc[i + 1] - self.arc[i]))
            }
            ProfileSegment::RimTop | ProfileSegment::OuterWall => None,
        }
    }

    /// Adds the removal volume `volume` (mm³) deposited around meridian `m` (mm), radius
    /// `r` (mm, the point's distance from the axis) and azimuth `theta` (rad), spread over
    /// the cells within `kernel_radius` (mm) with weights `(1 − d²/h²)²` (d: distance
    /// between cell centre and point, `d² = Δm² + 4·r·r_j·sin²(Δθ/2)`, exact on the flat),
    /// normalised by the weighted cell area so the volume is conserved exactly. When no
    /// cell centre is in reach the containing cell takes it all. Allocation-free.
    pub fn deposit_volume(&mut self, m: f64, r: f64, theta: f64, kernel_radius: f64, volume: f64) {
        if volume.is_nan()
            || volume <= 0.0
            || !m.is_finite()
            || !theta.is_finite()
            || !r.is_finite()
        {
            return;
        }
        let m = m.clamp(0.0, self.length);
        let r = r.max(0.0);
        let theta = theta.rem_euclid(TAU);
        let h2 = kernel_radius * kernel_radius;
        let inv_h2 = 1.0 / h2;
        let j_lo = ((m - kernel_radius) / self.cell_size).floor().max(0.0) as usize;
        let j_hi = (((m + kernel_radius) / self.cell_size).floor().max(0.0) as usize)
            .min(self.rows.len() - 1);
        // One pass stores (cell, weight) and Σ weight·area; a second scales by
        // volume/Σ. Kernels wider than the buffer (not the sander's) walk the cells twice.
        let mut buffer = [(0usize, 0.0f64); KERNEL_CELLS];
        let mut used = 0usize;
        let mut overflow = false;
        let mut total = 0.0;
        for j in j_lo..=j_hi {
            let row = self.rows[j];
            let dm = row.centre - m;
            let rest = h2 - dm * dm;
            if rest <= 0.0 {
                continue;
            }
            let rr = 4.0 * r * row.radius;
            // Cells with 4·r·r_j·sin²(Δθ/2) < h² − Δm² are in reach: |Δθ| < 2·asin(√x).
            // asin(y) ≤ tan(asin y) = y/√(1 − y²) bounds that by 2√(x/(1 − x)) without a
            // libm call (tight for the small x of a kernel off the pole); cells the bound
            // lets in beyond the kernel get zero weight below.
            let x = if rr > 0.0 { rest / rr } else { 2.0 };
            let half = if x >= 0.5 {
                std::f64::consts::PI
            } else {
                (2.0 * (x / (1.0 - x)).sqrt()).min(std::f64::consts::PI)
            };
            let i_lo = ((theta - half) / row.pitch - 0.5).ceil() as i64;
            let i_hi = ((theta + half) / row.pitch - 0.5).floor() as i64;
            let n = (i_hi - i_lo + 1).clamp(0, row.count as i64);
            // sin and cos of half the first cell's offset, then rotated by half a pitch
            // per cell (a few ulp of drift over a kernel's dozen cells).
            let (mut sh, mut ch) =
                arm::math::sin_cos(0.5 * ((i_lo as f64 + 0.5) * row.pitch - theta));
            let (sp, cp) = row.half_pitch;
            // Cell index wrapped into the row once, then stepped (no division per cell).
            let mut i = i_lo.rem_euclid(row.count as i64) as usize;
            for _ in 0..n {
                let this = i;
                i += 1;
                if i == row.count {
                    i = 0;
                }
                let d2 = dm * dm + rr * sh * sh;
                let (nsh, nch) = (sh * cp + ch * sp, ch * cp - sh * sp);
                sh = nsh;
                ch = nch;
                let q = 1.0 - d2 * inv_h2;
                if q <= 0.0 {
                    continue;
                }
                let w = q * q;
                total += w * row.cell_area;
                if used < KERNEL_CELLS {
                    buffer[used] = (row.start + this, w);
                    used += 1;
                } else {
                    overflow = true;
                }
            }
        }
        if total <= 0.0 {
            // No cell centre in reach: the containing cell takes it all.
            let j = ((m / self.cell_size) as usize).min(self.rows.len() - 1);
            let row = self.rows[j];
            let i = ((theta / row.pitch) as usize).min(row.count - 1);
            self.depth[row.start + i] += volume / row.cell_area;
            return;
        }
        let scale = volume / total;
        if !overflow {
            for &(idx, w) in &buffer[..used] {
                self.depth[idx] += w * scale;
            }
            return;
        }
        for j in j_lo..=j_hi {
            let row = self.rows[j];
            let dm = row.centre - m;
            if h2 - dm * dm <= 0.0 {
                continue;
            }
            let rr = 4.0 * r * row.radius;
            for i in 0..row.count {
                let sh = (0.5 * ((i as f64 + 0.5) * row.pitch - theta)).sin();
                let q = 1.0 - (dm * dm + rr * sh * sh) * inv_h2;
                if q > 0.0 {
                    self.depth[row.start + i] += q * q * scale;
                }
            }
        }
    }

    /// Adds the removal of the sander's last contact evaluation over `dt` seconds
    /// (Preston's law per pad point; see the module docs). Allocation-free.
    pub fn deposit(&mut self, sander: &SanderContact, dt: f64) {
        let a = sander.sample_area();
        let kernel = kernel_radius(a);
        for p in sander.points() {
            if p.pressure <= 0.0 {
                continue;
            }
            let volume = p.preston * p.pressure * p.slide_speed * a * dt;
            self.deposit_at(
                p.segment,
                p.profile_r,
                p.profile_z,
                &p.surface_point,
                kernel,
                volume,
            );
        }
    }

    /// Deposits `volume` (mm³) at the surface point `at` (bowl frame, mm) whose profile
    /// foot is `(profile_r, profile_z)` on `segment`; the rim's pieces take none.
    fn deposit_at(
        &mut self,
        segment: ProfileSegment,
        profile_r: f64,
        profile_z: f64,
        at: &Point3<f64>,
        kernel: f64,
        volume: f64,
    ) {
        let Some(m) = self.meridian(segment, profile_r, profile_z) else {
            return;
        };
        let theta = arm::math::atan2(at.y, at.x);
        self.deposit_volume(m, (at.x * at.x + at.y * at.y).sqrt(), theta, kernel, volume);
    }

    /// Depth at meridian `m` (mm) and azimuth `theta` (rad), mm (the cell's value).
    pub fn depth_at(&self, m: f64, theta: f64) -> f64 {
        let j = ((m.clamp(0.0, self.length) / self.cell_size) as usize).min(self.rows.len() - 1);
        let row = self.rows[j];
        let i = ((theta.rem_euclid(TAU) / (TAU / row.count as f64)) as usize).min(row.count - 1);
        self.depth[row.start + i]
    }

    /// Statistics of the removal so far; cells deeper than `threshold` mm count as covered.
    pub fn stats(&self, threshold: f64) -> Result<RemovalStats, CellError> {
        non_negative("coverage threshold (mm)", threshold, "mm")?;
        let (mut total, mut covered, mut vol, mut s2, mut max) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
        let mut vol_cov = 0.0;
        for row in &self.rows {
            for &d in &self.depth[row.start..row.start + row.count] {
                total += row.cell_area;
                vol += d * row.cell_area;
                max = max.max(d);
                if d > threshold {
                    covered += row.cell_area;
                    vol_cov += d * row.cell_area;
                    s2 += d * d * row.cell_area;
                }
            }
        }
        let mean = if covered > 0.0 {
            vol_cov / covered
        } else {
            0.0
        };
        let var = if covered > 0.0 {
            (s2 / covered - mean * mean).max(0.0)
        } else {
            0.0
        };
        Ok(RemovalStats {
            surface_area: total,
            coverage: covered / total,
            mean_depth: mean,
            depth_std_dev: var.sqrt(),
            max_depth: max,
            volume: vol,
        })
    }
}

/// Kernel radius for pad samples of area `a` (mm²): twice the radius of a sample's own
/// patch (≈ the sample spacing), so neighbouring samples' kernels overlap and the depth
/// map has no sampling holes, mm.
fn kernel_radius(a: f64) -> f64 {
    2.0 * (a / std::f64::consts::PI).sqrt()
}

/// The Preston removal of each pad sample summed over the physics steps between two
/// deposits into a [`RemovalMap`]: the volume `Σ k·p·v·a·Δt` and its volume-weighted
/// centroid (surface point and profile foot). A simulation adds every step and flushes
/// every few tens of milliseconds: no step's removal is dropped, and the map's kernel
/// work is done once per interval. Over an interval the pad moves about a millimetre
/// and each sample runs round its orbit (≤ 2.5 mm from its centroid), both small
/// against the kernel's ≈ 13 mm radius (the 32-cell pad).
#[derive(Clone, Debug, PartialEq)]
pub struct RemovalAccumulator {
    pending: Vec<PendingRemoval>,
    kernel: f64,
    empty: bool,
}

/// One pad sample's removal since the last flush: sums of volume (mm³) and of
/// volume × position (mm⁴).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
struct PendingRemoval {
    volume: f64,
    /// Of it, the volume removed on the flat.
    on_flat: f64,
    x: f64,
    y: f64,
    profile_r: f64,
    profile_z: f64,
}

impl RemovalAccumulator {
    /// An empty accumulator for the sander's pad samples (allocates once).
    pub fn new(sander: &SanderContact) -> Self {
        Self {
            pending: vec![PendingRemoval::default(); sander.sample_count()],
            kernel: kernel_radius(sander.sample_area()),
            empty: true,
        }
    }

    /// True when nothing is pending.
    pub fn is_empty(&self) -> bool {
        self.empty
    }

    /// Adds the removal of the sander's last contact evaluation over `dt` seconds.
    /// Points on the rim's pieces remove nothing (as in [`RemovalMap::deposit`]).
    /// Allocation-free.
    pub fn add(&mut self, sander: &SanderContact, dt: f64) {
        let a = sander.sample_area();
        for (acc, p) in self.pending.iter_mut().zip(sander.points()) {
            // Most steps leave part of the pad off the wood; its points remove nothing.
            if p.pressure.is_nan() || p.pressure <= 0.0 {
                continue;
            }
            let flat = match p.segment {
                ProfileSegment::Flat => true,
                ProfileSegment::Wall => false,
                ProfileSegment::RimTop | ProfileSegment::OuterWall => continue,
            };
            let v = p.preston * p.pressure * p.slide_speed * a * dt;
            if v.is_nan() || v <= 0.0 || v.is_infinite() {
                continue;
            }
            acc.volume += v;
            if flat {
                acc.on_flat += v;
            }
            acc.x += v * p.surface_point.x;
            acc.y += v * p.surface_point.y;
            acc.profile_r += v * p.profile_r;
            acc.profile_z += v * p.profile_z;
            self.empty = false;
        }
    }

    /// Deposits every sample's pending volume into `map` at its centroid (on the piece
    /// that took most of it) and empties the accumulator. Allocation-free.
    pub fn flush_into(&mut self, map: &mut RemovalMap) {
        if self.empty {
            return;
        }
        for acc in &mut self.pending {
            let v = acc.volume;
            if v > 0.0 {
                let segment = if acc.on_flat >= 0.5 * v {
                    ProfileSegment::Flat
                } else {
                    ProfileSegment::Wall
                };
                let at = Point3::new(acc.x / v, acc.y / v, 0.0);
                map.deposit_at(
                    segment,
                    acc.profile_r / v,
                    acc.profile_z / v,
                    &at,
                    self.kernel,
                    v,
                );
            }
            *acc = PendingRemoval::default();
        }
        self.empty = true;
    }
}

/// Radius of the inner surface at meridian coordinate `m`, mm.
fn radius_at_meridian(profile: &BowlProfile, arc: &[f64], m: f64) -> f64 {
    let a = profile.flat_radius();
    if m <= a {
        return m.max(0.0);
    }
    let s = m - a;
    // Binary search in the arc table, linear interpolation of t.
    let i = arc.partition_point(|&x| x < s).clamp(1, arc.len() - 1);
    let (s0, s1) = (arc[i - 1], arc[i]);
    let f = if s1 > s0 {
        ((s - s0) / (s1 - s0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let t = FRAC_PI_2 * ((i - 1) as f64 + f) / (arc.len() - 1) as f64;
    profile.wall_point(t).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bowl::NominalBowl;
    use crate::profile::BowlDimensions;
    use arm::Pose;

    /// Property: the grid's cells tile the inner surface (total area = the analytic area
    /// of a bowl with a circular wall).
    #[test]
    fn cells_tile_the_surface() {
        // Circular wall: R = 150, a = 50, A = H = 100. Surface = πa² + ∫ 2π r ds over the
        // quarter circle r = a + A sin t: 2πA(a·π/2 + A).
        let d = BowlDimensions::new(300.0, 100.0, 100.0).unwrap();
        let b = NominalBowl::new(d, Pose::identity()).unwrap();
        let map = RemovalMap::new(&b, 2.0).unwrap();
        let s = map.stats(0.0).unwrap();
        let pi = std::f64::consts::PI;
        let exact = pi * 2500.0 + 2.0 * pi * 100.0 * (50.0 * pi / 2.0 + 100.0);
        assert!(
            (s.surface_area - exact).abs() / exact < 1e-4,
            "{} vs {exact}",
            s.surface_area
        );
        assert_eq!(s.coverage, 0.0);
    }

    /// Property: a deposit conserves volume wherever it lands, pole included.
    #[test]
    fn deposits_conserve_volume() {
        let b = NominalBowl::new(BowlDimensions::NOMINAL, Pose::identity()).unwrap();
        let mut map = RemovalMap::new(&b, 2.0).unwrap();
        let mut total = 0.0;
        for (k, m) in [0.0, 0.3, 5.0, 36.0, 100.0, 250.0, map.meridian_length()]
            .iter()
            .enumerate()
        {
            let r = radius_at_meridian(&map.profile, &map.arc, *m);
            map.deposit_volume(*m, r, k as f64 * 1.1 - 3.0, 4.0, 1.5);
            total += 1.5;
            // Tiny kernel: the containing cell.
            map.deposit_volume(*m, r, 0.2, 0.1, 0.5);
            total += 0.5;
        }
        let s = map.stats(0.0).unwrap();
        assert!(
            (s.volume - total).abs() < 1e-9 * total,
            "{} vs {total}",
            s.volume
        );
    }
}
