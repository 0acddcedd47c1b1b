//! The sweep plot (the paper's Fig. 9): damaged area of the top and bottom faces against impact
//! velocity, drawn with plotters into SVG and rasterised to PNG with resvg.
//!
//! plotters' SVG backend writes text as `<text font-family="…">`; the family is set to the DejaVu Sans
//! Mono that [`svg_to_png`] embeds, so the PNG has its labels on every machine (a browser showing the SVG
//! falls back to its own monospace font).

use std::io;
use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::raster::svg_to_png;
use super::tables::SweepRow;
use crate::atomic::write_atomic;

/// Font family of every text element (embedded by the rasteriser).
const FONT: &str = "DejaVu Sans Mono";
/// Plot size in pixels.
const SIZE: (u32, u32) = (960, 600);
/// Colour of the top-face series.
const TOP: RGBColor = RGBColor(200, 40, 40);
/// Colour of the bottom-face series.
const BOTTOM: RGBColor = RGBColor(30, 90, 200);

/// Writes `STEM.svg` and its rendering `STEM.png` into `dir`, each atomically.
fn write_svg_and_png(dir: &Path, stem: &str, svg: &str) -> io::Result<()> {
    let png = svg_to_png(svg).map_err(io::Error::other)?;
    write_atomic(&dir.join(format!("{stem}.svg")), svg.as_bytes())?;
    write_atomic(&dir.join(format!("{stem}.png")), &png)
}

/// The SVG text of the sweep plot. `title` heads it; rows need not be sorted.
pub fn sweep_svg(title: &str, rows: &[SweepRow]) -> io::Result<String> {
    let mut rows = rows.to_vec();
    rows.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    let points: Vec<(f64, SweepRow)> = rows.iter().map(|r| (r.velocity_m_s, *r)).collect();
    let mut svg = String::new();
    draw(&mut svg, title, "impact velocity (m/s)", None, &points)
        .map_err(|e| io::Error::other(format!("cannot draw the sweep plot: {e}")))?;
    Ok(svg)
}

/// One varied key of a `--vary` sweep, as an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis title (the key, or "impact velocity (m/s)").
    pub label: String,
    /// Tick labels: each point's value as the sweep wrote it (text, so a word such as `pmb` is one).
    pub values: Vec<String>,
    /// The values as numbers, for a numeric key (then the axis is to scale).
    pub numbers: Option<Vec<f64>>,
}

/// The SVG of a `--vary` sweep: one axis gives damaged area against the key (to scale for a number,
/// evenly spaced words otherwise); two give a heat map of top + bottom damaged area over the grid.
/// `cells` holds the value index of each key and the point's row.
pub fn vary_svg(
    title: &str,
    axes: &[Axis],
    cells: &[(Vec<usize>, SweepRow)],
) -> io::Result<String> {
    let mut svg = String::new();
    let drawn = match axes {
        [x] => {
            let mut points: Vec<(f64, SweepRow)> = cells
                .iter()
                .map(|(i, r)| {
                    let k = i[0];
                    let at = x.numbers.as_ref().map_or(k as f64, |n| n[k]);
                    (at, *r)
                })
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let words = x.numbers.is_none().then_some(x.values.as_slice());
            draw(&mut svg, title, &x.label, words, &points)
        }
        [x, y] => heat_map(&mut svg, title, x, y, cells),
        _ => return Err(io::Error::other("a sweep plot has one or two varied keys")),
    };
    drawn.map_err(|e| io::Error::other(format!("cannot draw the sweep plot: {e}")))?;
    Ok(svg)
}

/// Writes `sweep.svg` and `sweep.png` of a `--vary` sweep into `dir`, atomically.
pub fn write_vary_plot(
    dir: &Path,
    title: &str,
    axes: &[Axis],
    cells: &[(Vec<usize>, SweepRow)],
) -> io::Result<()> {
    write_svg_and_png(dir, "sweep", &vary_svg(title, axes, cells)?)
}

/// Heat map of top + bottom damaged area: the first key down the rows (y), the second across (x), one
/// cell per point with its value in mm², "P" for a perforated plate.
fn heat_map(
    svg: &mut String,
    title: &str,
    rows_axis: &Axis,
    cols_axis: &Axis,
    cells: &[(Vec<usize>, SweepRow)],
) -> Result<(), Box<dyn std::error::Error>> {
    let total = |r: &SweepRow| r.top_area_mm2 + r.bottom_area_mm2;
    let cells: Vec<(Vec<usize>, f64, String)> = cells
        .iter()
        .map(|(i, r)| {
            let text = format!("{}{}", tick(total(r)), if r.perforated { " P" } else { "" });
            (i.clone(), total(r), text)
        })
        .collect();
    heat_cells(
        svg,
        &format!("{title} (top + bottom, mm²)"),
        rows_axis,
        cols_axis,
        &cells,
    )
}

/// A heat map of one value per cell: the first key down the rows (y), the second across (x), each
/// cell coloured by its value (viridis, 0 to the largest) and labelled with its text.
fn heat_cells(
    svg: &mut String,
    caption: &str,
    rows_axis: &Axis,
    cols_axis: &Axis,
    cells: &[(Vec<usize>, f64, String)],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (nx, ny) = (cols_axis.values.len().max(1), rows_axis.values.len().max(1));
    let max = cells
        .iter()
        .map(|c| c.1)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (FONT, 18))
        .margin(18)
        .x_label_area_size(56)
        .y_label_area_size(110)
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)?;
    let name = |axis: &Axis, v: f64| {
        let k = (v - 0.5).round();
        if (v - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < axis.values.len() {
            axis.values[k as usize].clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(cols_axis.label.as_str())
        .y_desc(rows_axis.label.as_str())
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .x_labels(2 * nx + 1)
        .y_labels(2 * ny + 1)
        .x_label_formatter(&|v| name(cols_axis, *v))
        .y_label_formatter(&|v| name(rows_axis, *v))
        .draw()?;
    for (index, value, text) in cells {
        let (i, j) = (index[1] as f64, index[0] as f64);
        let c = colorous::VIRIDIS.eval_continuous((value / max).clamp(0.0, 1.0));
        chart.draw_series(std::iter::once(Rectangle::new(
            [(i, j), (i + 1.0, j + 1.0)],
            RGBColor(c.r, c.g, c.b).filled(),
        )))?;
        let ink = if value / max > 0.6 { BLACK } else { WHITE };
        chart.draw_series(std::iter::once(Text::new(
            text.clone(),
            (i + 0.5, j + 0.5),
            (FONT, 15)
                .into_font()
                .color(&ink)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        )))?;
    }
    root.present()?;
    Ok(())
}

/// Writes `grid.svg` and `grid.png` of `paper --grid` into `dir`, atomically: a heat map of one value
/// per combination (the score), the first key down the rows and the second across; one key gives a
/// single row. `cells` holds the value index of each key, the value and the cell's text.
pub fn write_grid_plot(
    dir: &Path,
    title: &str,
    axes: &[Axis],
    cells: &[(Vec<usize>, f64, String)],
) -> io::Result<()> {
    let mut svg = String::new();
    let one = Axis {
        label: String::new(),
        values: vec![String::new()],
        numbers: None,
    };
    let drawn = match axes {
        [x] => {
            let cells: Vec<(Vec<usize>, f64, String)> = cells
                .iter()
                .map(|(i, v, t)| (vec![0, i[0]], *v, t.clone()))
                .collect();
            heat_cells(&mut svg, title, &one, x, &cells)
        }
        [y, x] => heat_cells(&mut svg, title, y, x, cells),
        _ => return Err(io::Error::other("a grid plot has one or two keys")),
    };
    drawn.map_err(|e| io::Error::other(format!("cannot draw the grid plot: {e}")))?;
    write_svg_and_png(dir, "grid", &svg)
}

/// Writes `sweep.svg` and `sweep.png` into `dir`, atomically.
pub fn write_sweep_plot(dir: &Path, title: &str, rows: &[SweepRow]) -> io::Result<()> {
    write_svg_and_png(dir, "sweep", &sweep_svg(title, rows)?)
}

/// Axis ranges: x padded by half a step (10 % of |x|, at least 0.5, for one point), areas from 0 to
/// 110 % of the largest. `points` are sorted by x.
fn ranges(points: &[(f64, SweepRow)]) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let vmin = points.first().map_or(0.0, |p| p.0);
    let vmax = points.last().map_or(1.0, |p| p.0);
    let pad = if points.len() > 1 && vmax > vmin {
        0.5 * (vmax - vmin) / (points.len() - 1) as f64
    } else {
        (0.1 * vmin.abs()).max(0.5)
    };
    let amax = points
        .iter()
        .flat_map(|(_, r)| [r.top_area_mm2, r.bottom_area_mm2])
        .filter(|a| a.is_finite())
        .fold(0.0, f64::max);
    let amax = if amax > 0.0 { 1.1 * amax } else { 1.0 };
    ((vmin - pad)..(vmax + pad), 0.0..amax)
}

/// The line plot: top and bottom damaged area at each `(x, row)`, sorted by x; `words` names the
/// points of a text key (x = 0, 1, …).
fn draw(
    svg: &mut String,
    title: &str,
    x_desc: &str,
    words: Option<&[String]>,
    points: &[(f64, SweepRow)],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (x, y) = ranges(points);
    let label = |v: f64| match words {
        Some(w) => {
            let k = v.round();
            if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < w.len() {
                w[k as usize].clone()
            } else {
                String::new()
            }
        }
        None => tick(v),
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(18)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("damaged area (mm²)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .x_labels(words.map_or(10, |w| 4 * w.len() + 1))
        .x_label_formatter(&|v| label(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(246, 246, 246))
        .draw()?;
    let series = [
        (
            "top face (impacted)",
            TOP,
            points
                .iter()
                .map(|(x, r)| (*x, r.top_area_mm2))
                .collect::<Vec<_>>(),
        ),
        (
            "bottom face",
            BOTTOM,
            points
                .iter()
                .map(|(x, r)| (*x, r.bottom_area_mm2))
                .collect(),
        ),
    ];
    for (i, (label, colour, points)) in series.iter().enumerate() {
        let colour = *colour;
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(2),
            ))?
            .label(*label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
            });
        if i == 0 {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
        } else {
            chart.draw_series(
                points
                    .iter()
                    .map(|&p| TriangleMarker::new(p, 5, colour.filled())),
            )?;
        }
    }
    let perforated: Vec<(f64, f64)> = points
        .iter()
        .filter(|(_, r)| r.perforated)
        .flat_map(|(x, r)| [(*x, r.top_area_mm2), (*x, r.bottom_area_mm2)])
        .collect();
    if !perforated.is_empty() {
        chart
            .draw_series(
                perforated
                    .iter()
                    .map(|&p| Circle::new(p, 8, BLACK.stroke_width(1))),
            )?
            .label("perforated")
            .legend(|(x, y)| Circle::new((x + 12, y), 6, BLACK.stroke_width(1)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    root.present()?;
    Ok(())
}

/// The SVG of a ballistic limit: residual against impact velocity of every probe (filled: perforated,
/// hollow: not), the fitted Lambert–Jonas curve and the bracket as two vertical lines.
pub fn limit_svg(
    title: &str,
    probes: &[(f64, f64, bool)],
    curve: &[(f64, f64)],
    bracket: Option<[f64; 2]>,
) -> io::Result<String> {
    let mut svg = String::new();
    draw_limit(&mut svg, title, probes, curve, bracket)
        .map_err(|e| io::Error::other(format!("cannot draw the limit plot: {e}")))?;
    Ok(svg)
}

/// Writes `limit.svg` and `limit.png` into `dir`, atomically.
pub fn write_limit_plot(
    dir: &Path,
    title: &str,
    probes: &[(f64, f64, bool)],
    curve: &[(f64, f64)],
    bracket: Option<[f64; 2]>,
) -> io::Result<()> {
    write_svg_and_png(dir, "limit", &limit_svg(title, probes, curve, bracket)?)
}

fn draw_limit(
    svg: &mut String,
    title: &str,
    probes: &[(f64, f64, bool)],
    curve: &[(f64, f64)],
    bracket: Option<[f64; 2]>,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let xs = probes.iter().map(|p| p.0).chain(curve.iter().map(|c| c.0));
    let (xmin, xmax) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let (xmin, xmax) = if xmin.is_finite() {
        (0.0f64.min(xmin), xmax.max(xmin + 1.0))
    } else {
        (0.0, 1.0)
    };
    let ys = probes.iter().map(|p| p.1).chain(curve.iter().map(|c| c.1));
    let (ymin, ymax) = ys.fold((0.0f64, 1.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 20))
        .margin(18)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(xmin..1.05 * xmax, (ymin - 0.05 * (ymax - ymin))..1.1 * ymax)?;
    chart
        .configure_mesh()
        .x_desc("impact velocity (m/s)")
        .y_desc("residual velocity (m/s)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(246, 246, 246))
        .draw()?;
    if !curve.is_empty() {
        chart
            .draw_series(LineSeries::new(
                curve.iter().copied(),
                BOTTOM.stroke_width(2),
            ))?
            .label("Lambert–Jonas fit")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BOTTOM.stroke_width(2)));
    }
    if let Some([lo, hi]) = bracket {
        for v in [lo, hi] {
            chart.draw_series(LineSeries::new(
                [(v, ymin - 0.05 * (ymax - ymin)), (v, 1.1 * ymax)],
                RGBColor(150, 150, 150).stroke_width(1),
            ))?;
        }
    }
    chart
        .draw_series(
            probes
                .iter()
                .filter(|p| p.2)
                .map(|p| Circle::new((p.0, p.1), 5, TOP.filled())),
        )?
        .label("perforated")
        .legend(|(x, y)| Circle::new((x + 12, y), 5, TOP.filled()));
    chart
        .draw_series(
            probes
                .iter()
                .filter(|p| !p.2)
                .map(|p| Circle::new((p.0, p.1), 5, TOP.stroke_width(2))),
        )?
        .label("not perforated")
        .legend(|(x, y)| Circle::new((x + 12, y), 5, TOP.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    root.present()?;
    Ok(())
}

/// A tick label without trailing zeros: 40, 2.5, 0.25.
fn tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(v: f64, top: f64, bottom: f64, perforated: bool) -> SweepRow {
        SweepRow {
            velocity_m_s: v,
            top_area_mm2: top,
            bottom_area_mm2: bottom,
            edge_area_mm2: 0.0,
            top_centre_area_mm2: 0.0,
            top_edge_area_mm2: 0.0,
            bottom_centre_area_mm2: 0.0,
            bottom_edge_area_mm2: 0.0,
            residual_velocity_m_s: 0.0,
            perforated,
            max_force_n: 0.0,
            damping_j: 0.0,
            broken_bonds_j: 0.0,
            wall_time_s: 0.0,
        }
    }

    #[test]
    fn svg_uses_the_embedded_font_and_rasterises() {
        let rows = [
            row(30.0, 1.0, 0.5, false),
            row(100.0, 20.0, 25.0, false),
            row(200.0, 10.0, 30.0, true),
        ];
        let svg = sweep_svg("Fig. 9 test", &rows).expect("svg");
        assert!(svg.contains(r#"font-family="DejaVu Sans Mono""#));
        assert!(svg.contains("impact velocity (m/s)") && svg.contains("perforated"));
        let png = svg_to_png(&svg).expect("png");
        assert!(png.starts_with(b"\x89PNG"));
        if let Some(path) = std::env::var_os("PDIMPACT_SAMPLE_SWEEP_PNG") {
            std::fs::write(path, &png).expect("write sample");
        }
    }

    #[test]
    fn ticks_drop_trailing_zeros() {
        assert_eq!(tick(40.0), "40");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(-0.0001), "0");
        assert_eq!(tick(0.125), "0.125");
    }

    #[test]
    fn one_point_and_no_damage_still_draw() {
        assert!(sweep_svg("one", &[row(60.0, 0.0, 0.0, false)]).is_ok());
        assert!(sweep_svg("none", &[]).is_ok());
    }
}
