"""Shader assembly: the manifest's files behind one header, with a map back to file:line.

The page (web/shader-assembly.js) builds exactly the same text: `#version`, the precision
lines, one `#define` per setting given, the program's contract defines, the manifest's shader
constants (`#define CONST_NAME value`), then each file of the program in manifest order (an
"@NAME" entry stands for the manifest group NAME's files).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .contract import contract_defines
from .manifest import constant_defines, load_manifest, manifest_path, program_files
from .resources import ShaderFolderError, read_folder_text, shader_dir
from .settings import resolve

# Mesa: "0:12(5): error: ...";  ANGLE / glslang: "ERROR: 0:12: '...' : ..."
_MESA_LINE = re.compile(r"^\s*\d+:(\d+)\(\d+\):\s*(.*)$")
_ANGLE_LINE = re.compile(r"^\s*(?:ERROR|WARNING):\s*\d+:(\d+):\s*(.*)$")
_DEFINE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class ShaderCompileError(RuntimeError):
    """A program failed to compile or link; the message names file:line with an excerpt."""


def format_define(value) -> str:
    """A define's value as GLSL reads it: a float always has a point or an exponent."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        text = repr(value)
        return text if any(c in text for c in ".eE") else text + ".0"
    return str(value)


@dataclass
class AssembledSource:
    text: str
    line_map: list[tuple[str, int]]  # assembled line (1-based) -> (file, line in file)

    def locate(self, line: int) -> tuple[str, int]:
        if 1 <= line <= len(self.line_map):
            return self.line_map[line - 1]
        return ("<assembled>", line)

    def excerpt(self, line: int, radius: int = 2) -> str:
        lines = self.text.split("\n")
        rows = []
        for n in range(max(1, line - radius), min(len(lines), line + radius) + 1):
            name, local = self.locate(n)
            marker = ">" if n == line else " "
            rows.append(f"{marker} {name}:{local:<4d}| {lines[n - 1]}")
        return "\n".join(rows)

    def explain(self, log: str, stage: str) -> str:
        """Turn a driver's info log into 'file:line: message' plus an excerpt of the source."""
        first = None
        messages = []
        for raw in log.splitlines():
            match = _MESA_LINE.match(raw) or _ANGLE_LINE.match(raw)
            if not match:
                continue
            line = int(match.group(1))
            name, local = self.locate(line)
            messages.append(f"{name}:{local}: {match.group(2).strip()}")
            if first is None and "error" in raw.lower():
                first = line
        if not messages:
            return f"{stage} shader: {log.strip() or 'failed to compile'}"
        text = f"{stage} shader: {messages[0]}"
        if len(messages) > 1:
            text += "\n" + "\n".join(messages[1:6])
        if first is not None:
            text += "\n" + self.excerpt(first)
        return text


def build_header(
    manifest: Mapping, defines: Mapping[str, object] | None = None, program: str | None = None
) -> list[str]:
    lines = [f"#version {manifest['version']}"]
    lines += [f"precision {p};" for p in manifest["precision"]]
    for name, value in (defines or {}).items():
        if not _DEFINE_NAME.match(name):
            raise ValueError(f"not a valid define name: {name!r}")
        lines.append(f"#define {name} {format_define(value)}")
    if program is not None:
        lines += [f"#define {name} {value}" for name, value in contract_defines(manifest, program)]
    lines += [f"#define {name} {value}" for name, value in constant_defines(manifest)]
    return lines


def assemble(
    files: list[str],
    defines: Mapping[str, object] | None = None,
    directory: Path | None = None,
    manifest: Mapping | None = None,
    program: str | None = None,
) -> AssembledSource:
    directory = directory or shader_dir()
    manifest = manifest or load_manifest(directory)
    header = build_header(manifest, defines, program)
    text_lines = list(header)
    line_map = [("<header>", i + 1) for i in range(len(header))]
    for name in files:
        source = read_folder_text(directory, name)  # plain names, regular UTF-8 files, capped
        file_lines = source.split("\n")
        if file_lines and file_lines[-1] == "":
            file_lines.pop()
        text_lines += file_lines
        line_map += [(name, i + 1) for i in range(len(file_lines))]
    return AssembledSource("\n".join(text_lines) + "\n", line_map)


def assemble_program(
    program: str, defines: Mapping[str, object] | None = None, directory: Path | None = None
) -> tuple[AssembledSource, AssembledSource]:
    """Vertex and fragment text of a manifest program; defines are checked against
    settings.glsl first (an unknown name or a value out of range is a ValueError)."""
    directory = directory or shader_dir()
    manifest = load_manifest(directory)
    if program not in manifest["programs"] or program == "comment":
        known = ", ".join(sorted(k for k in manifest["programs"] if k != "comment")) or "none"
        raise ShaderFolderError(f"{manifest_path(directory)}: no program '{program}' (known: {known})")
    resolved = resolve(defines, directory)
    vertex = assemble(program_files(manifest, program, "vertex"), resolved, directory, manifest, program)
    fragment = assemble(program_files(manifest, program, "fragment"), resolved, directory, manifest, program)
    return vertex, fragment
