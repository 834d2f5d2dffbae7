// node --test: the Record button's logic (codec choice, file name, the clock of a recording,
// the recorder's life cycle) with a fake MediaRecorder; the browser test records for real.
import { test } from "node:test";
import assert from "node:assert/strict";
import {
  BITS_PER_SECOND, DEFAULT_LENGTH, FRAME_WAIT_S, LENGTHS, MIME_TYPES, Recorder, downloadName, formatClock, pickMimeType,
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

test("past its length a recording without a byte waits for a frame, for FRAME_WAIT_S at most", () => {
  const late = recordingClock(0, 12_000, 10, 0);
  assert.equal(late.done, false);
  assert.equal(late.waiting, true);
  assert.equal(late.label, "REC 0:12 / 0:10 waiting for a frame");
  assert.equal(recordingClock(0, 12_000, 10, 1).done, true);
  assert.equal(recordingClock(0, 9_000, 10, 0).waiting, false);      // not yet at the length
  assert.equal(recordingClock(0, (10 + FRAME_WAIT_S) * 1000, 10, 0).done, true);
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
    this.delivered = 0;
    this.options = options;
    this.state = "inactive";
    FakeMedia.made.push(this);
  }
  start(timeslice) {
    this.state = "recording";
    this.timeslice = timeslice;
  }
  // One timeslice's chunk from the encoder (the real one: every TIMESLICE_MS once frames come).
  deliver(size = 3) {
    this.delivered += size;
    this.ondataavailable({ data: new Blob([new Uint8Array(size)]) });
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
    ? { captureStream: () => {
      const track = { stopped: false, requested: 0, stop() { this.stopped = true; }, requestFrame() { this.requested += 1; } };
      tracks.push(track);
      return { getTracks: () => [track], getVideoTracks: () => [track] };
    } }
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

  assert.equal(tracks[0].requested, 1);                         // the canvas as it is is frame one

  advance(1000);
  media.deliver(3);                                             // the first timeslice
  advance(2200);
  intervals[0].fn();
  assert.equal(changes.at(-1).label, "REC 0:03 / 0:05");
  assert.equal(changes.at(-1).bytes, 3);
  assert.equal(saved.length, 0);
  advance(1900);
  intervals[0].fn();                                            // 5.1 s: past the length
  assert.equal(saved.length, 1);
  assert.equal(saved[0].name, "flight.webm");
  assert.equal(saved[0].blob.type, "video/webm");
  assert.equal(saved[0].blob.size, 8);
  assert.equal(new Uint8Array(await saved[0].blob.arrayBuffer())[3], 0x1a);
  assert.equal(changes.at(-1).elapsed, 5.1);                    // the length it ran, on its clock
  assert.deepEqual(changes.map((c) => c.state).slice(-2), ["saving", "idle"]);
  assert.equal(intervals[0].live, false);
  assert.equal(tracks[0].stopped, true);                        // the capture is released
  assert.equal(recorder.state, "idle");
});

// The failure on a 2-core machine: SwiftShader's next frame was 2-40 s away, so at the length
// the encoder had handed over nothing, the recording stopped on time and saved nothing.
test("frames seconds apart: the length waits for the first chunk, then stops at once", () => {
  const { recorder, intervals, changes, saved, advance } = rig();
  recorder.start("slow.webm", 5);
  const media = FakeMedia.made.at(-1);
  for (let ms = 0; ms < 12_000; ms += 250) {                    // the interval, 48 ticks
    advance(250);
    intervals[0].fn();
  }
  assert.equal(recorder.state, "recording");
  assert.equal(saved.length, 0);
  assert.equal(changes.at(-1).label, "REC 0:12 / 0:05 waiting for a frame");
  media.deliver(4);                                             // the frame drawn at 12 s arrives
  assert.equal(saved.length, 1);
  assert.equal(saved[0].blob.size, 9);
  assert.deepEqual(changes.map((c) => c.state).slice(-2), ["saving", "idle"]);
});

test("a canvas that never draws ends FRAME_WAIT_S past the length, with an empty file", () => {
  const { recorder, intervals, saved, advance } = rig({ Media: class Silent extends FakeMedia {
    stop() { this.state = "inactive"; this.onstop(); }
  } });
  recorder.start("silent.webm", 5);
  advance((5 + FRAME_WAIT_S) * 1000 - 1);
  intervals[0].fn();
  assert.equal(recorder.state, "recording");
  advance(1);
  intervals[0].fn();
  assert.equal(recorder.state, "idle");
  assert.equal(saved[0].blob.size, 0);                          // the page says "Nothing was recorded"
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
