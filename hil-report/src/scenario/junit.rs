//! The JUnit XML report of a set of scenarios, in the form GitHub (test
//! report actions), GitLab (`artifacts:reports:junit`) and Jenkins (the
//! JUnit plugin) display: `<testsuites>` with one `<testsuite>` per
//! scenario and one `<testcase>` per check; a failed check has a
//! `<failure>` whose message gives the expected and measured values, a
//! scenario that could not run has an `<error>` on each of its checks, a
//! scenario file that could not be read has one errored test case.
//! Every test case's `<system-out>` holds what it expected and measured.
//! The XML is `quick-junit`'s (cargo-nextest's serializer).

use super::{Outcome, ScenarioError};
use hil_engine::rundir::iso8601;
use quick_junit::{NonSuccessKind, Property, Report, TestCase, TestCaseStatus, TestSuite};
use std::time::Duration;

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

/// A suite of the report: its name, file, time, stamp and host.
fn new_suite(name: &str, file: &str, time_s: f64, stamp: &str, host: &str) -> TestSuite {
    let mut s = TestSuite::new(name);
    s.set_time(Duration::from_secs_f64(time_s.max(0.0)));
    s.extra.insert("timestamp".into(), stamp.into());
    s.extra.insert("hostname".into(), host.into());
    s.extra.insert("file".into(), file.into());
    s.add_property(Property::new("file", file));
    let src = hil_engine::source::get();
    s.add_property(Property::new("hil_source", src.to_string()));
    if let Some(c) = &src.git_commit {
        s.add_property(Property::new("git_commit", c.as_str()));
    }
    if let Some(d) = src.git_dirty {
        s.add_property(Property::new("git_dirty", d.to_string()));
    }
    s
}

/// A test case of `suite` in `file`.
fn case(name: &str, suite: &str, file: &str, status: TestCaseStatus) -> TestCase {
    let mut c = TestCase::new(name, status);
    c.set_classname(suite);
    c.set_time(Duration::ZERO);
    c.extra.insert("file".into(), file.into());
    c
}

/// A failure or error status with its message, type and text.
fn non_success(kind: NonSuccessKind, message: &str, ty: &str, text: &str) -> TestCaseStatus {
    let mut s = TestCaseStatus::non_success(kind);
    s.set_message(message);
    s.set_type(ty);
    s.set_description(text);
    s
}

fn suite(o: &Outcome, stamp: &str, host: &str) -> TestSuite {
    match o {
        Outcome::Ran(r) => {
            let file = r.file.display().to_string();
            let mut s = new_suite(&r.name, &file, r.wall_time_s, stamp, host);
            s.add_property(Property::new("status", r.summary.status.name()));
            for (i, p) in r.summary.problems.iter().enumerate() {
                s.add_property(Property::new(
                    format!("problem{}", i + 1),
                    p.message.as_str(),
                ));
            }
            s.add_property(Property::new("log_sha256", r.summary.log_sha256.as_str()));
            if r.kept {
                s.add_property(Property::new("run_folder", r.dir.display().to_string()));
            }
            if let Some(f) = &r.failure {
                s.add_property(Property::new("failure", f.as_str()));
            }
            for c in &r.results {
                let detail = c
                    .detail
                    .as_ref()
                    .map_or(String::new(), |d| format!("\nwhere: {d}"));
                let body = format!(
                    "check: {}\nexpected: {}\nmeasured: {}{detail}",
                    c.check, c.expected, c.measured
                );
                let status = if c.passed {
                    TestCaseStatus::success()
                } else {
                    let folder = if r.kept {
                        format!("\nrun folder: {}", r.dir.display())
                    } else {
                        String::new()
                    };
                    let text = format!("{body}{folder}");
                    non_success(NonSuccessKind::Failure, &c.message(), "check failed", &text)
                };
                let mut t = case(&c.check, &r.name, &file, status);
                t.set_system_out(body);
                s.add_test_case(t);
            }
            s
        }
        Outcome::NotRun(n) => {
            let file = n.file.display().to_string();
            let mut s = new_suite(&n.name, &file, 0.0, stamp, host);
            s.add_property(Property::new("error", n.error.to_string()));
            let why = format!("the scenario could not run: {}", n.error);
            for c in &n.checks {
                let text = format!("check: {c}\nnot evaluated: {why}");
                let status = non_success(NonSuccessKind::Error, &why, "scenario error", &text);
                s.add_test_case(case(c, &n.name, &file, status));
            }
            s
        }
    }
}

fn document(suites: Vec<TestSuite>, wall_time_s: f64) -> String {
    let mut r = Report::new("hil test");
    r.set_time(Duration::from_secs_f64(wall_time_s.max(0.0)));
    r.add_test_suites(suites);
    // Only text it was given, with the characters XML cannot carry dropped:
    // serializing it cannot fail.
    r.to_string().unwrap_or_default()
}

/// The report of scenarios that ran (or could not), `wall_time_s` the whole session's.
pub fn report(outcomes: &[Outcome], wall_time_s: f64) -> String {
    let (stamp, host) = (now(), hostname());
    let suites: Vec<TestSuite> = outcomes.iter().map(|o| suite(o, &stamp, &host)).collect();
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
            let mut s = new_suite(&name, &path, 0.0, &stamp, &host);
            let why = e.to_string();
            let status = non_success(NonSuccessKind::Error, &why, "bad scenario file", &why);
            s.add_test_case(case("scenario file", &name, &path, status));
            s
        })
        .collect();
    document(suites, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_characters_xml_cannot_carry() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00");
        assert_eq!(iso8601(951_782_400), "2000-02-29T00:00:00");
        assert_eq!(iso8601(1_700_000_000), "2023-11-14T22:13:20");
        let mut s = new_suite("a < b && \"c\"", "f.toml", 0.0, "t", "h");
        s.add_test_case(case("bell\u{7}", "s", "f.toml", TestCaseStatus::success()));
        let xml = document(vec![s], 0.0);
        assert!(xml.contains("a &lt; b &amp;&amp; &quot;c&quot;"), "{xml}");
        assert!(!xml.contains('\u{7}'), "{xml}");
    }
}
