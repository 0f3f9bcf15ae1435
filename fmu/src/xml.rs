//! modelDescription.xml for FMI 2.0 and 3.0, from the variable table
//! ([`crate::vars`]) and the configuration the FMU is built with (its
//! parameters' start values).

use crate::component::CATEGORIES;
use crate::vars::{Role, Type, Var};
use hil_engine::config::RunConfig;
use plant::config::{Field, Param};
use std::fmt::Write;

/// The FMU's model identifier (its binary's name).
pub const MODEL_IDENTIFIER: &str = "hexapod";

/// Which standard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi {
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

impl Fmi {
    /// The folder of the binary inside the FMU for x86_64 Linux.
    pub fn platform(self) -> &'static str {
        match self {
            Fmi::V2 => "linux64",
            Fmi::V3 => "x86_64-linux",
        }
    }
}

/// Text with XML's five special characters escaped.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The start value of a parameter in `cfg`, as text.
fn start(v: &Var, cfg: &RunConfig) -> String {
    match v.role {
        Role::RealParam { key, element } => match (key.get(&cfg.model), element) {
            (Param::Pair(p), Some(e)) => format!("{:?}", p[e]),
            (Param::Number(x), _) => format!("{x:?}"),
            (p, _) => p.to_string(),
        },
        Role::WordParam { key } => match key.get(&cfg.model) {
            Param::Word(w) => w,
            p => p.to_string(),
        },
        _ => "0.0".into(),
    }
}

/// What the model description says of the FMU.
pub struct Description<'a> {
    /// The configuration the FMU is built with.
    pub cfg: &'a RunConfig,
    /// The GUID (2.0) or instantiation token (3.0).
    pub token: &'a str,
    /// `generationTool`: the program and its source identity.
    pub tool: &'a str,
}

/// The units the variables use, once each, in first-use order.
fn units(vars: &[Var]) -> Vec<&'static str> {
    let mut u: Vec<&'static str> = Vec::new();
    for v in vars {
        if !v.unit.is_empty() && v.ty() == Type::Real && !u.contains(&v.unit) {
            u.push(v.unit);
        }
    }
    u
}

fn causality(v: &Var, fmi: Fmi) -> &'static str {
    match v.role {
        Role::Time => "independent",
        Role::Input { .. } => "input",
        Role::TotalMass => "calculatedParameter",
        _ if v.is_output() => "output",
        _ if fmi == Fmi::V3 && v.is_structural() => "structuralParameter",
        _ => "parameter",
    }
}

fn variability(v: &Var) -> &'static str {
    match v.role {
        Role::Time | Role::Input { .. } | Role::LegOutput { .. } | Role::BodyOutput { .. } => {
            "continuous"
        }
        Role::Contact { .. } | Role::Status { .. } => "discrete",
        _ => "fixed",
    }
}

/// The model description of `fmi` for `vars`.
pub fn model_description(fmi: Fmi, d: &Description<'_>, vars: &[Var]) -> String {
    let mut x = String::new();
    let stop = d.cfg.run.duration_s;
    let step = 1.0 / d.cfg.control_rate_hz();
    let about = escape(&format!(
        "The planar hexapod of Silva, Machado and Lopes (2005): {} legs, joints with friction, flexibility and backlash, saturated actuators, a segmented body and the ground of eq. (11-13); torque commands in, the plant's state out. Plant rate {} Hz ({}).",
        d.cfg.model.n_legs(),
        d.cfg.model.plant.rate_hz,
        d.cfg.model.plant.integrator.name()
    ));
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    match fmi {
        Fmi::V2 => {
            let _ = writeln!(
                x,
                r#"<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_IDENTIFIER}" guid="{}" description="{about}" generationTool="{}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
                escape(d.token),
                escape(d.tool)
            );
            let _ = writeln!(
                x,
                r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#
            );
        }
        Fmi::V3 => {
            let _ = writeln!(
                x,
                r#"<fmiModelDescription fmiVersion="3.0" modelName="{MODEL_IDENTIFIER}" instantiationToken="{}" description="{about}" generationTool="{}" variableNamingConvention="flat">"#,
                escape(d.token),
                escape(d.tool)
            );
            let _ = writeln!(
                x,
                r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" hasEventMode="false" fixedInternalStepSize="{:?}"/>"#,
                d.cfg.model.dt()
            );
        }
    }
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in units(vars) {
        let _ = writeln!(x, r#"    <Unit name="{}"/>"#, escape(u));
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    for (name, what) in CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(what)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{stop:?}" stepSize="{step:?}"/>"#
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for v in vars {
        let common = format!(
            r#"name="{}" valueReference="{}" causality="{}" variability="{}" description="{}""#,
            escape(&v.name),
            v.vr,
            causality(v, fmi),
            variability(v),
            escape(&v.description)
        );
        let unit = if v.unit.is_empty() {
            String::new()
        } else {
            format!(r#" unit="{}""#, escape(v.unit))
        };
        // A number key's range as FMI's min and max (an open lower bound,
        // such as a stiffness above 0, is refused by the FMU itself).
        let range = match v.role {
            Role::RealParam { key, .. } => match key.field {
                Field::Number(_, r) | Field::Pair(_, r) => {
                    format!(r#" min="{:?}" max="{:?}""#, r.lo, r.hi)
                }
                _ => String::new(),
            },
            _ => String::new(),
        };
        let unit = unit + &range;
        let start = match v.role {
            Role::Input { .. } => Some("0.0".to_string()),
            _ if v.is_parameter() => Some(escape(&start(v, d.cfg))),
            _ => None,
        };
        match (fmi, v.ty()) {
            (Fmi::V2, ty) => {
                let _ = writeln!(x, "    <ScalarVariable {common}>");
                let elem = match ty {
                    Type::Real => "Real",
                    Type::Boolean => "Boolean",
                    Type::String => "String",
                };
                let s = start.map_or(String::new(), |s| format!(r#" start="{s}""#));
                let u = if ty == Type::Real {
                    unit
                } else {
                    String::new()
                };
                let _ = writeln!(x, "      <{elem}{u}{s}/>");
                let _ = writeln!(x, "    </ScalarVariable>");
            }
            (Fmi::V3, Type::String) => {
                let _ = writeln!(x, "    <String {common}>");
                if let Some(s) = start {
                    let _ = writeln!(x, r#"      <Start value="{s}"/>"#);
                }
                let _ = writeln!(x, "    </String>");
            }
            (Fmi::V3, ty) => {
                let elem = if ty == Type::Real {
                    "Float64"
                } else {
                    "Boolean"
                };
                let s = start.map_or(String::new(), |s| format!(r#" start="{s}""#));
                let u = if ty == Type::Real {
                    unit
                } else {
                    String::new()
                };
                let _ = writeln!(x, "    <{elem} {common}{u}{s}/>");
            }
        }
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    // Outputs, then the initial unknowns: the outputs and the calculated
    // parameter (all computed at initialization).
    let initial = |v: &Var| v.is_output() || matches!(v.role, Role::TotalMass);
    match fmi {
        Fmi::V2 => {
            let index = |want: &dyn Fn(&Var) -> bool| -> Vec<usize> {
                vars.iter()
                    .enumerate()
                    .filter(|(_, v)| want(v))
                    .map(|(i, _)| i + 1)
                    .collect()
            };
            let _ = writeln!(x, "    <Outputs>");
            for i in index(&|v| v.is_output()) {
                let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
            }
            let _ = writeln!(x, "    </Outputs>");
            let _ = writeln!(x, "    <InitialUnknowns>");
            for i in index(&initial) {
                let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
            }
            let _ = writeln!(x, "    </InitialUnknowns>");
        }
        Fmi::V3 => {
            for v in vars.iter().filter(|v| v.is_output()) {
                let _ = writeln!(x, r#"    <Output valueReference="{}"/>"#, v.vr);
            }
            for v in vars.iter().filter(|v| initial(v)) {
                let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
            }
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
