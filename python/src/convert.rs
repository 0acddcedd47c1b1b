//! Values between Python and pdimpact: `set={…}` as `--set` overrides, TOML and JSON documents as
//! Python dicts, CSV tables and frames as numpy arrays.

use std::path::Path;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use pdimpact::export::frames::{sample_values, SAMPLE_COLUMNS};
use pdimpact::input_file;
use pdimpact::snapshot::{Grid, Sample, Snapshot};

use crate::errors::io_error;

/// `set={"projectile.velocity_m_s": 60}` (or a list of `"KEY=VALUE"` strings) as the `--set
/// KEY=VALUE` overrides of the command line.
pub fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    if let Ok(d) = set.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| {
                let key: String = k.extract().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "set: a key is a dotted name such as \"projectile.velocity_m_s\", not {}",
                        k.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                    ))
                })?;
                Ok(format!("{key}={}", value_text(&key, &v)?))
            })
            .collect();
    }
    if set.is_instance_of::<PyList>() || set.is_instance_of::<PyTuple>() {
        return set
            .try_iter()?
            .map(|item| {
                item?.extract::<String>().map_err(|_| {
                    PyTypeError::new_err(
                        "set: a list holds \"KEY=VALUE\" strings; or give a dict {\"KEY\": value}",
                    )
                })
            })
            .collect();
    }
    Err(PyTypeError::new_err(
        "set: give a dict {\"section.key\": value} (or a list of \"KEY=VALUE\" strings)",
    ))
}

/// A Python value as the text after `KEY=`: booleans and numbers as TOML writes them, strings as
/// they are (the override parser reads a bare word as a string), lists as TOML arrays.
fn value_text(key: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Ok(if v.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
        // repr() is the shortest text that reads back to the same float (inf and nan included).
        return Ok(v.repr()?.to_string());
    }
    if v.is_instance_of::<PyString>() {
        return v.extract();
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .try_iter()?
            .map(|x| {
                let x = x?;
                if x.is_instance_of::<PyString>() {
                    Ok(toml::Value::String(x.extract()?).to_string())
                } else {
                    value_text(key, &x)
                }
            })
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("[{}]", items.join(", ")));
    }
    Err(PyTypeError::new_err(format!(
        "set: {key}: a value is a bool, a number, a string or a list of them, not {}",
        v.get_type().name()?
    )))
}

/// A TOML value as the Python value `tomllib` would give.
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// `dir/name`, a JSON document pdimpact wrote, as Python objects (`json.loads` of the text, read
/// as every pdimpact input is: a regular file, with a size cap).
pub fn json_file<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyAny>> {
    let text = input_file::read_text(path, input_file::DOCUMENT_CAP)
        .map_err(|e| io_error(&e, format!("{}: {e}", path.display())))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A CSV table pdimpact wrote (`timeseries.csv`, `sweep.csv`, `limit.csv`, `compare.csv`) as
/// `{column: values}`: a float64 array where every cell is a number, a bool array where every cell
/// is `true` / `false`, else a list of strings. Columns keep the file's order.
pub fn csv_columns<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyDict>> {
    let text = input_file::read_text(path, input_file::DOCUMENT_CAP)
        .map_err(|e| io_error(&e, format!("{}: {e}", path.display())))?;
    let bad =
        |e: csv::Error| pyo3::exceptions::PyValueError::new_err(format!("{}: {e}", path.display()));
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers: Vec<String> = reader
        .headers()
        .map_err(bad)?
        .iter()
        .map(String::from)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); headers.len()];
    for record in reader.records() {
        let record = record.map_err(bad)?;
        for (column, cell) in cells.iter_mut().zip(record.iter()) {
            column.push(cell.to_string());
        }
    }
    let out = PyDict::new(py);
    for (name, column) in headers.iter().zip(cells) {
        let numbers: Option<Vec<f64>> = column.iter().map(|c| c.trim().parse().ok()).collect();
        let flags: Option<Vec<bool>> = column.iter().map(|c| c.trim().parse().ok()).collect();
        match (numbers, flags) {
            (Some(v), _) => out.set_item(name, PyArray1::from_vec(py, v))?,
            (None, Some(v)) => out.set_item(name, PyArray1::from_vec(py, v))?,
            (None, None) => out.set_item(name, PyList::new(py, column)?)?,
        }
    }
    Ok(out)
}

/// A grid as a 2-D float32 array (height, width), row 0 at the bottom, NaN where there is no node.
fn grid_array<'py>(py: Python<'py>, g: &Grid) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_slice(py, &g.values)
        .reshape([g.height, g.width])?
        .into_any())
}

/// A frame as the dict of its grids: `top`, `bottom`, `edge`, `cross_section`, then
/// `delamination_0` … per interface (bottom first), the names `frames.bin` stores them under.
pub fn frame_dict<'py>(py: Python<'py>, s: &Snapshot) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("top", grid_array(py, &s.top)?)?;
    d.set_item("bottom", grid_array(py, &s.bottom)?)?;
    d.set_item("edge", grid_array(py, &s.edge)?)?;
    d.set_item("cross_section", grid_array(py, &s.cross_section)?)?;
    for (k, g) in s.delamination.iter().enumerate() {
        d.set_item(format!("delamination_{k}"), grid_array(py, g)?)?;
    }
    Ok(d)
}

/// Samples as `{column: float64 array}` with the columns of `frames.bin` (booleans as 0.0 / 1.0).
pub fn sample_columns<'py>(py: Python<'py>, samples: &[Sample]) -> PyResult<Bound<'py, PyDict>> {
    let rows: Vec<[f64; 26]> = samples.iter().map(sample_values).collect();
    let d = PyDict::new(py);
    for (c, name) in SAMPLE_COLUMNS.iter().enumerate() {
        let column: Vec<f64> = rows.iter().map(|r| r[c]).collect();
        d.set_item(*name, PyArray1::from_vec(py, column))?;
    }
    Ok(d)
}

/// Rows of three as an (N, 3) float64 array.
pub fn rows3<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([rows.len(), 3])?
        .into_any())
}
