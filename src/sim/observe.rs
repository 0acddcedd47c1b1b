//! Observables (docs/MODEL.md §7): damage, damaged areas per face and edge slice, delamination, the energy
//! budget, and the projectile's state, packed into `Sample`s and `Snapshot`s. Read-only on the run.

use rayon::prelude::*;

use super::Simulation;
use crate::model::bonds::Group;
use crate::model::lattice::{Shape, RADIUS_TOL};
use crate::model::material::FamilyKind;
use crate::model::Body;
use crate::snapshot::{DamageAreas, EnergyBudget, Grid, ProjectileSample, Sample, Snapshot};

/// Damage φ_i = 1 − intact/initial bonds of every node (Eq. 8/15; no ν weighting).
pub fn damage(sim: &Simulation) -> Vec<f64> {
    sim.body
        .bonds
        .initial_count
        .iter()
        .zip(&sim.state.intact_count)
        .map(|(&n0, &n)| {
            if n0 == 0 {
                0.0
            } else {
                1.0 - f64::from(n) / f64::from(n0)
            }
        })
        .collect()
}

/// Elastic energy of the intact bonds, Σ_bonds ½ c ν s² ‖ξ‖ V² (J), each bond once. Accumulated per
/// first node of each bond and then summed in node order within each group, so the value does not
/// depend on the thread count.
pub fn strain_energy(sim: &Simulation) -> f64 {
    let b = &sim.body.bonds;
    let per_group: Vec<f64> = sim.install(|| {
        b.groups
            .par_iter()
            .map(|g| {
                let mut acc = vec![0.0; (g.nodes.1 - g.nodes.0) as usize];
                group_strain(sim, g, &mut acc);
                acc.iter().sum::<f64>()
            })
            .collect()
    });
    per_group.iter().sum()
}

super::isa::dispatch! {
    /// acc += ½ c ν s² ‖ξ‖ V² of one group's intact bonds, per first node (acc indexed from the
    /// group's first node), with the widest vector instructions the CPU has (`sim::isa`, the bond
    /// kernel's choice).
    fn group_strain(sim: &Simulation, g: &Group, acc: &mut [f64]) -> () => group_strain_isa
}

/// `group_strain` for instruction set `ISA` (the loop is the same; the copy it is inlined into
/// decides the instructions).
#[inline(always)]
fn group_strain_isa<const ISA: u8>(sim: &Simulation, g: &Group, acc: &mut [f64]) {
    let b = &sim.body.bonds;
    let st = &sim.state;
    let v = sim.body.node_volume_m3;
    let pos = [&st.pos[0][..], &st.pos[1][..], &st.pos[2][..]];
    let n0 = g.nodes.0 as usize;
    for run in &b.runs[g.runs.0 as usize..g.runs.1 as usize] {
        let sten = &b.stencils[run.stencil as usize];
        let c = b.families[run.family as usize].micromodulus * sten.nu;
        let (i, j, n) = (run.node as usize, run.nbr as usize, run.len as usize);
        let bond = run.bond as usize;
        run_strain_plain(
            0.5 * c * sten.len * v * v,
            std::array::from_fn(|c| f64::from(run.wrap[c]) * st.box_m[c]),
            (sten.len, sten.inv_len),
            pos.map(|p| &p[i..i + n]),
            pos.map(|p| &p[j..j + n]),
            &st.intact[bond..bond + n],
            &mut acc[i - n0..i - n0 + n],
        );
    }
}

/// acc_t += k s² over one run's intact bonds (separate slices so that the loop vectorises).
#[inline(always)]
fn run_strain_plain(
    k: f64,
    shift: [f64; 3],
    (l, inv_l): (f64, f64),
    xi: [&[f64]; 3],
    xj: [&[f64]; 3],
    intact: &[u8],
    acc: &mut [f64],
) {
    let n = acc.len();
    let (xi0, xi1, xi2) = (&xi[0][..n], &xi[1][..n], &xi[2][..n]);
    let (xj0, xj1, xj2) = (&xj[0][..n], &xj[1][..n], &xj[2][..n]);
    let intact = &intact[..n];
    for t in 0..n {
        let dx = xj0[t] - xi0[t] + shift[0];
        let dy = xj1[t] - xi1[t] + shift[1];
        let dz = xj2[t] - xi2[t] + shift[2];
        let s = ((dx * dx + dy * dy + dz * dz).sqrt() - l) * inv_l;
        acc[t] += if intact[t] != 0 { k * s * s } else { 0.0 };
    }
}

/// Kinetic energy of the plate, Σ ½ ρ V |v|² (J).
pub fn plate_kinetic_energy(sim: &Simulation) -> f64 {
    let m = sim.body.constants.density_kg_m3() * sim.body.node_volume_m3;
    let v = &sim.state.vel;
    (0..sim.body.nodes())
        .map(|i| 0.5 * m * (v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i]))
        .sum()
}

/// Energy stored in the penalty indenter and the short-range springs (J).
pub fn contact_energy(sim: &Simulation) -> f64 {
    let pos = [
        &sim.state.pos[0][..],
        &sim.state.pos[1][..],
        &sim.state.pos[2][..],
    ];
    let mut e = 0.0;
    if let Some(s) = sim
        .sphere
        .as_ref()
        .filter(|s| s.contact == crate::config::ContactLaw::Penalty)
    {
        for i in 0..sim.body.nodes() {
            if let Some((_, w)) = s.penalty_force([pos[0][i], pos[1][i], pos[2][i]]) {
                e += w;
            }
        }
    }
    if let Some((params, list)) = sim.contact() {
        // Fixed chunks summed in order: the same value for any thread count.
        let n = sim.body.nodes();
        // Quiet nodes (from the evaluation at these positions) skip their intact bonds, which cannot touch.
        let quiet = sim.quiet_nodes();
        let chunks: Vec<f64> = sim.install(|| {
            (0..n.div_ceil(1024))
                .into_par_iter()
                .map(|c| {
                    (c * 1024..((c + 1) * 1024).min(n))
                        .map(|i| {
                            let q = quiet.is_some_and(|q| q[i]);
                            list.energy(params, pos, sim.body.node_volume_m3, i, q)
                        })
                        .sum::<f64>()
                })
                .collect()
        });
        e += chunks.iter().sum::<f64>();
    }
    e
}

/// The full energy budget of docs/MODEL.md §7.
pub fn energy_budget(sim: &Simulation) -> EnergyBudget {
    let mut e = EnergyBudget {
        projectile_kinetic_initial: sim.initial_kinetic_j(),
        projectile_kinetic: sim.sphere.as_ref().map_or(0.0, |s| s.kinetic_energy()),
        plate_kinetic: plate_kinetic_energy(sim),
        strain: strain_energy(sim),
        broken_bonds: sim.broken_energy_j(),
        damping: sim.damping_energy_j(),
        contact: contact_energy(sim),
        balance_error: 0.0,
    };
    e.balance_error = e.projectile_kinetic_initial
        - (e.projectile_kinetic
            + e.plate_kinetic
            + e.strain
            + e.broken_bonds
            + e.damping
            + e.contact);
    e
}

/// The projectile's state (zeros when the scenario has none).
pub fn projectile_sample(sim: &Simulation) -> ProjectileSample {
    let Some(s) = sim.sphere.as_ref() else {
        return ProjectileSample::default();
    };
    ProjectileSample {
        z_m: s.center[2],
        vz_m_s: s.vel[2],
        contact_force_n: s.force[2],
        in_contact: s.in_contact,
        perforated: s.center[2] < 0.0,
        rebounded: s.vel[2] > 0.0 && !s.in_contact,
    }
}

/// Which region of a face a node belongs to: centre r < R − 2δ, edge r ≥ R − 2δ (docs/MODEL.md [D12]).
fn is_edge_region(body: &Body, node: usize) -> bool {
    match body.lattice.shape {
        Shape::Plate { radius_m, .. } => {
            let limit = (radius_m - 2.0 * body.horizon_m) / body.lattice.spacing_m;
            body.lattice.radius_lattice(node) >= limit - RADIUS_TOL
        }
        Shape::Block { .. } => false,
    }
}

/// Which nodes the damaged areas read, found once per body (`Simulation` keeps it): the nodes of the
/// top and bottom faces with their region, and the cell of the edge slice of every node in it.
#[derive(Debug, Clone)]
pub struct Regions {
    /// Face nodes, ascending: (node, [`TOP`] | [`BOTTOM`] | [`EDGE`] flags).
    faces: Vec<(u32, u8)>,
    /// Edge-slice nodes, ascending: (node, cell = layer · bins + bin).
    edge: Vec<(u32, u32)>,
    /// The interlayer runs (indices into `BondSet::runs`), with the count slot of their first node
    /// (0: the bond goes down, 2: up) and of their neighbour.
    interlayer_runs: Vec<(u32, usize, usize)>,
    /// Per node, [bonds down, 0, bonds up, 0]: the totals of [`interlayer_counts`], which do not
    /// change during a run (empty for isotropic bodies).
    interlayer_totals: Vec<[u32; 4]>,
}

const TOP: u8 = 1;
const BOTTOM: u8 = 2;
const EDGE: u8 = 4;

impl Regions {
    /// The regions of `body`'s nodes (docs/MODEL.md [D12], §7).
    pub fn of(body: &Body) -> Regions {
        let top = body.lattice.n_layers - 1;
        let bins = edge_bins(body);
        let mut r = Regions {
            faces: Vec::new(),
            edge: Vec::new(),
            interlayer_runs: Vec::new(),
            interlayer_totals: Vec::new(),
        };
        for i in 0..body.nodes() {
            let layer = body.lattice.layer(i);
            if layer == top || layer == 0 {
                let mut flags = 0;
                if layer == top {
                    flags |= TOP;
                }
                if layer == 0 {
                    flags |= BOTTOM;
                }
                if is_edge_region(body, i) {
                    flags |= EDGE;
                }
                r.faces.push((i as u32, flags));
            }
            if let Some(bin) = edge_bin(body, i) {
                r.edge.push((i as u32, (layer * bins + bin) as u32));
            }
        }
        let b = &body.bonds;
        for (k, run) in b.runs.iter().enumerate() {
            if b.families[run.family as usize].kind != FamilyKind::Interlayer {
                continue;
            }
            // The first node sees the bond below (dk < 0) or above; the neighbour sees it the other way.
            let dk = b.stencils[run.stencil as usize].d[2];
            let (slot_i, slot_j) = if dk < 0 { (0, 2) } else { (2, 0) };
            if r.interlayer_totals.is_empty() {
                r.interlayer_totals = vec![[0u32; 4]; body.nodes()];
            }
            for t in 0..run.len as usize {
                r.interlayer_totals[run.node as usize + t][slot_i] += 1;
                r.interlayer_totals[run.nbr as usize + t][slot_j] += 1;
            }
            r.interlayer_runs.push((k as u32, slot_i, slot_j));
        }
        r
    }
}

/// Damaged areas of the top and bottom faces and the edge slice at threshold `phi_c`.
pub fn damage_areas(sim: &Simulation, phi: &[f64], phi_c: f64) -> DamageAreas {
    let body = &sim.body;
    let regions = sim.regions();
    let a2_mm2 = (body.lattice.spacing_m * 1e3).powi(2);
    let mut d = DamageAreas {
        threshold: phi_c,
        ..DamageAreas::default()
    };
    for &(i, flags) in &regions.faces {
        let f = phi[i as usize];
        let edge = flags & EDGE != 0;
        let hit = if f >= phi_c { a2_mm2 } else { 0.0 };
        if flags & TOP != 0 {
            d.top_area_mm2 += hit;
            d.top_damage_sum_mm2 += a2_mm2 * f;
            if edge {
                d.top_edge_area_mm2 += hit;
            } else {
                d.top_centre_area_mm2 += hit;
            }
        }
        if flags & BOTTOM != 0 {
            d.bottom_area_mm2 += hit;
            d.bottom_damage_sum_mm2 += a2_mm2 * f;
            if edge {
                d.bottom_edge_area_mm2 += hit;
            } else {
                d.bottom_centre_area_mm2 += hit;
            }
        }
    }
    let edge = edge_slice_of(body, regions, phi);
    d.edge_area_mm2 = a2_mm2
        * edge
            .values
            .iter()
            .filter(|v| v.is_finite() && f64::from(**v) >= phi_c)
            .count() as f64;
    let directed = body.bonds.directed.max(1) as f64;
    d.broken_bond_fraction = sim.broken_bonds() as f64 / directed;
    d
}

/// One time-series sample of the run's current state.
pub fn sample(sim: &Simulation) -> Sample {
    let phi = damage(sim);
    Sample {
        t_s: sim.time_s(),
        projectile: projectile_sample(sim),
        damage: damage_areas(sim, &phi, sim.scenario.spec.output.damage_threshold),
        energy: energy_budget(sim),
    }
}

/// Grid of one layer's damage, one cell per node, x right and y up.
pub fn layer_grid(body: &Body, values: &[f64], layer: usize) -> Grid {
    let lat = &body.lattice;
    let a = lat.spacing_m;
    let (i_lo, i_hi, j_lo, j_hi) = in_plane_bounds(body);
    let w = (i_hi - i_lo + 1) as usize;
    let h = (j_hi - j_lo + 1) as usize;
    let mut g = Grid::empty(w, h, a, a);
    g.origin_x = lat.position[0][0] - f64::from(lat.ijk[0][0] - i_lo) * a;
    g.origin_y = lat.position[0][1] - f64::from(lat.ijk[0][1] - j_lo) * a;
    for row in lat.rows.iter().filter(|r| r.k as usize == layer) {
        for i in row.i_min..=row.i_max {
            let node = row.first as usize + (i - row.i_min) as usize;
            g.values[(row.j - j_lo) as usize * w + (i - i_lo) as usize] = values[node] as f32;
        }
    }
    g
}

fn in_plane_bounds(body: &Body) -> (i32, i32, i32, i32) {
    let rows = &body.lattice.rows;
    let i_lo = rows.iter().map(|r| r.i_min).min().unwrap_or(0);
    let i_hi = rows.iter().map(|r| r.i_max).max().unwrap_or(0);
    let j_lo = rows.iter().map(|r| r.j).min().unwrap_or(0);
    let j_hi = rows.iter().map(|r| r.j).max().unwrap_or(0);
    (i_lo, i_hi, j_lo, j_hi)
}

/// Number of angular bins of the edge slice: arc length a at radius R − δ (docs/MODEL.md §7).
pub fn edge_bins(body: &Body) -> usize {
    match body.lattice.shape {
        Shape::Plate { radius_m, .. } => ((2.0 * std::f64::consts::PI * (radius_m - body.horizon_m)
            / body.lattice.spacing_m)
            .round() as usize)
            .max(1),
        Shape::Block { .. } => 0,
    }
}

/// Angular bin of a node of the edge slice, or `None` when the node is not in it (r ≤ R − 2δ).
pub fn edge_bin(body: &Body, node: usize) -> Option<usize> {
    let Shape::Plate { radius_m, .. } = body.lattice.shape else {
        return None;
    };
    let limit = (radius_m - 2.0 * body.horizon_m) / body.lattice.spacing_m;
    if body.lattice.radius_lattice(node) <= limit + RADIUS_TOL {
        return None;
    }
    let [i, j, _] = body.lattice.ijk[node];
    let theta = f64::from(j)
        .atan2(f64::from(i))
        .rem_euclid(std::f64::consts::TAU);
    let n = edge_bins(body);
    Some(((theta / std::f64::consts::TAU * n as f64).floor() as usize).min(n - 1))
}

/// Unrolled edge slice: angle bins × layers, each cell the maximum φ of its nodes.
pub fn edge_slice(body: &Body, phi: &[f64]) -> Grid {
    edge_slice_of(body, &Regions::of(body), phi)
}

/// [`edge_slice`] with the body's regions already found.
pub(crate) fn edge_slice_of(body: &Body, regions: &Regions, phi: &[f64]) -> Grid {
    let n = edge_bins(body);
    let layers = body.lattice.n_layers;
    let a = body.lattice.spacing_m;
    let mut g = Grid::empty(n, if n == 0 { 0 } else { layers }, a, a);
    if n == 0 {
        return g;
    }
    g.origin_x = 0.5 * std::f64::consts::TAU / n as f64;
    g.origin_y = 0.5 * a;
    for &(node, cell) in &regions.edge {
        let f = phi[node as usize];
        let cell = &mut g.values[cell as usize];
        *cell = if cell.is_nan() {
            f as f32
        } else {
            cell.max(f as f32)
        };
    }
    g
}

/// Diametral cross-section y = 0 (j = 0): columns x, rows layers.
pub fn cross_section(body: &Body, phi: &[f64]) -> Grid {
    let lat = &body.lattice;
    let (i_lo, i_hi, j_lo, j_hi) = in_plane_bounds(body);
    let j_mid = (j_lo + j_hi).div_euclid(2);
    let w = (i_hi - i_lo + 1) as usize;
    let mut g = Grid::empty(w, lat.n_layers, lat.spacing_m, lat.spacing_m);
    g.origin_x = f64::from(i_lo) * lat.spacing_m;
    g.origin_y = 0.5 * lat.spacing_m;
    for row in lat.rows.iter().filter(|r| r.j == j_mid) {
        for i in row.i_min..=row.i_max {
            let node = row.first as usize + (i - row.i_min) as usize;
            g.values[row.k as usize * w + (i - i_lo) as usize] = phi[node] as f32;
        }
    }
    g
}

/// Per-node interlayer bond counts: (total below, broken below, total above, broken above); the totals
/// come from the run's regions (found once), the broken counts from the runs that have a broken bond.
pub fn interlayer_counts(sim: &Simulation) -> Vec<[u32; 4]> {
    let b = &sim.body.bonds;
    let regions = sim.regions();
    let mut out = regions.interlayer_totals.clone();
    if out.is_empty() {
        return vec![[0u32; 4]; sim.body.nodes()];
    }
    for &(k, slot_i, slot_j) in &regions.interlayer_runs {
        let run = &b.runs[k as usize];
        let intact = &sim.state.intact[run.bond as usize..(run.bond + run.len) as usize];
        // Most runs have no broken bond: one fast scan finds them.
        if !intact.contains(&0) {
            continue;
        }
        for (t, _) in intact.iter().enumerate().filter(|(_, &x)| x == 0) {
            out[run.node as usize + t][slot_i + 1] += 1;
            out[run.nbr as usize + t][slot_j + 1] += 1;
        }
    }
    out
}

/// Delamination per node: fraction of its interlayer bonds to the layer below / above that are broken
/// (0 where it has none).
pub fn delamination_fractions(counts: &[[u32; 4]]) -> (Vec<f64>, Vec<f64>) {
    let frac = |total: u32, broken: u32| {
        if total == 0 {
            0.0
        } else {
            f64::from(broken) / f64::from(total)
        }
    };
    counts
        .iter()
        .map(|c| (frac(c[0], c[1]), frac(c[2], c[3])))
        .unzip()
}

/// Delamination maps per interface k|k+1 (bottom first): per column, the broken fraction of the bonds
/// crossing that interface from both of its nodes; and the delaminated area (mm²) at `phi_c`.
pub fn delamination_maps(sim: &Simulation, phi_c: f64) -> (Vec<Grid>, Vec<f64>) {
    let body = &sim.body;
    if body.ply_steps.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let counts = interlayer_counts(sim);
    let lat = &body.lattice;
    let a2_mm2 = (lat.spacing_m * 1e3).powi(2);
    let mut grids = Vec::new();
    let mut areas = Vec::new();
    for k in 0..lat.n_layers.saturating_sub(1) {
        let mut frac = vec![f64::NAN; body.nodes()];
        for row in lat.rows.iter().filter(|r| r.k as usize == k) {
            for i in row.i_min..=row.i_max {
                let lower = row.first as usize + (i - row.i_min) as usize;
                let Some(upper) = lat.node_at(i, row.j, row.k + 1) else {
                    continue;
                };
                let total = counts[lower][2] + counts[upper][0];
                let broken = counts[lower][3] + counts[upper][1];
                frac[lower] = if total == 0 {
                    0.0
                } else {
                    f64::from(broken) / f64::from(total)
                };
            }
        }
        let g = layer_grid(body, &frac, k);
        areas.push(
            a2_mm2
                * g.values
                    .iter()
                    .filter(|v| v.is_finite() && f64::from(**v) >= phi_c)
                    .count() as f64,
        );
        grids.push(g);
    }
    (grids, areas)
}

/// Directed broken bonds per family kind (twice the broken bonds), over the kinds present in the body.
pub fn broken_by_family(sim: &Simulation) -> Vec<(FamilyKind, u64)> {
    let b = &sim.body.bonds;
    let mut counts: Vec<(FamilyKind, u64)> = Vec::new();
    for run in &b.runs {
        let kind = b.families[run.family as usize].kind;
        let broken = sim.state.intact[run.bond as usize..(run.bond + run.len) as usize]
            .iter()
            .filter(|&&x| x == 0)
            .count() as u64
            * 2;
        match counts.iter_mut().find(|(k, _)| *k == kind) {
            Some(e) => e.1 += broken,
            None => counts.push((kind, broken)),
        }
    }
    counts.sort_by_key(|(k, _)| FamilyKind::ALL.iter().position(|x| x == k));
    counts
}

/// A full snapshot of the run: the latest sample, `history`, and every map.
pub fn snapshot(sim: &Simulation, run_id: u64, history: &[Sample]) -> Snapshot {
    let body = &sim.body;
    let phi = damage(sim);
    let current = history
        .last()
        .copied()
        .filter(|s| s.t_s == sim.time_s())
        .unwrap_or_else(|| sample(sim));
    let phi_c = sim.scenario.spec.output.damage_threshold;
    let (delamination, delamination_mm2) = delamination_maps(sim, phi_c);
    Snapshot {
        run_id,
        step: sim.step_count(),
        time_s: sim.time_s(),
        end_time_s: sim.end_time_s(),
        dt_s: sim.dt_s(),
        finished: sim.is_finished(),
        current,
        history: history.to_vec(),
        top: layer_grid(body, &phi, body.lattice.n_layers - 1),
        bottom: layer_grid(body, &phi, 0),
        edge: edge_slice_of(body, sim.regions(), &phi),
        cross_section: cross_section(body, &phi),
        delamination,
        delamination_mm2,
    }
}
