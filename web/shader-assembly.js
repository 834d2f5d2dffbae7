// shader-assembly.js: the manifest's files behind one header, with a map back to file:line.
// Builds byte-for-byte the text of bloom_passage/assembly.py (tests/test_page_js.py compares
// them), so the page and the headless renderer compile the same program: version,
// precision, the defines given, the program's contract defines, then its files in order
// (an "@NAME" entry stands for the manifest group NAME's files).
// No DOM and no fetch: the caller passes the file texts in.

// Mesa: "0:12(5): error: ...";  ANGLE / glslang: "ERROR: 0:12: '...' : ..."
const MESA_LINE = /^\s*\d+:(\d+)\(\d+\):\s*(.*)$/;
const ANGLE_LINE = /^\s*(?:ERROR|WARNING):\s*\d+:(\d+):\s*(.*)$/;
const DEFINE_NAME = /^[A-Za-z_][A-Za-z0-9_]*$/;

const SETTING_LINE = /^#define\s+(BP_[A-Z0-9_]+)\s+\S+\s*\/\/\s*(\w+)/gm;
export const SETTINGS_FILE = "settings.glsl";

// Which settings are floats, from settings.glsl's "// float LO..HI:" lines (the one list of
// settings; bloom_passage/settings.py reads the same lines).
export function floatSettings(settingsText = "") {
  const floats = new Set();
  for (const match of settingsText.matchAll(SETTING_LINE)) {
    if (match[2] === "float") floats.add(match[1]);
  }
  return floats;
}

// Python's format_define: booleans as 1/0, and a float setting always with a point, so that
// an integral value such as 1 still reads as a float in GLSL ES.
export function formatDefine(value, isFloat = false) {
  if (typeof value === "boolean") return value ? "1" : "0";
  if (isFloat && Number.isInteger(value)) return value.toFixed(1);
  return String(value);
}

// An enum (a list of names) gives PREFIX_NAME = index; the probe layout gives its target
// count, each mode's id and each output field's first slot ("name:K" spans K slots).
export function contractDefines(manifest, program) {
  const contract = manifest.contract || {};
  const out = [];
  for (const group of manifest.programs[program].contract || []) {
    const spec = contract[group];
    if (spec === undefined) throw new Error(`manifest: program '${program}' takes contract group '${group}', which is not defined`);
    if (Array.isArray(spec)) {
      spec.forEach((name, i) => out.push([`${group}_${name.toUpperCase()}`, i]));
      continue;
    }
    out.push([`${group}_TARGETS`, spec.targets], [`${group}_SLOTS`, 4 * spec.targets]);
    Object.entries(spec.modes).forEach(([mode, { out: fields }], index) => {
      out.push([`${group}_MODE_${mode.toUpperCase()}`, index]);
      let slot = 0;
      for (const field of fields) {
        const [name, kind = ""] = field.split(":");
        out.push([`${group}_${mode.toUpperCase()}_${name.toUpperCase()}`, slot]);
        slot += kind === "int" || kind === "" ? 1 : Number(kind);
      }
    });
  }
  return out;
}

export function buildHeader(manifest, defines = {}, program = null, floats = new Set()) {
  const lines = [`#version ${manifest.version}`];
  for (const precision of manifest.precision) lines.push(`precision ${precision};`);
  for (const [name, value] of Object.entries(defines)) {
    if (!DEFINE_NAME.test(name)) throw new Error(`not a valid define name: ${name}`);
    lines.push(`#define ${name} ${formatDefine(value, floats.has(name))}`);
  }
  if (program !== null) {
    for (const [name, value] of contractDefines(manifest, program)) lines.push(`#define ${name} ${value}`);
  }
  return lines;
}

export class AssembledSource {
  constructor(text, lineMap) {
    this.text = text;
    this.lineMap = lineMap; // assembled line (1-based) - 1 -> [file, line in file]
  }

  locate(line) {
    if (line >= 1 && line <= this.lineMap.length) return this.lineMap[line - 1];
    return ["<assembled>", line];
  }

  excerpt(line, radius = 2) {
    const lines = this.text.split("\n");
    const rows = [];
    const last = Math.min(lines.length, line + radius);
    for (let n = Math.max(1, line - radius); n <= last; n++) {
      const [name, local] = this.locate(n);
      const marker = n === line ? ">" : " ";
      rows.push(`${marker} ${name}:${String(local).padEnd(4)}| ${lines[n - 1]}`);
    }
    return rows.join("\n");
  }

  // A driver's info log as "stage shader: file:line: message", further messages, an excerpt.
  explain(log, stage) {
    let first = null;
    const messages = [];
    for (const raw of log.split(/\r?\n/)) {
      const match = MESA_LINE.exec(raw) || ANGLE_LINE.exec(raw);
      if (!match) continue;
      const line = Number(match[1]);
      const [name, local] = this.locate(line);
      messages.push(`${name}:${local}: ${match[2].trim()}`);
      if (first === null && raw.toLowerCase().includes("error")) first = line;
    }
    if (messages.length === 0) return `${stage} shader: ${log.trim() || "failed to compile"}`;
    let text = `${stage} shader: ${messages[0]}`;
    if (messages.length > 1) text += "\n" + messages.slice(1, 6).join("\n");
    if (first !== null) text += "\n" + this.excerpt(first);
    return text;
  }
}

// files: names in manifest order; texts: {name: file contents}.
export function assemble(files, texts, manifest, defines = {}, program = null) {
  const header = buildHeader(manifest, defines, program, floatSettings(texts[SETTINGS_FILE]));
  const textLines = [...header];
  const lineMap = header.map((_, i) => ["<header>", i + 1]);
  for (const name of files) {
    if (!(name in texts)) throw new Error(`shader file not loaded: ${name}`);
    const fileLines = texts[name].split("\n");
    if (fileLines.length > 0 && fileLines[fileLines.length - 1] === "") fileLines.pop();
    fileLines.forEach((line, i) => {
      textLines.push(line);
      lineMap.push([name, i + 1]);
    });
  }
  return new AssembledSource(textLines.join("\n") + "\n", lineMap);
}

// A program's file list with each "@NAME" entry replaced in place by the manifest group
// NAME's files (plain names only: groups do not nest), as bloom_passage/assembly.py does.
export function expandGroups(manifest, files) {
  const groups = manifest.groups || {};
  const out = [];
  for (const name of files) {
    if (!name.startsWith("@")) {
      out.push(name);
      continue;
    }
    const members = groups[name.slice(1)];
    if (!Array.isArray(members)) {
      const known = Object.keys(groups).sort().join(", ") || "none";
      throw new Error(`manifest.json: no file group '${name.slice(1)}' (known: ${known})`);
    }
    const nested = members.find((m) => typeof m !== "string" || m.startsWith("@"));
    if (nested !== undefined) {
      throw new Error(`manifest.json: group '${name.slice(1)}' holds '${nested}': groups list plain file names only`);
    }
    out.push(...members);
  }
  return out;
}

// A program's vertex and fragment file lists, groups expanded.
export function programFiles(manifest, program) {
  const spec = manifest.programs[program];
  if (!spec) {
    const known = Object.keys(manifest.programs).sort().join(", ");
    throw new Error(`no program '${program}' in manifest.json (known: ${known})`);
  }
  return { vertex: expandGroups(manifest, spec.vertex), fragment: expandGroups(manifest, spec.fragment) };
}

export function assembleProgram(manifest, texts, program, defines = {}) {
  const spec = programFiles(manifest, program);
  return {
    vertex: assemble(spec.vertex, texts, manifest, defines, program),
    fragment: assemble(spec.fragment, texts, manifest, defines, program),
  };
}
