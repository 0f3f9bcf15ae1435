//! The JUnit XML report of a set of scenarios, in the form GitHub (test
//! report actions), GitLab (`artifacts:reports:junit`) and Jenkins (the
//! JUnit plugin) display: `<testsuites>` with one `<testsuite>` per
//! scenario and one `<testcase>` per check; a failed check has a
//! `<failure>` whose message gives the expected and measured values, a
//! scenario that could not run has an `<error>` on each of its checks, a
//! scenario file that could not be read has one errored test case.
//! Every test case's `<system-out>` holds what it expected and measured.

use super::{Outcome, ScenarioError};
use crate::rundir::iso8601;
use std::fmt::Write as _;

/// Escapes text for XML content and attribute values; characters XML 1.0
/// cannot carry at all are replaced by U+FFFD.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\t' => out.push_str("&#9;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Text content (newlines kept as they are).
fn content(text: &str) -> String {
    escape(text).replace("&#10;", "\n")
}

fn now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    iso8601(secs)
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".into())
}

struct Suite {
    xml: String,
    tests: usize,
    failures: usize,
    errors: usize,
}

fn suite(o: &Outcome, stamp: &str, host: &str) -> Suite {
    let mut xml = String::new();
    let (name, file, tests, failures, errors, time) = match o {
        Outcome::Ran(r) => (
            &r.name,
            &r.file,
            r.results.len(),
            r.failures().count(),
            0,
            r.wall_time_s,
        ),
        Outcome::NotRun(n) => (&n.name, &n.file, n.checks.len(), 0, n.checks.len(), 0.0),
    };
    let file_attr = escape(&file.display().to_string());
    let _ = writeln!(
        xml,
        "  <testsuite name=\"{}\" tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"0\" time=\"{time:.3}\" timestamp=\"{stamp}\" hostname=\"{}\" file=\"{file_attr}\">",
        escape(name),
        escape(host)
    );
    let _ = writeln!(xml, "    <properties>");
    let mut prop = |k: &str, v: &str| {
        let _ = writeln!(
            xml,
            "      <property name=\"{}\" value=\"{}\"/>",
            escape(k),
            escape(v)
        );
    };
    prop("file", &file.display().to_string());
    match o {
        Outcome::Ran(r) => {
            prop("status", r.summary.status.name());
            for (i, p) in r.summary.problems.iter().enumerate() {
                prop(&format!("problem{}", i + 1), &p.message);
            }
            prop("log_sha256", &r.summary.log_sha256);
            if r.kept {
                prop("run_folder", &r.dir.display().to_string());
            }
            if let Some(f) = &r.failure {
                prop("failure", f);
            }
        }
        Outcome::NotRun(n) => prop("error", &n.error.to_string()),
    }
    let _ = writeln!(xml, "    </properties>");
    match o {
        Outcome::Ran(r) => {
            for c in &r.results {
                let _ = writeln!(
                    xml,
                    "    <testcase name=\"{}\" classname=\"{}\" file=\"{file_attr}\" time=\"0\">",
                    escape(&c.check),
                    escape(name)
                );
                let detail = c
                    .detail
                    .as_ref()
                    .map_or(String::new(), |d| format!("\nwhere: {d}"));
                let body = format!(
                    "check: {}\nexpected: {}\nmeasured: {}{detail}",
                    c.check, c.expected, c.measured
                );
                if !c.passed {
                    let folder = if r.kept {
                        format!("\nrun folder: {}", r.dir.display())
                    } else {
                        String::new()
                    };
                    let _ = writeln!(
                        xml,
                        "      <failure message=\"{}\" type=\"check failed\">{}{}</failure>",
                        escape(&c.message()),
                        content(&body),
                        content(&folder)
                    );
                }
                let _ = writeln!(xml, "      <system-out>{}</system-out>", content(&body));
                let _ = writeln!(xml, "    </testcase>");
            }
        }
        Outcome::NotRun(n) => {
            let why = format!("the scenario could not run: {}", n.error);
            for c in &n.checks {
                let _ = writeln!(
                    xml,
                    "    <testcase name=\"{}\" classname=\"{}\" file=\"{file_attr}\" time=\"0\">",
                    escape(c),
                    escape(name)
                );
                let _ = writeln!(
                    xml,
                    "      <error message=\"{}\" type=\"scenario error\">{}</error>",
                    escape(&why),
                    content(&format!("check: {c}\nnot evaluated: {why}"))
                );
                let _ = writeln!(xml, "    </testcase>");
            }
        }
    }
    let _ = writeln!(xml, "  </testsuite>");
    Suite {
        xml,
        tests,
        failures,
        errors,
    }
}

fn document(suites: Vec<Suite>, wall_time_s: f64) -> String {
    let tests: usize = suites.iter().map(|s| s.tests).sum();
    let failures: usize = suites.iter().map(|s| s.failures).sum();
    let errors: usize = suites.iter().map(|s| s.errors).sum();
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        xml,
        "<testsuites name=\"hil test\" tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{wall_time_s:.3}\">"
    );
    for s in suites {
        xml += &s.xml;
    }
    xml += "</testsuites>\n";
    xml
}

/// The report of scenarios that ran (or could not), `wall_time_s` the whole session's.
pub fn report(outcomes: &[Outcome], wall_time_s: f64) -> String {
    let (stamp, host) = (now(), hostname());
    let suites: Vec<Suite> = outcomes.iter().map(|o| suite(o, &stamp, &host)).collect();
    document(suites, wall_time_s)
}

/// The report of scenario files that could not be loaded (nothing ran):
/// one errored test case per file.
pub fn bad_files(errors: &[ScenarioError]) -> String {
    let (stamp, host) = (now(), hostname());
    let suites = errors
        .iter()
        .map(|e| {
            let path = e.path().display().to_string();
            let name = e
                .path()
                .file_stem()
                .map_or_else(|| path.clone(), |s| s.to_string_lossy().into_owned());
            let mut xml = String::new();
            let _ = writeln!(
                xml,
                "  <testsuite name=\"{}\" tests=\"1\" failures=\"0\" errors=\"1\" skipped=\"0\" time=\"0\" timestamp=\"{stamp}\" hostname=\"{}\" file=\"{}\">",
                escape(&name),
                escape(&host),
                escape(&path)
            );
            let _ = writeln!(
                xml,
                "    <testcase name=\"scenario file\" classname=\"{}\" file=\"{}\" time=\"0\">",
                escape(&name),
                escape(&path)
            );
            let _ = writeln!(
                xml,
                "      <error message=\"{}\" type=\"bad scenario file\">{}</error>",
                escape(&e.to_string()),
                content(&e.to_string())
            );
            let _ = writeln!(xml, "    </testcase>");
            let _ = writeln!(xml, "  </testsuite>");
            Suite {
                xml,
                tests: 1,
                failures: 0,
                errors: 1,
            }
        })
        .collect();
    document(suites, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_times() {
        assert_eq!(
            escape("a < b && \"c\"\n'd'"),
            "a &lt; b &amp;&amp; &quot;c&quot;&#10;&apos;d&apos;"
        );
        assert_eq!(escape("bell\u{7}"), "bell\u{FFFD}");
        assert_eq!(iso8601(0), "1970-01-01T00:00:00");
        assert_eq!(iso8601(951_782_400), "2000-02-29T00:00:00");
        assert_eq!(iso8601(1_700_000_000), "2023-11-14T22:13:20");
    }
}
