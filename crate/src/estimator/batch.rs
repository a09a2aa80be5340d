//! Batch runs: the streaming [`Tracker`] over a whole recording, so batch and streaming give bit-identical
//! results.
use crate::calibration::ImuSamples;
use crate::error::{setting, Error, Result};
use crate::estimator::aiding::range::PulseAiding;
use crate::estimator::settings::TrackerSettings;
use crate::estimator::tracker::Tracker;
use crate::estimator::trajectory::Trajectory;
use crate::recording::{Proximity, UltrasoundFrame};

/// Batch API: run the streaming tracker over all samples.
pub fn track(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    settings: &TrackerSettings,
) -> Result<Trajectory> {
    track_aided(
        samples,
        proximity,
        BatchOptions::default(),
        settings,
        &mut |_, _| {},
    )
}

/// [`track`] that reports its progress: `progress(done, total)` in samples, every 4096 samples and once at the
/// end (for a progress bar on long recordings); `done` increases and ends at `total`.
pub fn track_with_progress(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    settings: &TrackerSettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Trajectory> {
    track_aided(
        samples,
        proximity,
        BatchOptions::default(),
        settings,
        progress,
    )
}

/// What a batch run does beyond the IMU system's defaults.
#[derive(Debug, Default)]
pub struct BatchOptions<'a> {
    /// Pulse aiding: its updates at the times of these pulses (all pushed before the samples; they are applied
    /// as the filter reaches them). The IMU/US system's range updates run this way.
    pub ranging: Option<(&'a [UltrasoundFrame], Box<dyn PulseAiding>)>,
    /// Keep a record of every measurement update in [`Trajectory::updates`].
    pub log_updates: bool,
}

/// [`track_with_progress`] with `options`: pulse aiding, the update log.
pub fn track_aided(
    samples: &ImuSamples,
    proximity: Option<&Proximity>,
    options: BatchOptions,
    settings: &TrackerSettings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Trajectory> {
    let n = samples.time_s.len();
    if n < 2 {
        return Err(setting(
            "samples",
            format!("need at least 2 samples, got {n}"),
        ));
    }
    let dt = crate::recording::median_dt_s(&samples.time_s);
    if dt.is_nan() || dt <= 0.0 {
        return Err(setting("samples.time_s", "times do not increase"));
    }
    let mut tracker = Tracker::new(settings, 1.0 / dt)?;
    if options.log_updates {
        tracker = tracker.with_update_log();
    }
    if let Some((pulses, aiding)) = options.ranging {
        tracker = tracker.with_pulse_aiding(aiding);
        for p in pulses {
            tracker.push_ultrasound(p)?;
        }
    }
    let mut out = Trajectory::with_capacity(n);
    for i in 0..n {
        let prox = proximity.map(|p| [p.toe_m[i], p.heel_m[i]]);
        tracker.push(
            samples.time_s[i],
            samples.accel_in_body_mps2[i],
            samples.gyro_in_body_radps[i],
            prox,
        )?;
        if tracker.ready_samples() >= 4096 {
            tracker.drain_samples_into(&mut out);
        }
        if i % 4096 == 4095 {
            progress(i + 1, n);
        }
    }
    tracker.finish();
    if !n.is_multiple_of(4096) {
        progress(n, n);
    }
    tracker.drain_samples_into(&mut out);
    out.steps = tracker.drain_steps();
    out.updates = tracker.drain_updates();
    out.diagnostics = tracker.diagnostics();
    if let Some(i) = out
        .pos_in_nav_m
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(Error::Diverged {
            index: i,
            time_s: out.time_s[i],
        });
    }
    Ok(out)
}
