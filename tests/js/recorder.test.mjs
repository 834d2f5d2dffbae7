// node --test: the Record button's logic (codec choice, file name, the clock of a recording,
// the recorder's life cycle) with a fake MediaRecorder; the browser test records for real.
import { test } from "node:test";
import assert from "node:assert/strict";
import {
  BITS_PER_SECOND, DEFAULT_LENGTH, LENGTHS, MIME_TYPES, Recorder, downloadName, formatClock, pickMimeType,
  recordingClock, unsupportedReason,
} from "../../web/recorder.js";
import { DEFAULTS, formatState } from "../../web/url-state.js";

const supports = (...types) => (type) => types.includes(type);

test("VP9 is preferred, then VP8, then plain WebM, else none", () => {
  assert.equal(pickMimeType(supports(...MIME_TYPES)), "video/webm;codecs=vp9");
  assert.equal(pickMimeType(supports("video/webm;codecs=vp8", "video/webm")), "video/webm;codecs=vp8");
  assert.equal(pickMimeType(supports("video/webm")), "video/webm");
  assert.equal(pickMimeType(supports("video/mp4")), null);
  assert.equal(pickMimeType(() => { throw new Error("unknown type"); }), null);
  assert.equal(pickMimeType(undefined), null);
});

test("a browser that cannot record is told why", () => {
  const capture = () => {};
  const Media = { isTypeSupported: supports("video/webm;codecs=vp8") };
  const asClass = Object.assign(function MediaRecorder() {}, Media);
  assert.match(unsupportedReason({ MediaRecorder: undefined, captureStream: capture }), /no MediaRecorder/);
  assert.match(unsupportedReason({ MediaRecorder: asClass, captureStream: undefined }), /cannot capture/);
  const noWebm = Object.assign(function MediaRecorder() {}, { isTypeSupported: () => false });
  assert.match(unsupportedReason({ MediaRecorder: noWebm, captureStream: capture }), /no WebM/);
  assert.equal(unsupportedReason({ MediaRecorder: asClass, captureStream: capture }), null);
});

test("the file is named after the URL state where the recording began", () => {
  const query = formatState({ ...DEFAULTS, seed: 3, z: 12.5, t: 1, gx: 0.25, gy: -0.5, paused: true, scale: 0.5 });
  assert.equal(downloadName(query),
    "bloom-passage_seed3_z12.5_t1_speed0.82_near1.6_far10.8_gx0.25_gy-0.5.webm");
  assert.equal(downloadName(`http://127.0.0.1:8000/?${query}#x`), downloadName(query));
  assert.equal(downloadName("w=64&h=36"), "bloom-passage_w64_h36.webm");
  assert.equal(downloadName(""), "bloom-passage.webm");
  // Nothing a file system could trip on, whatever the query holds.
  assert.match(downloadName("seed=1&z=../../etc&t=a/b\\c: d*"), /^bloom-passage_seed1_z\.\.\.\.etc_tabcd\.webm$/);
});

test("the recording clock counts up to the chosen length", () => {
  assert.equal(formatClock(0), "0:00");
  assert.equal(formatClock(7.9), "0:07");
  assert.equal(formatClock(65), "1:05");
  assert.equal(formatClock(-1), "0:00");
  const mid = recordingClock(1000, 4500, 10);
  assert.equal(mid.elapsed, 3.5);
  assert.equal(mid.remaining, 6.5);
  assert.equal(mid.done, false);
  assert.equal(mid.label, "REC 0:03 / 0:10");
  assert.equal(recordingClock(1000, 11000, 10).done, true);
  assert.ok(LENGTHS.includes(DEFAULT_LENGTH));
});

// A MediaRecorder stand-in: records what it was asked, and on stop() hands over one chunk
// and fires onstop, as the real one does (there, asynchronously).
class FakeMedia {
  static types = MIME_TYPES;
  static made = [];
  static isTypeSupported(type) {
    return FakeMedia.types.includes(type);
  }
  constructor(stream, options) {
    this.stream = stream;
    this.options = options;
    this.state = "inactive";
    FakeMedia.made.push(this);
  }
  start(timeslice) {
    this.state = "recording";
    this.timeslice = timeslice;
  }
  stop() {
    this.state = "inactive";
    this.ondataavailable({ data: new Blob([new Uint8Array([0x1a, 0x45, 0xdf, 0xa3, 0x9f])]) });
    this.ondataavailable({ data: new Blob([]) });           // empty chunks are dropped
    this.onstop();
  }
}

function rig({ Media = FakeMedia, captureStream = true } = {}) {
  let now = 0;
  const intervals = [];
  const tracks = [];
  const canvas = captureStream
    ? { captureStream: () => ({ getTracks: () => { const t = { stopped: false, stop() { this.stopped = true; } }; tracks.push(t); return [t]; } }) }
    : {};
  const changes = [];
  const saved = [];
  const recorder = new Recorder({
    canvas, MediaRecorder: Media, now: () => now,
    setInterval: (fn, ms) => { intervals.push({ fn, ms, live: true }); return intervals.length - 1; },
    clearInterval: (id) => { if (intervals[id]) intervals[id].live = false; },
    onChange: (status) => changes.push(status),
    onSaved: (blob, name) => saved.push({ blob, name }),
  });
  return { recorder, intervals, changes, saved, tracks, advance: (ms) => { now += ms; } };
}

test("a recording stops itself at the chosen length and hands over a WebM blob", async () => {
  const { recorder, intervals, changes, saved, tracks, advance } = rig();
  assert.equal(recorder.supported, true);
  assert.equal(recorder.start("flight.webm", 5), true);
  const media = FakeMedia.made.at(-1);
  assert.deepEqual(media.options, { mimeType: "video/webm;codecs=vp9", videoBitsPerSecond: BITS_PER_SECOND });
  assert.equal(media.timeslice, 1000);
  assert.equal(changes.at(-1).state, "recording");
  assert.equal(recorder.start("again.webm", 5), false);         // one at a time

  advance(3200);
  intervals[0].fn();
  assert.equal(changes.at(-1).label, "REC 0:03 / 0:05");
  assert.equal(saved.length, 0);
  advance(1900);
  intervals[0].fn();                                            // 5.1 s: past the length
  assert.equal(saved.length, 1);
  assert.equal(saved[0].name, "flight.webm");
  assert.equal(saved[0].blob.type, "video/webm");
  assert.equal(saved[0].blob.size, 5);
  assert.equal(new Uint8Array(await saved[0].blob.arrayBuffer())[0], 0x1a);
  assert.deepEqual(changes.map((c) => c.state).slice(-2), ["saving", "idle"]);
  assert.equal(intervals[0].live, false);
  assert.equal(tracks[0].stopped, true);                        // the capture is released
  assert.equal(recorder.state, "idle");
});

test("a second press stops early; the recorder can record again", () => {
  const { recorder, saved, advance } = rig();
  assert.equal(recorder.toggle("one.webm", 30), true);
  advance(1000);
  assert.equal(recorder.toggle("ignored.webm", 30), true);      // the second press
  assert.deepEqual(saved.map((s) => s.name), ["one.webm"]);
  assert.equal(recorder.toggle("two.webm", 30), true);
  assert.equal(recorder.stop(), true);
  assert.equal(recorder.stop(), false);
  assert.deepEqual(saved.map((s) => s.name), ["one.webm", "two.webm"]);
});

test("VP8 is used where VP9 is not offered", () => {
  class Vp8Only extends FakeMedia {
    static isTypeSupported(type) {
      return type === "video/webm;codecs=vp8";
    }
  }
  const { recorder } = rig({ Media: Vp8Only });
  recorder.start("x.webm", 5);
  assert.equal(FakeMedia.made.at(-1).options.mimeType, "video/webm;codecs=vp8");
});

test("without MediaRecorder or captureStream nothing starts", () => {
  for (const options of [{ Media: null }, { captureStream: false }]) {
    const { recorder, changes } = rig(options);
    assert.equal(recorder.supported, false);
    assert.ok(recorder.reason.length > 0);
    assert.equal(recorder.start("x.webm", 5), false);
    assert.equal(recorder.toggle("x.webm", 5), false);
    assert.deepEqual(changes, []);
  }
});
