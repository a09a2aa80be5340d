//! The IUP system (§2.6): the steps of the IMU (or IMU/US) track drive the map-constrained particle filter, and
//! the filter's estimate replaces each step's position. The result is in the floor plan's frame.
use super::clustering::{cluster_for_cloud_with, BinBuffers};
use super::particle_settings::ParticleSettings;
use super::particles::{Particles, StepOutcome};
use super::plan::{FloorPlan, StartPose};
use super::walls::WallIndex;
use crate::error::setting;
use crate::estimator::Trajectory;
use crate::Result;
use rand::SeedableRng;
use serde::Serialize;

/// One step through the particle filter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IupStep {
    /// Step number (index into the trajectory's steps).
    pub step: usize,
    /// The input step rotated into the map frame, m.
    pub input_step_m: [f64; 2],
    /// This step's position on the IUP path, m: the smoothed estimate when `smoothing_lag_steps` > 0, else the
    /// filter's (`outcome.estimate_m`).
    pub position_m: [f64; 2],
    /// That position's highest-potential particle lay across a wall from the previous position, so it was
    /// moved to the nearest reachable particle.
    pub moved_around_wall: bool,
    /// What the filter did.
    pub outcome: StepOutcome,
}

/// How the input walk was put on the plan: p_map = R(yaw_rad) (p_input − pivot_m) + to_m (horizontal; heights
/// unchanged), as [`Trajectory::transformed`]. Other paths in the input's frame (IMU/US) go onto the plan the
/// same way.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapFromInput {
    /// Rotation about the vertical, rad.
    pub yaw_rad: f64,
    /// The input's first stance, m (input frame).
    pub pivot_m: [f64; 2],
    /// Where it lands: the plan's start, m (map frame).
    pub to_m: [f64; 2],
}

/// Totals over an IUP run, for a summary line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IupSummary {
    /// Steps through the filter (the standing start excluded).
    pub steps: usize,
    /// Steps where at least one particle hit a wall.
    pub steps_with_blocked_particles: usize,
    /// Steps where every particle hit a wall, so the step was held back.
    pub all_blocked_steps: usize,
    /// Steps whose estimate was moved to a reachable particle (a split cloud).
    pub moved_around_wall: usize,
    /// Horizontal distance of the filtered footsteps, m.
    pub distance_m: f64,
    /// The cloud's spread after the last step, m (RMS distance from its mean).
    pub final_spread_m: f64,
    /// The mean spread over the run's steps, m.
    pub mean_spread_m: f64,
    /// The largest spread over the run, m.
    pub max_spread_m: f64,
    /// Estimates that moved through a wall from the previous estimate, and estimates outside the plan's
    /// bounding box. Both are zero for a good run.
    pub map_violations: (usize, usize),
}

/// The IUP system's output.
#[derive(Debug, Clone, PartialEq)]
pub struct IupRun {
    /// The input walk in the map frame, each stance moved to the filter's estimate.
    pub trajectory: Trajectory,
    /// How the input was put on the plan.
    pub map_from_input: MapFromInput,
    /// Per step (the standing start excluded).
    pub steps: Vec<IupStep>,
    /// When asked for: the cloud after each step (the start first), x y interleaved, m.
    pub particles_xy_m: Vec<f32>,
    /// Particles in each snapshot of `particles_xy_m`.
    pub particle_counts: Vec<u32>,
    /// See [`IupSummary::map_violations`].
    pub map_violations: (usize, usize),
}

impl IupRun {
    /// Totals over the run.
    pub fn summary(&self) -> IupSummary {
        let spreads = self.steps.iter().map(|s| s.outcome.spread_m());
        let count = |f: fn(&IupStep) -> bool| self.steps.iter().filter(|s| f(s)).count();
        IupSummary {
            steps: self.steps.len(),
            steps_with_blocked_particles: count(|s| s.outcome.blocked > 0),
            all_blocked_steps: count(|s| s.outcome.all_blocked),
            moved_around_wall: count(|s| s.moved_around_wall),
            distance_m: self
                .trajectory
                .steps
                .windows(2)
                .map(|w| {
                    let (a, b) = (w[0].pos_in_nav_m, w[1].pos_in_nav_m);
                    (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .sum(),
            final_spread_m: self.steps.last().map_or(0.0, |s| s.outcome.spread_m()),
            mean_spread_m: spreads.clone().sum::<f64>() / self.steps.len().max(1) as f64,
            max_spread_m: spreads.fold(0.0, f64::max),
            map_violations: self.map_violations,
        }
    }
}

/// Steps whose estimate (`xy`, one per step) moved through a wall from the previous one, and estimates outside
/// the plan's bounding box.
fn wall_violations(xy: &[[f64; 2]], plan: &FloorPlan, walls: &WallIndex) -> (usize, usize) {
    let through = xy.windows(2).filter(|w| walls.crosses(w[0], w[1])).count();
    let outside = plan.bounds_m().map_or(0, |b| {
        xy.iter()
            .filter(|p| !(p[0] >= b[0] && p[0] <= b[2] && p[1] >= b[1] && p[1] <= b[3]))
            .count()
    });
    (through, outside)
}

/// The clouds of the last steps and the resampling parents that link each to the one before: enough to follow
/// the particles alive now back to their ancestors.
#[derive(Default)]
struct Lineage {
    /// Oldest first.
    clouds: std::collections::VecDeque<Snapshot>,
    /// Each cloud's smoothed position once it is the oldest, with whether it was moved round a wall.
    smoothed: Vec<([f64; 2], bool)>,
    bins: BinBuffers,
}

/// One cloud in a [`Lineage`].
struct Snapshot {
    x_m: Vec<f32>,
    y_m: Vec<f32>,
    /// Each particle's parent in the cloud before (`None`: every particle is its own).
    parents: Option<Vec<u32>>,
}

impl Lineage {
    fn len(&self) -> usize {
        self.clouds.len()
    }

    fn push(&mut self, cloud: &Particles) {
        self.clouds.push_back(Snapshot {
            x_m: cloud.x_m.clone(),
            y_m: cloud.y_m.clone(),
            parents: cloud.parents().map(<[u32]>::to_vec),
        });
    }

    /// Smooth the oldest cloud from the newest and drop it: its position is the subtractive-clustering centre
    /// of its particles that have descendants in the newest cloud, each counted once per descendant (the
    /// newest cloud's weights are equal), moved to the nearest such particle reachable from the previous
    /// smoothed position when a wall lies between them.
    fn smooth_oldest(&mut self, walls: &WallIndex, s: &ParticleSettings) {
        let prev = self.smoothed.last().map(|p| p.0);
        let newest = self.clouds.back().expect("a cloud");
        let mut index: Vec<u32> = (0..newest.x_m.len() as u32).collect();
        for snapshot in self.clouds.iter().skip(1).rev() {
            if let Some(p) = &snapshot.parents {
                for i in &mut index {
                    *i = p[*i as usize];
                }
            }
        }
        let oldest = self.clouds.front().expect("a cloud");
        let x: Vec<f32> = index.iter().map(|&i| oldest.x_m[i as usize]).collect();
        let y: Vec<f32> = index.iter().map(|&i| oldest.y_m[i as usize]).collect();
        let k = cluster_for_cloud_with(&x, &y, s, &mut self.bins);
        let e = [f64::from(x[k]), f64::from(y[k])];
        self.smoothed.push(match prev {
            Some(prev) => reachable_from(prev, e, &x, &y, walls),
            None => (e, false),
        });
        self.clouds.pop_front();
    }
}

/// `estimate`, or when a wall lies between it and `prev` the point of (`x`, `y`) nearest it that is reachable
/// from `prev` (or `prev` itself when none is); `true` when it was moved.
fn reachable_from(
    prev: [f64; 2],
    estimate: [f64; 2],
    x: &[f32],
    y: &[f32],
    walls: &WallIndex,
) -> ([f64; 2], bool) {
    if !walls.crosses(prev, estimate) {
        return (estimate, false);
    }
    let xy = |i: usize| [f64::from(x[i]), f64::from(y[i])];
    let d2 = |i: usize| (xy(i)[0] - estimate[0]).powi(2) + (xy(i)[1] - estimate[1]).powi(2);
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| d2(a).total_cmp(&d2(b)));
    let moved = order
        .into_iter()
        .map(xy)
        .find(|&p| !walls.crosses(prev, p))
        .unwrap_or(prev);
    (moved, true)
}

/// Run the particle filter over the steps of `input` (any frame; its first stance is put on `start`, turned so
/// the foot's heading there is `start.heading_deg`). Deterministic for a given `seed`. With `keep_particles`,
/// every cloud is kept for display (8 bytes a particle a step).
pub fn run_iup(
    input: &Trajectory,
    plan: &FloorPlan,
    start: &StartPose,
    settings: &ParticleSettings,
    seed: u64,
    keep_particles: bool,
) -> Result<IupRun> {
    plan.validate("map")?;
    start.validate("start")?;
    settings.validate()?;
    let Some(first) = input.steps.first() else {
        return Err(setting(
            "iup",
            "the walk has no stance, so there is no step to filter",
        ));
    };
    let map_from_input = MapFromInput {
        yaw_rad: start.heading_deg.to_radians() - first.heading_rad,
        pivot_m: [first.pos_in_nav_m[0], first.pos_in_nav_m[1]],
        to_m: [start.x_m, start.y_m],
    };
    let in_map = input.transformed(
        map_from_input.yaw_rad,
        map_from_input.pivot_m,
        map_from_input.to_m,
    );
    let walls = WallIndex::new(plan, settings.grid_cell_m);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut cloud = Particles::new(
        [start.x_m, start.y_m],
        start.position_std_m,
        start.heading_std_deg,
        settings,
        &mut rng,
    )?;
    let mut run = IupRun {
        trajectory: Trajectory::default(),
        map_from_input,
        steps: Vec::with_capacity(in_map.steps.len()),
        particles_xy_m: Vec::new(),
        particle_counts: Vec::new(),
        map_violations: (0, 0),
    };
    let keep = |cloud: &Particles, run: &mut IupRun| {
        if keep_particles {
            run.particle_counts.push(cloud.len() as u32);
            for (x, y) in cloud.x_m.iter().zip(&cloud.y_m) {
                run.particles_xy_m.push(*x);
                run.particles_xy_m.push(*y);
            }
        }
    };
    keep(&cloud, &mut run);
    let lag = settings.smoothing_lag_steps;
    let mut lineage = Lineage::default();
    if lag > 0 {
        lineage.push(&cloud);
    }
    // The IUP path: one position a step, the start first.
    let mut path = vec![[start.x_m, start.y_m]];
    for k in 1..in_map.steps.len() {
        let (a, b) = (
            in_map.steps[k - 1].pos_in_nav_m,
            in_map.steps[k].pos_in_nav_m,
        );
        let d = [b[0] - a[0], b[1] - a[1]];
        let mut outcome = cloud.step(d, &walls, settings, &mut rng);
        let prev = *path.last().expect("the start");
        // A split cloud can move the highest-potential particle to the other side of a wall. The estimate
        // then goes to the particle nearest it that the walker can reach from the previous estimate (or stays).
        let (estimate, moved_around_wall) =
            reachable_from(prev, outcome.estimate_m, &cloud.x_m, &cloud.y_m, &walls);
        outcome.estimate_m = estimate;
        path.push(estimate);
        if lag > 0 {
            lineage.push(&cloud);
            if lineage.len() > lag {
                lineage.smooth_oldest(&walls, settings);
            }
        }
        run.steps.push(IupStep {
            step: k,
            input_step_m: d,
            position_m: estimate,
            moved_around_wall,
            outcome,
        });
        keep(&cloud, &mut run);
    }
    if lag > 0 {
        // The last steps: smoothed with the lag that remains.
        while lineage.len() > 0 {
            lineage.smooth_oldest(&walls, settings);
        }
        let smoothed = &lineage.smoothed;
        path = smoothed.iter().map(|s| s.0).collect();
        for (step, &(p, moved)) in run.steps.iter_mut().zip(&smoothed[1..]) {
            step.position_m = p;
            step.moved_around_wall = moved;
        }
    }
    run.trajectory = in_map.moved_to_steps(&path);
    let estimates: Vec<[f64; 2]> = run
        .trajectory
        .steps
        .iter()
        .map(|s| [s.pos_in_nav_m[0], s.pos_in_nav_m[1]])
        .collect();
    run.map_violations = wall_violations(&estimates, plan, &walls);
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(steps: &[[f64; 2]]) -> Trajectory {
        Trajectory::from_footsteps(steps)
    }

    #[test]
    fn a_drifting_walk_is_held_in_its_room_and_never_crosses_the_wall() {
        // Two rooms side by side, x < 5 and x > 5, with a closed wall between them. The IMU walk goes east
        // along y = 1 and drifts 3° a step to the north-east: unconstrained it would leave through x = 5.
        let plan = FloorPlan {
            walls: vec![
                [0.0, 0.0, 10.0, 0.0],
                [10.0, 0.0, 10.0, 4.0],
                [10.0, 4.0, 0.0, 4.0],
                [0.0, 4.0, 0.0, 0.0],
                [5.0, 0.0, 5.0, 4.0],
            ],
            ..Default::default()
        };
        let mut pts = vec![[1.0, 1.0]];
        for k in 1..12 {
            let a = (3.0 * k as f64).to_radians();
            let p = pts[k - 1];
            pts.push([p[0] + 0.6 * a.cos(), p[1] + 0.6 * a.sin()]);
        }
        let start = StartPose {
            x_m: 1.0,
            y_m: 1.0,
            ..Default::default()
        };
        let run = run_iup(
            &walk(&pts),
            &plan,
            &start,
            &ParticleSettings::default(),
            7,
            true,
        )
        .unwrap();
        assert_eq!(run.map_violations, (0, 0));
        for s in &run.trajectory.steps {
            assert!(s.pos_in_nav_m[0] < 5.0, "estimate {:?}", s.pos_in_nav_m);
        }
        assert_eq!(run.particle_counts.len(), pts.len());
        // The CSV faces: one row a filter step; one row a particle of every kept cloud.
        let steps_csv = crate::export::iup_steps_csv(&run);
        assert!(steps_csv.starts_with("step,position x (m),position y (m),moved around a wall,"));
        assert_eq!(steps_csv.lines().count(), 1 + run.steps.len());
        let cloud_csv = crate::export::particles_csv(&run);
        let total: u32 = run.particle_counts.iter().sum();
        assert_eq!(cloud_csv.lines().count(), 1 + total as usize);
        assert!(cloud_csv
            .lines()
            .last()
            .unwrap()
            .starts_with(&format!("{},", pts.len() - 1)));
        // Deterministic for a seed.
        let again = run_iup(
            &walk(&pts),
            &plan,
            &start,
            &ParticleSettings::default(),
            7,
            false,
        )
        .unwrap();
        assert_eq!(again.trajectory, run.trajectory);
    }

    #[test]
    fn smoothing_puts_the_steps_before_a_door_on_the_line_through_it() {
        // A room (x < 4) opening through a 0.6 m door at y = 0.7-1.3 into a corridor of the same width. The
        // walk goes east along y = 1, but the start is given at y = 2 with 0.8 m of uncertainty: only the
        // particles near y = 1 pass the door, so the walls learn the start only when the walk reaches it.
        let plan = FloorPlan {
            walls: vec![
                [0.0, 0.0, 4.0, 0.0],
                [0.0, 4.0, 4.0, 4.0],
                [0.0, 0.0, 0.0, 4.0],
                [4.0, 0.0, 4.0, 0.7],
                [4.0, 1.3, 4.0, 4.0],
                [4.0, 0.7, 10.0, 0.7],
                [4.0, 1.3, 10.0, 1.3],
                [10.0, 0.7, 10.0, 1.3],
            ],
            ..Default::default()
        };
        let pts: Vec<[f64; 2]> = (0..14).map(|k| [0.5 + 0.6 * k as f64, 1.0]).collect();
        let start = StartPose {
            x_m: 0.5,
            y_m: 2.0,
            heading_deg: 0.0,
            position_std_m: 0.8,
            heading_std_deg: 0.0,
        };
        let run_with = |lag: usize| {
            let s = ParticleSettings {
                smoothing_lag_steps: lag,
                ..Default::default()
            };
            run_iup(&walk(&pts), &plan, &start, &s, 3, true).unwrap()
        };
        let (filtered, smoothed) = (run_with(0), run_with(20));
        // Without smoothing the path is the filter's estimate at each step.
        for st in &filtered.steps {
            assert_eq!(st.position_m, st.outcome.estimate_m);
        }
        // The same filter either way: smoothing only changes which estimate the path takes.
        assert_eq!(filtered.particles_xy_m, smoothed.particles_xy_m);
        let y_error =
            |run: &IupRun, k: usize| (run.trajectory.steps[k].pos_in_nav_m[1] - 1.0).abs();
        let before_door = 0..6;
        let mean = |run: &IupRun| before_door.clone().map(|k| y_error(run, k)).sum::<f64>() / 6.0;
        println!(
            "mean y error before the door: filtered {:.3} m, smoothed {:.3} m",
            mean(&filtered),
            mean(&smoothed)
        );
        assert!(mean(&filtered) > 0.4, "filtered {}", mean(&filtered));
        assert!(mean(&smoothed) < 0.15, "smoothed {}", mean(&smoothed));
        // Each smoothed position is a position a particle held at that step, and the path passes no wall.
        let mut offset = 0;
        for (k, &n) in smoothed.particle_counts.iter().enumerate() {
            let cloud = &smoothed.particles_xy_m[offset..offset + 2 * n as usize];
            offset += 2 * n as usize;
            let p = smoothed.trajectory.steps[k].pos_in_nav_m;
            assert!(
                cloud
                    .chunks(2)
                    .any(|c| f64::from(c[0]) == p[0] && f64::from(c[1]) == p[1]),
                "step {k}: {p:?} is no particle of its cloud"
            );
            if k > 0 {
                assert_eq!(smoothed.steps[k - 1].position_m, [p[0], p[1]]);
            }
        }
        assert_eq!(smoothed.map_violations, (0, 0));
        // A lag that would keep too many clouds is a settings error, not an allocation failure.
        let greedy = ParticleSettings {
            particles: 1_000_000,
            smoothing_lag_steps: 100,
            ..Default::default()
        };
        let e = run_iup(&walk(&pts), &plan, &start, &greedy, 3, false).unwrap_err();
        assert!(
            e.to_string().contains("particles.smoothing_lag_steps")
                && e.to_string().contains("1212 MB"),
            "{e}"
        );
        // A lag shorter than the walk does as well where the door lies within the lag.
        let short = run_with(8);
        for k in 0..pts.len() {
            assert!(
                y_error(&short, k) < 0.3,
                "lag 8, step {k}: {}",
                y_error(&short, k)
            );
        }
    }

    #[test]
    fn the_start_pose_turns_and_moves_the_walk() {
        let pts = [[0.0, 0.0], [0.7, 0.0], [1.4, 0.0]];
        let start = StartPose {
            x_m: 2.0,
            y_m: 3.0,
            heading_deg: 90.0,
            position_std_m: 0.0,
            heading_std_deg: 0.0,
        };
        let s = ParticleSettings {
            length_std: 0.0,
            heading_std_deg: 0.0,
            ..Default::default()
        };
        let run = run_iup(&walk(&pts), &FloorPlan::default(), &start, &s, 1, false).unwrap();
        let last = run.trajectory.steps[2].pos_in_nav_m;
        // The particles hold single-precision positions (spacing 0.5 µm at 4 m).
        assert!(
            (last[0] - 2.0).abs() < 1e-6 && (last[1] - 4.4).abs() < 1e-6,
            "{last:?}"
        );
        // The transform reported puts the input's last step where the run has it.
        let m = run.map_from_input;
        assert!((m.yaw_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let (sn, cs) = m.yaw_rad.sin_cos();
        let (x, y) = (1.4 - m.pivot_m[0], -m.pivot_m[1]);
        assert!((cs * x - sn * y + m.to_m[0] - last[0]).abs() < 1e-6);
        assert!((sn * x + cs * y + m.to_m[1] - last[1]).abs() < 1e-6);
        let summary = run.summary();
        assert_eq!((summary.steps, summary.all_blocked_steps), (2, 0));
        assert!((summary.distance_m - 1.4).abs() < 1e-6, "{summary:?}");
        let lost = StartPose {
            heading_deg: f64::NAN,
            ..start.clone()
        };
        assert!(
            run_iup(&walk(&pts), &FloorPlan::default(), &lost, &s, 1, false)
                .unwrap_err()
                .to_string()
                .contains("heading_deg must be finite")
        );
        let none = Trajectory::default();
        assert!(run_iup(&none, &FloorPlan::default(), &start, &s, 1, false)
            .unwrap_err()
            .to_string()
            .contains("iup"));
    }
}
