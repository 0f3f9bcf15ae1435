//! `hil fmu`: the plant as an FMI co-simulation FMU (FMI 2.0 or 3.0) of a
//! configuration (`--config`, `--set`), for FMPy, OpenModelica, Simulink
//! and the other importers (docs/FMU.md).

use super::args::ConfigArgs;
use hil_engine::HilError;
use hil_fmu::xml::Fmi;
use std::path::PathBuf;

/// Flags of `hil fmu`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// The FMU file to write.
    #[arg(long, value_name = "FILE", default_value = "hexapod.fmu")]
    pub out: PathBuf,
    /// The FMI version: 2 (2.0, which most importers take) or 3 (3.0).
    #[arg(long, value_name = "VERSION", default_value = "2")]
    pub fmi: String,
    #[command(flatten)]
    pub common: ConfigArgs,
}

/// Writes the FMU.
pub fn run(a: &Args) -> Result<(), HilError> {
    let fmi = match a.fmi.as_str() {
        "2" | "2.0" => Fmi::V2,
        "3" | "3.0" => Fmi::V3,
        other => {
            return Err(HilError::BadInput(format!(
                "--fmi {other}: allowed 2 (FMI 2.0) or 3 (FMI 3.0)"
            )))
        }
    };
    super::out_file("--out", &a.out)?;
    if a.out.extension().is_none_or(|e| e != "fmu") {
        return Err(HilError::BadInput(format!(
            "--out {}: an FMU's file name ends in .fmu (importers read the model identifier from it)",
            a.out.display()
        )));
    }
    let cfg = a.common.build()?;
    let lib = hil_fmu::package::find_library().map_err(HilError::BadInput)?;
    let tool = hil_engine::source::get().to_string();
    let bytes = hil_fmu::package::write_fmu(fmi, &cfg, &lib, &tool, &a.out)
        .map_err(|e| HilError::RunFailed(format!("writing {}: {e}", a.out.display())))?;
    say!(
        "{} (FMI {}, co-simulation, {} legs, plant at {} Hz; {} bytes)",
        a.out.display(),
        match fmi {
            Fmi::V2 => "2.0",
            Fmi::V3 => "3.0",
        },
        cfg.model.n_legs(),
        cfg.model.plant.rate_hz,
        bytes
    );
    Ok(())
}
