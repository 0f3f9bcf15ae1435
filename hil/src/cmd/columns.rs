//! `hil columns`: the columns of `ticks.csv` (name, unit, type, meaning),
//! from the same list the writer uses; `--json` prints the schema that
//! every run writes beside its log (`ticks.schema.json`); `--plant`, the
//! columns of `plant.csv` (`run.plant_log`).

use hil_engine::log::columns;
use hil_engine::HilError;

/// Flags of `hil columns`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Legs of the robot (the per-leg columns repeat for each).
    #[arg(long, default_value_t = 6)]
    pub legs: usize,
    /// Print the schema as JSON (as in ticks.schema.json).
    #[arg(long)]
    pub json: bool,
    /// The columns of plant.csv (one leg at every plant step, run.plant_log) instead.
    #[arg(long)]
    pub plant: bool,
}

/// Prints the table or the schema.
pub fn run(a: &Args) -> Result<(), HilError> {
    if a.legs == 0 || a.legs > usize::from(protocol::MAX_LEGS) {
        return Err(HilError::BadInput(format!(
            "--legs {}: allowed 1..={}",
            a.legs,
            protocol::MAX_LEGS
        )));
    }
    if a.plant {
        return plant(a.json, a.legs);
    }
    if a.json {
        let text = serde_json::to_string_pretty(&columns::schema_json(a.legs))
            .expect("a schema serialises");
        say!("{text}");
        return Ok(());
    }
    say!("{:<22} {:<8} {:<5} meaning", "column", "unit", "type");
    let show = |name: &str, c: &columns::ColumnInfo| {
        say!(
            "{name:<22} {:<8} {:<5} {}",
            c.unit,
            c.cell.name(),
            c.meaning
        );
    };
    for c in columns::BODY {
        show(c.name, c);
    }
    for c in columns::LEG {
        show(&format!("leg{{1..{}}}_{}", a.legs, c.name), c);
    }
    for c in columns::TAIL {
        show(c.name, c);
    }
    say!(
        "state codes: {}",
        protocol::NodeState::ALL
            .iter()
            .map(|s| format!("{} {}", *s as u8, s.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    say!(
        "fault codes: {}",
        protocol::FaultCode::ALL
            .iter()
            .map(|f| format!("{} {}", *f as u8, f.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// `plant.csv`'s columns, or its schema.
fn plant(json: bool, legs: usize) -> Result<(), HilError> {
    use hil_engine::log::plant::{columns, schema_json};
    if json {
        let text =
            serde_json::to_string_pretty(&schema_json(1, legs)).expect("a schema serialises");
        say!("{text}");
        return Ok(());
    }
    say!("{:<22} {:<8} {:<5} meaning", "column", "unit", "type");
    for (name, c) in columns(legs) {
        say!("{:<22} {:<8} {:<5} {}", name, c.unit, c.cell, c.meaning);
    }
    Ok(())
}
