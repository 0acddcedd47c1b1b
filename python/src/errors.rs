//! pdimpact's errors as Python exceptions, each with the library's message: bad input (a preset key,
//! a value out of range, a folder pdimpact did not write) is a `ValueError`, a missing file a
//! `FileNotFoundError`, another I/O failure an `OSError`, a damaged frames file a
//! [`FramesError`], a stop a `KeyboardInterrupt`, a failed run a `RuntimeError`.

use std::io;

use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::PyErr;

use pdimpact::cli::CliError;
use pdimpact::config::ConfigError;
use pdimpact::export::frames;

create_exception!(
    pdimpact,
    FramesError,
    PyValueError,
    "A frames file (RUN_DIR/frames.bin) is not one this pdimpact reads: not a frames file, another \
     version, truncated, padded, or a damaged frame. The message names the file (and the frame)."
);

/// An I/O error with `message` (which names the file) as the matching `OSError` subclass.
pub fn io_error(e: &io::Error, message: String) -> PyErr {
    match e.kind() {
        io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// A preset or override error: `ValueError` naming the file, the field and the allowed values.
pub fn config_error(e: ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A command's error.
pub fn cli_error(e: CliError) -> PyErr {
    match e {
        CliError::Input(m) => PyValueError::new_err(m),
        CliError::Interrupted => PyKeyboardInterrupt::new_err(CliError::Interrupted.to_string()),
        CliError::Runtime(e) => PyRuntimeError::new_err(format!("{e:#}")),
    }
}

/// A frames file's error.
pub fn frames_error(e: frames::FramesError) -> PyErr {
    let message = e.to_string();
    match &e {
        frames::FramesError::Io { source, .. } => io_error(source, message),
        frames::FramesError::Format { .. } => FramesError::new_err(message),
    }
}
