//! `glisten-sim`: the desktop simulator and command line of the glisten
//! renderer.
//!
//! The binary is a thin shell over this library, so the integration tests
//! can use the same loaders and renderer the command line uses:
//!
//! - [`cli`]: the command line (clap) and its value parsers;
//! - [`meshes`]: the built-in meshes and OBJ files, through the workspace's
//!   mesh crate `glisten-mesh` (one owned mesh type, one OBJ loader fitted
//!   to the unit sphere and quantised to the core's formats);
//! - [`stage`]: material, lights, camera and poses from the options;
//! - [`run`]: rendering a turntable, the `--compare` reference render, and
//!   the counters summed over the frames;
//! - [`scene`]: scene files (`--scene`): several objects, a camera that
//!   looks at a target, lights;
//! - [`report`]: the counter table and the `--stats-json` object;
//! - [`output`]: PNG files, written atomically;
//! - [`convert`]: the `convert` subcommand (an OBJ as Rust `const` data);
//! - [`live`]: what the live window shows (its frames, status lines and
//!   key legend), testable without a display;
//! - `window` (cargo feature `window`): the live SDL2 window.

use std::fmt;

pub mod cli;
pub mod convert;
pub mod live;
pub mod meshes;
pub mod output;
pub mod report;
pub mod run;
pub mod scene;
pub mod stage;
#[cfg(feature = "window")]
pub mod window;

/// Why a command failed. [`Error::exit_code`] tells the process status.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Error {
    /// Bad input: a missing or malformed file, an invalid mesh, a bad option
    /// value, an output file that cannot be written. Exit status 2.
    Input(String),
    /// Something that valid input cannot cause (a bug). Exit status 1.
    Internal(String),
    /// SIGINT or SIGTERM arrived; nothing was written. The exit status is
    /// the shell's, 128 plus the signal number.
    Interrupted(u8),
}

impl Error {
    /// Bad input with this message.
    pub fn input(message: impl Into<String>) -> Self {
        Self::Input(message.into())
    }

    /// The process exit status for this error: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
            Self::Internal(_) => 1,
            Self::Interrupted(code) => *code,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(message) => f.write_str(message),
            Self::Internal(message) => write!(f, "internal error: {message}"),
            Self::Interrupted(_) => f.write_str("interrupted: no output written"),
        }
    }
}

impl std::error::Error for Error {}
