// Small pieces the panels share: the step scrubber (the Simulate panel and the floor plan editor's particle
// cloud) and the summaries' definition lists.

/** A range input and a Play/Pause button that advances it at about two steps a second (a walker's pace). Wire
 * `slider` and `button`; `onChange()` redraws. Returns `{ stop }`. */
export function scrubber(slider, button, onChange) {
  let playing = null;
  const stop = () => {
    if (!playing) return;
    clearInterval(playing);
    playing = null;
    button.textContent = '▶ Play';
  };
  button.addEventListener('click', () => {
    if (playing) { stop(); return; }
    if (Number(slider.value) >= Number(slider.max)) slider.value = '0';
    button.textContent = '⏸ Pause';
    playing = setInterval(() => {
      slider.value = String(Number(slider.value) + 1);
      onChange();
      if (Number(slider.value) >= Number(slider.max)) stop();
    }, 500);
  });
  slider.addEventListener('input', onChange);
  return { stop };
}

/** Fill a <dl> with [term, value] rows (the summaries of the panels). */
export function fillDefinitions(dl, rows) {
  dl.replaceChildren(...rows.flatMap(([k, v]) => [
    Object.assign(document.createElement('dt'), { textContent: k }),
    Object.assign(document.createElement('dd'), { textContent: v }),
  ]));
}

/** What the particle filter did at scrubber step `k` (0 = the start): `steps` are the IUP steps' outcomes
 * (wasm `iupSteps()` / `steps()`), `counts` the particles of each kept cloud. */
export function particleStepText(k, steps, counts) {
  if (k === 0) return `start: ${counts[0] ?? '–'} particles`;
  const o = steps[k - 1].outcome;
  const spread = Math.sqrt(o.covariance_m2[0] + o.covariance_m2[2]);
  return `step ${k} of ${steps.length}: ${o.particles} particles, spread ${spread.toFixed(2)} m, `
    + `${o.blocked} hit a wall${o.all_blocked ? ' (all: step held back)' : ''}`;
}

/** Draw the cloud after step `k` from the flat x y array of every cloud: every particle, or every so many above
 * 3000; `toPx(x, y)` gives canvas pixels. */
export function drawCloud(ctx, particles, counts, k, toPx) {
  let off = 0;
  for (let j = 0; j < k; j++) off += 2 * counts[j];
  const n = counts[k] ?? 0, stride = Math.max(1, Math.floor(n / 3000));
  for (let i = 0; i < n; i += stride) {
    const [X, Y] = toPx(particles[off + 2 * i], particles[off + 2 * i + 1]);
    ctx.fillRect(X - 1, Y - 1, 2, 2);
  }
}
