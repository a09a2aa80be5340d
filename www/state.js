// The track view's state: one object, and the processing phase's transitions. The phase is mirrored on
// document.body.dataset.state, which the e2e tests read: idle (nothing shown yet), processing (a recording on
// its way), columns (the column dialog is open), processed (a recording on show).
export const state = {
  /** The processing worker, its next request id, the replies awaited, and the ids of panel requests. */
  worker: null,
  nextId: 1,
  pending: new Map(),
  requested: new Set(),
  /** The request whose progress the bar shows, or null. */
  inFlight: null,
  /** The result on show (worker `result`), or null. */
  current: null,
  /** { name, bytes, run(map) } of the last recording opened, to process again with another column map. */
  lastInput: null,
  /** The recording on show, to process again with other settings. */
  lastRecording: null,
  /** The settings in use; null: the paper's defaults. */
  settingsInUse: null,
  /** Recording name -> its bytes or File, for the experiment file. */
  sources: new Map(),
  /** Recording name -> how to open it again. */
  lastOpened: new Map(),
  /** The recordings compared, the current one first. */
  recordings: [],
  /** A note for the next status line. */
  nextNote: '',
  /** World-to-canvas mapping of the top view, and the zoomed or panned view (null: fit the walk). */
  view: null,
  topView: null,
  /** The header the column dialog is open for. */
  dialogHeader: null,
  /** The core's version, for files that record what made them. */
  footpathVersion: null,
  /** An experiment waiting for its recording, when it was too large to embed. */
  pendingExperiment: null,
  /** The processing phase (see `enter`). */
  phase: 'idle',
};

/** The phases each phase may go to. */
const NEXT = {
  idle: ['idle', 'processing', 'columns', 'processed'],
  processing: ['idle', 'processing', 'columns', 'processed'],
  columns: ['idle', 'processing', 'columns', 'processed'],
  // A recording on show stays on show until another replaces it: never back to idle.
  processed: ['processing', 'columns', 'processed'],
};

/** Go to `phase`; a transition the table does not allow is a bug, and throws. */
export function enter(phase) {
  if (!NEXT[state.phase]?.includes(phase)) throw new Error(`page state: ${state.phase} -> ${phase} is not a transition`);
  state.phase = phase;
  document.body.dataset.state = phase;
}

/** Back to what is on show after a request ends without a new result: processed, or idle. */
export function settle() {
  enter(state.current ? 'processed' : 'idle');
}
