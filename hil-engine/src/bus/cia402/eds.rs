//! The drive's electronic data sheet (CiA 306 EDS), written from the
//! dictionary ([`super::od::OBJECTS`]); `hil eds` prints it, and
//! contrib/actuators/cia402.eds is it, committed (a test keeps them equal).
//! One EDS serves every joint: node-dependent defaults are `$NODEID+base`.

use super::od::{Entry, Init, Type, COMPOUNDS, OBJECTS};
use std::fmt::Write as _;

/// The EDS text.
pub fn text() -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "; The CiA 402 joint drive of `hil plant --profile cia402`, written by `hil eds`"
    );
    let _ = writeln!(
        w,
        "; from hil-engine/src/bus/cia402/od.rs (docs/CIA402.md)."
    );
    let _ = writeln!(w, "[FileInfo]");
    let _ = writeln!(
        w,
        "FileName=cia402.eds\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0"
    );
    let _ = writeln!(
        w,
        "Description=hil simulated joint drive (CiA 402: CSP, CSV, CST)"
    );
    let _ = writeln!(w, "CreatedBy=hil\n");
    let _ = writeln!(w, "[DeviceInfo]");
    let _ = writeln!(
        w,
        "VendorName=hil (simulated; no CiA vendor-ID)\nVendorNumber=0"
    );
    let _ = writeln!(
        w,
        "ProductName=hil simulated joint drive\nProductNumber=402\nRevisionNumber=1"
    );
    for (rate, yes) in [
        (10, 0),
        (20, 0),
        (50, 0),
        (125, 1),
        (250, 1),
        (500, 1),
        (800, 0),
        (1000, 1),
    ] {
        let _ = writeln!(w, "BaudRate_{rate}={yes}");
    }
    let _ = writeln!(
        w,
        "SimpleBootUpMaster=0\nSimpleBootUpSlave=1\nGranularity=8"
    );
    let _ = writeln!(w, "DynamicChannelsSupported=0\nGroupMessaging=0");
    let pdos = |lo: u16| COMPOUNDS.iter().filter(|c| c.0 & 0xFF00 == lo).count();
    let _ = writeln!(
        w,
        "NrOfRXPDO={}\nNrOfTXPDO={}\nLSS_Supported=0\n",
        pdos(0x1400),
        pdos(0x1800)
    );
    let _ = writeln!(w, "[DummyUsage]");
    for d in 1..=7 {
        let _ = writeln!(w, "Dummy000{d}=0");
    }
    let _ = writeln!(w);
    let mut indices: Vec<u16> = OBJECTS.iter().map(|e| e.index).collect();
    indices.dedup();
    let mandatory = [0x1000u16, 0x1001, 0x1018];
    let groups: [(&str, Vec<u16>); 3] = [
        ("MandatoryObjects", mandatory.to_vec()),
        (
            "OptionalObjects",
            indices
                .iter()
                .copied()
                .filter(|i| !mandatory.contains(i) && !(0x2000..0x6000).contains(i))
                .collect(),
        ),
        (
            "ManufacturerObjects",
            indices
                .iter()
                .copied()
                .filter(|i| (0x2000..0x6000).contains(i))
                .collect(),
        ),
    ];
    for (name, list) in &groups {
        let _ = writeln!(w, "[{name}]\nSupportedObjects={}", list.len());
        for (k, i) in list.iter().enumerate() {
            let _ = writeln!(w, "{}=0x{i:04X}", k + 1);
        }
        let _ = writeln!(w);
    }
    for index in indices {
        let entries: Vec<&Entry> = OBJECTS.iter().filter(|e| e.index == index).collect();
        match COMPOUNDS.iter().find(|c| c.0 == index) {
            None => variable(w, &format!("{index:04X}"), entries[0]),
            Some(&(_, name, array)) => {
                let kind = if array { 0x8 } else { 0x9 };
                let _ = writeln!(
                    w,
                    "[{index:04X}]\nParameterName={name}\nObjectType=0x{kind}"
                );
                let _ = writeln!(w, "SubNumber={}\n", entries.len());
                for e in entries {
                    variable(w, &format!("{index:04X}sub{:X}", e.sub), e);
                }
            }
        }
    }
    s
}

/// One variable's section.
fn variable(w: &mut String, section: &str, e: &Entry) {
    let _ = writeln!(w, "[{section}]\nParameterName={}\nObjectType=0x7", e.name);
    let _ = writeln!(
        w,
        "DataType=0x{:04X}\nAccessType={}",
        e.ty.code(),
        e.access.eds()
    );
    let default = match e.default {
        Init::Value(v) if e.ty == Type::U32 && v > 0xFFFF => format!("0x{v:08X}"),
        Init::Value(v) => v.to_string(),
        Init::NodeId(base) => format!("$NODEID+0x{base:X}"),
        Init::Text(t) => t.into(),
    };
    let _ = writeln!(w, "DefaultValue={default}");
    if e.ty != Type::Str && (e.min, e.max) != e.ty.limits() {
        let _ = writeln!(w, "LowLimit={}\nHighLimit={}", e.min, e.max);
    }
    let _ = writeln!(w, "PDOMapping={}", u8::from(e.pdo));
    if !e.unit.is_empty() {
        // Not an EDS key a reader acts on: the unit, for the reader of the file.
        let _ = writeln!(w, ";Unit={}", e.unit);
    }
    let _ = writeln!(w);
}
