// node --test: shader-loader.js against a fake fetch: the first base that answers, every file
// of both pipelines fetched once, the live-reload header kept, HTTP errors named.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { LIVE_RELOAD_HEADER, ShaderLoader } from "../../web/shader-loader.js";

const SHADERS = new URL("../../shaders/", import.meta.url);

function fakeFetch(base, { header = null } = {}) {
  const asked = [];
  const get = async (url) => {
    asked.push(url);
    if (!url.startsWith(base)) return { ok: false, status: 404 };
    const name = url.slice(base.length);
    let text;
    try {
      text = readFileSync(new URL(name, SHADERS), "utf8");
    } catch {
      return { ok: false, status: 404 };
    }
    return { ok: true, status: 200, text: async () => text, json: async () => JSON.parse(text),
      headers: { get: (key) => (key === LIVE_RELOAD_HEADER ? header : null) } };
  };
  return { get, asked };
}

test("the second base is used when the first does not answer, with every file once", async () => {
  const { get, asked } = fakeFetch("../shaders/", { header: "/events" });
  const loader = new ShaderLoader({ fetch: get });
  const { base, manifest, texts } = await loader.load();
  assert.equal(base, "../shaders/");
  assert.equal(loader.liveReloadPath, "/events");
  assert.ok(manifest.pipelines.raw && manifest.pipelines.temporal);
  const files = asked.filter((url) => !url.endsWith("manifest.json"));
  assert.equal(new Set(files).size, files.length);
  assert.ok(Object.keys(texts).length >= 3);
  for (const text of Object.values(texts)) assert.ok(text.length > 0);
  asked.length = 0;
  await loader.load();                              // a reload goes straight to the base found
  assert.equal(asked[0], "../shaders/manifest.json");
});

test("no base answers: the last HTTP error is thrown", async () => {
  const loader = new ShaderLoader({ fetch: fakeFetch("nowhere/").get });
  await assert.rejects(loader.load(), /\.\.\/shaders\/manifest\.json: HTTP 404/);
});
