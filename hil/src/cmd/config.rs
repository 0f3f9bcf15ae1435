//! `hil config show [--defaults]`: every configuration key with its value,
//! unit, allowed range and meaning, from the key lists that validate it
//! (the host's and the plant's). The output is a valid config file.

use super::args::ConfigArgs;
use hil_engine::config::{self, keys};
use hil_engine::HilError;
use toml::{Table, Value};

/// Flags of `hil config`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: ConfigCommand,
}

/// The `hil config` subcommands.
#[derive(Debug, clap::Subcommand, Clone)]
pub enum ConfigCommand {
    /// Print every key with the value a run would use (--config, --set and --transport applied), its unit, range and meaning, as a config file.
    Show(ShowArgs),
}

/// Flags of `hil config show`.
#[derive(Debug, clap::Args, Clone)]
pub struct ShowArgs {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// Print the defaults (the paper's Tables I-IV), ignoring --config and --set.
    #[arg(long, conflicts_with_all = ["config", "set", "transport"])]
    pub defaults: bool,
}

/// Runs `hil config ...`.
pub fn run(args: &Args) -> Result<(), HilError> {
    match &args.command {
        ConfigCommand::Show(a) => show(a),
    }
}

fn show(a: &ShowArgs) -> Result<(), HilError> {
    let cfg = if a.defaults {
        config::build(Table::new())?
    } else {
        a.common.build()?
    };
    crate::say!("{}", render(&config::resolved(&cfg), a.defaults));
    Ok(())
}

/// What one key's comment says.
struct Doc<'a> {
    meaning: &'a str,
    unit: &'a str,
    allowed: String,
}

fn doc_of(section: &str, name: &str) -> Option<Doc<'static>> {
    if let Some(k) = keys::find(section, name) {
        return Some(Doc {
            meaning: k.meaning,
            unit: k.unit,
            allowed: k.kind.allowed(),
        });
    }
    plant::config::find(section, name).map(|k| Doc {
        meaning: k.meaning,
        unit: k.unit,
        allowed: k.field.allowed(),
    })
}

/// The resolved configuration as a commented TOML document: each section
/// in the order of the key lists, each key preceded by its meaning, unit
/// and range, then the soils as `[[soil]]` tables.
fn render(all: &Table, defaults: bool) -> String {
    let mut out = String::new();
    out.push_str(if defaults {
        "# The default configuration (the paper's Tables I-IV): every key, its unit, range and meaning.\n"
    } else {
        "# The configuration a run with these flags uses: every key, given or default, its unit, range and meaning.\n"
    });
    out.push_str(
        "# A valid config file: edit and pass it with --config FILE. [pade] (reference data, checked if given) is not shown.\n",
    );
    let sections = keys::SECTIONS
        .iter()
        .chain(plant::config::SECTIONS)
        .copied();
    for section in sections {
        let Some(Value::Table(t)) = all.get(section) else {
            continue;
        };
        out.push_str(&format!("\n[{section}]\n"));
        let names: Vec<&str> = keys::of_section(section)
            .map(|k| k.name)
            .chain(
                plant::config::KEYS
                    .iter()
                    .filter(|k| k.section == section)
                    .map(|k| k.name),
            )
            .collect();
        for name in names {
            let (Some(v), Some(d)) = (t.get(name), doc_of(section, name)) else {
                continue;
            };
            let unit = if d.unit.is_empty() {
                String::new()
            } else {
                format!("unit {}; ", d.unit)
            };
            out.push_str(&format!(
                "# {}\n#   {unit}allowed: {}\n{name} = {v}\n",
                d.meaning, d.allowed
            ));
        }
    }
    if let Some(soils) = all.get("soil") {
        out.push_str(
            "\n# The soils of Table II (and any [[soil]] given): Young's modulus range [kN/m^2], K [N/m] and B [N s/m] of eq. (11) per axis.\n",
        );
        let mut t = Table::new();
        t.insert("soil".into(), soils.clone());
        out.push_str(&toml::to_string(&t).unwrap_or_default());
    }
    out
}
