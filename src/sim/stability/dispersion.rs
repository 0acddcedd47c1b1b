//! ω_max of a body from the dispersion relation of its layer stack (docs/MODEL.md §6).
//!
//! **Operator.** The stable step needs the largest eigenvalue of M⁻¹K, K the bond stiffness linearised
//! about the reference state with the clamped rows removed (the operator `sim::stability`'s power
//! iteration applies). A bond along ξ (unit vector e) between nodes i and j adds
//! k_b (e eᵀ) ⊗ [[1, −1], [−1, 1]] to M⁻¹K, with k_b = c ν V / (ρ ‖ξ‖) (Eqs. 3–4 linearised:
//! f_i = c ν V e·(u_j − u_i)/‖ξ‖ e per unit volume, divided by ρ).
//!
//! **Slab.** A body's bond families depend only on the layer of the bond's end and the lattice offset
//! (`model::laminate::classify`), never on the in-plane position, and every node has the same mass. So
//! the plate is a piece of the *slab*: the same stack of layers, unbounded in x and y, where every site of
//! layer ℓ carries every bond type (ℓ, offset, family) that some node of layer ℓ has in the body. A
//! displacement v_ℓ e^{ik·X} (in-plane wave vector k) turns the slab's M⁻¹K into the 3L×3L Hermitian
//! Bloch matrix (L layers)
//!
//!   H(k)_ℓℓ  += k_b E,   H(k)_ℓ'ℓ' += k_b E,   H(k)_ℓℓ' −= k_b E e^{ik·ξ},   H(k)_ℓ'ℓ −= k_b E e^{−ik·ξ}
//!
//! per bond type from layer ℓ to layer ℓ' along ξ, E = e eᵀ. A bond inside one layer gives the familiar
//! 3×3 dynamical matrix Σ 2 k_b (1 − cos k·ξ) E of a single stencil; bonds between layers couple the
//! layers' blocks. (An axis along which a block is periodic adds its Bloch phase the same way, with kz
//! scanned over the zone of the L-layer period.)
//!
//! **Why an upper bound.** Every bond of the body is a bond of the slab with the same k_b, and each bond's
//! term xᵀK_b x is ≥ 0, so for a displacement x of the body's nodes (zero elsewhere)
//! xᵀK_body x ≤ xᵀK_slab x; removing the clamped rows restricts x further. Hence
//! λ_max(body) ≤ ‖K_slab‖ = sup_k λ_max(H(k)), and ω_max from the sup can only shorten Δt_crit:
//! Δt_crit = 2/(ω(√(1+ζ²)+ζ)) decreases with ω for ζ = χω/2 ≥ 0. On the paper's plates the bound is
//! within a fraction of a percent of the plate's own ω_max (tests).
//!
//! **The sup over k, certified.** The maximum of λ_max(H(k)) is not always at the zone corner (bonds
//! whose offset has an even coordinate sum vanish there), so the zone is searched by branch and bound.
//! With v* the top eigenvector at the maximiser k*, f(k) = v*ᴴH(k)v* is smooth, ≤ λ_max(H(k)) ≤ f(k*),
//! hence ∇f(k*) = 0, and its second derivative along a unit direction u is bounded by
//! M = max_ℓ λ_max(Σ_{types touching ℓ} k_b ξξᵀ) (each in-layer type counted twice; see
//! [`Slab::curvature_bound`]).
//! So a cell of half-diagonal r whose centre has λ_c can hold k* only if λ* ≤ λ_c + ½ M r². Cells whose
//! bound falls below the best λ found are dropped, the others split, until the largest bound is within
//! [`REL_GAP`] of the best value: the returned ω_max² is that largest bound, an upper bound of the sup.
//! No I/O; cells are evaluated in parallel (deterministically: each value is computed alone and the
//! values are combined in cell order). The eigenvalues come from nalgebra's `SymmetricEigen`
//! (Hermitian matrices).

use nalgebra::{Complex, DMatrix, Matrix3, Vector3};
use rayon::prelude::*;

use crate::model::Body;

/// Stop refining when the certified upper bound is within this fraction of the best value found.
pub const REL_GAP: f64 = 1e-4;

/// At most this many cell evaluations (a cap against pathological stencils; the bound is still an
/// upper bound when it is reached, only looser).
pub const MAX_EVALUATIONS: usize = 200_000;

/// Cells per π/a of the first grid along each in-plane axis.
const FIRST_GRID: usize = 8;

/// A box of wave vectors: centre and half-widths (1/m).
#[derive(Debug, Clone, Copy)]
struct Cell {
    centre: [f64; 3],
    half: [f64; 3],
}

impl Cell {
    /// The 2^dims children of the cell (the first `dims` axes halved).
    fn split(self, dims: usize) -> impl Iterator<Item = Cell> {
        let hh = self.half.map(|x| x / 2.0);
        (0..1usize << dims).map(move |bits| Cell {
            centre: std::array::from_fn(|d| {
                let sign = if bits >> d & 1 == 1 { 1.0 } else { -1.0 };
                if d < dims {
                    self.centre[d] + sign * hh[d]
                } else {
                    self.centre[d]
                }
            }),
            half: std::array::from_fn(|d| if d < dims { hh[d] } else { self.half[d] }),
        })
    }

    /// Squared half-diagonal over the first `dims` axes.
    fn radius2(&self, dims: usize) -> f64 {
        self.half[..dims].iter().map(|x| x * x).sum()
    }
}

/// One bond type of the slab: from a site of layer `from` to layer `to` along `xi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlabBond {
    /// Layer of the bond's stored end.
    pub from: usize,
    /// Layer of the other end (wrapped for a block periodic in z).
    pub to: usize,
    /// Reference bond vector ξ (m).
    pub xi: Vector3<f64>,
    /// k_b = c ν V / (ρ ‖ξ‖) (1/s²).
    pub k: f64,
}

/// The slab of a body: its layers and bond types, and which axes carry a Bloch wave vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Slab {
    /// Number of layers L (the Bloch matrix is 3L × 3L).
    pub layers: usize,
    /// Every bond type, each once (from its stored, forward end).
    pub bonds: Vec<SlabBond>,
    /// Lattice spacing a (m): the in-plane period.
    pub spacing_m: f64,
    /// Period along z (m) when the body is periodic in z, else `None` (kz then plays no part).
    pub period_z_m: Option<f64>,
}

/// ω_max from the dispersion relation, with how it was found.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DispersionOmega {
    /// √ of the certified upper bound of sup_k λ_max(H(k)) (rad/s): the value the stable step uses.
    pub omega_max_rad_s: f64,
    /// √ of the largest λ_max(H(k)) evaluated (rad/s): a lower bound of the sup.
    pub omega_found_rad_s: f64,
    /// The wave vector (1/m) where `omega_found_rad_s` was found.
    pub k_at_max: [f64; 3],
    /// Bloch matrices evaluated.
    pub evaluations: usize,
}

impl Slab {
    /// The slab of `body`: the distinct (layer, stencil, family) of its bond runs.
    pub fn of(body: &Body) -> Slab {
        let b = &body.bonds;
        let lat = &body.lattice;
        let rho = body.constants.density_kg_m3();
        let v = body.node_volume_m3;
        let layers = lat.n_layers.max(1);
        let mut seen = std::collections::BTreeSet::new();
        let mut bonds = Vec::new();
        for run in &b.runs {
            let from = lat.ijk[run.node as usize][2] as usize;
            let to = lat.ijk[run.nbr as usize][2] as usize;
            if !seen.insert((from, run.stencil, run.family)) {
                continue;
            }
            let st = &b.stencils[run.stencil as usize];
            let c = b.families[run.family as usize].micromodulus;
            bonds.push(SlabBond {
                from,
                to,
                xi: st.xi,
                k: c * st.nu * v / (rho * st.len),
            });
        }
        Slab {
            layers,
            bonds,
            spacing_m: lat.spacing_m,
            period_z_m: lat.periods_m()[2],
        }
    }

    /// The Bloch matrix H(k) (1/s²), k in 1/m.
    pub fn matrix(&self, k: [f64; 3]) -> DMatrix<Complex<f64>> {
        let n = 3 * self.layers;
        let mut h = DMatrix::<Complex<f64>>::zeros(n, n);
        let kv = Vector3::new(
            k[0],
            k[1],
            if self.period_z_m.is_some() { k[2] } else { 0.0 },
        );
        for bond in &self.bonds {
            let e = bond.xi / bond.xi.norm();
            let ee: Matrix3<f64> = e * e.transpose() * bond.k;
            let phase = Complex::from_polar(1.0, kv.dot(&bond.xi));
            let (p, q) = (3 * bond.from, 3 * bond.to);
            for r in 0..3 {
                for c in 0..3 {
                    let x = ee[(r, c)];
                    h[(p + r, p + c)] += x;
                    h[(q + r, q + c)] += x;
                    h[(p + r, q + c)] -= phase * x;
                    h[(q + r, p + c)] -= phase.conj() * x;
                }
            }
        }
        h
    }

    /// λ_max(H(k)) (1/s²).
    pub fn lambda_max(&self, k: [f64; 3]) -> f64 {
        self.matrix(k)
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// M: a bound on the second derivative of v*ᴴH(k)v* along any unit direction u of the scanned
    /// axes (module docs): with S_ℓ = Σ k_b ξ_s ξ_sᵀ over the bond types touching layer ℓ (ξ_s: ξ's
    /// components along the scanned axes; in-layer types counted twice), the second derivative is at
    /// most Σ_ℓ |v_ℓ|² uᵀS_ℓu ≤ max_ℓ λ_max(S_ℓ).
    pub fn curvature_bound(&self) -> f64 {
        let mut per_layer = vec![Matrix3::<f64>::zeros(); self.layers];
        for bond in &self.bonds {
            let mut xi = bond.xi;
            if self.period_z_m.is_none() {
                xi[2] = 0.0;
            }
            let s = xi * xi.transpose() * bond.k;
            per_layer[bond.from] += s;
            per_layer[bond.to] += s;
        }
        per_layer
            .iter()
            .map(|s| s.symmetric_eigenvalues().max())
            .fold(0.0, f64::max)
    }

    /// ω_max: the certified upper bound of sup_k λ_max(H(k)) by branch and bound over the zone
    /// (module docs). Deterministic: cells are evaluated in parallel but kept in a fixed order.
    pub fn omega_max(&self) -> DispersionOmega {
        let a = self.spacing_m;
        let kmax = std::f64::consts::PI / a;
        // H(−k) is the complex conjugate of H(k) (same spectrum): kx ≥ 0 suffices.
        let mut lo = [0.0, -kmax, 0.0];
        let mut hi = [kmax, kmax, 0.0];
        let mut counts = [FIRST_GRID, 2 * FIRST_GRID, 1];
        if let Some(l) = self.period_z_m {
            let kz = std::f64::consts::PI / l;
            lo[2] = -kz;
            hi[2] = kz;
            counts[2] = 4;
        }
        let dims = if self.period_z_m.is_some() { 3 } else { 2 };
        let curvature = self.curvature_bound();
        // A cell: centre and half-widths.
        let mut cells: Vec<Cell> = Vec::new();
        let half: [f64; 3] = std::array::from_fn(|d| (hi[d] - lo[d]) / (2.0 * counts[d] as f64));
        for ix in 0..counts[0] {
            for iy in 0..counts[1] {
                for iz in 0..counts[2] {
                    let idx = [ix, iy, iz];
                    let centre = std::array::from_fn(|d| lo[d] + (2 * idx[d] + 1) as f64 * half[d]);
                    cells.push(Cell { centre, half });
                }
            }
        }
        let mut best = f64::NEG_INFINITY;
        let mut best_k = [0.0; 3];
        let mut evaluations = 0;
        let mut upper = f64::INFINITY;
        while !cells.is_empty() {
            let values: Vec<f64> = cells
                .par_iter()
                .map(|c| self.lambda_max(c.centre))
                .collect();
            evaluations += cells.len();
            for (c, &v) in cells.iter().zip(&values) {
                if v > best {
                    best = v;
                    best_k = c.centre;
                }
            }
            // Keep the cells that may hold the maximiser, with their bounds.
            let alive: Vec<(Cell, f64)> = cells
                .iter()
                .zip(&values)
                .map(|(c, &v)| (*c, v + 0.5 * curvature * c.radius2(dims)))
                .filter(|&(_, ub)| ub >= best)
                .collect();
            upper = alive.iter().map(|&(_, ub)| ub).fold(best, f64::max);
            // Stop when the bound is tight, or before a split would pass the cap (`upper` is an upper
            // bound at every round, so stopping early only loosens it).
            let next = alive.len() << dims;
            if upper <= best * (1.0 + REL_GAP) || evaluations + next > MAX_EVALUATIONS {
                break;
            }
            cells = alive.iter().flat_map(|&(c, _)| c.split(dims)).collect();
        }
        DispersionOmega {
            omega_max_rad_s: upper.max(0.0).sqrt(),
            omega_found_rad_s: best.max(0.0).sqrt(),
            k_at_max: best_k,
            evaluations,
        }
    }
}

/// ω_max of `body` from the dispersion relation of its slab.
pub fn omega_max(body: &Body) -> DispersionOmega {
    Slab::of(body).omega_max()
}
