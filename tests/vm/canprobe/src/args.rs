//! Command-line parsing for canprobe (no dependencies).

use std::fmt;

/// What canprobe was asked to do.
#[derive(Debug, PartialEq, Eq)]
pub enum Mode {
    /// CAN round trip on the named interface.
    Probe { iface: String },
    /// Print a line and exit with this code.
    Exit { code: u8 },
    /// Sleep this many seconds, then exit 0.
    Sleep { seconds: u64 },
    /// Report whether the kernel has the CAN core (an AF_CAN socket opens).
    CanCore,
    /// Write a file of this many bytes.
    Write { path: String, bytes: u64 },
}

/// A bad command line, naming what is wrong.
#[derive(Debug, PartialEq, Eq)]
pub enum ArgsError {
    /// The option needs more values than were given.
    Missing(&'static str),
    /// A value is not a number in range.
    NotANumber(String),
    /// Extra arguments after a complete command.
    Extra(String),
}

impl fmt::Display for ArgsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArgsError::Missing(what) => write!(f, "missing {what}"),
            ArgsError::NotANumber(v) => write!(f, "not a number in range: {v:?}"),
            ArgsError::Extra(v) => write!(f, "unexpected argument {v:?}"),
        }
    }
}

/// Parses the arguments after the program name.
pub fn parse(argv: &[String]) -> Result<Mode, ArgsError> {
    let (mode, used) = match argv.first().map(String::as_str) {
        None => (
            Mode::Probe {
                iface: "vcan0".into(),
            },
            0,
        ),
        Some("--can-core") => (Mode::CanCore, 1),
        Some("--exit") => (
            Mode::Exit {
                code: number(argv.get(1), "exit code")?,
            },
            2,
        ),
        Some("--sleep") => (
            Mode::Sleep {
                seconds: number(argv.get(1), "seconds")?,
            },
            2,
        ),
        Some("--write") => (
            Mode::Write {
                path: argv.get(1).ok_or(ArgsError::Missing("file"))?.clone(),
                bytes: number(argv.get(2), "byte count")?,
            },
            3,
        ),
        Some(iface) => (
            Mode::Probe {
                iface: iface.into(),
            },
            1,
        ),
    };
    match argv.get(used) {
        Some(extra) => Err(ArgsError::Extra(extra.clone())),
        None => Ok(mode),
    }
}

fn number<T: std::str::FromStr>(v: Option<&String>, what: &'static str) -> Result<T, ArgsError> {
    let v = v.ok_or(ArgsError::Missing(what))?;
    v.parse().map_err(|_| ArgsError::NotANumber(v.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn defaults_to_vcan0_probe() {
        assert_eq!(
            parse(&[]),
            Ok(Mode::Probe {
                iface: "vcan0".into()
            })
        );
    }

    #[test]
    fn parses_modes_and_rejects_bad_input() {
        assert_eq!(parse(&s(&["--exit", "3"])), Ok(Mode::Exit { code: 3 }));
        assert_eq!(
            parse(&s(&["--exit", "300"])),
            Err(ArgsError::NotANumber("300".into()))
        );
        assert_eq!(parse(&s(&["--sleep"])), Err(ArgsError::Missing("seconds")));
        assert_eq!(parse(&s(&["--can-core"])), Ok(Mode::CanCore));
        assert_eq!(
            parse(&s(&["--write", "/out/x", "10"])),
            Ok(Mode::Write {
                path: "/out/x".into(),
                bytes: 10
            })
        );
        assert_eq!(
            parse(&s(&["vcan1", "x"])),
            Err(ArgsError::Extra("x".into()))
        );
    }
}
