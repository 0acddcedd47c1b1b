//! Range checks and default resolution. Each check names the field, the value and the allowed range.

use super::text::num;
use super::{
    ConfigError, GeometryKind, GeometrySpec, IsotropicSpec, LaminateSpec, MaterialSpec, PresetFile,
    PresetInput, Source,
};

/// Tolerance for "this length is a whole number of lattice spacings".
const LATTICE_FIT_TOL: f64 = 1e-6;
/// Largest node count accepted (memory guard: about 1 KiB per node with bonds).
const MAX_NODES: f64 = 4.0e6;

struct Checker<'a> {
    source: &'a Source,
}

impl Checker<'_> {
    /// `lo < value ≤ hi` (or `lo ≤ value` when `lo_inclusive`).
    fn range(
        &self,
        field: &str,
        value: f64,
        lo: f64,
        lo_inclusive: bool,
        hi: f64,
        unit: &str,
    ) -> Result<(), ConfigError> {
        let ok_lo = if lo_inclusive {
            value >= lo
        } else {
            value > lo
        };
        if value.is_finite() && ok_lo && value <= hi {
            return Ok(());
        }
        let open = if lo_inclusive { "≥" } else { ">" };
        Err(self.source.error(
            field,
            format!(
                "{} is out of range: allowed {open} {} and ≤ {} {unit}",
                num(value),
                num(lo),
                num(hi)
            ),
        ))
    }

    fn fail(&self, field: &str, message: String) -> ConfigError {
        self.source.error(field, message)
    }

    /// The field to blame for a limit that several fields together exceed: the last of `fields`
    /// that a `--set` override changed (that is what the user just did), else `fields[0]`.
    fn blame<'f>(&self, fields: &[&'f str]) -> &'f str {
        self.source
            .overrides
            .iter()
            .rev()
            .find_map(|o| fields.iter().copied().find(|f| *f == o.key()))
            .unwrap_or(fields[0])
    }

    /// `length` must be a positive whole number of spacings; returns that number.
    fn cells(&self, field: &str, length: f64, spacing: f64) -> Result<usize, ConfigError> {
        self.range(field, length, 0.0, false, 10.0, "m")?;
        let n = (length / spacing).round();
        if n < 1.0 || (length / spacing - n).abs() > LATTICE_FIT_TOL {
            return Err(self.fail(
                field,
                format!(
                    "{} m is not a whole number of lattice spacings ({} m): allowed n·a, n ≥ 1",
                    num(length),
                    num(spacing)
                ),
            ));
        }
        Ok(n as usize)
    }
}

/// Validate a parsed preset and decide the defaults that depend on other fields (the one place they
/// are decided), one section at a time in file order (so the first error reported is the first bad
/// field a reader meets).
pub(super) fn validate(spec: PresetInput, source: &Source) -> Result<PresetFile, ConfigError> {
    let c = Checker { source };
    let clamp_width_m = geometry(&c, &spec)?;
    material(&c, &spec)?;
    model(&c, &spec)?;
    projectile(&c, &spec)?;
    let end_time_s = run(&c, &spec)?;
    output(&c, &spec)?;
    Ok(spec.resolved(clamp_width_m, end_time_s))
}

/// `[geometry]`: spacing, horizon, plate or block size (whole numbers of spacings), periodic axes,
/// node-count guard; returns `clamp_width_m` (δ by default for a plate, always 0 for a block).
fn geometry(c: &Checker, spec: &PresetInput) -> Result<f64, ConfigError> {
    let g = spec.geometry.clone();
    c.range("geometry.spacing_m", g.spacing_m, 0.0, false, 0.1, "m")?;
    let a = g.spacing_m;
    c.range(
        "geometry.horizon_m",
        g.horizon_m,
        a,
        true,
        6.0 * a,
        "m (a ≤ δ ≤ 6a)",
    )?;
    let delta = g.horizon_m;
    let (nodes, clamp) = match g.kind {
        GeometryKind::Plate => {
            c.range(
                "geometry.radius_m",
                g.radius_m,
                2.0 * delta,
                false,
                1.0,
                "m (> 2δ)",
            )?;
            let nz = c.cells("geometry.thickness_m", g.thickness_m, a)?;
            let clamp = clamp_width(&g);
            c.range(
                "geometry.clamp_width_m",
                clamp,
                0.0,
                true,
                g.radius_m * 0.5,
                "m (0 ≤ w ≤ R/2)",
            )?;
            (
                std::f64::consts::PI * (g.radius_m / a).powi(2) * nz as f64,
                clamp,
            )
        }
        GeometryKind::Block => {
            let n = [
                c.cells("geometry.lx_m", g.lx_m, a)?,
                c.cells("geometry.ly_m", g.ly_m, a)?,
                c.cells("geometry.lz_m", g.lz_m, a)?,
            ];
            for (axis, name) in ["geometry.lx_m", "geometry.ly_m", "geometry.lz_m"]
                .iter()
                .enumerate()
            {
                let min = (2.0 * delta / a).floor() as usize + 1;
                if g.periodic[axis] && n[axis] < min {
                    return Err(c.fail(
                        name,
                        format!(
                            "a periodic axis needs at least {min} nodes (2δ/a + 1) for minimum-image bonds, got {}",
                            n[axis]
                        ),
                    ));
                }
            }
            ((n[0] * n[1] * n[2]) as f64, clamp_width(&g))
        }
    };
    if nodes > MAX_NODES {
        let field = c.blame(&[
            "geometry.spacing_m",
            "geometry.radius_m",
            "geometry.thickness_m",
            "geometry.lx_m",
            "geometry.ly_m",
            "geometry.lz_m",
        ]);
        return Err(c.fail(
            field,
            format!("the lattice would have about {nodes:.0} nodes: allowed ≤ {MAX_NODES:.0}"),
        ));
    }
    Ok(clamp)
}

/// The clamped ring's width: as given, else δ for a plate (docs/MODEL.md [D9]); always 0 for a block.
fn clamp_width(g: &GeometrySpec<Option<f64>>) -> f64 {
    match g.kind {
        GeometryKind::Plate => g.clamp_width_m.unwrap_or(g.horizon_m),
        GeometryKind::Block => 0.0,
    }
}

/// A geometry with its clamp width decided as validation decides it, unchecked (the model's unit
/// tests build lattices without a whole preset).
#[cfg(test)]
pub(crate) fn resolve_geometry(g: GeometrySpec<Option<f64>>) -> GeometrySpec {
    let w = clamp_width(&g);
    g.with_clamp_width(w)
}

/// `[material]`: isotropic or laminate constants, the ply stack against the layer count.
fn material(c: &Checker, spec: &PresetInput) -> Result<(), ConfigError> {
    match &spec.material {
        MaterialSpec::Isotropic(m) => isotropic(c, m),
        MaterialSpec::Laminate(m) => laminate(c, &spec.geometry, m),
    }
}

/// An isotropic material: density, bulk modulus, fracture energy, optional direct micromodulus and
/// critical stretch, the rate exponent α.
fn isotropic(c: &Checker, m: &IsotropicSpec) -> Result<(), ConfigError> {
    c.range(
        "material.density_kg_m3",
        m.density_kg_m3,
        0.0,
        false,
        1e5,
        "kg/m³",
    )?;
    c.range(
        "material.bulk_modulus_pa",
        m.bulk_modulus_pa,
        0.0,
        false,
        1e13,
        "Pa",
    )?;
    if let Some(v) = m.micromodulus {
        c.range("material.micromodulus", v, 0.0, false, 1e30, "N/m⁶")?;
    }
    c.range(
        "material.fracture_energy_j_m2",
        m.fracture_energy_j_m2,
        0.0,
        false,
        1e8,
        "J/m²",
    )?;
    if let Some(v) = m.critical_stretch {
        c.range("material.critical_stretch", v, 0.0, false, 1.0, "")?;
    }
    c.range("material.alpha", m.alpha, 0.0, true, 1.0, "")?;
    Ok(())
}

/// A laminate (plates only): ply and matrix constants, fibre volume fraction, fracture energies, the
/// ply stack against the layer count `thickness / spacing`, optional direct bond constants.
fn laminate(
    c: &Checker,
    g: &GeometrySpec<Option<f64>>,
    m: &LaminateSpec,
) -> Result<(), ConfigError> {
    let a = g.spacing_m;
    if g.kind != GeometryKind::Plate {
        return Err(c.fail(
            "material.kind",
            "\"laminate\" needs geometry.kind = \"plate\"".to_string(),
        ));
    }
    c.range(
        "material.density_kg_m3",
        m.density_kg_m3,
        0.0,
        false,
        1e5,
        "kg/m³",
    )?;
    c.range("material.e1_pa", m.e1_pa, 0.0, false, 1e13, "Pa")?;
    c.range(
        "material.e2_pa",
        m.e2_pa,
        0.0,
        false,
        m.e1_pa,
        "Pa (≤ e1_pa)",
    )?;
    c.range("material.nu12", m.nu12, 0.0, true, 0.5, "")?;
    c.range(
        "material.fiber_volume_fraction",
        m.fiber_volume_fraction,
        0.0,
        true,
        1.0,
        "(κ, 0 ≤ κ < 1)",
    )?;
    if m.fiber_volume_fraction >= 1.0 {
        return Err(c.fail(
            "material.fiber_volume_fraction",
            "1 is out of range: allowed 0 ≤ κ < 1".to_string(),
        ));
    }
    c.range(
        "material.matrix_modulus_pa",
        m.matrix_modulus_pa,
        0.0,
        false,
        1e13,
        "Pa",
    )?;
    c.range(
        "material.fiber_fracture_energy_j_m2",
        m.fiber_fracture_energy_j_m2,
        0.0,
        false,
        1e8,
        "J/m²",
    )?;
    c.range(
        "material.matrix_fracture_energy_j_m2",
        m.matrix_fracture_energy_j_m2,
        0.0,
        false,
        1e8,
        "J/m²",
    )?;
    c.range("material.alpha", m.alpha, 0.0, true, 1.0, "")?;
    let layers = (g.thickness_m / a).round() as usize;
    super::layup::Layup::parse(&m.layup)
        .and_then(|l| l.check_layers(layers))
        .map_err(|e| c.fail("material.layup", format!("\n{e}")))?;
    for (name, v) in [
        ("material.fiber_micromodulus", m.fiber_micromodulus),
        ("material.matrix_micromodulus", m.matrix_micromodulus),
        (
            "material.interlayer_micromodulus",
            m.interlayer_micromodulus,
        ),
    ] {
        if let Some(v) = v {
            c.range(name, v, 0.0, true, 1e30, "N/m⁶")?;
        }
    }
    for (name, v) in [
        ("material.fiber_critical_stretch", m.fiber_critical_stretch),
        (
            "material.matrix_critical_stretch",
            m.matrix_critical_stretch,
        ),
        (
            "material.interlayer_critical_stretch",
            m.interlayer_critical_stretch,
        ),
    ] {
        if let Some(v) = v {
            c.range(name, v, 0.0, false, 1.0, "")?;
        }
    }
    Ok(())
}

/// `[model]`: the damping time.
fn model(c: &Checker, spec: &PresetInput) -> Result<(), ConfigError> {
    let md = &spec.model;
    c.range("model.damping_s", md.damping_s, 0.0, true, 1e-3, "s")?;
    Ok(())
}

/// `[projectile]` (when enabled): ball radius against the target's size, density, speed, gap, penalty.
fn projectile(c: &Checker, spec: &PresetInput) -> Result<(), ConfigError> {
    let g = &spec.geometry;
    let p = &spec.projectile;
    if p.enabled {
        let limit = match g.kind {
            GeometryKind::Plate => g.radius_m,
            GeometryKind::Block => 0.5 * g.lx_m.min(g.ly_m),
        };
        c.range(
            "projectile.radius_m",
            p.radius_m,
            0.0,
            false,
            limit,
            "m (the ball must be narrower than the plate radius)",
        )?;
        c.range(
            "projectile.density_kg_m3",
            p.density_kg_m3,
            0.0,
            false,
            1e5,
            "kg/m³",
        )?;
        c.range(
            "projectile.velocity_m_s",
            p.velocity_m_s,
            0.0,
            true,
            2000.0,
            "m/s",
        )?;
        c.range("projectile.gap_m", p.gap_m, 0.0, true, 0.1, "m")?;
        c.range(
            "projectile.penalty_n_m2",
            p.penalty_n_m2,
            0.0,
            false,
            1e16,
            "N/m²",
        )?;
    }
    Ok(())
}

/// `[run]`: time step, end time (its default depends on the material and speed, see
/// [`default_end_time`]), the step-count guard and the sampling interval; returns `end_time_s`.
fn run(c: &Checker, spec: &PresetInput) -> Result<f64, ConfigError> {
    let r = spec.run.clone();
    // "auto" is 0.8 Δt_crit, found when the run starts; the step guard then applies to the run.
    let dt = r.dt_s.seconds();
    if let Some(dt) = dt {
        c.range("run.dt_s", dt, 0.0, false, 1e-4, "s")?;
    }
    let end = r.end_time_s.unwrap_or_else(|| default_end_time(spec));
    c.range("run.end_time_s", end, 0.0, false, 1.0, "s")?;
    if let Some(dt) = dt.filter(|&dt| end / dt > 1e8) {
        let field = c.blame(&["run.dt_s", "run.end_time_s"]);
        let steps = (end / dt).round();
        return Err(c.fail(
            field,
            format!(
                "end_time_s = {} s needs {} steps at dt_s = {} s: allowed ≤ 1e8 steps",
                num(end),
                if steps < 1e9 {
                    num(steps)
                } else {
                    format!("about {steps:.0e}")
                },
                num(dt)
            ),
        ));
    }
    if r.sample_every_steps == 0 || r.sample_every_steps > 1_000_000 {
        return Err(c.fail(
            "run.sample_every_steps",
            format!(
                "{} is out of range: allowed 1 to 1000000",
                r.sample_every_steps
            ),
        ));
    }
    Ok(end)
}

/// `[output]`: the damage threshold.
fn output(c: &Checker, spec: &PresetInput) -> Result<(), ConfigError> {
    c.range(
        "output.damage_threshold",
        spec.output.damage_threshold,
        0.0,
        false,
        1.0,
        "(0 < φ_c ≤ 1)",
    )?;
    Ok(())
}

/// docs/MODEL.md §8: isotropic 300 µs; laminates 300 µs below 100 m/s, 200 µs from 100 m/s.
fn default_end_time(spec: &PresetInput) -> f64 {
    match spec.material {
        MaterialSpec::Laminate(_) if spec.projectile.velocity_m_s >= 100.0 => 200e-6,
        _ => 300e-6,
    }
}
