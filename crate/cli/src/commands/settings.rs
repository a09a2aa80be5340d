//! `footpath settings`: the default settings as JSON.
use crate::args::SettingsArgs;
use footpath::estimator::TrackerSettings;
use footpath::Error;

pub fn run(args: SettingsArgs) -> Result<(), Error> {
    let SettingsArgs {
        particles,
        ultrasound,
    } = args;
    let json = if particles {
        serde_json::to_string_pretty(
            &footpath::systems::iup::particle_settings::ParticleSettings::default(),
        )
    } else if ultrasound {
        serde_json::to_string_pretty(&footpath::systems::imu_us::UltrasoundSettings::default())
    } else {
        serde_json::to_string_pretty(&TrackerSettings::default())
    };
    println!("{}", json.expect("serialisable"));

    Ok(())
}
