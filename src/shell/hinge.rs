//! Hinge bending (thesis §2.3.2.1, eqs. 2.37–2.44), one element per interior edge:
//!
//! $$E_b = k\,[1 - \cos(\theta - \bar\theta)],\qquad k = \frac{D L^2}{A_1 + A_2} = \frac{E t^3 L^2}{12(1-\nu^2)(A_1+A_2)},$$
//!
//! with $\theta$ the angle between the two triangle normals (eq. 2.40 corrected:
//! $\arccos(N_1\cdot N_2)$, evaluated without `acos` as a signed angle),
//! $\bar\theta$ its rest value, $L$ the rest edge length and $A_1, A_2$ the rest
//! areas of the two triangles.
//!
//! **The constant** (eqs. 2.42/2.44 print it inverted; docs/errata.md). Eq. 2.41
//! gives $|\kappa| = \theta L/(A_1+A_2)$ along the edge normal, a uniaxial
//! curvature, so $W_b = (D/2)\kappa^2$ whatever $\nu$. Taking $A_1 + A_2$ as the
//! area of the hinge gives $E_b = D L^2\theta^2/(2(A_1+A_2))$, i.e.
//! $k = DL^2/(A_1+A_2)$ with $1 - \cos x \approx x^2/2$: eq. 2.44 inverted
//! (and eq. 2.42 should read $Et^3L^2(\theta-\bar\theta)^2/(24(1-\nu^2)(A_1+A_2))$,
//! a further erratum: printed inverted *and* with 6 for 1/24).
//! The cylinder test pins the constant independently: an equilateral sheet
//! bent isometrically onto a cylinder of radius $R$ gives $D/(2R^2)$ per unit
//! area (measured 1.0028 and 0.9915 of it for the two lattice orientations at
//! $a/R = 1/160$, `tests/shell_hinge.rs`). A naive estimate that puts the
//! fold of each edge at its centroid distance times the normal curvature
//! predicts *twice* this; it misses the chord (sagitta) fold of edges along the
//! curved direction, so only the numerical cylinder test is trusted here.
//!
//! **No Poisson ratio.** On a sphere the same lattice gives $(2/3)D/R^2$ per
//! unit area (measured 0.6656), while Koiter gives $D(1+\nu)/R^2$: the
//! hinge model's effective Gaussian modulus is $-4D/3$ instead of
//! $-D(1-\nu)$, i.e. it behaves as $\nu = -1/3$. Where $\int\det\kappa$
//! vanishes (closed or periodic surfaces, the plate modes of Figs. 2.6/2.7)
//! this does not matter; for doubly curved shells with boundaries it does.
//!
//! **Kernel.** The hinge is the network's dihedral element
//! ([`crate::kernels::dihedral_element::Dihedrals`]) with one stiffness and
//! phase per hinge: $k[1 - \cos(\theta-\bar\theta)] = k[1 + \cos(\phi - \phi_0)]$
//! with $\phi_0 = \phi_{rest} - \pi$, so this file only computes $k$ and
//! $\phi_0$ from the mesh and the material. By default
//! ([`crate::HessianMethod::Fastest`]) the gradient and Hessian are closed
//! forms ([`crate::kernels::dihedral_hessian`]) and the model's energy and
//! gradient run the vectorised loop of [`crate::kernels::dihedral_fast`];
//! hyper-dual numbers ([`crate::HessianMethod::HyperDual`]) are the
//! reference the tests hold them to. Node order `[wing1, i, j, wing2]` as in
//! [`crate::topology::Topology::hinges`]; local DOF order
//! `[x_w1, y_w1, z_w1, x_i, …, z_w2]`.
//!
//! Degenerate deformed hinges (zero edge or collinear wing) follow the legacy
//! guard: energy `k`, zero gradient and zero Hessian (finite, never NaN).

use crate::element::ElementTerm;
use crate::error::Result;
use crate::kernels::dihedral_element::{DihedralFamily, Dihedrals};
use crate::kernels::geom::rest_area;
use crate::material::Koiter;
use crate::term::node;
use crate::topology::{hinge_angle, Topology};

/// The shell's dihedral family: named `"hinge"`.
#[derive(Clone, Copy, Debug)]
pub struct ShellHinge;

impl DihedralFamily for ShellHinge {
    const NAME: &'static str = "hinge";
}

/// Hinge bending over every interior edge of a mesh: the network's dihedral
/// element ([`Dihedrals`]) with one stiffness and phase per hinge.
pub type HingeTerm = ElementTerm<Dihedrals<ShellHinge>, 4, 12>;

impl HingeTerm {
    /// Hinges of the mesh `triangles` (0-based, consistently oriented) whose rest
    /// shape is `rest` (node-major). Fails on a zero-area rest triangle (naming it,
    /// 1-based), an invalid material or a non-manifold mesh.
    pub fn new(rest: &[f64], triangles: &[[usize; 3]], material: Koiter) -> Result<Self> {
        material.validate()?;
        let topo = Topology::new(rest.len() / 3, triangles)?;
        for (t, tri) in triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|n| node(rest, n));
            rest_area(t, &a, &b, &c)?;
        }
        Self::from_hinges(rest, topo.hinges, material)
    }
    /// Hinges given directly (0-based `[wing1, i, j, wing2]`, the order of
    /// [`Topology::hinges`]) with rest shape `rest` (node-major): the
    /// constructor of a single element (`dsm::shell::element`). Fails on an
    /// invalid material, an out-of-range node or a zero-area rest wing
    /// triangle (naming the 1-based hinge).
    pub fn from_hinges(rest: &[f64], hinges: Vec<[usize; 4]>, material: Koiter) -> Result<Self> {
        material.validate()?;
        let nnode = rest.len() / 3;
        let d = material.bending_stiffness();
        let mut k = Vec::with_capacity(hinges.len());
        let mut phi0 = Vec::with_capacity(hinges.len());
        for (e, h) in hinges.iter().enumerate() {
            if h.iter().any(|&n| n >= nnode) {
                return Err(crate::error::DsmError::invalid(format!(
                    "hinge {} names a node beyond the {nnode} nodes",
                    e + 1
                )));
            }
            let [w1, i, j, w2] = h.map(|n| node(rest, n));
            rest_area(e, &w1, &i, &j).and_then(|_| rest_area(e, &w2, &j, &i))?;
            let a1 = 0.5 * (i - w1).cross(&(j - w1)).norm();
            let a2 = 0.5 * (j - w2).cross(&(i - w2)).norm();
            let l2 = (j - i).norm_squared();
            k.push(d * l2 / (a1 + a2));
            phi0.push(hinge_angle(rest, h) - std::f64::consts::PI);
        }
        // one "type" per hinge
        let types = (0..hinges.len()).collect();
        Ok(Self::from_kernel(Dihedrals::new(hinges, types, k, phi0)))
    }
    /// Stiffness `k` of hinge `e` (energy units).
    pub fn stiffness(&self, e: usize) -> f64 {
        self.kernel().params(e).0
    }
    /// Legacy phase `phi0 = phi_rest - pi` of hinge `e` (radians).
    pub fn phase(&self, e: usize) -> f64 {
        self.kernel().params(e).1
    }
}
