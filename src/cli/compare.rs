//! `pdimpact compare A B`: two presets run side by side (at their own velocities or at each of
//! `--velocities`), with A | B | B − A damage pictures of the top face, bottom face and edge ring and
//! the tables `compare.csv` / `compare.md` (the paper's Table 4 compares PMB with rate-dependent bonds
//! this way).

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::sweep::{load_at, parse_velocities, run_points, velocity_label, Point, PoolArgs};
use super::CliError;
use crate::config::{Override, Scenario};
use crate::export::maps::{comparison_figure, Labelled};
use crate::export::tables::{compare_markdown, read_damage_csv, write_compare_csv, ComparePair};
use crate::export::write_atomic;
use crate::model::Body;
use crate::sim::observe;
use crate::snapshot::Grid;

/// Arguments of `pdimpact compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Preset A (name or TOML path), e.g. lam45-pmb-100.
    pub a: String,
    /// Preset B (name or TOML path), e.g. lam45-100; differences are B − A.
    pub b: String,
    /// Run both presets at each of these velocities (m/s): START:STOP:STEP or 60,100,140. Default: each
    /// at its own preset velocity.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub velocities: Option<String>,
    /// Override a value in both presets, e.g. `--set run.end_time_s=1e-4` (repeatable).
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub overrides: Vec<Override>,
    /// Output folder: compare.csv, compare.md, [vXXX/]{top,bottom,edge}.png and one folder per run.
    /// Runs already complete there are skipped.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Do not write each run's final.vtu.
    #[arg(long)]
    pub no_vtu: bool,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub pool: PoolArgs,
}

/// A folder name from a preset name or path: its file stem with unusual characters replaced.
fn folder_name(preset: &str) -> String {
    let stem = Path::new(preset)
        .file_stem()
        .map_or_else(|| preset.to_string(), |s| s.to_string_lossy().into_owned());
    let clean: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.is_empty() {
        "case".into()
    } else {
        clean
    }
}

/// One velocity group: where its pictures go and its two points (indices into the point list).
struct Group {
    velocity_m_s: Option<f64>,
    dir: PathBuf,
    a: usize,
    b: usize,
}

/// Run both presets and write the comparison.
pub fn compare(args: &CompareArgs) -> Result<(), CliError> {
    let velocities = match &args.velocities {
        Some(list) => parse_velocities(list)
            .map_err(CliError::Input)?
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None],
    };
    if let (Some(o), true) = (
        args.overrides
            .iter()
            .find(|o| o.key() == "projectile.velocity_m_s"),
        args.velocities.is_some(),
    ) {
        return Err(CliError::Input(format!(
            "--set {o}: the velocities come from --velocities; drop this override"
        )));
    }
    let (mut name_a, mut name_b) = (folder_name(&args.a), folder_name(&args.b));
    if name_a == name_b {
        (name_a, name_b) = (format!("a-{name_a}"), format!("b-{name_b}"));
    }
    let mut points = Vec::new();
    let mut groups = Vec::new();
    for v in velocities {
        let dir = match v {
            Some(v) => args.out.join(velocity_label(v)),
            None => args.out.clone(),
        };
        let prefix = v.map_or(String::new(), |v| format!("{}/", velocity_label(v)));
        for (preset, name) in [(&args.a, &name_a), (&args.b, &name_b)] {
            points.push(Point {
                label: format!("{prefix}{name}"),
                scenario: load_at(preset, &args.overrides, v)?,
                dir: dir.join(name),
            });
        }
        groups.push(Group {
            velocity_m_s: v,
            dir,
            a: points.len() - 2,
            b: points.len() - 1,
        });
    }
    let _lock = super::lock_folder("--out", &args.out)?;
    let opts = args.pool.options(!args.no_vtu);
    let report = run_points(&points, &opts, &mut |_| Ok(()))?;
    let mut pairs = Vec::new();
    for g in &groups {
        let (Some(a), Some(b)) = (&report.results[g.a], &report.results[g.b]) else {
            continue;
        };
        write_pictures(g, &points, (&name_a, &name_b))?;
        pairs.push(ComparePair {
            velocity_m_s: g.velocity_m_s,
            a: a.clone(),
            b: b.clone(),
        });
    }
    if !pairs.is_empty() {
        let names = (name_a.as_str(), name_b.as_str());
        write_compare_csv(&args.out.join("compare.csv"), names, &pairs)
            .context("cannot write compare.csv")?;
        let md = compare_markdown(names, &pairs);
        write_atomic(&args.out.join("compare.md"), md.as_bytes())
            .context("cannot write compare.md")?;
        print!("{md}");
        println!(
            "\nwrote {}, {} and {} of top/bottom/edge pictures",
            args.out.join("compare.csv").display(),
            args.out.join("compare.md").display(),
            crate::config::text::plural(pairs.len(), "set", "sets"),
        );
    }
    if report.interrupted {
        eprintln!("interrupted: run the same command again to resume");
        return Err(CliError::Interrupted);
    }
    report.check_failed("runs failed")?;
    Ok(())
}

/// Top face, bottom face and edge ring of a finished run, rebuilt from its `damage.csv` on the
/// scenario's lattice (the same for fresh and skipped runs).
fn run_grids(point: &Point) -> Result<[Grid; 3], CliError> {
    let body = Body::build(&point.scenario)
        .map_err(|e| CliError::Input(format!("{}: {e}", point.label)))?;
    let path = point.dir.join("damage.csv");
    let phi = read_damage_csv(&path, &body.lattice.position)
        .with_context(|| format!("cannot read {}", path.display()))?;
    Ok([
        observe::layer_grid(&body, &phi, body.lattice.n_layers - 1),
        observe::layer_grid(&body, &phi, 0),
        observe::edge_slice(&body, &phi),
    ])
}

/// `top.png`, `bottom.png`, `edge.png` of one velocity group.
fn write_pictures(g: &Group, points: &[Point], names: (&str, &str)) -> Result<(), CliError> {
    let (pa, pb) = (&points[g.a], &points[g.b]);
    let (ga, gb) = (run_grids(pa)?, run_grids(pb)?);
    let at = |s: &Scenario| s.spec.projectile.velocity_m_s;
    let speed = match g.velocity_m_s {
        Some(v) => format!("{v} m/s"),
        None => format!(
            "A at {} m/s, B at {} m/s",
            at(&pa.scenario),
            at(&pb.scenario)
        ),
    };
    let label_a = format!("A: {}", names.0);
    let label_b = format!("B: {}", names.1);
    let phi_c = pa.scenario.spec.output.damage_threshold;
    for (k, (file, what, stacked)) in [
        ("top.png", "Top face (impacted)", false),
        ("bottom.png", "Bottom face", false),
        ("edge.png", "Edge ring (unrolled 0-360°)", true),
    ]
    .into_iter()
    .enumerate()
    {
        let caption = format!("{what} damage, {speed} (damaged: φ ≥ {phi_c})");
        let figure = comparison_figure(
            &caption,
            Labelled {
                label: &label_a,
                grid: &ga[k],
            },
            Labelled {
                label: &label_b,
                grid: &gb[k],
            },
            stacked,
        );
        let path = g.dir.join(file);
        figure
            .write_png(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folder_names_are_safe() {
        assert_eq!(folder_name("lam45-100"), "lam45-100");
        assert_eq!(folder_name("presets/my case.toml"), "my_case");
        assert_eq!(folder_name("../x/p.toml"), "p");
    }
}
