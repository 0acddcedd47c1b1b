//! A plate's final damage field as the scorecard reads it (one entry per node, from `damage.csv`), and
//! the measures the statements are decided on: damaged areas at a threshold φ_c, the ring test of the
//! top face and the 4-fold symmetry of the bottom face.
//!
//! The areas follow docs/MODEL.md §7 [D12] exactly as `sim::observe` computes them (centre r < R − 2δ, edge
//! r ≥ R − 2δ, edge slice r > R − 2δ in angular bins of arc length a at R − δ, each cell the maximum
//! φ of its nodes), but from the stored field, so a run can be scored again at another threshold
//! without running it again. The end-to-end test checks that both agree at the run's own threshold.

use serde::{Deserialize, Serialize};

/// Relative tolerance of lattice-unit radius comparisons (the lattice's own, docs/MODEL.md §1).
const RADIUS_TOL: f64 = 1e-9;

/// One node of a plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// In-plane lattice coordinates (x = i·a, y = j·a; the plate axis at i = j = 0).
    pub i: i32,
    /// In-plane lattice index along y (see `i`).
    pub j: i32,
    /// Layer k (0 = bottom face).
    pub layer: usize,
    /// Damage φ (docs/MODEL.md §7).
    pub damage: f64,
}

/// What the measures read of a plate's damage: its two faces node by node and its edge slice cell by
/// cell. Built from every node (`damage.csv`, [`Field::from_nodes`]) or from the grids of one frame of
/// `frames.bin` (the top and bottom layers one cell per node, the edge slice as the run drew it), which
/// is what lets a run be read at any of its sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Lattice spacing a (m).
    pub spacing_m: f64,
    /// Plate radius R (m).
    pub radius_m: f64,
    /// Horizon δ (m).
    pub horizon_m: f64,
    /// The top layer's nodes (layer = top).
    pub top: Vec<Node>,
    /// The bottom layer's nodes (layer 0).
    pub bottom: Vec<Node>,
    /// The edge slice's cells (angular bin × layer), each the largest φ of its nodes; NaN for a cell
    /// without nodes.
    pub edge_cells: Vec<f64>,
}

/// Damaged areas at one threshold (mm²), as in docs/MODEL.md §7.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Areas {
    /// Threshold φ_c.
    pub threshold: f64,
    /// Top face (impacted), all of it.
    pub top_mm2: f64,
    /// Top face, r < R − 2δ.
    pub top_centre_mm2: f64,
    /// Bottom face, all of it.
    pub bottom_mm2: f64,
    /// Bottom face, r < R − 2δ.
    pub bottom_centre_mm2: f64,
    /// Edge slice (unrolled ring r > R − 2δ, angle × layer).
    pub edge_mm2: f64,
}

impl Field {
    fn r_lattice(n: &Node) -> f64 {
        f64::from(n.i * n.i + n.j * n.j).sqrt()
    }

    /// R − 2δ in lattice units.
    fn edge_limit(&self) -> f64 {
        (self.radius_m - 2.0 * self.horizon_m) / self.spacing_m
    }

    /// The field of a plate with `n_layers` node layers from every node: the faces are layers 0 and
    /// `n_layers − 1`, the edge slice the nodes with r > R − 2δ in angular bins of arc length a at
    /// R − δ, exactly as `sim::observe` bins them.
    pub fn from_nodes(
        spacing_m: f64,
        radius_m: f64,
        horizon_m: f64,
        n_layers: usize,
        nodes: &[Node],
    ) -> Field {
        let mut f = Field {
            spacing_m,
            radius_m,
            horizon_m,
            top: Vec::new(),
            bottom: Vec::new(),
            edge_cells: Vec::new(),
        };
        let top = n_layers.saturating_sub(1);
        let limit = f.edge_limit();
        let bins = (std::f64::consts::TAU * (radius_m - horizon_m) / spacing_m)
            .round()
            .max(1.0) as usize;
        let mut cells = vec![f64::NAN; bins * n_layers];
        for n in nodes {
            if Self::r_lattice(n) > limit + RADIUS_TOL {
                let theta = f64::from(n.j)
                    .atan2(f64::from(n.i))
                    .rem_euclid(std::f64::consts::TAU);
                let bin =
                    ((theta / std::f64::consts::TAU * bins as f64).floor() as usize).min(bins - 1);
                let cell = &mut cells[n.layer * bins + bin];
                *cell = if cell.is_nan() {
                    n.damage
                } else {
                    cell.max(n.damage)
                };
            }
            if n.layer == top {
                f.top.push(*n);
            }
            if n.layer == 0 {
                f.bottom.push(*n);
            }
        }
        f.edge_cells = cells;
        f
    }

    /// Damaged areas at threshold `phi_c`; at 0 the geometric maxima (φ ≥ 0 everywhere: every cell of
    /// every region counted).
    pub fn areas(&self, phi_c: f64) -> Areas {
        let a2 = (self.spacing_m * 1e3).powi(2);
        let limit = self.edge_limit();
        let face = |nodes: &[Node]| {
            let (mut all, mut centre) = (0.0, 0.0);
            for n in nodes.iter().filter(|n| n.damage >= phi_c) {
                all += a2;
                if Self::r_lattice(n) < limit - RADIUS_TOL {
                    centre += a2;
                }
            }
            (all, centre)
        };
        let (top_mm2, top_centre_mm2) = face(&self.top);
        let (bottom_mm2, bottom_centre_mm2) = face(&self.bottom);
        Areas {
            threshold: phi_c,
            top_mm2,
            top_centre_mm2,
            bottom_mm2,
            bottom_centre_mm2,
            edge_mm2: a2 * self.edge_cells.iter().filter(|&&v| v >= phi_c).count() as f64,
        }
    }

    /// Mean φ of the top-face nodes with `r_lo ≤ r < r_hi` (m); NaN when there are none.
    pub fn top_mean(&self, r_lo: f64, r_hi: f64) -> f64 {
        let (lo, hi) = (r_lo / self.spacing_m, r_hi / self.spacing_m);
        let (mut sum, mut n) = (0.0, 0usize);
        for node in &self.top {
            let r = Self::r_lattice(node);
            if r >= lo - RADIUS_TOL && r < hi - RADIUS_TOL {
                sum += node.damage;
                n += 1;
            }
        }
        if n == 0 {
            f64::NAN
        } else {
            sum / n as f64
        }
    }

    /// The ring test of the top face: mean φ under the contact patch (r < Rp/2) and in the annulus
    /// around it (Rp/2 ≤ r < Rp), `rp_m` the ball's radius.
    pub fn ring(&self, rp_m: f64) -> Ring {
        Ring {
            patch_mean: self.top_mean(0.0, 0.5 * rp_m),
            annulus_mean: self.top_mean(0.5 * rp_m, rp_m),
        }
    }

    /// The symmetry test of the bottom face's central damage (φ ≥ φ_c, r < R − 2δ).
    pub fn bottom_symmetry(&self, phi_c: f64) -> Symmetry {
        let limit = self.edge_limit();
        let set: std::collections::BTreeSet<(i32, i32)> = self
            .bottom
            .iter()
            .filter(|n| n.damage >= phi_c && Self::r_lattice(n) < limit - RADIUS_TOL)
            .map(|n| (n.i, n.j))
            .collect();
        // The seven non-identity operations of the square's symmetry group D4.
        type Op = fn(i32, i32) -> (i32, i32);
        let ops: [Op; 7] = [
            |i, j| (-j, i),
            |i, j| (-i, -j),
            |i, j| (j, -i),
            |i, j| (-i, j),
            |i, j| (i, -j),
            |i, j| (j, i),
            |i, j| (-j, -i),
        ];
        let min_jaccard = if set.is_empty() {
            0.0
        } else {
            ops.iter()
                .map(|op| {
                    let common = set
                        .iter()
                        .filter(|&&(i, j)| set.contains(&op(i, j)))
                        .count();
                    // |S ∩ gS| / |S ∪ gS|, with |gS| = |S|.
                    common as f64 / (2 * set.len() - common) as f64
                })
                .fold(1.0, f64::min)
        };
        // Radial reach of the damage in 16 angular sectors: arms make it uneven.
        let mut reach = [0.0f64; 16];
        for &(i, j) in &set {
            let theta = f64::from(j)
                .atan2(f64::from(i))
                .rem_euclid(std::f64::consts::TAU);
            let s = ((theta / std::f64::consts::TAU * 16.0 + 0.5).floor() as usize) % 16;
            reach[s] = reach[s].max(f64::from(i * i + j * j).sqrt());
        }
        let max = reach.iter().copied().fold(0.0, f64::max);
        let min = reach.iter().copied().fold(f64::INFINITY, f64::min);
        Symmetry {
            nodes: set.len(),
            min_jaccard,
            reach_ratio: if min > 0.0 { max / min } else { f64::INFINITY },
        }
    }
}

/// Mean top-face damage under the contact patch and around it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ring {
    /// Mean φ of the top-face nodes with r < Rp/2 (NaN without nodes).
    #[serde(with = "super::json::nan_as_null")]
    pub patch_mean: f64,
    /// Mean φ of the top-face nodes with Rp/2 ≤ r < Rp (NaN without nodes).
    #[serde(with = "super::json::nan_as_null")]
    pub annulus_mean: f64,
}

/// How symmetric and how star-shaped the bottom face's central damage is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Symmetry {
    /// Damaged central bottom nodes.
    pub nodes: usize,
    /// Smallest Jaccard overlap |S ∩ gS| / |S ∪ gS| over the 7 non-identity operations g of D4.
    pub min_jaccard: f64,
    /// Largest over smallest radial reach of the damage in 16 angular sectors (∞ when a sector is
    /// empty).
    #[serde(with = "super::json::infinite_as_null")]
    pub reach_ratio: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2-layer plate of R = 10a, δ = 2a (a = 1 mm): centre r < 6a.
    fn plate(damage: impl Fn(i32, i32, usize) -> f64) -> Field {
        plate_of(10, damage)
    }

    /// A 2-layer plate of R = `r` a, δ = 2a (a = 1 mm).
    fn plate_of(r: i32, damage: impl Fn(i32, i32, usize) -> f64) -> Field {
        let mut nodes = Vec::new();
        for layer in 0..2 {
            for j in -r..=r {
                for i in -r..=r {
                    if i * i + j * j <= r * r {
                        nodes.push(Node {
                            i,
                            j,
                            layer,
                            damage: damage(i, j, layer),
                        });
                    }
                }
            }
        }
        Field::from_nodes(1e-3, f64::from(r) * 1e-3, 2e-3, 2, &nodes)
    }

    #[test]
    fn areas_split_centre_and_edge() {
        // Bottom: the 5 nodes of a plus at the centre; top: one node at r = 8a (edge region).
        let f = plate(|i, j, l| match l {
            0 if i.abs() + j.abs() <= 1 => 1.0,
            1 if (i, j) == (8, 0) => 0.5,
            _ => 0.0,
        });
        let a = f.areas(0.3);
        assert_eq!((a.bottom_mm2, a.bottom_centre_mm2), (5.0, 5.0));
        assert_eq!((a.top_mm2, a.top_centre_mm2), (1.0, 0.0));
        assert_eq!(a.edge_mm2, 1.0);
        // At φ_c = 0.6 the top node no longer counts.
        assert_eq!(f.areas(0.6).top_mm2, 0.0);
        // The geometric maxima: every node of a face (π r² ≈ 317 nodes of a = 1 mm at r = 10a), every
        // edge cell (bins round(2π(R − δ)/a) = 50 × 2 layers, each holding a node at this size).
        let max = f.areas(0.0);
        assert_eq!(max.top_mm2, f.top.len() as f64);
        assert_eq!(max.top_mm2, 317.0);
        assert_eq!(max.edge_mm2, 100.0);
    }

    #[test]
    fn a_ring_and_a_hole_are_told_apart() {
        let ring = plate(|i, j, l| {
            let r = f64::from(i * i + j * j).sqrt();
            if l == 1 && (3.0..5.0).contains(&r) {
                1.0
            } else {
                0.0
            }
        });
        let r = ring.ring(5e-3);
        assert!(r.patch_mean < r.annulus_mean, "{r:?}");
        let hole = plate(|i, j, l| {
            if l == 1 && i * i + j * j < 9 {
                1.0
            } else {
                0.0
            }
        });
        let h = hole.ring(5e-3);
        assert!(h.patch_mean > h.annulus_mean, "{h:?}");
    }

    #[test]
    fn a_diagonal_cross_is_symmetric_and_star_shaped() {
        let cross = plate(|i, j, l| {
            if l == 0 && i.abs() == j.abs() && i.abs() <= 4 {
                1.0
            } else {
                0.0
            }
        });
        let s = cross.bottom_symmetry(0.3);
        assert_eq!(s.nodes, 17);
        assert_eq!(s.min_jaccard, 1.0);
        assert!(s.reach_ratio.is_infinite());
        // A disc (r ≤ 12a on a plate of R = 20a) is symmetric but has no arms.
        let disc = plate_of(20, |i, j, l| {
            if l == 0 && i * i + j * j <= 144 {
                1.0
            } else {
                0.0
            }
        });
        let d = disc.bottom_symmetry(0.3);
        assert_eq!(d.min_jaccard, 1.0);
        assert!(d.reach_ratio < 1.25, "{d:?}");
        // One arm only breaks the symmetry.
        let arm = plate(|i, j, l| {
            if l == 0 && i == j && (0..=4).contains(&i) {
                1.0
            } else {
                0.0
            }
        });
        assert!(arm.bottom_symmetry(0.3).min_jaccard < 0.5);
    }
}
