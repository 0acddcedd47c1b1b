//! Point clouds as VTK XML UnstructuredGrid files (`.vtu`), and `.pvd` collections that put a series of
//! them on a time axis, for ParaView, VisIt and meshio.
//!
//! The format is ASCII: it is what every reader accepts, and numbers are written in Rust's shortest
//! round-trip notation (`{:?}`), so every `f64` reads back bit for bit. Non-finite values are written as
//! `NaN`, `inf` and `-inf`. Each point is its own `VTK_VERTEX` cell, so ParaView shows the nodes without
//! a Glyph filter.

use std::borrow::Cow;
use std::collections::HashSet;
use std::fmt::Debug;
use std::io::{self, Write};
use std::path::Path;

use super::atomic::write_atomic_with;

/// `VTK_VERTEX`: a cell made of one point.
const VTK_VERTEX: u8 = 1;
/// Scalars per text line, to keep lines of a few hundred characters at most.
const SCALARS_PER_LINE: usize = 8;
const DATA_INDENT: &str = "          ";

/// Nodes and the per-node arrays to attach to them.
#[derive(Debug, Clone, Default)]
pub struct PointCloud<'a> {
    /// Node positions (m).
    pub points: &'a [[f64; 3]],
    /// Named per-node arrays (names unique), each with one entry per point, e.g. `("damage", F64(..))`.
    pub scalars: Vec<(&'a str, PointData<'a>)>,
}

/// One per-node array, in the VTK type that matches it.
#[derive(Debug, Clone, Copy)]
pub enum PointData<'a> {
    /// `Float64`, one component (damage, stretch, …).
    F64(&'a [f64]),
    /// `Float64`, three components (displacement, velocity, …).
    Vec3(&'a [[f64; 3]]),
    /// `Int32`, one component (layer index, node id, …).
    I32(&'a [i32]),
    /// `UInt8`, one component (flags, material id, …).
    U8(&'a [u8]),
}

impl PointData<'_> {
    /// Number of points the array covers (tuples, not components).
    pub fn len(&self) -> usize {
        match self {
            PointData::F64(v) => v.len(),
            PointData::Vec3(v) => v.len(),
            PointData::I32(v) => v.len(),
            PointData::U8(v) => v.len(),
        }
    }

    /// Whether the array covers no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn vtk_type(&self) -> &'static str {
        match self {
            PointData::F64(_) | PointData::Vec3(_) => "Float64",
            PointData::I32(_) => "Int32",
            PointData::U8(_) => "UInt8",
        }
    }

    fn components(&self) -> usize {
        match self {
            PointData::Vec3(_) => 3,
            _ => 1,
        }
    }

    fn write_values(&self, w: &mut dyn Write) -> io::Result<()> {
        match self {
            PointData::F64(v) => write_values(w, v.iter(), SCALARS_PER_LINE),
            PointData::Vec3(v) => write_values(w, v.as_flattened().iter(), 3),
            PointData::I32(v) => write_values(w, v.iter(), SCALARS_PER_LINE),
            PointData::U8(v) => write_values(w, v.iter(), SCALARS_PER_LINE),
        }
    }
}

/// Writes `cloud` as an ASCII `.vtu` file, atomically (see [`write_atomic_with`]).
///
/// Fails with [`io::ErrorKind::InvalidInput`], writing nothing, when an array's length differs from the
/// number of points or two arrays share a name.
pub fn write_vtu(path: &Path, cloud: &PointCloud) -> io::Result<()> {
    validate(cloud)?;
    write_atomic_with(path, |w| write_vtu_to(w, cloud))
}

/// Streams `cloud` as an ASCII VTK UnstructuredGrid document into `w` (same checks as [`write_vtu`]).
pub fn write_vtu_to(w: &mut dyn Write, cloud: &PointCloud) -> io::Result<()> {
    validate(cloud)?;
    let n = cloud.points.len();
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(w, r#"    <Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#)?;
    write_point_data(w, &cloud.scalars)?;
    writeln!(w, "      <Points>")?;
    write_data_array(w, "Float64", "Points", 3, |w| {
        write_values(w, cloud.points.as_flattened().iter(), 3)
    })?;
    writeln!(w, "      </Points>")?;
    write_vertex_cells(w, n)?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")
}

/// Writes a ParaView collection (`.pvd`) listing `(time in s, .vtu file name relative to the .pvd)`
/// entries, atomically, so a run's frames load as one animated data set.
///
/// Fails with [`io::ErrorKind::InvalidInput`], writing nothing, for a non-finite time.
pub fn write_pvd(path: &Path, entries: &[(f64, &str)]) -> io::Result<()> {
    validate_times(entries)?;
    write_atomic_with(path, |w| write_pvd_to(w, entries))
}

/// Streams a `.pvd` collection into `w` (same checks as [`write_pvd`]).
pub fn write_pvd_to(w: &mut dyn Write, entries: &[(f64, &str)]) -> io::Result<()> {
    validate_times(entries)?;
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(w, "  <Collection>")?;
    for (time, file) in entries {
        writeln!(
            w,
            r#"    <DataSet timestep="{time:?}" group="" part="0" file="{}"/>"#,
            escape(file)
        )?;
    }
    writeln!(w, "  </Collection>")?;
    writeln!(w, "</VTKFile>")
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

fn validate(cloud: &PointCloud) -> io::Result<()> {
    let n = cloud.points.len();
    let mut names = HashSet::new();
    for (name, data) in &cloud.scalars {
        if data.len() != n {
            return Err(invalid(format!(
                "point array {name:?} has {} entries for {n} points",
                data.len()
            )));
        }
        if !names.insert(*name) {
            return Err(invalid(format!("two point arrays are named {name:?}")));
        }
    }
    Ok(())
}

fn validate_times(entries: &[(f64, &str)]) -> io::Result<()> {
    match entries.iter().find(|(t, _)| !t.is_finite()) {
        Some((t, file)) => Err(invalid(format!("time {t} of {file:?} is not finite"))),
        None => Ok(()),
    }
}

fn write_point_data(w: &mut dyn Write, scalars: &[(&str, PointData)]) -> io::Result<()> {
    writeln!(w, "      <PointData>")?;
    for (name, data) in scalars {
        write_data_array(w, data.vtk_type(), name, data.components(), |w| {
            data.write_values(w)
        })?;
    }
    writeln!(w, "      </PointData>")
}

/// One `VTK_VERTEX` cell per point: connectivity `0..n`, offsets `1..=n`.
fn write_vertex_cells(w: &mut dyn Write, n: usize) -> io::Result<()> {
    writeln!(w, "      <Cells>")?;
    write_data_array(w, "Int64", "connectivity", 1, |w| {
        write_values(w, 0..n, SCALARS_PER_LINE)
    })?;
    write_data_array(w, "Int64", "offsets", 1, |w| {
        write_values(w, 1..=n, SCALARS_PER_LINE)
    })?;
    write_data_array(w, "UInt8", "types", 1, |w| {
        write_values(w, std::iter::repeat_n(VTK_VERTEX, n), SCALARS_PER_LINE * 4)
    })?;
    writeln!(w, "      </Cells>")
}

/// A `<DataArray>` element whose content `body` writes.
fn write_data_array(
    w: &mut dyn Write,
    vtk_type: &str,
    name: &str,
    components: usize,
    body: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let components = if components == 1 {
        String::new()
    } else {
        format!(r#" NumberOfComponents="{components}""#)
    };
    writeln!(
        w,
        r#"        <DataArray type="{vtk_type}" Name="{}"{components} format="ascii">"#,
        escape(name)
    )?;
    body(w)?;
    writeln!(w, "        </DataArray>")
}

/// Writes `values` separated by spaces, `per_line` to a line. `Debug` is the shortest round-trip form for
/// floats and the plain decimal form for integers.
fn write_values<T: Debug>(
    w: &mut dyn Write,
    values: impl IntoIterator<Item = T>,
    per_line: usize,
) -> io::Result<()> {
    let mut in_line = 0;
    for value in values {
        if in_line == 0 {
            w.write_all(DATA_INDENT.as_bytes())?;
        } else {
            w.write_all(b" ")?;
        }
        write!(w, "{value:?}")?;
        in_line += 1;
        if in_line == per_line {
            w.write_all(b"\n")?;
            in_line = 0;
        }
    }
    if in_line > 0 {
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Escapes the XML special characters of an attribute value.
fn escape(s: &str) -> Cow<'_, str> {
    if !s.contains(['&', '<', '>', '"', '\'']) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRICKY: [f64; 8] = [
        0.1,
        1.0 / 3.0,
        -0.0,
        1e-300,
        f64::MAX,
        5e-324,
        -2.5e-7,
        123456789.0,
    ];

    fn render(cloud: &PointCloud) -> String {
        let mut out = Vec::new();
        write_vtu_to(&mut out, cloud).expect("write vtu");
        String::from_utf8(out).expect("utf-8")
    }

    fn data_array<'a, 'i>(doc: &'a roxmltree::Document<'i>, name: &str) -> roxmltree::Node<'a, 'i> {
        doc.descendants()
            .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == Some(name))
            .unwrap_or_else(|| panic!("no DataArray {name:?}"))
    }

    fn values<T: std::str::FromStr>(node: roxmltree::Node) -> Vec<T>
    where
        T::Err: Debug,
    {
        node.text()
            .unwrap_or("")
            .split_whitespace()
            .map(|s| s.parse().expect("number"))
            .collect()
    }

    fn sample_points() -> Vec<[f64; 3]> {
        (0..8)
            .map(|i| [TRICKY[i], -TRICKY[7 - i], i as f64 * 1e-3])
            .collect()
    }

    #[test]
    fn document_structure_and_counts() {
        let points = sample_points();
        let damage: Vec<f64> = TRICKY.to_vec();
        let velocity: Vec<[f64; 3]> = points.iter().map(|p| [p[2], p[0], -1.5]).collect();
        let layer: Vec<i32> = vec![i32::MIN, -1, 0, 1, 2, 3, 4, i32::MAX];
        let flags: Vec<u8> = vec![0, 1, 2, 3, 127, 128, 254, 255];
        let cloud = PointCloud {
            points: &points,
            scalars: vec![
                ("damage", PointData::F64(&damage)),
                ("velocity", PointData::Vec3(&velocity)),
                ("layer", PointData::I32(&layer)),
                ("flags", PointData::U8(&flags)),
            ],
        };
        let text = render(&cloud);
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "VTKFile");
        assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
        let piece = doc
            .descendants()
            .find(|n| n.has_tag_name("Piece"))
            .expect("Piece");
        assert_eq!(piece.attribute("NumberOfPoints"), Some("8"));
        assert_eq!(piece.attribute("NumberOfCells"), Some("8"));

        let arrays: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("DataArray"))
            .collect();
        assert_eq!(arrays.len(), 4 + 1 + 3);
        for array in &arrays {
            let components: usize = array
                .attribute("NumberOfComponents")
                .map_or(1, |c| c.parse().expect("components"));
            let count = values::<String>(*array).len();
            assert_eq!(count, 8 * components, "{:?}", array.attribute("Name"));
            assert_eq!(array.attribute("format"), Some("ascii"));
        }

        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let read_damage: Vec<f64> = values(data_array(&doc, "damage"));
        assert_eq!(bits(&read_damage), bits(&damage));
        let read_points: Vec<f64> = values(data_array(&doc, "Points"));
        assert_eq!(bits(&read_points), bits(points.as_flattened()));
        let read_velocity: Vec<f64> = values(data_array(&doc, "velocity"));
        assert_eq!(bits(&read_velocity), bits(velocity.as_flattened()));
        assert_eq!(values::<i32>(data_array(&doc, "layer")), layer);
        assert_eq!(values::<u8>(data_array(&doc, "flags")), flags);
        assert_eq!(data_array(&doc, "layer").attribute("type"), Some("Int32"));
        assert_eq!(data_array(&doc, "flags").attribute("type"), Some("UInt8"));

        let connectivity: Vec<i64> = values(data_array(&doc, "connectivity"));
        assert_eq!(connectivity, (0..8).collect::<Vec<_>>());
        let offsets: Vec<i64> = values(data_array(&doc, "offsets"));
        assert_eq!(offsets, (1..=8).collect::<Vec<_>>());
        assert_eq!(values::<u8>(data_array(&doc, "types")), vec![VTK_VERTEX; 8]);
    }

    #[test]
    fn non_finite_values_round_trip() {
        let points = [[0.0; 3]; 3];
        let v = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let cloud = PointCloud {
            points: &points,
            scalars: vec![("v", PointData::F64(&v))],
        };
        let text = render(&cloud);
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let read: Vec<f64> = values(data_array(&doc, "v"));
        assert!(read[0].is_nan());
        assert_eq!(read[1..], v[1..]);
    }

    #[test]
    fn empty_cloud_is_valid() {
        let text = render(&PointCloud::default());
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let piece = doc
            .descendants()
            .find(|n| n.has_tag_name("Piece"))
            .expect("Piece");
        assert_eq!(piece.attribute("NumberOfPoints"), Some("0"));
        assert!(values::<f64>(data_array(&doc, "Points")).is_empty());
    }

    #[test]
    fn names_are_escaped() {
        let points = [[1.0, 2.0, 3.0]];
        let name = r#"a<b & "c"'"#;
        let cloud = PointCloud {
            points: &points,
            scalars: vec![(name, PointData::U8(&[7]))],
        };
        let text = render(&cloud);
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        assert_eq!(values::<u8>(data_array(&doc, name)), [7]);
    }

    #[test]
    fn wrong_length_and_duplicate_names_are_rejected_without_a_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("bad.vtu");
        let points = [[0.0; 3]; 2];
        let short = PointCloud {
            points: &points,
            scalars: vec![("d", PointData::F64(&[1.0]))],
        };
        let err = write_vtu(&path, &short).expect_err("length mismatch");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        let twice = PointCloud {
            points: &points,
            scalars: vec![
                ("d", PointData::I32(&[1, 2])),
                ("d", PointData::U8(&[1, 2])),
            ],
        };
        let err = write_vtu(&path, &twice).expect_err("duplicate name");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(!path.exists());
        assert!(std::fs::read_dir(dir.path()).expect("dir").next().is_none());
    }

    #[test]
    fn write_vtu_writes_the_same_document_to_disk() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("frame_0000.vtu");
        let points = sample_points();
        let cloud = PointCloud {
            points: &points,
            scalars: vec![("damage", PointData::F64(&TRICKY))],
        };
        write_vtu(&path, &cloud).expect("write vtu");
        let on_disk = std::fs::read_to_string(&path).expect("read back");
        assert_eq!(on_disk, render(&cloud));
    }

    #[test]
    fn pvd_lists_times_and_files() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("run.pvd");
        let entries = [
            (0.0, "frame_0000.vtu"),
            (1e-5 / 3.0, "frame_0001.vtu"),
            (2.5e-4, "a&b.vtu"),
        ];
        write_pvd(&path, &entries).expect("write pvd");
        let text = std::fs::read_to_string(&path).expect("read back");
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
        let sets: Vec<(f64, &str)> = doc
            .descendants()
            .filter(|n| n.has_tag_name("DataSet"))
            .map(|n| {
                let t = n.attribute("timestep").expect("timestep");
                (t.parse().expect("time"), n.attribute("file").expect("file"))
            })
            .collect();
        assert_eq!(sets, entries);
    }

    #[test]
    fn pvd_rejects_non_finite_times() {
        let mut out = Vec::new();
        let err = write_pvd_to(&mut out, &[(f64::NAN, "x.vtu")]).expect_err("NaN time");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(out.is_empty());
    }

    /// Set `PDIMPACT_SAMPLE_VTU=/path/out.vtu` to keep a sample for checking with meshio or ParaView.
    #[test]
    fn sample_vtu() {
        let points = sample_points();
        let velocity: Vec<[f64; 3]> = points.iter().map(|p| [p[2], 0.0, -1.5]).collect();
        let layer: Vec<i32> = (0..8).collect();
        let cloud = PointCloud {
            points: &points,
            scalars: vec![
                ("damage", PointData::F64(&TRICKY)),
                ("velocity", PointData::Vec3(&velocity)),
                ("layer", PointData::I32(&layer)),
                ("flags", PointData::U8(&[0, 1, 0, 1, 0, 1, 0, 1])),
            ],
        };
        assert!(!render(&cloud).is_empty());
        if let Some(path) = std::env::var_os("PDIMPACT_SAMPLE_VTU") {
            let path = std::path::PathBuf::from(path);
            write_vtu(&path, &cloud).expect("write sample vtu");
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            write_pvd(&path.with_extension("pvd"), &[(1e-6, name.as_str())]).expect("pvd");
        }
    }
}
