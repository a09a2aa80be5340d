//! The benchmarks' inputs for `npm run bench` (feature `lab`): an hour of samples tiled from a recording and the
//! strapdown-only baseline, the particle filter on the 500-wall room grid, and the whole IUP system on its lap.
use super::*;

/// Benchmark helpers: an hour of 200 Hz samples from the demo, and the strapdown-only baseline.
#[wasm_bindgen]
pub struct BenchInput {
    samples: ImuSamples,
}

#[wasm_bindgen]
impl BenchInput {
    /// `n` samples at `rate_hz`, tiled from an imported recording's (calibrated, averaged) samples.
    #[wasm_bindgen(constructor)]
    pub fn new(rec: &RawRecording, n: usize, rate_hz: f64) -> Result<BenchInput, JsError> {
        let s = calibrate_and_average(&rec.rec, None).map_err(js_err)?;
        Ok(Self {
            samples: footpath::eval::bench::tiled(&s, n, rate_hz),
        })
    }
    /// Run the full IMU pipeline with `settings` (defaults when null); returns the number of steps.
    #[wasm_bindgen(js_name = runPipeline)]
    pub fn run_pipeline(&self, settings: JsValue) -> Result<usize, JsError> {
        let settings = settings_from(settings)?;
        Ok(track(&self.samples, None, &settings)
            .map_err(js_err)?
            .steps
            .len())
    }
    /// Baseline: strapdown integration only; returns the final x, m.
    #[wasm_bindgen(js_name = runStrapdownOnly)]
    pub fn run_strapdown_only(&self) -> f64 {
        footpath::eval::bench::strapdown_only(&self.samples, 9.80665)[0]
    }
}

/// The particle-filter benchmark of `cargo bench` for `npm run bench`: 10,000 (or `particles`) particles on
/// the 500-wall room grid, walking its lap; `steps(k)` runs k filter steps (JS times them).
#[wasm_bindgen]
pub struct ParticleBench {
    cloud: footpath::systems::iup::particles::Particles,
    start: footpath::systems::iup::particles::Particles,
    walls: footpath::systems::iup::walls::WallIndex,
    settings: footpath::systems::iup::particle_settings::ParticleSettings,
    lap: Vec<[f64; 2]>,
    k: usize,
    rng: rand_xoshiro::Xoshiro256PlusPlus,
}

#[wasm_bindgen]
impl ParticleBench {
    /// `with_walls = false` is the baseline: the same steps on an empty plan.
    #[wasm_bindgen(constructor)]
    pub fn new(particles: usize, with_walls: bool) -> Result<ParticleBench, JsError> {
        use rand::SeedableRng;
        let settings = footpath::systems::iup::particle_settings::ParticleSettings {
            particles,
            ..Default::default()
        };
        let plan = if with_walls {
            footpath::systems::iup::room_grid_500_walls()
        } else {
            Default::default()
        };
        let (start_xy, lap) = footpath::systems::iup::room_grid_lap();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        let start = footpath::systems::iup::particles::Particles::new(
            start_xy, 0.1, 2.0, &settings, &mut rng,
        )
        .map_err(js_err)?;
        Ok(Self {
            cloud: start.clone(),
            start,
            walls: footpath::systems::iup::walls::WallIndex::new(&plan, settings.grid_cell_m),
            settings,
            lap,
            k: 0,
            rng,
        })
    }
    /// Run `n` steps; returns the last estimate's x, m.
    pub fn steps(&mut self, n: usize) -> f64 {
        let mut x = 0.0;
        for _ in 0..n {
            self.k = (self.k + 1) % self.lap.len();
            if self.k == 0 {
                self.cloud = self.start.clone();
            }
            x = self
                .cloud
                .step(self.lap[self.k], &self.walls, &self.settings, &mut self.rng)
                .estimate_m[0];
        }
        x
    }
}

/// The whole IUP system on a lap of the 500-wall room grid (`run_iup`, 10,000 or `particles` particles), for
/// `npm run bench`: with `smoothing_lag_steps` = 0 the filter's own estimates, else the smoother's.
#[wasm_bindgen]
pub struct IupLapBench {
    plan: footpath::systems::iup::FloorPlan,
    pose: footpath::systems::iup::StartPose,
    walk: footpath::estimator::Trajectory,
    settings: footpath::systems::iup::particle_settings::ParticleSettings,
}

#[wasm_bindgen]
impl IupLapBench {
    /// Build the plan, the lap and the settings.
    #[wasm_bindgen(constructor)]
    pub fn new(particles: usize, smoothing_lag_steps: usize) -> IupLapBench {
        let (pose, walk) = footpath::systems::iup::room_grid_lap_walk();
        IupLapBench {
            plan: footpath::systems::iup::room_grid_500_walls(),
            pose,
            walk,
            settings: footpath::systems::iup::particle_settings::ParticleSettings {
                particles,
                smoothing_lag_steps,
                ..Default::default()
            },
        }
    }
    /// Filter steps in one lap.
    #[wasm_bindgen(js_name = stepsPerLap)]
    pub fn steps_per_lap(&self) -> usize {
        self.walk.steps.len() - 1
    }
    /// Run the lap once; returns the last position's x, m.
    pub fn run(&self) -> Result<f64, JsError> {
        let run = footpath::systems::iup::run::run_iup(
            &self.walk,
            &self.plan,
            &self.pose,
            &self.settings,
            1,
            false,
        )
        .map_err(js_err)?;
        Ok(run
            .trajectory
            .steps
            .last()
            .map_or(0.0, |s| s.pos_in_nav_m[0]))
    }
}
