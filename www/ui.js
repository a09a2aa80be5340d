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
