//! Intra-body compliance, eq. (10), on the ladder graph with rest offsets (MODEL.md section 1).

use crate::model::Model;

/// One body spring-dashpot between segments `i` and `j` (0-based legs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// First segment.
    pub i: usize,
    /// Second segment.
    pub j: usize,
    /// Rest offset d_ij = nominal hip i - nominal hip j [m].
    pub rest: [f64; 2],
}

/// The ladder: both legs of a pair, and same-side legs of consecutive pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Edges, each once.
    pub edges: Vec<Edge>,
    /// K_xH, K_yH [N/m].
    pub stiffness: [f64; 2],
    /// B_xH, B_yH [N s/m].
    pub damping: [f64; 2],
}

impl Body {
    /// Builds the ladder of `model` (3p - 2 edges for n = 2p legs).
    pub fn new(model: &Model) -> Body {
        let n = model.n_legs();
        let sp = model.robot.stroke_pitch_m;
        let mut edges = Vec::with_capacity(3 * n / 2);
        for k in 0..n / 2 {
            edges.push(Edge {
                i: 2 * k,
                j: 2 * k + 1,
                rest: [0.0, 0.0],
            });
            if 2 * k + 2 < n {
                // Pair k sits at x = -k S_P, pair k + 1 one pitch behind it.
                for side in 0..2 {
                    edges.push(Edge {
                        i: 2 * k + side,
                        j: 2 * k + 2 + side,
                        rest: [sp, 0.0],
                    });
                }
            }
        }
        Body {
            edges,
            stiffness: model.robot.body_stiffness,
            damping: model.robot.body_damping,
        }
    }

    /// Number of neighbours u of each segment.
    pub fn neighbours(&self, n: usize) -> Vec<usize> {
        let mut u = vec![0; n];
        for e in &self.edges {
            u[e.i] += 1;
            u[e.j] += 1;
        }
        u
    }

    /// Adds eq. (10) forces into `force` (zeroed first); returns the damper power [W].
    #[inline(always)]
    pub fn forces(
        &self,
        pos: impl Fn(usize) -> ([f64; 2], [f64; 2]),
        force: &mut [[f64; 2]],
    ) -> f64 {
        for f in force.iter_mut() {
            *f = [0.0, 0.0];
        }
        let (k, b) = (self.stiffness, self.damping);
        let mut power = 0.0;
        for e in &self.edges {
            let (pi, vi) = pos(e.i);
            let (pj, vj) = pos(e.j);
            let mut f = [0.0; 2];
            for a in 0..2 {
                let dv = vi[a] - vj[a];
                f[a] = -k[a] * (pi[a] - pj[a] - e.rest[a]) - b[a] * dv;
                power += b[a] * dv * dv;
            }
            force[e.i][0] += f[0];
            force[e.i][1] += f[1];
            force[e.j][0] -= f[0];
            force[e.j][1] -= f[1];
        }
        power
    }

    /// Spring potential of all edges [J].
    pub fn energy(&self, pos: impl Fn(usize) -> [f64; 2]) -> f64 {
        self.edges
            .iter()
            .map(|e| {
                let (pi, pj) = (pos(e.i), pos(e.j));
                (0..2)
                    .map(|a| {
                        let d = pi[a] - pj[a] - e.rest[a];
                        0.5 * self.stiffness[a] * d * d
                    })
                    .sum::<f64>()
            })
            .sum()
    }
}
