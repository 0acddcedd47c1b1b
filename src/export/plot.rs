//! The sweep plot (the paper's Fig. 9): damaged area of the top and bottom faces against impact
//! velocity, drawn with plotters into SVG and rasterised to PNG with resvg.
//!
//! plotters' SVG backend writes text as `<text font-family="…">`; the family is set to the DejaVu Sans
//! Mono that [`svg_to_png`] embeds, so the PNG has its labels on every machine (a browser showing the SVG
//! falls back to its own monospace font).

use std::io;
use std::path::Path;

use plotters::prelude::*;

use super::atomic::write_atomic;
use super::raster::svg_to_png;
use super::tables::SweepRow;

/// Font family of every text element (embedded by the rasteriser).
const FONT: &str = "DejaVu Sans Mono";
/// Plot size in pixels.
const SIZE: (u32, u32) = (960, 600);
/// Colour of the top-face series.
const TOP: RGBColor = RGBColor(200, 40, 40);
/// Colour of the bottom-face series.
const BOTTOM: RGBColor = RGBColor(30, 90, 200);

/// The SVG text of the sweep plot. `title` heads it; rows need not be sorted.
pub fn sweep_svg(title: &str, rows: &[SweepRow]) -> io::Result<String> {
    let mut rows = rows.to_vec();
    rows.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    let mut svg = String::new();
    draw(&mut svg, title, &rows)
        .map_err(|e| io::Error::other(format!("cannot draw the sweep plot: {e}")))?;
    Ok(svg)
}

/// Writes `sweep.svg` and `sweep.png` into `dir`, atomically.
pub fn write_sweep_plot(dir: &Path, title: &str, rows: &[SweepRow]) -> io::Result<()> {
    let svg = sweep_svg(title, rows)?;
    let png = svg_to_png(&svg).map_err(io::Error::other)?;
    write_atomic(&dir.join("sweep.svg"), svg.as_bytes())?;
    write_atomic(&dir.join("sweep.png"), &png)
}

/// Axis ranges: velocities padded by half a step (10 m/s for one point), areas from 0 to 110 % of the
/// largest.
fn ranges(rows: &[SweepRow]) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let vmin = rows.first().map_or(0.0, |r| r.velocity_m_s);
    let vmax = rows.last().map_or(1.0, |r| r.velocity_m_s);
    let pad = if rows.len() > 1 {
        0.5 * (vmax - vmin) / (rows.len() - 1) as f64
    } else {
        10.0
    };
    let amax = rows
        .iter()
        .flat_map(|r| [r.top_area_mm2, r.bottom_area_mm2])
        .filter(|a| a.is_finite())
        .fold(0.0, f64::max);
    let amax = if amax > 0.0 { 1.1 * amax } else { 1.0 };
    ((vmin - pad)..(vmax + pad), 0.0..amax)
}

fn draw(
    svg: &mut String,
    title: &str,
    rows: &[SweepRow],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (x, y) = ranges(rows);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(18)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc("impact velocity (m/s)")
        .y_desc("damaged area (mm²)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(246, 246, 246))
        .draw()?;
    let series = [
        (
            "top face (impacted)",
            TOP,
            rows.iter()
                .map(|r| (r.velocity_m_s, r.top_area_mm2))
                .collect::<Vec<_>>(),
        ),
        (
            "bottom face",
            BOTTOM,
            rows.iter()
                .map(|r| (r.velocity_m_s, r.bottom_area_mm2))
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
    let perforated: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.perforated)
        .flat_map(|r| {
            [
                (r.velocity_m_s, r.top_area_mm2),
                (r.velocity_m_s, r.bottom_area_mm2),
            ]
        })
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
