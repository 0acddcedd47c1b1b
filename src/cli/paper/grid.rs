//! `pdimpact paper --grid KEY=LIST [--grid KEY2=LIST]`: a scorecard for every combination of values
//! (issue 20, item 4), all sharing one run store, with `grid.csv` (one row per combination: its
//! values, its score and the statements it reproduces) and a heat map of the score (`grid.svg`,
//! `grid.png`). `--emit-jobs DIR` writes the cases of every combination as cluster jobs instead.

use std::collections::BTreeMap;
use std::path::Path;

use super::hypothesis::Hypothesis;
use super::{card, emit, plan_cases, score, Job, PaperArgs};
use crate::cli::ballistic::Store;
use crate::cli::sweep::{check_keys, grid as combinations, parse_vary, point_label, Point, Vary};
use crate::cli::CliError;
use crate::export::plot::{self, Axis};
use crate::export::write_atomic;

/// One row of `grid.csv`.
struct Row {
    values: Vec<String>,
    folder: String,
    score: usize,
    of: usize,
    reproduced: Vec<u32>,
}

/// The varied keys of `--grid`.
fn keys(args: &PaperArgs) -> Result<Vec<Vary>, CliError> {
    let keys: Vec<Vary> = args
        .grid
        .iter()
        .map(|g| parse_vary(g).map_err(|e| CliError::Input(e.replace("--vary", "--grid"))))
        .collect::<Result<_, _>>()?;
    check_keys(&keys).map_err(|e| CliError::Input(e.replace("--vary", "--grid")))?;
    if let Some(v) = keys.iter().find(|v| v.key == "projectile.velocity_m_s") {
        return Err(CliError::Input(format!(
            "--grid {}=…: the velocity of each case comes from the paper; vary another key",
            v.key
        )));
    }
    Ok(keys)
}

/// Runs the grid.
pub fn grid(args: &PaperArgs, h: &Hypothesis, store: &Store, out: &Path) -> Result<(), CliError> {
    let vary = keys(args)?;
    let combos = combinations(&vary);
    // Plan every combination first: bad input stops here, before anything runs or is written.
    let mut jobs = Vec::new();
    for index in &combos {
        let mut extra: Vec<String> = args.overrides.iter().map(|o| o.to_string()).collect();
        for (v, &i) in vary.iter().zip(index) {
            extra.push(format!("{}={}", v.key, v.values[i]));
        }
        let job = Job {
            h,
            extra,
            depth: args.depth(),
        };
        let points = plan_cases(&job, store)?;
        jobs.push((index.clone(), point_label(&vary, index), job, points));
    }
    if let Some(dir) = &args.emit_jobs {
        let mut all: BTreeMap<std::path::PathBuf, Point> = BTreeMap::new();
        for (_, _, _, points) in &jobs {
            for (_, p) in points {
                all.entry(p.dir.clone()).or_insert_with(|| p.clone());
            }
        }
        let points: Vec<Point> = all.into_values().collect();
        return emit(args, h, dir, &points);
    }
    let opts = args.pool.options(args.vtu);
    let mut rows = Vec::new();
    let mut ran = 0;
    for (index, label, job, points) in &jobs {
        let dir = out.join(label);
        let (e, n) = score(job, store, points, &opts, Some(&dir))?;
        ran += n;
        let c = card::card(&e);
        println!(
            "  {label}: {}/{} ({})",
            c.score,
            c.of,
            reproduced(&c)
                .iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(" ")
        );
        rows.push((
            index.clone(),
            Row {
                values: vary
                    .iter()
                    .zip(index)
                    .map(|(v, &i)| v.values[i].clone())
                    .collect(),
                folder: label.clone(),
                score: c.score,
                of: c.of,
                reproduced: reproduced(&c),
            },
        ));
    }
    write_csv(out, &vary, &rows)?;
    let axes: Vec<Axis> = vary
        .iter()
        .map(|v| Axis {
            label: v.key.clone(),
            values: v.values.clone(),
            numbers: v.numbers(),
        })
        .collect();
    let cells: Vec<(Vec<usize>, f64, String)> = rows
        .iter()
        .map(|(i, r)| (i.clone(), r.score as f64, format!("{}/{}", r.score, r.of)))
        .collect();
    plot::write_grid_plot(
        out,
        &format!("{}: statements reproduced", h.name),
        &axes,
        &cells,
    )
    .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot write the grid plot: {e}")))?;
    let best = rows.iter().map(|(_, r)| r.score).max().unwrap_or(0);
    println!(
        "{}: {} combinations, best {best}/{} ({ran} runs run now) → {d}/grid.csv, {d}/grid.png",
        h.name,
        rows.len(),
        rows.first().map_or(15, |(_, r)| r.of),
        d = out.display()
    );
    Ok(())
}

/// Ids of the reproduced statements of a card.
fn reproduced(c: &card::Scorecard) -> Vec<u32> {
    c.statements
        .iter()
        .filter(|s| s.reproduced)
        .map(|s| s.id)
        .collect()
}

/// `grid.csv`: the varied keys, the score, how many statements were decided, the reproduced ones
/// (space-separated ids) and the card's folder.
fn write_csv(out: &Path, vary: &[Vary], rows: &[(Vec<usize>, Row)]) -> Result<(), CliError> {
    let mut text = vary
        .iter()
        .map(|v| v.key.clone())
        .collect::<Vec<_>>()
        .join(",");
    text.push_str(",score,of,reproduced,card\n");
    for (_, r) in rows {
        text.push_str(&format!(
            "{},{},{},{},{}\n",
            r.values.join(","),
            r.score,
            r.of,
            r.reproduced
                .iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            r.folder
        ));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot create {}: {e}", out.display())))?;
    write_atomic(&out.join("grid.csv"), text.as_bytes())
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot write grid.csv: {e}")))?;
    Ok(())
}
