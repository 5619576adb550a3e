//! Inertial parameters of rigid bodies: the user-facing form ([`LinkInertia`]: mass,
//! centre of mass in mm, inertia about the centre of mass) and the form the algorithms
//! use ([`BodyParameters`]: SI, about the frame origin, linear in the dynamics).

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::DynamicsError;
use crate::model::Frame;

/// Metres per millimetre: lengths enter the dynamics in SI (DESIGN §3 keeps mm at
/// the API; torques in N·m need metres).
pub const M_PER_MM: f64 = 1e-3;

/// Cross-product matrix `[v]×`, so that `[v]× w = v × w`.
#[inline(always)]
pub(crate) fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Mass properties of one rigid body, expressed in the frame it is attached to
/// (a link's Craig DH frame, or the flange frame for a payload).
///
/// Units follow DESIGN §3 for lengths (mm) and SI for inertia (kg·m², the unit every
/// datasheet and URDF uses); the inertia tensor is taken about the centre of mass,
/// with the frame's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    /// Mass, kg (≥ 0).
    pub mass_kg: f64,
    /// Centre of mass in the body's frame, mm.
    pub com_mm: Vector3<f64>,
    /// Inertia tensor about the centre of mass, frame axes, kg·m² (symmetric,
    /// positive semidefinite, principal moments obeying the triangle inequality).
    pub inertia_kg_m2: Matrix3<f64>,
}

/// Axis of symmetry of a primitive solid used by the preset's estimates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The frame's x axis.
    X,
    /// The frame's y axis.
    Y,
    /// The frame's z axis.
    Z,
}

impl LinkInertia {
    /// A massless body.
    pub fn zero() -> Self {
        Self {
            mass_kg: 0.0,
            com_mm: Vector3::zeros(),
            inertia_kg_m2: Matrix3::zeros(),
        }
    }

    /// A point mass at `com_mm`.
    pub fn point_mass(mass_kg: f64, com_mm: Vector3<f64>) -> Self {
        Self {
            mass_kg,
            com_mm,
            inertia_kg_m2: Matrix3::zeros(),
        }
    }

    /// A solid cylinder of radius `radius_mm` and length `length_mm` along `axis`,
    /// centred at `com_mm`: `I_axis = m r²/2`, `I_transverse = m (3r² + h²)/12`.
    pub fn solid_cylinder(
        mass_kg: f64,
        radius_mm: f64,
        length_mm: f64,
        axis: Axis,
        com_mm: Vector3<f64>,
    ) -> Self {
        let (r, h) = (radius_mm * M_PER_MM, length_mm * M_PER_MM);
        let along = 0.5 * mass_kg * r * r;
        let across = mass_kg * (3.0 * r * r + h * h) / 12.0;
        let d = match axis {
            Axis::X => Vector3::new(along, across, across),
            Axis::Y => Vector3::new(across, along, across),
            Axis::Z => Vector3::new(across, across, along),
        };
        Self {
            mass_kg,
            com_mm,
            inertia_kg_m2: Matrix3::from_diagonal(&d),
        }
    }

    /// A solid box with edge lengths `size_mm` along x, y, z, centred at `com_mm`:
    /// `I_xx = m (b² + c²)/12` and so on.
    pub fn solid_box(mass_kg: f64, size_mm: Vector3<f64>, com_mm: Vector3<f64>) -> Self {
        let s = size_mm * M_PER_MM;
        let (a2, b2, c2) = (s.x * s.x, s.y * s.y, s.z * s.z);
        let k = mass_kg / 12.0;
        Self {
            mass_kg,
            com_mm,
            inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(
                k * (b2 + c2),
                k * (a2 + c2),
                k * (a2 + b2),
            )),
        }
    }

    /// This body seen from a parent frame, `parent_from_body` mapping body-frame
    /// coordinates (mm) into the parent's: `c' = R c + t`, `I' = R I Rᵀ`.
    pub fn transformed(&self, parent_from_body: &Frame) -> Self {
        let r = &parent_from_body.rotation;
        Self {
            mass_kg: self.mass_kg,
            com_mm: r * self.com_mm + parent_from_body.translation,
            inertia_kg_m2: r * self.inertia_kg_m2 * r.transpose(),
        }
    }

    /// The rigid union of two bodies given in the same frame (parallel-axis theorem
    /// about the joint centre of mass).
    pub fn combined(&self, other: &LinkInertia) -> Self {
        let m = self.mass_kg + other.mass_kg;
        if m <= 0.0 {
            // Two massless bodies: only their (massless) inertia tensors add.
            return Self {
                mass_kg: 0.0,
                com_mm: Vector3::zeros(),
                inertia_kg_m2: self.inertia_kg_m2 + other.inertia_kg_m2,
            };
        }
        let c = (self.com_mm * self.mass_kg + other.com_mm * other.mass_kg) / m;
        let shifted = |b: &LinkInertia| {
            let d = (b.com_mm - c) * M_PER_MM;
            b.inertia_kg_m2 + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * b.mass_kg
        };
        Self {
            mass_kg: m,
            com_mm: c,
            inertia_kg_m2: shifted(self) + shifted(other),
        }
    }

    /// Checks that the body is physically possible; `link` (1-based, 7 for the
    /// payload) and `what` name it in the error.
    pub fn validate(&self, body: &'static str, index: usize) -> Result<(), DynamicsError> {
        let bad = |what: &'static str, value: f64, allowed: &'static str| {
            DynamicsError::InvalidParameter {
                body,
                index,
                what,
                value,
                allowed,
            }
        };
        if !(self.mass_kg.is_finite() && self.mass_kg >= 0.0) {
            return Err(bad("mass_kg", self.mass_kg, "a finite number ≥ 0"));
        }
        for (k, v) in self.com_mm.iter().enumerate() {
            if !v.is_finite() {
                return Err(bad(
                    ["com_mm.x", "com_mm.y", "com_mm.z"][k],
                    *v,
                    "a finite number",
                ));
            }
        }
        let i = &self.inertia_kg_m2;
        for v in i.iter() {
            if !v.is_finite() {
                return Err(bad("inertia_kg_m2", *v, "finite entries"));
            }
        }
        let scale = i.abs().max().max(f64::MIN_POSITIVE);
        let asym = (i - i.transpose()).abs().max();
        if asym > 1e-12 * scale {
            return Err(bad("inertia_kg_m2", asym, "a symmetric tensor"));
        }
        // Principal moments must be ≥ 0 and each at most the sum of the other two
        // (a real mass distribution), with a little room for rounding.
        let e = i.symmetric_eigenvalues();
        let tol = 1e-9 * scale;
        for k in 0..3 {
            if e[k] < -tol {
                return Err(bad("inertia_kg_m2", e[k], "principal moments ≥ 0"));
            }
            if e[k] > e[(k + 1) % 3] + e[(k + 2) % 3] + tol {
                return Err(bad(
                    "inertia_kg_m2",
                    e[k],
                    "principal moments obeying the triangle inequality",
                ));
            }
        }
        Ok(())
    }

    /// The ten standard parameters in SI about the frame origin (see
    /// [`BodyParameters`]).
    pub fn body_parameters(&self) -> BodyParameters {
        let c = self.com_mm * M_PER_MM;
        let m = self.mass_kg;
        BodyParameters {
            mass: m,
            first_moment: c * m,
            inertia: self.inertia_kg_m2 + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m,
        }
    }
}

/// A body's inertial parameters in the form that makes the Newton–Euler equations
/// linear in them: mass `m` (kg), first moment `h = m c` (kg·m, c the centre of mass
/// in m), and the inertia tensor `I_o` about the frame origin (kg·m²), all in the
/// body's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyParameters {
    /// `m`, kg.
    pub mass: f64,
    /// `h = m c`, kg·m.
    pub first_moment: Vector3<f64>,
    /// `I_o = I_c + m([c]×ᵀ[c]×)`, kg·m².
    pub inertia: Matrix3<f64>,
}

impl BodyParameters {
    /// The standard parameter vector `[m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz,
    /// I_zz]` (inertia about the frame origin), the order of the regressor's columns.
    pub fn to_array(&self) -> [f64; 10] {
        let (h, i) = (&self.first_moment, &self.inertia);
        [
            self.mass,
            h.x,
            h.y,
            h.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)],
        ]
    }

    /// Inverse of [`BodyParameters::to_array`].
    pub fn from_array(p: &[f64; 10]) -> Self {
        Self {
            mass: p[0],
            first_moment: Vector3::new(p[1], p[2], p[3]),
            inertia: Matrix3::new(p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9]),
        }
    }

    /// The parameters expressed about the origin of a parent frame, where the body's
    /// frame sits at `p` (m) with orientation `r`: `h' = R h + m p`,
    /// `I' = R I Rᵀ − [p]×[R h]× − [R h]×[p]× − m [p]×[p]×`.
    #[inline(always)]
    pub(crate) fn in_parent(&self, r: &Matrix3<f64>, p: &Vector3<f64>) -> Self {
        let hr = r * self.first_moment;
        let rot = r * self.inertia * r.transpose();
        let pp = p.dot(p);
        let ph = p.dot(&hr);
        // −[a]×[b]× = (a·b) 1 − b aᵀ.
        let shift = Matrix3::identity() * (self.mass * pp + 2.0 * ph)
            - (p * p.transpose()) * self.mass
            - hr * p.transpose()
            - p * hr.transpose();
        Self {
            mass: self.mass,
            first_moment: hr + p * self.mass,
            inertia: rot + shift,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combining_matches_the_parallel_axis_theorem() {
        // Protects `combined`: two point masses 1 kg at ±100 mm on x have I_yy = I_zz
        // = 2·1·0.1² about their common centre and no I_xx.
        let a = LinkInertia::point_mass(1.0, Vector3::new(100.0, 0.0, 0.0));
        let b = LinkInertia::point_mass(1.0, Vector3::new(-100.0, 0.0, 0.0));
        let c = a.combined(&b);
        assert_eq!(c.mass_kg, 2.0);
        assert!(c.com_mm.norm() < 1e-12);
        let expected = Matrix3::from_diagonal(&Vector3::new(0.0, 0.02, 0.02));
        assert!((c.inertia_kg_m2 - expected).abs().max() < 1e-15);
    }

    #[test]
    fn body_parameters_about_parent_equal_direct_computation() {
        // Protects `in_parent` against computing the parent-frame parameters of the
        // same body through `transformed` (mm) and `body_parameters`.
        let body = LinkInertia::solid_box(
            2.0,
            Vector3::new(50.0, 80.0, 120.0),
            Vector3::new(10.0, -20.0, 30.0),
        );
        let r = *nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).matrix();
        let t_mm = Vector3::new(100.0, 50.0, -25.0);
        let direct = body
            .transformed(&Frame {
                rotation: r,
                translation: t_mm,
            })
            .body_parameters();
        let via = body.body_parameters().in_parent(&r, &(t_mm * M_PER_MM));
        assert!((direct.mass - via.mass).abs() < 1e-15);
        assert!((direct.first_moment - via.first_moment).norm() < 1e-15);
        assert!((direct.inertia - via.inertia).abs().max() < 1e-14);
    }

    #[test]
    fn impossible_inertia_is_rejected_with_its_name() {
        // Protects validation: a tensor breaking the triangle inequality is not a body.
        let mut b = LinkInertia::zero();
        b.mass_kg = 1.0;
        b.inertia_kg_m2 = Matrix3::from_diagonal(&Vector3::new(1.0, 0.1, 0.1));
        let e = b.validate("link", 3).unwrap_err();
        assert!(e.to_string().contains("link 3"), "{e}");
        assert!(e.to_string().contains("triangle"), "{e}");
    }
}
