//! A reader for the `.vtu` files pdimpact writes, in both encodings (ASCII text, and zlib-compressed
//! raw appended binary with UInt64 headers), written from the VTK file-format description rather than
//! from the writer, so the tests of the writer can fail. Used by `tests/it/export_files.rs` and by the unit
//! tests of `src/export/vtu.rs` (through `#[path]`).
#![allow(dead_code)]

use std::io::Read;
use std::path::Path;

/// One `<DataArray>` with its values as `f64` (integers up to 2⁵³ are exact).
#[derive(Debug, Clone)]
pub struct Array {
    pub name: String,
    pub vtk_type: String,
    pub components: usize,
    /// `ascii` or `appended`.
    pub format: String,
    /// Parent element: `PointData`, `Points` or `Cells`.
    pub section: String,
    pub values: Vec<f64>,
}

/// A parsed file.
#[derive(Debug, Clone)]
pub struct Vtu {
    /// Attributes of `<VTKFile>`.
    pub root: Vec<(String, String)>,
    pub points: usize,
    pub cells: usize,
    pub arrays: Vec<Array>,
}

impl Vtu {
    pub fn read(path: &Path) -> Vtu {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Vtu::parse(&bytes)
    }

    /// Parses a document; panics on anything malformed.
    pub fn parse(bytes: &[u8]) -> Vtu {
        let marker = b"<AppendedData";
        let (xml, appended) = match find(bytes, marker) {
            Some(i) => {
                let rest = &bytes[i..];
                let open = find(rest, b">").expect("AppendedData tag") + 1;
                let tag = std::str::from_utf8(&rest[..open]).expect("utf-8 tag");
                assert!(tag.contains(r#"encoding="raw""#), "{tag}");
                let underscore = find(&rest[open..], b"_").expect("'_' before the data");
                let mut xml = bytes[..i].to_vec();
                xml.extend_from_slice(b"</VTKFile>");
                (xml, Some(&rest[open + underscore + 1..]))
            }
            None => (bytes.to_vec(), None),
        };
        let text = String::from_utf8(xml).expect("the XML part is UTF-8");
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "VTKFile");
        let attr = |k: &str| root.attribute(k);
        let header64 = attr("header_type") == Some("UInt64");
        let zlib = attr("compressor") == Some("vtkZLibDataCompressor");
        let piece = doc
            .descendants()
            .find(|n| n.has_tag_name("Piece"))
            .expect("Piece");
        let count =
            |k: &str| -> usize { piece.attribute(k).expect("count").parse().expect("a count") };
        let arrays = doc
            .descendants()
            .filter(|n| n.has_tag_name("DataArray"))
            .map(|n| {
                let vtk_type = n.attribute("type").expect("type").to_string();
                let format = n.attribute("format").expect("format").to_string();
                let values = match format.as_str() {
                    "ascii" => n
                        .text()
                        .unwrap_or("")
                        .split_whitespace()
                        .map(|s| s.parse::<f64>().unwrap_or_else(|_| panic!("{s:?}")))
                        .collect(),
                    "appended" => {
                        let data = appended.expect("appended data");
                        let offset: usize = n
                            .attribute("offset")
                            .expect("offset")
                            .parse()
                            .expect("offset");
                        let raw = block(&data[offset..], header64, zlib);
                        decode(&raw, &vtk_type)
                    }
                    other => panic!("format {other}"),
                };
                Array {
                    name: n.attribute("Name").expect("Name").to_string(),
                    components: n
                        .attribute("NumberOfComponents")
                        .map_or(1, |c| c.parse().expect("components")),
                    section: n
                        .parent_element()
                        .map(|p| p.tag_name().name().to_string())
                        .unwrap_or_default(),
                    vtk_type,
                    format,
                    values,
                }
            })
            .collect();
        Vtu {
            root: root
                .attributes()
                .map(|a| (a.name().to_string(), a.value().to_string()))
                .collect(),
            points: count("NumberOfPoints"),
            cells: count("NumberOfCells"),
            arrays,
        }
    }

    pub fn array(&self, name: &str) -> &Array {
        self.arrays
            .iter()
            .find(|a| a.name == name)
            .unwrap_or_else(|| panic!("no DataArray {name}"))
    }

    pub fn values(&self, name: &str) -> &[f64] {
        &self.array(name).values
    }

    pub fn point_data_names(&self) -> Vec<&str> {
        self.arrays
            .iter()
            .filter(|a| a.section == "PointData")
            .map(|a| a.name.as_str())
            .collect()
    }
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn uint(bytes: &[u8], at: usize, wide: bool) -> usize {
    if wide {
        u64::from_le_bytes(bytes[at * 8..at * 8 + 8].try_into().expect("8 bytes")) as usize
    } else {
        u32::from_le_bytes(bytes[at * 4..at * 4 + 4].try_into().expect("4 bytes")) as usize
    }
}

/// The uncompressed bytes of the array that starts at `data[0]`.
fn block(data: &[u8], wide: bool, zlib: bool) -> Vec<u8> {
    let w = if wide { 8 } else { 4 };
    if !zlib {
        let n = uint(data, 0, wide);
        return data[w..w + n].to_vec();
    }
    // [blocks, block size, last partial block size, compressed size of each block], then the blocks.
    let blocks = uint(data, 0, wide);
    let block_size = uint(data, 1, wide);
    let last = uint(data, 2, wide);
    let mut at = (3 + blocks) * w;
    let mut out = Vec::new();
    for b in 0..blocks {
        let size = uint(data, 3 + b, wide);
        let mut part = Vec::new();
        flate2::read::ZlibDecoder::new(&data[at..at + size])
            .read_to_end(&mut part)
            .expect("zlib block");
        let expected = if b + 1 == blocks && last != 0 {
            last
        } else {
            block_size
        };
        assert_eq!(part.len(), expected, "block {b} of {blocks}");
        out.extend_from_slice(&part);
        at += size;
    }
    out
}

fn decode(raw: &[u8], vtk_type: &str) -> Vec<f64> {
    match vtk_type {
        "Float64" => raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8")))
            .collect(),
        "Int64" => raw
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().expect("8")) as f64)
            .collect(),
        "Int32" => raw
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().expect("4")) as f64)
            .collect(),
        "UInt8" => raw.iter().map(|&b| b as f64).collect(),
        other => panic!("type {other}"),
    }
}
