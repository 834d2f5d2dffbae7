// recorder.js: records the canvas to WebM (captureStream + MediaRecorder) and hands the file
// over as a download named after the view's URL state. The pure parts (codec choice, file
// name, the clock of a recording) need no DOM, so `node --test` runs them; Recorder takes
// its browser objects as arguments, so it runs under node with fakes too.

// In order of preference: VP9 where the browser encodes it, else VP8, else its own WebM.
export const MIME_TYPES = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"];
export const LENGTHS = [5, 10, 30, 60];    // seconds offered in the panel
export const DEFAULT_LENGTH = 10;
export const BITS_PER_SECOND = 8_000_000;  // MediaRecorder's 2.5 Mbit/s default smears the petals
const TIMESLICE_MS = 1000;                 // chunks as it goes, not one buffer at the end
const TICK_MS = 250;                       // indicator refresh and limit check
// A recording that reaches its length before the encoder has handed over a byte (a software
// GPU draws a frame every 2-40 s) keeps going until the first chunk arrives, at most this long:
// stopping on time alone saved nothing at all (measured: 5 s at 320x180 on SwiftShader).
export const FRAME_WAIT_S = 60;

// The first of MIME_TYPES that isTypeSupported accepts, or null.
export function pickMimeType(isTypeSupported) {
  if (typeof isTypeSupported !== "function") return null;
  for (const type of MIME_TYPES) {
    try {
      if (isTypeSupported(type)) return type;
    } catch {
      // a browser that throws for a type does not support it
    }
  }
  return null;
}

// Why this browser cannot record, or null if it can. `env` holds MediaRecorder and the
// canvas's captureStream (window.MediaRecorder, HTMLCanvasElement.prototype.captureStream).
export function unsupportedReason(env) {
  if (typeof env.MediaRecorder !== "function") return "this browser has no MediaRecorder";
  if (typeof env.captureStream !== "function") return "this browser cannot capture a canvas";
  if (pickMimeType(env.MediaRecorder.isTypeSupported?.bind(env.MediaRecorder)) === null) {
    return "this browser records no WebM";
  }
  return null;
}

// "bloom-passage_seed3_z12.5_t1_speed0.5_near1.6_far10.8.webm" for the query
// "seed=3&z=12.5&t=1&speed=0.5&near=1.6&far=10.8": the view where the recording began, in a
// name every file system takes. Page-only keys that do not change the view are left out.
export function downloadName(query, extension = "webm") {
  const skip = new Set(["paused", "scale"]);
  const parts = [];
  const text = String(query ?? "").split("#")[0].replace(/^[^?]*\?/, "");
  for (const [key, value] of new URLSearchParams(text)) {
    if (skip.has(key)) continue;
    const safe = `${key}${value}`.replace(/[^A-Za-z0-9.+-]/g, "");
    if (safe) parts.push(safe);
  }
  return `${["bloom-passage", ...parts].join("_")}.${extension}`;
}

// 0:07, 1:05
export function formatClock(seconds) {
  const whole = Math.max(0, Math.floor(seconds));
  return `${Math.floor(whole / 60)}:${String(whole % 60).padStart(2, "0")}`;
}

// Where a recording that began at startMs (limit in seconds) stands at nowMs; `bytes` is
// what the encoder has handed over so far. Past the length it is done once it holds data,
// or FRAME_WAIT_S later without any (then there is nothing to wait for).
export function recordingClock(startMs, nowMs, limitSeconds, bytes = 1) {
  const elapsed = Math.max(0, (nowMs - startMs) / 1000);
  const over = elapsed >= limitSeconds;
  const waiting = over && bytes === 0 && elapsed < limitSeconds + FRAME_WAIT_S;
  return {
    elapsed,
    remaining: Math.max(0, limitSeconds - elapsed),
    done: over && !waiting,
    waiting,
    label: `REC ${formatClock(elapsed)} / ${formatClock(limitSeconds)}${waiting ? " waiting for a frame" : ""}`,
  };
}

// One recording at a time. `onChange(status)` hears every change: { state: "idle" |
// "recording" | "saving", label, mimeType, error, elapsed (seconds recorded), bytes (handed
// over so far) }; `onSaved(blob, name)` gets the file.
export class Recorder {
  constructor({
    canvas, MediaRecorder: Media = globalThis.MediaRecorder,
    // Wrapped: window's timers throw "Illegal invocation" when called as another object's method.
    now = () => performance.now(), setInterval: every = (fn, ms) => globalThis.setInterval(fn, ms),
    clearInterval: stopEvery = (id) => globalThis.clearInterval(id), onChange = () => {}, onSaved = () => {},
  }) {
    this.canvas = canvas;
    this.Media = Media;
    this.now = now;
    this.every = every;
    this.stopEvery = stopEvery;
    this.onChange = onChange;
    this.onSaved = onSaved;
    this.reason = unsupportedReason({ MediaRecorder: Media, captureStream: canvas?.captureStream });
    this.mimeType = this.reason ? null : pickMimeType(Media.isTypeSupported.bind(Media));
    this.media = null;
    this.state = "idle";
  }

  get supported() {
    return this.reason === null;
  }

  // Start recording for at most `limitSeconds`, the file to be called `name`.
  start(name, limitSeconds = DEFAULT_LENGTH) {
    if (!this.supported || this.state !== "idle") return false;
    const stream = this.canvas.captureStream();
    const media = new this.Media(stream, { mimeType: this.mimeType, videoBitsPerSecond: BITS_PER_SECOND });
    const chunks = [];
    const started = this.now();
    this.bytes = 0;
    media.ondataavailable = (event) => {
      if (!event.data || event.data.size === 0) return;
      chunks.push(event.data);
      this.bytes += event.data.size;
      this.tick();                         // a recording waiting for its first frame may end now
    };
    media.onstop = () => {
      this.stopEvery(this.timer);
      for (const track of stream.getTracks?.() ?? []) track.stop();
      const blob = new Blob(chunks, { type: this.mimeType.split(";")[0] });
      this.media = null;
      this.state = "idle";
      this.onChange(this.status());
      this.onSaved(blob, name);
    };
    media.onerror = (event) => {
      this.lastError = event?.error?.message || "the recorder failed";
      this.stop();
    };
    this.media = media;
    this.limit = limitSeconds;
    this.started = started;
    this.stopped = null;
    this.state = "recording";
    media.start(TIMESLICE_MS);
    // The image on the canvas now is the first frame, even where the next one is seconds away
    // or the page is paused and draws none (captureStream otherwise waits for a draw).
    for (const track of stream.getVideoTracks?.() ?? []) track.requestFrame?.();
    this.timer = this.every(() => this.tick(), TICK_MS);
    this.onChange(this.status());
    return true;
  }

  // Stop now (the second press); the file follows through onSaved once the recorder flushes.
  stop() {
    if (this.state !== "recording") return false;
    this.stopped = this.now();
    this.state = "saving";
    this.stopEvery(this.timer);
    this.onChange(this.status());
    if (this.media.state !== "inactive") this.media.stop();
    return true;
  }

  toggle(name, limitSeconds) {
    return this.state === "idle" ? this.start(name, limitSeconds) : this.stop();
  }

  // The interval's work: refresh the indicator, stop at the chosen length.
  tick() {
    if (this.state !== "recording") return;
    if (recordingClock(this.started, this.now(), this.limit, this.bytes).done) {
      this.stop();
    } else {
      this.onChange(this.status());
    }
  }

  status() {
    const recording = this.state === "recording";
    const clock = recording ? recordingClock(this.started, this.now(), this.limit, this.bytes) : null;
    return {
      state: this.state,
      label: clock ? clock.label : this.state === "saving" ? "REC saving…" : "",
      mimeType: this.mimeType,
      error: this.lastError ?? null,
      elapsed: this.started === undefined ? 0 : ((this.stopped ?? this.now()) - this.started) / 1000,
      bytes: this.bytes ?? 0,
    };
  }
}

// Hand a file to the browser as a download (the page's side; needs a DOM).
export function saveBlob(blob, name, doc = document) {
  const url = URL.createObjectURL(blob);
  const link = doc.createElement("a");
  link.href = url;
  link.download = name;
  link.hidden = true;
  doc.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60_000);   // the download has started by then
}

const NOTICE_MS = 4000;                    // how long a "cannot record" notice stays up

// The page's hooks: the Record button and length list in the panel, the indicator in the
// overlay. `query()` gives the URL state when a recording begins (the file's name);
// `report(status)` hears every change (for window.bloomPassage). Returns { recorder, toggle }.
export function attachRecorder({ canvas, button, length, indicator, query, report = () => {},
  MediaRecorder: Media = globalThis.MediaRecorder, doc = document }) {
  for (const seconds of LENGTHS) {
    const option = doc.createElement("option");
    option.value = String(seconds);
    option.textContent = `${seconds} s`;
    option.selected = seconds === DEFAULT_LENGTH;
    length.append(option);
  }
  let notice = null;
  const show = (text, kind = "notice") => {
    indicator.textContent = text;
    indicator.dataset.kind = kind;         // the red dot only while recording (style.css)
    indicator.hidden = !text;
  };
  const recorder = new Recorder({
    canvas, MediaRecorder: Media,
    onChange: (status) => {
      show(status.label, status.state);
      button.textContent = status.state === "recording" ? "Stop recording" : "Record";
      button.setAttribute("aria-pressed", String(status.state === "recording"));
      button.disabled = status.state === "saving";
      length.disabled = status.state !== "idle";
      report(status);
    },
    onSaved: (blob, name) => {
      if (blob.size === 0) {
        flash("Nothing was recorded (no frame was drawn)");
        report({ state: "idle", saved: null });
        return;
      }
      saveBlob(blob, name, doc);
      report({ state: "idle", saved: { name, size: blob.size, type: blob.type } });
    },
  });
  const flash = (text) => {
    clearTimeout(notice);
    show(text);
    notice = setTimeout(() => show(""), NOTICE_MS);
  };
  if (!recorder.supported) {
    button.disabled = true;
    length.disabled = true;
    button.textContent = `Cannot record: ${recorder.reason}`;
    button.title = "Recording needs MediaRecorder and canvas.captureStream (WebM); "
      + "bloom-passage video renders a file from the command line instead";
    report({ state: "unsupported", reason: recorder.reason });
  } else {
    button.title = "Record the canvas to a WebM file (R)";
    report(recorder.status());
  }
  const toggle = () => {
    if (!recorder.supported) {
      flash(`Cannot record: ${recorder.reason}`);
      return false;
    }
    return recorder.toggle(downloadName(query()), Number(length.value) || DEFAULT_LENGTH);
  };
  button.addEventListener("click", () => {
    toggle();
    button.blur();                 // Space must keep meaning pause
  });
  return { recorder, toggle };
}
