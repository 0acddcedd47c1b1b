//! Point clouds as VTK XML UnstructuredGrid files (`.vtu`), and `.pvd` collections that put a series of
//! them on a time axis, for ParaView, VisIt and meshio.
//!
//! Two encodings ([`VtuFormat`]):
//! - **binary** (the default): every array as little-endian bytes in one raw `<AppendedData>` block,
//!   zlib-compressed in 64 KiB blocks (`compressor="vtkZLibDataCompressor"`, `header_type="UInt64"`),
//!   the layout VTK itself writes; values are the `f64`s bit for bit.
//! - **ascii**: numbers as text in Rust's shortest round-trip notation (`{:?}`), so every `f64` also reads
//!   back bit for bit; non-finite values are written as `NaN`, `inf` and `-inf`. Larger and slower, but
//!   readable with a text editor and by any reader.
//!
//! Each point is its own `VTK_VERTEX` cell, so ParaView shows the nodes without a Glyph filter.

use std::collections::HashSet;
use std::fmt::Debug;
use std::io::{self, Write};
use std::path::Path;

use flate2::write::ZlibEncoder;
use flate2::Compression;

use super::svg::escape;
use crate::atomic::write_atomic_with;

/// `VTK_VERTEX`: a cell made of one point.
const VTK_VERTEX: u8 = 1;
/// Scalars per text line, to keep lines of a few hundred characters at most.
const SCALARS_PER_LINE: usize = 8;
const DATA_INDENT: &str = "          ";
/// Uncompressed bytes per zlib block of the binary encoding (VTK's reader takes any size; 64 KiB keeps
/// the per-block header small and lets readers decompress block by block).
const BLOCK_BYTES: usize = 1 << 16;

/// How the arrays of a `.vtu` file are encoded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum VtuFormat {
    /// zlib-compressed little-endian bytes in a raw appended block.
    #[default]
    Binary,
    /// Numbers as text, shortest round-trip form.
    Ascii,
}

/// Nodes and the per-node arrays to attach to them.
#[derive(Debug, Clone, Default)]
pub struct PointCloud<'a> {
    /// Node positions (m).
    pub points: &'a [[f64; 3]],
    /// Named per-node arrays (names unique), each with one entry per point, e.g. `("damage", F64(..))`.
    pub scalars: Vec<(&'a str, PointData<'a>)>,
    /// Simulated time of the state (s), written as the `TimeValue` field VTK readers take as the
    /// file's time, so that a plain series of files (without the `.pvd`) keeps its times.
    pub time_s: Option<f64>,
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

    /// The values as little-endian bytes.
    fn le_bytes(&self) -> Vec<u8> {
        match self {
            PointData::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            PointData::Vec3(v) => v
                .as_flattened()
                .iter()
                .flat_map(|x| x.to_le_bytes())
                .collect(),
            PointData::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            PointData::U8(v) => v.to_vec(),
        }
    }
}

/// Writes `cloud` as a `.vtu` file in `format`, atomically (see [`write_atomic_with`]).
///
/// Fails with [`io::ErrorKind::InvalidInput`], writing nothing, when an array's length differs from the
/// number of points or two arrays share a name.
pub fn write_vtu(path: &Path, cloud: &PointCloud, format: VtuFormat) -> io::Result<()> {
    validate(cloud)?;
    write_atomic_with(path, |w| write_vtu_to(w, cloud, format))
}

/// One array of the document: its attributes and how to write its values.
struct Array<'a> {
    vtk_type: &'static str,
    name: &'a str,
    components: usize,
    data: ArrayData<'a>,
}

enum ArrayData<'a> {
    Point(PointData<'a>),
    /// `0..n` (connectivity) or `1..=n` (offsets) as Int64.
    Counting {
        from: usize,
        n: usize,
    },
    /// `n` times `VTK_VERTEX` as UInt8.
    Types(usize),
}

impl Array<'_> {
    fn write_text(&self, w: &mut dyn Write) -> io::Result<()> {
        match self.data {
            ArrayData::Point(d) => d.write_values(w),
            ArrayData::Counting { from, n } => write_values(w, from..from + n, SCALARS_PER_LINE),
            ArrayData::Types(n) => {
                write_values(w, std::iter::repeat_n(VTK_VERTEX, n), SCALARS_PER_LINE * 4)
            }
        }
    }

    fn le_bytes(&self) -> Vec<u8> {
        match self.data {
            ArrayData::Point(d) => d.le_bytes(),
            ArrayData::Counting { from, n } => (from..from + n)
                .flat_map(|i| (i as i64).to_le_bytes())
                .collect(),
            ArrayData::Types(n) => vec![VTK_VERTEX; n],
        }
    }
}

/// The arrays of `cloud` in document order: point data, points, then the vertex cells (connectivity
/// `0..n`, offsets `1..=n`, types).
fn arrays<'a>(cloud: &PointCloud<'a>) -> Vec<Array<'a>> {
    let n = cloud.points.len();
    let mut out: Vec<Array> = cloud
        .scalars
        .iter()
        .map(|(name, data)| Array {
            vtk_type: data.vtk_type(),
            name,
            components: data.components(),
            data: ArrayData::Point(*data),
        })
        .collect();
    out.push(Array {
        vtk_type: "Float64",
        name: "Points",
        components: 3,
        data: ArrayData::Point(PointData::Vec3(cloud.points)),
    });
    for (name, from) in [("connectivity", 0), ("offsets", 1)] {
        out.push(Array {
            vtk_type: "Int64",
            name,
            components: 1,
            data: ArrayData::Counting { from, n },
        });
    }
    out.push(Array {
        vtk_type: "UInt8",
        name: "types",
        components: 1,
        data: ArrayData::Types(n),
    });
    out
}

/// Streams `cloud` as a VTK UnstructuredGrid document in `format` into `w` (same checks as
/// [`write_vtu`]).
pub fn write_vtu_to(w: &mut dyn Write, cloud: &PointCloud, format: VtuFormat) -> io::Result<()> {
    validate(cloud)?;
    let n = cloud.points.len();
    let arrays = arrays(cloud);
    // Binary: the compressed blocks of every array, and each one's offset into the appended data.
    let blobs: Vec<Vec<u8>> = match format {
        VtuFormat::Ascii => Vec::new(),
        VtuFormat::Binary => arrays
            .iter()
            .map(|a| compressed(&a.le_bytes()))
            .collect::<io::Result<_>>()?,
    };
    // The TimeValue field first in the appended data (binary), then the arrays.
    let time_blob = match (format, cloud.time_s) {
        (VtuFormat::Binary, Some(t)) => Some(compressed(&t.to_le_bytes())?),
        _ => None,
    };
    let mut offsets = Vec::with_capacity(blobs.len());
    let mut offset = time_blob.as_ref().map_or(0, Vec::len);
    for b in &blobs {
        offsets.push(offset);
        offset += b.len();
    }
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    match format {
        VtuFormat::Ascii => writeln!(
            w,
            r#"<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">"#
        )?,
        VtuFormat::Binary => writeln!(
            w,
            r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">"#
        )?,
    }
    writeln!(w, "  <UnstructuredGrid>")?;
    if let Some(t) = cloud.time_s {
        // VTK's convention for the time of a dataset: a one-tuple field array named TimeValue.
        writeln!(w, "    <FieldData>")?;
        let head = r#"      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1""#;
        match format {
            VtuFormat::Ascii => writeln!(w, r#"{head} format="ascii">{t:?}</DataArray>"#)?,
            VtuFormat::Binary => writeln!(w, r#"{head} format="appended" offset="0"/>"#)?,
        }
        writeln!(w, "    </FieldData>")?;
    }
    writeln!(w, r#"    <Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#)?;
    let points_at = cloud.scalars.len();
    let write_array = |w: &mut dyn Write, i: usize| -> io::Result<()> {
        let a = &arrays[i];
        let components = if a.components == 1 {
            String::new()
        } else {
            format!(r#" NumberOfComponents="{}""#, a.components)
        };
        let head = format!(
            r#"        <DataArray type="{}" Name="{}"{components}"#,
            a.vtk_type,
            escape(a.name)
        );
        match format {
            VtuFormat::Ascii => {
                writeln!(w, r#"{head} format="ascii">"#)?;
                a.write_text(w)?;
                writeln!(w, "        </DataArray>")
            }
            VtuFormat::Binary => {
                writeln!(w, r#"{head} format="appended" offset="{}"/>"#, offsets[i])
            }
        }
    };
    writeln!(w, "      <PointData>")?;
    for i in 0..points_at {
        write_array(w, i)?;
    }
    writeln!(w, "      </PointData>")?;
    writeln!(w, "      <Points>")?;
    write_array(w, points_at)?;
    writeln!(w, "      </Points>")?;
    writeln!(w, "      <Cells>")?;
    for i in points_at + 1..arrays.len() {
        write_array(w, i)?;
    }
    writeln!(w, "      </Cells>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    if format == VtuFormat::Binary {
        write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
        if let Some(b) = &time_blob {
            w.write_all(b)?;
        }
        for b in &blobs {
            w.write_all(b)?;
        }
        writeln!(w, "\n  </AppendedData>")?;
    }
    writeln!(w, "</VTKFile>")
}

/// `raw` as VTK's compressed layout: a UInt64 header `[blocks, block size, size of the last partial
/// block (0: none), compressed size of each block]`, then the zlib streams of the blocks.
fn compressed(raw: &[u8]) -> io::Result<Vec<u8>> {
    let mut streams = Vec::new();
    for block in raw.chunks(BLOCK_BYTES) {
        let mut z = ZlibEncoder::new(Vec::new(), Compression::new(6));
        z.write_all(block)?;
        streams.push(z.finish()?);
    }
    let header = [
        streams.len() as u64,
        BLOCK_BYTES as u64,
        (raw.len() % BLOCK_BYTES) as u64,
    ]
    .into_iter()
    .chain(streams.iter().map(|s| s.len() as u64));
    let mut out: Vec<u8> = header.flat_map(u64::to_le_bytes).collect();
    for s in &streams {
        out.extend_from_slice(s);
    }
    Ok(out)
}

/// Writes a ParaView collection (`.pvd`) listing `(time in s, .vtu file name relative to the .pvd)`
/// entries, atomically, so a run's frames load as one animated data set.
///
/// Fails with [`io::ErrorKind::InvalidInput`], writing nothing, for a non-finite time.
pub fn write_pvd(path: &Path, entries: &[(f64, &str)]) -> io::Result<()> {
    validate_times(entries)?;
    write_atomic_with(path, |w| write_pvd_to(w, entries))
}

/// Streams a `.pvd` collection into `w` (same checks as [`write_pvd`]). Times are written as
/// [`time_text`].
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
            r#"    <DataSet timestep="{}" group="" part="0" file="{}"/>"#,
            time_text(*time),
            escape(file)
        )?;
    }
    writeln!(w, "  </Collection>")?;
    writeln!(w, "</VTKFile>")
}

/// A frame time as the shortest decimal that round-trips at 12 significant digits: `step × Δt` carries
/// binary noise in its last bits (100 × 5e-8 is 4.9999999999999996e-6), which is far below any time step
/// (Δt / t ≥ 1e-12 for runs of less than 10¹² steps), so `5e-6` is written. Exactly the `{:?}` form of
/// the value rounded to 12 digits.
pub fn time_text(t: f64) -> String {
    let rounded: f64 = format!("{t:.11e}").parse().unwrap_or(t);
    format!("{rounded:?}")
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

fn validate(cloud: &PointCloud) -> io::Result<()> {
    if let Some(t) = cloud.time_s.filter(|t| !t.is_finite()) {
        return Err(invalid(format!("time {t} is not finite")));
    }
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

#[cfg(test)]
#[path = "../../tests/it/vtu_reader.rs"]
mod vtu_reader;

#[cfg(test)]
mod tests {
    use super::vtu_reader::Vtu;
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
    const FORMATS: [VtuFormat; 2] = [VtuFormat::Binary, VtuFormat::Ascii];

    fn render(cloud: &PointCloud, format: VtuFormat) -> Vec<u8> {
        let mut out = Vec::new();
        write_vtu_to(&mut out, cloud, format).expect("write vtu");
        out
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn sample_points(n: usize) -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| [TRICKY[i % 8], -TRICKY[7 - i % 8], i as f64 * 1e-3])
            .collect()
    }

    #[test]
    fn document_structure_counts_and_values_in_both_encodings() {
        // 9,000 points: the Vec3 arrays (216,000 bytes) span four 64 KiB zlib blocks, the last partial.
        for n in [8, 9000] {
            let points = sample_points(n);
            let damage: Vec<f64> = (0..n).map(|i| TRICKY[(i * 3) % 8]).collect();
            let velocity: Vec<[f64; 3]> = points.iter().map(|p| [p[2], p[0], -1.5]).collect();
            let layer: Vec<i32> = (0..n)
                .map(|i| [i32::MIN, -1, 0, 1, 2, 3, 4, i32::MAX][i % 8])
                .collect();
            let flags: Vec<u8> = (0..n)
                .map(|i| [0, 1, 2, 3, 127, 128, 254, 255][i % 8])
                .collect();
            let cloud = PointCloud {
                time_s: None,
                points: &points,
                scalars: vec![
                    ("damage", PointData::F64(&damage)),
                    ("velocity", PointData::Vec3(&velocity)),
                    ("layer", PointData::I32(&layer)),
                    ("flags", PointData::U8(&flags)),
                ],
            };
            for format in FORMATS {
                let vtu = Vtu::parse(&render(&cloud, format));
                assert_eq!((vtu.points, vtu.cells), (n, n));
                assert_eq!(vtu.arrays.len(), 4 + 1 + 3);
                assert_eq!(
                    vtu.point_data_names(),
                    ["damage", "velocity", "layer", "flags"]
                );
                for a in &vtu.arrays {
                    assert_eq!(a.values.len(), n * a.components, "{}", a.name);
                    let expected = match format {
                        VtuFormat::Ascii => "ascii",
                        VtuFormat::Binary => "appended",
                    };
                    assert_eq!(a.format, expected);
                }
                assert_eq!(bits(vtu.values("damage")), bits(&damage));
                assert_eq!(bits(vtu.values("Points")), bits(points.as_flattened()));
                assert_eq!(bits(vtu.values("velocity")), bits(velocity.as_flattened()));
                let as_f64 = |v: &[i32]| v.iter().map(|&x| x as f64).collect::<Vec<_>>();
                assert_eq!(vtu.values("layer"), as_f64(&layer));
                let flags_f64: Vec<f64> = flags.iter().map(|&x| x as f64).collect();
                assert_eq!(vtu.values("flags"), flags_f64);
                assert_eq!(vtu.array("layer").vtk_type, "Int32");
                assert_eq!(vtu.array("flags").vtk_type, "UInt8");
                let count: Vec<f64> = (0..n).map(|i| i as f64).collect();
                assert_eq!(vtu.values("connectivity"), count);
                let offsets: Vec<f64> = (1..=n).map(|i| i as f64).collect();
                assert_eq!(vtu.values("offsets"), offsets);
                assert_eq!(vtu.values("types"), vec![VTK_VERTEX as f64; n]);
            }
        }
    }

    #[test]
    fn non_finite_values_round_trip() {
        let points = [[0.0; 3]; 3];
        let v = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let cloud = PointCloud {
            time_s: None,
            points: &points,
            scalars: vec![("v", PointData::F64(&v))],
        };
        for format in FORMATS {
            let read = Vtu::parse(&render(&cloud, format)).values("v").to_vec();
            assert!(read[0].is_nan());
            assert_eq!(read[1..], v[1..]);
        }
    }

    #[test]
    fn empty_cloud_is_valid() {
        for format in FORMATS {
            let vtu = Vtu::parse(&render(&PointCloud::default(), format));
            assert_eq!(vtu.points, 0);
            assert!(vtu.values("Points").is_empty());
        }
    }

    #[test]
    fn names_are_escaped() {
        let points = [[1.0, 2.0, 3.0]];
        let name = r#"a<b & "c"'"#;
        let cloud = PointCloud {
            time_s: None,
            points: &points,
            scalars: vec![(name, PointData::U8(&[7]))],
        };
        for format in FORMATS {
            assert_eq!(Vtu::parse(&render(&cloud, format)).values(name), [7.0]);
        }
    }

    #[test]
    fn wrong_length_and_duplicate_names_are_rejected_without_a_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("bad.vtu");
        let points = [[0.0; 3]; 2];
        let short = PointCloud {
            time_s: None,
            points: &points,
            scalars: vec![("d", PointData::F64(&[1.0]))],
        };
        let twice = PointCloud {
            time_s: None,
            points: &points,
            scalars: vec![
                ("d", PointData::I32(&[1, 2])),
                ("d", PointData::U8(&[1, 2])),
            ],
        };
        for format in FORMATS {
            let err = write_vtu(&path, &short, format).expect_err("length mismatch");
            assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
            let err = write_vtu(&path, &twice, format).expect_err("duplicate name");
            assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        }
        assert!(!path.exists());
        assert!(std::fs::read_dir(dir.path()).expect("dir").next().is_none());
    }

    #[test]
    fn write_vtu_writes_the_same_document_to_disk() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("frame_0000.vtu");
        let points = sample_points(8);
        let cloud = PointCloud {
            time_s: None,
            points: &points,
            scalars: vec![("damage", PointData::F64(&TRICKY))],
        };
        for format in FORMATS {
            write_vtu(&path, &cloud, format).expect("write vtu");
            assert_eq!(
                std::fs::read(&path).expect("read back"),
                render(&cloud, format)
            );
        }
    }

    #[test]
    fn pvd_lists_times_and_files() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("run.pvd");
        let entries = [
            (0.0, "frame_0000.vtu"),
            (2.5e-6, "frame_0001.vtu"),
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
    fn times_are_written_without_binary_noise() {
        // 100 steps of 5e-8 s: the product is 4.9999999999999996e-6 in binary.
        let t = 100.0 * 5e-8;
        assert_eq!(format!("{t:?}"), "4.9999999999999996e-6");
        assert_eq!(time_text(t), "5e-6");
        assert_eq!(time_text(0.0), "0.0");
        assert_eq!(time_text(3.0 * 2e-7), "6e-7");
        // Values that need their digits keep them (12 significant digits survive).
        assert_eq!(time_text(1.23456789012e-4), "0.000123456789012");
        assert_eq!(time_text(1e-5 / 3.0), "3.33333333333e-6");
    }

    #[test]
    fn pvd_rejects_non_finite_times() {
        let mut out = Vec::new();
        let err = write_pvd_to(&mut out, &[(f64::NAN, "x.vtu")]).expect_err("NaN time");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(out.is_empty());
    }

    /// Writes `out-binary.vtu`, `out-ascii.vtu` and a `.pvd` of each for checking by hand with meshio
    /// or ParaView: `PDIMPACT_SAMPLE_VTU=/path/out cargo test --lib sample_vtu -- --ignored`.
    #[test]
    #[ignore = "writes sample files for a look in meshio or ParaView; set PDIMPACT_SAMPLE_VTU=/path/out"]
    fn sample_vtu() {
        let points = sample_points(8);
        let velocity: Vec<[f64; 3]> = points.iter().map(|p| [p[2], 0.0, -1.5]).collect();
        let layer: Vec<i32> = (0..8).collect();
        let cloud = PointCloud {
            time_s: None,
            points: &points,
            scalars: vec![
                ("damage", PointData::F64(&TRICKY)),
                ("velocity", PointData::Vec3(&velocity)),
                ("layer", PointData::I32(&layer)),
                ("flags", PointData::U8(&[0, 1, 0, 1, 0, 1, 0, 1])),
            ],
        };
        let stem = std::env::var_os("PDIMPACT_SAMPLE_VTU")
            .expect("PDIMPACT_SAMPLE_VTU=/path/out names the files to write");
        for (format, tag) in [(VtuFormat::Binary, "binary"), (VtuFormat::Ascii, "ascii")] {
            let mut name = stem.clone();
            name.push(format!("-{tag}.vtu"));
            let path = std::path::PathBuf::from(name);
            write_vtu(&path, &cloud, format).expect("write sample vtu");
            let file = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            write_pvd(&path.with_extension("pvd"), &[(1e-6, file.as_str())]).expect("pvd");
        }
    }
}
