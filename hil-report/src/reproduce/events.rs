//! The event times the paper's Section V text names (the landing spikes of
//! Figs 7-8 "around t = 0.9 s", the rebound of Fig. 14 "at t ≈ 0.95 s"),
//! found in this run's logs and printed beside the paper's
//! (docs/MODEL.md section 3.5: the runs use the touchdown time origin).

use super::experiments::Done;
use super::metrics as m;
use hil_engine::log::columns::{Col, LegCol};

/// One event: the paper's time, ours, and whether they agree.
#[derive(Debug, Clone, PartialEq)]
pub struct EventTime {
    /// The paper's figure.
    pub figure: u8,
    /// What happens.
    pub event: &'static str,
    /// The run (folder under runs/).
    pub run: String,
    /// The paper's words.
    pub paper: &'static str,
    /// The times that count as agreeing with the paper's words [s].
    pub window: (f64, f64),
    /// The time found in the run [s] (NaN if the run has no such event); a rebound is an interval.
    pub found: (f64, f64),
    /// How it is found.
    pub how: &'static str,
}

impl EventTime {
    /// Whether the event lies in (or, for an interval, overlaps) the window.
    pub fn agrees(&self) -> bool {
        let (a, b) = self.found;
        a.is_finite() && b.is_finite() && a <= self.window.1 && b >= self.window.0
    }

    /// The found time as printed: `0.9495` or `0.9665 - 1.031`.
    pub fn found_text(&self) -> String {
        let (a, b) = self.found;
        if !(a.is_finite() && b.is_finite()) {
            "not found".into()
        } else if a == b {
            super::claims::print_value(a)
        } else {
            format!(
                "{} - {}",
                super::claims::print_value(a),
                super::claims::print_value(b)
            )
        }
    }
}

fn col(d: &Done, c: Col) -> &[f64] {
    d.ticks.get(c).unwrap_or(&[])
}

fn legc(d: &Done, leg: usize, c: LegCol) -> &[f64] {
    d.ticks.of_leg(leg, c).unwrap_or(&[])
}

/// Leg 1's first landing ([`m::landings`]) [s].
pub fn first_contact(d: &Done) -> f64 {
    m::landings(
        col(d, Col::T),
        legc(d, 1, LegCol::Contact),
        legc(d, 1, LegCol::SupportD),
    )
    .first()
    .copied()
    .unwrap_or(f64::NAN)
}

/// Time of the largest |tau_11I| from 10 ms before to 40 ms after leg 1's first touchdown [s].
fn spike_time(d: &Done) -> f64 {
    let td = first_contact(d);
    let (t, v) = (col(d, Col::T), legc(d, 1, LegCol::TauI1));
    t.iter()
        .zip(v)
        .filter(|(tk, _)| **tk >= td - 0.01 && **tk <= td + 0.04)
        .fold((f64::NAN, f64::NEG_INFINITY), |best, (tk, x)| {
            if x.abs() > best.1 {
                (*tk, x.abs())
            } else {
                best
            }
        })
        .0
}

/// Time of the largest |tau_11I| over the run [s].
fn peak_time(d: &Done) -> f64 {
    let (t, v) = (col(d, Col::T), legc(d, 1, LegCol::TauI1));
    t.iter()
        .zip(v)
        .fold((f64::NAN, f64::NEG_INFINITY), |best, (tk, x)| {
            if x.abs() > best.1 {
                (*tk, x.abs())
            } else {
                best
            }
        })
        .0
}

/// Leg 1's first rebound after its first touchdown: from the first contact
/// loss more than 50 ms from a planned lift-off to the next contact [s].
fn first_rebound(d: &Done) -> (f64, f64) {
    let t = col(d, Col::T);
    let contact = legc(d, 1, LegCol::Contact);
    let lift_offs = m::edges(t, legc(d, 1, LegCol::SupportD), false);
    let td = first_contact(d);
    let losses = m::edges(t, contact, false);
    let Some(start) = losses
        .into_iter()
        .find(|&l| l > td && lift_offs.iter().all(|e| (l - e).abs() > 0.05))
    else {
        return (f64::NAN, f64::NAN);
    };
    let end = m::edges(t, contact, true)
        .into_iter()
        .find(|&c| c > start)
        .unwrap_or(f64::NAN);
    (start, end)
}

/// The events of Figs 7, 8 and 14 in runs `wg`, `epfc` and `flex`.
pub fn paper_events(wg: &Done, epfc: &Done, flex: &Done) -> Vec<EventTime> {
    let around_09 =
        "spikes of the inertial (and Coriolis) torque \"around t = 0.9 s\", from the feet's impact";
    let spike_how =
        "time of the largest abs(tau_11I) from 10 ms before to 40 ms after leg 1's first touchdown";
    let contact_how = "first logged sample with leg 1 in contact after one without, past the middle of its first planned transfer";
    let mut out = Vec::new();
    for (figure, d) in [(7u8, wg), (8, epfc)] {
        out.push(EventTime {
            figure,
            event: "leg 1 touches the ground",
            run: d.exp.name.clone(),
            paper: around_09,
            window: (0.8, 1.0),
            found: (first_contact(d), first_contact(d)),
            how: contact_how,
        });
        out.push(EventTime {
            figure,
            event: "inertial torque spike at landing",
            run: d.exp.name.clone(),
            paper: around_09,
            window: (0.8, 1.0),
            found: (spike_time(d), spike_time(d)),
            how: spike_how,
        });
        out.push(EventTime {
            figure,
            event: "largest inertial torque spike of the run",
            run: d.exp.name.clone(),
            paper: around_09,
            window: (0.8, 1.0),
            found: (peak_time(d), peak_time(d)),
            how: "time of the largest abs(tau_11I) over the run",
        });
    }
    let rebound_095 = "a small rebound of y_1F \"after the feet touch the ground, at t ≈ 0.95 s\"";
    out.push(EventTime {
        figure: 14,
        event: "leg 1 touches the ground",
        run: flex.exp.name.clone(),
        paper: rebound_095,
        window: (0.9, 1.0),
        found: (first_contact(flex), first_contact(flex)),
        how: contact_how,
    });
    out.push(EventTime {
        figure: 14,
        event: "leg 1 rebounds (contact lost, then regained)",
        run: flex.exp.name.clone(),
        paper: rebound_095,
        window: (0.9, 1.0),
        found: first_rebound(flex),
        how: "first contact loss after the first touchdown more than 50 ms from a planned lift-off, to the next contact",
    });
    out
}
