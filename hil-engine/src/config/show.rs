//! The resolved configuration as a commented TOML document (`hil config
//! show`, a run's `resolved.toml`): every key with the value the run uses,
//! its meaning, unit and range, and for a key whose value comes from
//! another key (a soil's ground numbers, eq. 13) which key set it.

use super::{keys, model, resolved, RunConfig};
use toml::{Table, Value};

/// What the document's first line says it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Header {
    /// `hil config show --defaults`.
    Defaults,
    /// `hil config show` with flags.
    Flags,
    /// A run's `resolved.toml`.
    Run,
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

/// `cfg` resolved and commented: each section in the order of the key
/// lists, each key preceded by its meaning, unit and range (and what set
/// it, if another key did), then the soils as `[[soil]]` tables. A valid
/// configuration file that builds the same run.
pub fn render(cfg: &RunConfig, header: Header) -> String {
    let all = resolved(cfg);
    let derived = model::derived(&cfg.model);
    let mut out = String::new();
    out.push_str(match header {
        Header::Defaults => "# The default configuration (the paper's Tables I-IV): every key, its unit, range and meaning.\n",
        Header::Flags => "# The configuration a run with these flags uses: every key, given or default, its unit, range and meaning.\n",
        Header::Run => "# Every key with the value this run used, given or default, its unit, range and meaning.\n",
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
        for name in super::key_names(section) {
            let (Some(v), Some(d)) = (t.get(name), doc_of(section, name)) else {
                continue;
            };
            let unit = if d.unit.is_empty() {
                String::new()
            } else {
                format!("unit {}; ", d.unit)
            };
            out.push_str(&format!(
                "# {}\n#   {unit}allowed: {}\n",
                d.meaning, d.allowed
            ));
            if let Some(x) = derived
                .iter()
                .find(|x| section == "ground" && x.key == name)
            {
                if x.replaces {
                    out.push_str(&format!("#   the value used, set by {}\n", x.why));
                } else {
                    out.push_str(&format!(
                        "#   the value used: {} {}, {}\n",
                        crate::values::short_number(x.value),
                        d.unit,
                        x.why
                    ));
                }
            }
            out.push_str(&format!("{name} = {v}\n"));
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
