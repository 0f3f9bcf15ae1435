//! The controller side on the host: one firmware node per leg, exactly the
//! code that runs on the Cortex-M4F (`controller::node`), fed frame by frame.

use controller::node::{Node, NodeSettings};
use protocol::CanFrame;

/// The leg controllers served by one process (`hil controller --legs ...`).
pub struct ControllerHost {
    nodes: Vec<Node>,
}

impl ControllerHost {
    /// A host for the given legs (1-based leg numbers).
    pub fn new(legs: &[u8], settings: NodeSettings) -> Self {
        Self {
            nodes: legs.iter().map(|&l| Node::new(l, settings)).collect(),
        }
    }

    /// Hands a frame to every node; replies go to `reply` in node order.
    pub fn handle(&mut self, frame: &CanFrame, mut reply: impl FnMut(CanFrame)) {
        for n in &mut self.nodes {
            for r in n.handle(frame) {
                reply(r);
            }
        }
    }

    /// Power-cycles leg `leg`'s node; its boot-up frame goes to `reply`.
    /// False if this host does not serve that leg.
    pub fn reboot(&mut self, leg: u8, mut reply: impl FnMut(CanFrame)) -> bool {
        match self.nodes.iter_mut().find(|n| n.leg() == leg) {
            Some(n) => {
                for f in n.reboot() {
                    reply(f);
                }
                true
            }
            None => false,
        }
    }

    /// The nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
}

/// Parses a leg list such as `1-6`, `1,3,5` or `2` against `n_legs`.
pub fn parse_legs(s: &str, n_legs: u8) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    for part in s.split(',') {
        let part = part.trim();
        let (lo, hi) = match part.split_once('-') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (part, part),
        };
        let bad =
            || format!("--legs {s:?}: expected legs such as 1-6 or 1,3,5 within 1..={n_legs}");
        let lo: u8 = lo.parse().map_err(|_| bad())?;
        let hi: u8 = hi.parse().map_err(|_| bad())?;
        if lo == 0 || hi > n_legs || lo > hi {
            return Err(bad());
        }
        for l in lo..=hi {
            if out.contains(&l) {
                return Err(format!("--legs {s:?}: leg {l} is listed twice"));
            }
            out.push(l);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::parse_legs;

    #[test]
    fn leg_lists() {
        assert_eq!(parse_legs("1-6", 6).unwrap(), vec![1, 2, 3, 4, 5, 6]);
        assert_eq!(parse_legs("1,3,5", 6).unwrap(), vec![1, 3, 5]);
        assert!(parse_legs("0-2", 6).is_err());
        assert!(parse_legs("1-7", 6).is_err());
        assert!(parse_legs("2,2", 6).unwrap_err().contains("twice"));
        assert!(parse_legs("x", 6).is_err());
    }
}
