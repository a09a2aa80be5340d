//! TypeScript types of the objects the API returns as JSON (the `.d.ts` has them, so `summary().distance_m` is a
//! number to a type checker, not `any`). `tests/node/types.test.mjs` holds each interface to the keys the wasm
//! really returns, so a field added in Rust and not here fails there.
use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &'static str = r#"
/** Loop misclosure: from the start to the end, horizontally and in 3-D, and as a share of the path. */
export interface Misclosure {
  horizontal_m: number;
  full_m: number;
  path_length_m: number;
  horizontal_percent: number;
  full_percent: number;
}

/** What the filter did (docs/API.md). */
export interface Diagnostics {
  samples: number;
  stance_samples: number;
  zupt_updates: number;
  hdr_updates: number;
  /** Stances that began with the foot still moving (a steady stair descent): their ZUPTs waited. */
  moving_stances: number;
  /** Stances the detector's threshold missed and its shallower one found, alone in a long swing. */
  filled_stances: number;
  hde_updates: number;
  capped_steps: number;
  bridged_gaps: number;
  /** Intervals of 1.5 sample periods or more; `restarts`: those past `ekf.gap_restart_s`, velocity restarted. */
  gaps: Gaps;
  init_at_rest: boolean;
  init_gyro_scatter_radps: number;
  init_gyro_bias_from_rest: boolean;
  gyro_noise_std_radps: number;
  accel_noise_std_mps2: number;
  gyro_clipped_runs_repaired: number;
  gyro_clipped_runs_unrepaired: number;
  /** Mean ZUPT normalised innovation squared: about 3 for a filter that knows its uncertainty. */
  zupt_mean_nis: number | null;
  final_position_std_m: [number, number, number];
  final_gyro_bias_radps: [number, number, number];
  final_accel_bias_mps2: [number, number, number];
  range_aiding: unknown | null;
}

/** The gaps the tracker met (docs/API.md). */
export interface Gaps {
  count: number;
  lost_s: number;
  longest_s: number;
  longest_from_s: number;
  restarts: number;
}

/** `Trajectory.summary()`. */
export interface Summary {
  distance_m: number;
  steps: number;
  duration_s: number;
  misclosure: Misclosure;
  diagnostics: Diagnostics;
  /** A path no person walks (free fall, a sprint, a misclosure past the path): the CLI's warning text. */
  warnings: string[];
}

/** One footstep, `Trajectory.stepList()`. */
export interface Step {
  number: number;
  index: number;
  stance_first: number;
  stance_last: number;
  time_s: number;
  pos_in_nav_m: [number, number, number];
  heading_rad: number;
  length_m: number;
  heading_change_rad: number;
  hdr_applied: boolean;
}

/** A column by its header name or its 1-based number. */
export type ColumnRef = string | number;

/** Which column is which (docs/FORMAT.md); a map may give only part. */
export interface ColumnMap {
  time?: { column: ColumnRef; unit: string } | { sample_rate_hz: number };
  imus?: { accel: [ColumnRef, ColumnRef, ColumnRef]; accel_unit: string; gyro: [ColumnRef, ColumnRef, ColumnRef]; gyro_unit: string }[];
  toe?: { column: ColumnRef; unit: string };
  heel?: { column: ColumnRef; unit: string };
  ultrasound?: { transmitter: ColumnRef; tof_us: ColumnRef[] };
  header_rows?: number;
}

/** A gap in the time stamps. */
export interface Gap {
  line: number;
  from_s: number;
  to_s: number;
}

/** `Recording.report()`: what the import read, dropped, inferred and doubts. */
export interface ImportReport {
  file: string;
  header: string[];
  column_map: ColumnMap;
  rows: number;
  samples: number;
  duplicate_rows_dropped: number;
  blank_lines: number;
  truncated_last_line: boolean;
  gaps: Gap[];
  /** The regular clock put under bunched time stamps, when they were (docs/ALGORITHMS.md). */
  regular_clock: { period_s: number; start_s: number; max_deviation_s: number; median_interval_s: number } | null;
  time_column: string | null;
  warnings: string[];
  /** What was inferred (units the header lacks, the foot tracked), in words. */
  notes: string[];
}
"#;
