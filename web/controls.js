// controls.js: the page's inputs, wired to its state (page-state.js): the panel's sliders,
// stage switches and New cavern, the keys (Space, H, R, T/A/M/P), drag and double-click on
// the canvas (SPEC §9). What each input means is page-state.js's; what follows it (a
// rebuild, the URL) is the caller's, through the callbacks.

// Run `action` and give the focus back: Space must keep meaning pause.
const andBlur = (element, action) => () => { action(); element.blur(); };

// Show `view`'s values on the panel.
export function syncControls(ui, view) {
  ui.stages.temporal.checked = view.pipeline === "temporal";
  for (const stage of ["taa", "blur", "prefilter"]) ui.stages[stage].checked = view.stages[stage];
  ui.stages.taa.disabled = ui.stages.blur.disabled = view.pipeline !== "temporal";
  ui.speed.value = String(view.flight.speed);
  ui.near.value = String(view.near);
  ui.far.value = String(view.far);
  ui.speedValue.textContent = view.flight.speed.toFixed(2);
  ui.nearValue.textContent = view.near.toFixed(2);
  ui.farValue.textContent = view.far.toFixed(1);
}

// Callbacks: onStage(stage, on) a stage switched; onPause() Space; onRecord() R;
// onChange() the view changed (write the URL soon); onVisibility() the tab was hidden or shown.
export function attachControls({ canvas, ui, view, onStage, onPause, onRecord, onChange, onVisibility,
  random = () => crypto.getRandomValues(new Uint32Array(1))[0], win = window, doc = document }) {
  syncControls(ui, view);
  for (const [name, slider] of Object.entries({ speed: ui.speed, near: ui.near, far: ui.far })) {
    slider.addEventListener("input", () => {
      view.setSlider(name, Number(slider.value));
      syncControls(ui, view);
      onChange();
    });
  }
  for (const [stage, box] of Object.entries(ui.stages)) {
    box.addEventListener("change", andBlur(box, () => onStage(stage, box.checked)));
  }
  ui.newCavern.addEventListener("click", andBlur(ui.newCavern, () => {
    view.newSeed(random);
    onChange();
  }));
  win.addEventListener("keydown", (event) => {
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    const switched = view.stageForKey(event.key);
    if (event.code === "Space" || event.key === " ") {
      event.preventDefault();        // no page scroll, no click on a focused button
      if (!event.repeat) onPause();
    } else if (event.key === "h" || event.key === "H") {
      ui.panel.hidden = !ui.panel.hidden;
    } else if ((event.key === "r" || event.key === "R") && !event.repeat) {
      onRecord();
    } else if (switched && !event.repeat) {
      onStage(switched.stage, switched.on);
    }
  });
  win.addEventListener("keyup", (event) => {
    if (event.code === "Space") event.preventDefault();
  });

  // Drag moves only the look-ahead target (SPEC §9); pointer events cover mouse, pen, touch.
  let dragging = null;
  canvas.addEventListener("pointerdown", (event) => {
    if (dragging !== null || (event.pointerType === "mouse" && event.button !== 0)) return;
    dragging = { id: event.pointerId, x: event.clientX, y: event.clientY };
    canvas.setPointerCapture(event.pointerId);
    event.preventDefault();
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!dragging || event.pointerId !== dragging.id) return;
    view.flight.drag(event.clientX - dragging.x, event.clientY - dragging.y, canvas.clientHeight);
    dragging.x = event.clientX;
    dragging.y = event.clientY;
    view.invalidate();
  });
  const endDrag = (event) => {
    if (!dragging || event.pointerId !== dragging.id) return;
    dragging = null;
    onChange();
  };
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
  canvas.addEventListener("dblclick", () => {
    view.flight.recentre();
    view.invalidate();
    onChange();
  });
  doc.addEventListener("visibilitychange", onVisibility);
}
