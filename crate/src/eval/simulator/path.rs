//! The walked centre line: a polyline whose corners are rounded by circular arcs, parametrised by arc length.
use std::f64::consts::PI;

/// One piece of the centre line.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    /// Straight from `start` with heading `heading_rad`.
    Line {
        start: [f64; 2],
        heading_rad: f64,
        length_m: f64,
    },
    /// Arc about `centre` of `radius_m`, starting at `start_heading_rad`, turning by `sweep_rad` (left > 0).
    Arc {
        centre: [f64; 2],
        radius_m: f64,
        start_heading_rad: f64,
        sweep_rad: f64,
    },
}

impl Piece {
    fn length_m(&self) -> f64 {
        match *self {
            Piece::Line { length_m, .. } => length_m,
            Piece::Arc {
                radius_m,
                sweep_rad,
                ..
            } => radius_m * sweep_rad.abs(),
        }
    }

    /// Position and heading at distance `s` into the piece.
    fn at(&self, s: f64) -> ([f64; 2], f64) {
        match *self {
            Piece::Line {
                start, heading_rad, ..
            } => {
                let (sn, cs) = heading_rad.sin_cos();
                ([start[0] + s * cs, start[1] + s * sn], heading_rad)
            }
            Piece::Arc {
                centre,
                radius_m,
                start_heading_rad,
                sweep_rad,
            } => {
                let turn = sweep_rad.signum();
                let heading = start_heading_rad + turn * s / radius_m;
                // The centre lies to the left (turn > 0) or right of the direction of travel.
                let (sn, cs) = heading.sin_cos();
                let normal = [-sn * turn, cs * turn];
                (
                    [
                        centre[0] - radius_m * normal[0],
                        centre[1] - radius_m * normal[1],
                    ],
                    heading,
                )
            }
        }
    }
}

/// A centre line of lines and arcs.
#[derive(Debug, Clone, PartialEq)]
pub struct CentreLine {
    pieces: Vec<Piece>,
    /// Arc length at the start of each piece, m.
    starts_m: Vec<f64>,
    /// Arc length of each input waypoint along the line, m (corners are cut, so this is the closest point).
    pub waypoint_s_m: Vec<f64>,
    length_m: f64,
}

fn wrap_pi(a: f64) -> f64 {
    let mut a = (a + PI).rem_euclid(2.0 * PI) - PI;
    if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

impl CentreLine {
    /// Round each interior corner of `points` with an arc of `turn_radius_m`, shrunk where the neighbouring
    /// segments are too short. Consecutive duplicate points are skipped. Needs two distinct points.
    pub fn new(points: &[[f64; 2]], turn_radius_m: f64) -> Option<Self> {
        let mut pts: Vec<[f64; 2]> = Vec::with_capacity(points.len());
        let mut index_of_input = Vec::with_capacity(points.len());
        for p in points {
            if pts
                .last()
                .is_none_or(|q: &[f64; 2]| (q[0] - p[0]).hypot(q[1] - p[1]) > 1e-9)
            {
                pts.push(*p);
            }
            index_of_input.push(pts.len() - 1);
        }
        if pts.len() < 2 {
            return None;
        }
        let n = pts.len();
        let seg_len: Vec<f64> = (0..n - 1)
            .map(|i| (pts[i + 1][0] - pts[i][0]).hypot(pts[i + 1][1] - pts[i][1]))
            .collect();
        let seg_heading: Vec<f64> = (0..n - 1)
            .map(|i| (pts[i + 1][1] - pts[i][1]).atan2(pts[i + 1][0] - pts[i][0]))
            .collect();
        // Cut-back distance d = r tan(|φ|/2) at each interior vertex, at most half of each neighbour.
        let mut cut = vec![0.0; n];
        let mut turn = vec![0.0; n];
        for v in 1..n - 1 {
            let phi = wrap_pi(seg_heading[v] - seg_heading[v - 1]);
            turn[v] = phi;
            if phi.abs() > 1e-9 {
                let d = turn_radius_m * (phi.abs() / 2.0).tan();
                cut[v] = d.min(0.5 * seg_len[v - 1]).min(0.5 * seg_len[v]);
            }
        }
        let mut pieces = Vec::new();
        let mut vertex_s = vec![0.0; n];
        let mut s = 0.0;
        for i in 0..n - 1 {
            let (a, b) = (pts[i], pts[i + 1]);
            let h = seg_heading[i];
            let (sn, cs) = h.sin_cos();
            let start = [a[0] + cut[i] * cs, a[1] + cut[i] * sn];
            let len = seg_len[i] - cut[i] - cut[i + 1];
            if i == 0 {
                vertex_s[0] = 0.0;
            }
            if len > 1e-12 {
                pieces.push(Piece::Line {
                    start,
                    heading_rad: h,
                    length_m: len,
                });
                s += len;
            }
            let v = i + 1;
            if v < n - 1 && cut[v] > 0.0 {
                let phi = turn[v];
                let radius = cut[v] / (phi.abs() / 2.0).tan();
                let tangent_in = [b[0] - cut[v] * cs, b[1] - cut[v] * sn];
                let sign = phi.signum();
                let centre = [
                    tangent_in[0] - sn * radius * sign,
                    tangent_in[1] + cs * radius * sign,
                ];
                let arc = Piece::Arc {
                    centre,
                    radius_m: radius,
                    start_heading_rad: h,
                    sweep_rad: phi,
                };
                vertex_s[v] = s + 0.5 * arc.length_m();
                s += arc.length_m();
                pieces.push(arc);
            } else {
                vertex_s[v] = s;
            }
        }
        let mut starts_m = Vec::with_capacity(pieces.len());
        let mut acc = 0.0;
        for p in &pieces {
            starts_m.push(acc);
            acc += p.length_m();
        }
        Some(Self {
            pieces,
            starts_m,
            waypoint_s_m: index_of_input.iter().map(|&k| vertex_s[k]).collect(),
            length_m: acc,
        })
    }

    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Position (m) and heading (rad, unwrapped within a piece) at arc length `s_m`, clamped to the line.
    pub fn at(&self, s_m: f64) -> ([f64; 2], f64) {
        let s = s_m.clamp(0.0, self.length_m);
        let k = match self.starts_m.partition_point(|&a| a <= s) {
            0 => 0,
            k => k - 1,
        };
        self.pieces[k].at(s - self.starts_m[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounded_square_is_continuous_and_shorter_than_the_polyline() {
        let sq = [[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0], [0.0, 0.0]];
        let line = CentreLine::new(&sq, 0.5).unwrap();
        // Each 90° corner of radius r replaces 2r of straight by πr/2.
        let expected = 12.0 - 3.0 * (2.0 * 0.5 - PI * 0.5 / 2.0);
        assert!(
            (line.length_m() - expected).abs() < 1e-9,
            "{}",
            line.length_m()
        );
        let mut prev = line.at(0.0).0;
        let n = 2000;
        for i in 1..=n {
            let (p, _) = line.at(line.length_m() * i as f64 / n as f64);
            let step = (p[0] - prev[0]).hypot(p[1] - prev[1]);
            assert!(step <= line.length_m() / n as f64 + 1e-9, "jump at {i}");
            prev = p;
        }
        assert!((prev[0] - 0.0).abs() < 1e-9 && (prev[1] - 0.0).abs() < 1e-9);
        let (_, h) = line.at(line.length_m() * 0.5);
        assert!(h.is_finite());
        assert_eq!(line.waypoint_s_m.len(), 5);
        assert!((line.waypoint_s_m[4] - line.length_m()).abs() < 1e-9);
    }
}
