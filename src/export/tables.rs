//! Tables over several runs: `sweep.csv` (one row per impact velocity, the data of the paper's Fig. 9)
//! and `compare.csv` / `compare.md` (two presets side by side, the paper's Table 4).
//!
//! Rows are built from each run's `summary.json` as read back from disk ([`SummaryRecord`]), for
//! freshly run, resumed and collected points alike, so a table never depends on how its points were
//! obtained; its parts are the very types `summary.json` is written from. Numbers are written in Rust's shortest round-trip form.

use std::io::{self, Write};
use std::path::Path;

use serde::Deserialize;

use crate::atomic::write_atomic_with;
use crate::report::ProjectileSummary;
use crate::snapshot::{DamageAreas, EnergyBudget};

/// File name of a run's summary in its folder.
pub const SUMMARY: &str = "summary.json";

/// The fields of a run's `summary.json` that the tables use.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SummaryRecord {
    /// Preset name or path the run came from.
    pub preset: String,
    /// Nodes of the lattice.
    pub nodes: usize,
    /// Steps taken.
    pub steps: u64,
    /// Time step Δt (s).
    #[serde(default)]
    pub dt_s: f64,
    /// Planned end of the run (s).
    #[serde(default)]
    pub end_time_s: f64,
    /// Simulated time reached (s).
    pub time_s: f64,
    /// Wall time of the time loop (s).
    pub wall_time_s: f64,
    /// Stopped by the user.
    pub interrupted: bool,
    /// Why the run failed, if it did.
    pub failure: Option<String>,
    /// The projectile's outcome.
    pub projectile: ProjectileSummary,
    /// Damaged areas.
    pub damage: DamageAreas,
    /// Energy budget (J).
    pub energy_j: EnergyBudget,
    /// Delaminated area per interface, bottom first (mm²).
    #[serde(default)]
    pub delamination_mm2: Vec<f64>,
}

impl SummaryRecord {
    /// Reads `dir/summary.json`.
    pub fn read(dir: &Path) -> io::Result<SummaryRecord> {
        let text =
            crate::input_file::read_text(&dir.join(SUMMARY), crate::input_file::DOCUMENT_CAP)
                .map_err(|e| {
                    io::Error::new(e.kind(), format!("{}: {e}", dir.join(SUMMARY).display()))
                })?;
        serde_json::from_str(&text).map_err(|e| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {e}", dir.join(SUMMARY).display()),
            )
        })
    }

    /// The run reached its end: not interrupted and not failed.
    pub fn is_complete(&self) -> bool {
        !self.interrupted && self.failure.is_none()
    }
}

/// Columns of `sweep.csv`.
pub const SWEEP_HEADER: [&str; 14] = [
    "velocity_m_s",
    "top_area_mm2",
    "bottom_area_mm2",
    "edge_area_mm2",
    "top_centre_area_mm2",
    "top_edge_area_mm2",
    "bottom_centre_area_mm2",
    "bottom_edge_area_mm2",
    "residual_velocity_m_s",
    "perforated",
    "max_force_n",
    "damping_j",
    "broken_bonds_j",
    "wall_time_s",
];

/// One row of `sweep.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepRow {
    /// Impact velocity (m/s).
    pub velocity_m_s: f64,
    /// Damaged area of the top (impacted) face.
    pub top_area_mm2: f64,
    /// Damaged area of the bottom face.
    pub bottom_area_mm2: f64,
    /// Damaged cells of the unrolled edge ring × a² (mm²).
    pub edge_area_mm2: f64,
    /// Top face, r < R − 2δ.
    pub top_centre_area_mm2: f64,
    /// Top face, r ≥ R − 2δ.
    pub top_edge_area_mm2: f64,
    /// Bottom face, r < R − 2δ.
    pub bottom_centre_area_mm2: f64,
    /// Bottom face, r ≥ R − 2δ.
    pub bottom_edge_area_mm2: f64,
    /// Final projectile velocity along its travel (m/s; negative = rebounding).
    pub residual_velocity_m_s: f64,
    /// The ball's centre passed below the bottom face.
    pub perforated: bool,
    /// Largest contact force (N).
    pub max_force_n: f64,
    /// Energy dissipated by bond damping (J).
    pub damping_j: f64,
    /// Elastic energy carried away by broken bonds (J).
    pub broken_bonds_j: f64,
    /// Wall time of the point's time loop (s).
    pub wall_time_s: f64,
}

impl SweepRow {
    /// The `sweep.csv` row of one run, from its `summary.json`.
    pub fn from_summary(s: &SummaryRecord) -> SweepRow {
        let d = &s.damage;
        SweepRow {
            velocity_m_s: s.projectile.v0_m_s,
            top_area_mm2: d.top_area_mm2,
            bottom_area_mm2: d.bottom_area_mm2,
            edge_area_mm2: d.edge_area_mm2,
            top_centre_area_mm2: d.top_centre_area_mm2,
            top_edge_area_mm2: d.top_edge_area_mm2,
            bottom_centre_area_mm2: d.bottom_centre_area_mm2,
            bottom_edge_area_mm2: d.bottom_edge_area_mm2,
            residual_velocity_m_s: s.projectile.v_final_m_s,
            perforated: s.projectile.perforated,
            max_force_n: s.projectile.max_force_n,
            damping_j: s.energy_j.damping,
            broken_bonds_j: s.energy_j.broken_bonds,
            wall_time_s: s.wall_time_s,
        }
    }

    fn cells(&self) -> [String; 14] {
        let f = |v: f64| format!("{v}");
        [
            f(self.velocity_m_s),
            f(self.top_area_mm2),
            f(self.bottom_area_mm2),
            f(self.edge_area_mm2),
            f(self.top_centre_area_mm2),
            f(self.top_edge_area_mm2),
            f(self.bottom_centre_area_mm2),
            f(self.bottom_edge_area_mm2),
            f(self.residual_velocity_m_s),
            self.perforated.to_string(),
            f(self.max_force_n),
            f(self.damping_j),
            f(self.broken_bonds_j),
            f(self.wall_time_s),
        ]
    }
}

/// Writes `sweep.csv` atomically, rows sorted by velocity.
pub fn write_sweep_csv(path: &Path, rows: &[SweepRow]) -> io::Result<()> {
    let mut sorted = rows.to_vec();
    sorted.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    write_atomic_with(path, |w: &mut dyn Write| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(SWEEP_HEADER)?;
        for row in &sorted {
            csv.write_record(row.cells())?;
        }
        csv.flush()?;
        Ok(())
    })
}

/// Writes the `sweep.csv` of a `--vary` sweep atomically: first one column per varied key (named by
/// the key), then the columns of [`SWEEP_HEADER`]; rows in point order.
pub fn write_keyed_sweep_csv(
    path: &Path,
    keys: &[String],
    rows: &[(Vec<String>, SweepRow)],
) -> io::Result<()> {
    write_atomic_with(path, |w: &mut dyn Write| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(keys.iter().map(String::as_str).chain(SWEEP_HEADER))?;
        for (values, row) in rows {
            csv.write_record(values.iter().cloned().chain(row.cells()))?;
        }
        csv.flush()?;
        Ok(())
    })
}

/// One quantity of the comparison table: label, unit and how to read it from a summary.
struct Quantity {
    name: &'static str,
    unit: &'static str,
    get: fn(&SummaryRecord) -> f64,
}

const QUANTITIES: &[Quantity] = &[
    Quantity {
        name: "top_area_mm2",
        unit: "top damaged area (mm²)",
        get: |s| s.damage.top_area_mm2,
    },
    Quantity {
        name: "top_centre_area_mm2",
        unit: "  top centre (mm²)",
        get: |s| s.damage.top_centre_area_mm2,
    },
    Quantity {
        name: "top_edge_area_mm2",
        unit: "  top edge (mm²)",
        get: |s| s.damage.top_edge_area_mm2,
    },
    Quantity {
        name: "bottom_area_mm2",
        unit: "bottom damaged area (mm²)",
        get: |s| s.damage.bottom_area_mm2,
    },
    Quantity {
        name: "bottom_centre_area_mm2",
        unit: "  bottom centre (mm²)",
        get: |s| s.damage.bottom_centre_area_mm2,
    },
    Quantity {
        name: "bottom_edge_area_mm2",
        unit: "  bottom edge (mm²)",
        get: |s| s.damage.bottom_edge_area_mm2,
    },
    Quantity {
        name: "edge_area_mm2",
        unit: "edge ring damaged area (mm²)",
        get: |s| s.damage.edge_area_mm2,
    },
    Quantity {
        name: "delamination_mm2",
        unit: "delaminated area, all interfaces (mm²)",
        get: |s| s.delamination_mm2.iter().sum(),
    },
    Quantity {
        name: "broken_bond_fraction",
        unit: "broken bonds (fraction)",
        get: |s| s.damage.broken_bond_fraction,
    },
    Quantity {
        name: "residual_velocity_m_s",
        unit: "residual velocity (m/s)",
        get: |s| s.projectile.v_final_m_s,
    },
    Quantity {
        name: "perforated",
        unit: "perforated (1 = yes)",
        get: |s| f64::from(u8::from(s.projectile.perforated)),
    },
    Quantity {
        name: "max_force_n",
        unit: "max contact force (N)",
        get: |s| s.projectile.max_force_n,
    },
    Quantity {
        name: "damping_j",
        unit: "damping dissipation (J)",
        get: |s| s.energy_j.damping,
    },
    Quantity {
        name: "broken_bonds_j",
        unit: "energy of broken bonds (J)",
        get: |s| s.energy_j.broken_bonds,
    },
    Quantity {
        name: "wall_time_s",
        unit: "wall time (s)",
        get: |s| s.wall_time_s,
    },
];

/// One velocity of a comparison: the two runs' summaries.
#[derive(Debug, Clone)]
pub struct ComparePair {
    /// Impact velocity of the pair (m/s), or `None` when each preset ran at its own velocity.
    pub velocity_m_s: Option<f64>,
    /// Preset A's run.
    pub a: SummaryRecord,
    /// Preset B's run.
    pub b: SummaryRecord,
}

/// Writes `compare.csv` atomically: one row per run (case, velocity, then the quantities).
pub fn write_compare_csv(
    path: &Path,
    names: (&str, &str),
    pairs: &[ComparePair],
) -> io::Result<()> {
    write_atomic_with(path, |w: &mut dyn Write| {
        let mut csv = csv::Writer::from_writer(w);
        let mut header = vec!["case", "preset", "velocity_m_s"];
        header.extend(QUANTITIES.iter().map(|q| q.name));
        csv.write_record(&header)?;
        for pair in pairs {
            for (case, name, s) in [("A", names.0, &pair.a), ("B", names.1, &pair.b)] {
                let mut row = vec![
                    case.to_string(),
                    name.to_string(),
                    format!("{}", s.projectile.v0_m_s),
                ];
                row.extend(QUANTITIES.iter().map(|q| format!("{}", (q.get)(s))));
                csv.write_record(&row)?;
            }
        }
        csv.flush()?;
        Ok(())
    })
}

/// `compare.md`: per velocity, a Markdown table of the quantities of A and B, B − A and B / A.
pub fn compare_markdown(names: (&str, &str), pairs: &[ComparePair]) -> String {
    let mut s = format!("# {} (A) vs {} (B)\n", names.0, names.1);
    for pair in pairs {
        match pair.velocity_m_s {
            Some(v) => s += &format!("\n## {v} m/s\n\n"),
            None => {
                s += &format!(
                    "\n## A at {} m/s, B at {} m/s\n\n",
                    pair.a.projectile.v0_m_s, pair.b.projectile.v0_m_s
                )
            }
        }
        s += &format!(
            "| quantity | A: {} | B: {} | B − A | B / A |\n",
            names.0, names.1
        );
        s += "|---|---:|---:|---:|---:|\n";
        for q in QUANTITIES {
            let (a, b) = ((q.get)(&pair.a), (q.get)(&pair.b));
            let ratio = if a != 0.0 {
                format!("{:.3}", b / a)
            } else {
                "–".to_string()
            };
            s += &format!(
                "| {} | {} | {} | {} | {ratio} |\n",
                q.unit.trim(),
                short(a),
                short(b),
                short(b - a)
            );
        }
    }
    s
}

/// Two decimals from 1 up, four significant digits below, scientific outside 0.001..1e6: for people.
fn short(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else if v.abs() >= 1.0 && v.abs() < 1e6 {
        format!("{v:.2}")
    } else if v.abs() >= 1e-3 && v.abs() < 1.0 {
        let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

/// Why [`open_csv`] failed. The text is the reason alone, so that each caller names the file in its
/// own error type.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvError {
    /// The file could not be opened or its header read (the csv crate's message).
    Read(String),
    /// The header has no column of this name.
    MissingColumn(String),
}

impl std::fmt::Display for CsvError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CsvError::Read(why) => f.write_str(why),
            CsvError::MissingColumn(name) => write!(f, "no {name} column"),
        }
    }
}

/// Opens the CSV file `path` and finds the columns `names` in its header.
pub fn open_csv<const N: usize>(
    path: &Path,
    names: [&str; N],
) -> Result<(csv::Reader<std::fs::File>, [usize; N]), CsvError> {
    let read = |e: csv::Error| CsvError::Read(e.to_string());
    let file = crate::input_file::open_regular(path).map_err(|e| CsvError::Read(e.to_string()))?;
    let mut reader = csv::Reader::from_reader(file);
    let headers = reader.headers().map_err(read)?.clone();
    let mut cols = [0; N];
    for (col, name) in cols.iter_mut().zip(names) {
        *col = headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| CsvError::MissingColumn(name.to_string()))?;
    }
    Ok((reader, cols))
}

/// Reads the `damage` column of a run's `damage.csv` onto a lattice whose reference positions are
/// `positions` (one value per node, lattice order).
///
/// Every row's `x_m, y_m, z_m` must be the position of the node of that index (to 1e-9 of the
/// largest coordinate), so a file written with another node order (v0.1 stored nodes x, then y,
/// then z) or on another lattice is refused instead of read onto the wrong nodes.
pub fn read_damage_csv(path: &Path, positions: &[[f64; 3]]) -> io::Result<Vec<f64>> {
    let bad = |what: String| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    let (mut reader, cols) =
        open_csv(path, ["x_m", "y_m", "z_m", "damage"]).map_err(|e| bad(e.to_string()))?;
    let scale = positions
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut phi = Vec::with_capacity(positions.len());
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(io::Error::other)?;
        let value = |c: usize, name: &str| -> io::Result<f64> {
            record
                .get(c)
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad(format!("bad {name} value in row {}", row + 1)))
        };
        let Some(expected) = positions.get(row) else {
            return Err(bad(format!(
                "more rows than the case's {} nodes",
                positions.len()
            )));
        };
        for (axis, name) in ["x_m", "y_m", "z_m"].into_iter().enumerate() {
            let got = value(cols[axis], name)?;
            if (got - expected[axis]).abs() > 1e-9 * scale {
                return Err(bad(format!(
                    "row {} is at {name} = {got:e}, node {row} of the case at {:e}: \
                     the file lists nodes in another order or on another lattice",
                    row + 1,
                    expected[axis]
                )));
            }
        }
        phi.push(value(cols[3], "damage")?);
    }
    if phi.len() != positions.len() {
        return Err(bad(format!(
            "{} rows, the case has {} nodes",
            phi.len(),
            positions.len()
        )));
    }
    Ok(phi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damage_rows_are_matched_to_nodes_by_position() {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("damage.csv");
        let a = 5e-4;
        // Two nodes in this version's order, then the same two swapped (another node order).
        let nodes = [[a, 0.0, 0.0], [0.0, a, 0.0]];
        let file = |rows: &[([f64; 3], f64)]| {
            let mut s = String::from("x_m,y_m,z_m,layer,damage\n");
            for (p, d) in rows {
                s += &format!("{:e},{:e},{:e},0,{d:e}\n", p[0], p[1], p[2]);
            }
            std::fs::write(&path, s).expect("write");
        };
        file(&[(nodes[0], 0.25), (nodes[1], 0.5)]);
        assert_eq!(read_damage_csv(&path, &nodes).expect("read"), [0.25, 0.5]);
        file(&[(nodes[1], 0.5), (nodes[0], 0.25)]);
        let e = read_damage_csv(&path, &nodes).expect_err("swapped rows");
        assert!(e.to_string().contains("another order"), "{e}");
        file(&[(nodes[0], 0.25)]);
        let e = read_damage_csv(&path, &nodes).expect_err("short file");
        assert!(
            e.to_string().contains("1 rows, the case has 2 nodes"),
            "{e}"
        );
    }

    fn record(v: f64, top: f64) -> SummaryRecord {
        let json = format!(
            r#"{{"preset":"p","nodes":1,"steps":1,"time_s":1e-6,"wall_time_s":0.5,"interrupted":false,"failure":null,
            "projectile":{{"v0_m_s":{v},"v_final_m_s":-3.0,"max_force_n":100,"perforated":false,"rebounded":true}},
            "damage":{{"threshold":0.3,"top_area_mm2":{top},"bottom_area_mm2":2,"top_centre_area_mm2":1,"top_edge_area_mm2":0,
              "bottom_centre_area_mm2":2,"bottom_edge_area_mm2":0,"edge_area_mm2":0.25,"top_damage_sum_mm2":0,
              "bottom_damage_sum_mm2":0,"broken_bond_fraction":0.01}},
            "energy_j":{{"projectile_kinetic_initial":1,"projectile_kinetic":0,"plate_kinetic":0,"strain":0,
              "broken_bonds":0.1,"damping":0.2,"contact":0,"balance_error":0}},"delamination_mm2":[1.0,2.5]}}"#
        );
        serde_json::from_str(&json).expect("summary")
    }

    #[test]
    fn sweep_csv_is_sorted_and_exact() {
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("sweep.csv");
        let rows = [
            SweepRow::from_summary(&record(100.0, 0.1 + 0.2)),
            SweepRow::from_summary(&record(60.0, 1.0)),
        ];
        write_sweep_csv(&path, &rows).expect("write");
        let text = std::fs::read_to_string(&path).expect("read");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], SWEEP_HEADER.join(","));
        assert!(lines[1].starts_with("60,1,2,0.25,"), "{}", lines[1]);
        assert!(
            lines[2].starts_with("100,0.30000000000000004,"),
            "{}",
            lines[2]
        );
        assert!(lines[2].contains(",false,"));
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn compare_tables_list_both_cases() {
        let pairs = [ComparePair {
            velocity_m_s: Some(60.0),
            a: record(60.0, 4.0),
            b: record(60.0, 3.0),
        }];
        let md = compare_markdown(("pmb", "rate"), &pairs);
        assert!(md.contains("## 60 m/s"));
        assert!(
            md.contains("| top damaged area (mm²) | 4.00 | 3.00 | -1.00 | 0.750 |"),
            "{md}"
        );
        assert!(
            md.contains("| delaminated area, all interfaces (mm²) | 3.50 |"),
            "{md}"
        );
        let dir = tempfile::tempdir().expect("dir");
        let path = dir.path().join("compare.csv");
        write_compare_csv(&path, ("pmb", "rate"), &pairs).expect("csv");
        let text = std::fs::read_to_string(&path).expect("read");
        assert_eq!(text.lines().count(), 3);
        assert!(text
            .lines()
            .nth(1)
            .expect("A row")
            .starts_with("A,pmb,60,4,"));
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.0), "0");
        assert_eq!(short(12.345678), "12.35");
        assert_eq!(short(1234.4), "1234.40");
        assert_eq!(short(0.0209123), "0.02091");
        assert_eq!(short(2.5e-7), "2.500e-7");
    }
}
