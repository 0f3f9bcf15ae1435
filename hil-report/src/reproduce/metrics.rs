//! The numbers the claims are tested with: events, peaks near and away from
//! them, RMS values and foot rebounds, over columns of a log.

/// Times [s] where a 0/1 flag rises (`rising`) or falls.
pub fn edges(t: &[f64], flag: &[f64], rising: bool) -> Vec<f64> {
    flag.windows(2)
        .zip(t.iter().skip(1))
        .filter(|(w, _)| {
            let (a, b) = (w[0] > 0.5, w[1] > 0.5);
            if rising {
                !a && b
            } else {
                a && !b
            }
        })
        .map(|(_, t)| *t)
        .collect()
}

/// The landings: for each planned transfer (`support` < 0.5, the last one
/// possibly cut by the end of the log), the first sample in contact after
/// one without past its middle, where the foot is at its clearance (so
/// this is the contact that ends that transfer, however early) [s].
pub fn landings(t: &[f64], contact: &[f64], support: &[f64]) -> Vec<f64> {
    let n = t.len().min(contact.len()).min(support.len());
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        if support[k] >= 0.5 {
            k += 1;
            continue;
        }
        let a = k;
        while k < n && support[k] < 0.5 {
            k += 1;
        }
        let middle = 0.5 * (t[a] + t[k.min(n - 1)]);
        if let Some(j) =
            (a.max(1)..n).find(|&j| t[j] > middle && contact[j] > 0.5 && contact[j - 1] < 0.5)
        {
            out.push(t[j]);
        }
    }
    out
}

/// Largest |v| over samples whose time is in [e - before, e + after] for some event e.
pub fn peak_near(t: &[f64], v: &[f64], events: &[f64], before: f64, after: f64) -> f64 {
    t.iter()
        .zip(v)
        .filter(|(tk, _)| {
            events
                .iter()
                .any(|e| **tk >= e - before && **tk <= e + after)
        })
        .map(|(_, x)| x.abs())
        .fold(f64::NAN, f64::max)
}

/// Whether sample time `tk` is at least `guard` away from every event.
fn away(tk: f64, events: &[f64], guard: f64) -> bool {
    events.iter().all(|e| (tk - e).abs() > guard)
}

/// Largest |v|.
pub fn peak(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).fold(f64::NAN, f64::max)
}

/// Mean of |v|.
pub fn mean_abs(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64
}

/// Root mean square of v.
pub fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// RMS of a - b over the common length.
pub fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    rms(&d)
}

/// RMS of the sample-to-sample change of v (high-frequency content, chattering).
pub fn rms_step(v: &[f64]) -> f64 {
    let d: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    rms(&d)
}

/// Largest sample-to-sample |change| of v.
pub fn max_step(v: &[f64]) -> f64 {
    v.windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max)
}

/// The `p`-quantile (0..1) of |v| over samples with `mask` set (NaN if none).
pub fn quantile_abs(v: &[f64], mask: &[bool], p: f64) -> f64 {
    let mut a: Vec<f64> = v
        .iter()
        .zip(mask)
        .filter(|(x, m)| **m && x.is_finite())
        .map(|(x, _)| x.abs())
        .collect();
    if a.is_empty() {
        return f64::NAN;
    }
    a.sort_by(f64::total_cmp);
    let i = ((p * a.len() as f64) as usize).min(a.len() - 1);
    a[i]
}

/// RMS of a - b over samples with `mask` set.
pub fn rms_diff_masked(a: &[f64], b: &[f64], mask: &[bool]) -> f64 {
    let d: Vec<f64> = (0..a.len().min(b.len()).min(mask.len()))
        .filter(|&k| mask[k])
        .map(|k| a[k] - b[k])
        .collect();
    rms(&d)
}

/// Foot rebounds: every loss of contact (1 -> 0) more than `guard` [s] away
/// from a planned lift-off is the foot bouncing off the ground; returns
/// their count and the greatest height [m] reached before contact returns.
pub fn rebounds(
    t: &[f64],
    contact: &[f64],
    lift_offs: &[f64],
    y: &[f64],
    guard: f64,
) -> (u32, f64) {
    let (mut count, mut height) = (0u32, 0.0f64);
    let mut bouncing = false;
    for k in 1..t.len().min(contact.len()).min(y.len()) {
        let (was, on) = (contact[k - 1] > 0.5, contact[k] > 0.5);
        if was && !on {
            bouncing = away(t[k], lift_offs, guard);
            if bouncing {
                count += 1;
            }
        }
        if on {
            bouncing = false;
        } else if bouncing {
            height = height.max(y[k]);
        }
    }
    (count, height)
}

/// Euclidean distance per sample between (ax, ay) and (bx, by).
pub fn distance(ax: &[f64], ay: &[f64], bx: &[f64], by: &[f64]) -> Vec<f64> {
    (0..ax.len().min(ay.len()).min(bx.len()).min(by.len()))
        .map(|k| (ax[k] - bx[k]).hypot(ay[k] - by[k]))
        .collect()
}

/// The first |f| of each contact (the force on the first logged contact
/// sample) over that contact's peak, largest over the contacts.
pub fn first_contact_ratio(contact: &[f64], f: &[f64]) -> f64 {
    let mut worst = f64::NAN;
    let mut k = 1;
    while k < contact.len().min(f.len()) {
        if contact[k] > 0.5 && contact[k - 1] < 0.5 {
            let start = k;
            let mut peak = 0.0f64;
            while k < contact.len() && contact[k] > 0.5 {
                peak = peak.max(f[k].abs());
                k += 1;
            }
            // Contacts shorter than 5 samples are rebounds, not landings.
            if k - start >= 5 && peak > 0.0 {
                worst = worst.max(f[start].abs() / peak);
            }
        } else {
            k += 1;
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_and_windows() {
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        let f = [0.0, 0.0, 1.0, 1.0, 0.0, 0.0];
        assert_eq!(edges(&t, &f, true), vec![0.2]);
        assert_eq!(edges(&t, &f, false), vec![0.4]);
        let v = [1.0, -9.0, 2.0, 3.0, -4.0, 5.0];
        assert_eq!(peak_near(&t, &v, &[0.2], 0.05, 0.15), 3.0);
        assert_eq!(max_step(&v), 11.0);
    }

    #[test]
    fn rebounds_are_contact_losses_away_from_lift_off() {
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];
        let contact = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0];
        let y = [0.1, 0.01, 0.0, 0.002, 0.003, 0.0, 0.0, 0.05, 0.08];
        // The loss at 0.7 s is the lift-off; the one at 0.3 s a rebound.
        let (n, h) = rebounds(&t, &contact, &[0.7], &y, 0.05);
        assert_eq!(n, 1);
        assert_eq!(h, 0.003);
        assert_eq!(rebounds(&t, &contact, &[], &y, 0.05).0, 2);
    }

    #[test]
    fn quantiles_ignore_masked_spikes() {
        let v = [1.0, -2.0, 3.0, 4.0, 500.0];
        let all = [true; 5];
        assert_eq!(quantile_abs(&v, &all, 0.5), 3.0);
        assert_eq!(quantile_abs(&v, &[true, true, true, true, false], 0.9), 4.0);
        assert!(quantile_abs(&v, &[false; 5], 0.9).is_nan());
    }

    #[test]
    fn first_contact_ratio_sees_a_jump() {
        let contact = [0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0];
        let jump = [0.0, 90.0, 100.0, 80.0, 50.0, 10.0, 0.0];
        let smooth = [0.0, 1.0, 40.0, 100.0, 50.0, 10.0, 0.0];
        assert_eq!(first_contact_ratio(&contact, &jump), 0.9);
        assert_eq!(first_contact_ratio(&contact, &smooth), 0.01);
    }
}
