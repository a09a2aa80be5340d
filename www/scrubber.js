// A step scrubber: a range input and a Play/Pause button that advances it at about two steps a second (a
// walker's pace). Used by the Simulate panel and the floor plan editor for the particle cloud.

/** Wire `slider` and `button`; `onChange()` redraws. Returns `{ stop }`. */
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
