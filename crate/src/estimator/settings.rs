//! The tracker's settings: one struct per part, each in the file of the part it sets
//! ([`StanceSettings`], [`EkfSettings`]), gathered here. JSON with the paper's defaults.
use crate::error::Result;
use crate::estimator::ins::EkfSettings;
use crate::estimator::stance::StanceSettings;
use serde::{Deserialize, Serialize};

/// All tracker settings; JSON-serialisable with the paper's defaults.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerSettings {
    /// Stance detection.
    pub stance: StanceSettings,
    /// INS / EKF.
    pub ekf: EkfSettings,
}

impl TrackerSettings {
    /// The indoor preset (`docs/configs/indoors.json`), for real walks in buildings: the defaults with HDE on
    /// (corridors on a rectangular grid).
    pub fn indoors() -> Self {
        let mut s = Self::default();
        s.ekf.hde_enabled = true;
        s
    }

    /// Check every setting.
    pub fn validate(&self) -> Result<()> {
        self.stance.validate()?;
        self.ekf.validate()?;
        super::setting_ranges::check_ranges(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_indoor_preset_file_is_the_preset_the_page_offers() {
        let file: TrackerSettings =
            serde_json::from_str(include_str!("../../../docs/configs/indoors.json")).unwrap();
        assert_eq!(file, TrackerSettings::indoors());
        assert!(file.ekf.hde_enabled && !TrackerSettings::default().ekf.hde_enabled);
        let defaults_with_hde = TrackerSettings {
            ekf: EkfSettings {
                hde_enabled: true,
                ..EkfSettings::default()
            },
            ..TrackerSettings::default()
        };
        assert_eq!(file, defaults_with_hde);
    }
}
