"""Generate C from the assembled model, compile it, and keep generated/<model>/ consistent.

Contract:
    ensure_model(description, root) -> Path of model.json, after generating and/or compiling
    whatever is stale; generate_model(description, directory) writes model.c, model.h, dims.h
    and model.json; compile_model(directory) builds lib<name>-<hash16>.so.

Layout of generated/<model>/: model.c, model.h (CasADi), dims.h (sizes), model.json (names,
units, sizes, events, hashes; written last, it marks a complete generation) and the library,
named by its hash so that a process never reuses a stale library loaded under the same path.
The model hash is sha256 over each CasADi Function's name and serialize(), the CasADi and
modelgen versions and the toolchain (compiler, flags, platform); it is baked into the library.
Builds take an exclusive lock on generated/<model>.lock and move finished files into place
with os.replace, so that concurrent builds neither corrupt nor duplicate each other.
"""
from __future__ import annotations

import fcntl
import hashlib
import json
import os
import subprocess
import tempfile
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path

import casadi as ca

from . import MODELGEN_VERSION
from .assemble import assemble
from .fingerprint import SOURCE_DIR, canonical_json, library_name, model_status, source_fingerprint, toolchain

FUNCTION_ORDER = ("ode", "out", "guards", "init", "jac", "reset")


class BuildError(RuntimeError):
    """Generation or compilation failed; the message carries the compiler's output."""


def model_hash(functions: dict[str, ca.Function], tools: dict) -> str:
    digest = hashlib.sha256()
    for key in FUNCTION_ORDER:
        digest.update(functions[key].name().encode())
        digest.update(functions[key].serialize().encode())
    digest.update(f"casadi={ca.__version__};modelgen={MODELGEN_VERSION}".encode())
    digest.update(canonical_json(tools).encode())
    digest.update((SOURCE_DIR / "driver.c").read_bytes())  # compiled into the same library
    return digest.hexdigest()


def _dims_header(name: str, functions: dict[str, ca.Function], sizes: dict[str, int]) -> str:
    lines = ["/* Sizes of the generated model; written by cranesim.modelgen.build. */",
             "#ifndef CRANESIM_DIMS_H", "#define CRANESIM_DIMS_H",
             f'#define CRANESIM_MODEL_NAME "{name}"']
    lines += [f"#define {key} {value}" for key, value in sizes.items()]
    for key in FUNCTION_ORDER:
        f = functions[key]
        lines += [f"#define {key.upper()}_SZ_W {f.sz_w()}", f"#define {key.upper()}_SZ_IW {f.sz_iw()}"]
    lines += [f"#define JAC_NNZ {functions['jac'].sparsity_out(0).nnz()}", "#endif", ""]
    return "\n".join(lines)


def _atomic_write(path: Path, text: str) -> None:
    with tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=".tmp-", delete=False) as handle:
        handle.write(text)
    os.chmod(handle.name, 0o644)
    os.replace(handle.name, path)


@contextmanager
def _locked(directory: Path):
    directory.parent.mkdir(parents=True, exist_ok=True)
    with open(directory.parent / f"{directory.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def render_model(description: dict) -> tuple[dict[str, str], dict]:
    """(files, meta): the generated sources by file name and the model.json content."""
    tools = toolchain()
    builder, close = assemble(description)
    functions = builder.functions(close)
    sizes = {"NX": len(builder.states), "NU": len(builder.inputs), "NP": sum(c.size for c in builder.params),
             "NM": len(builder.modes), "NY": len(builder.outputs), "NZ": len(builder.guards),
             "NR": len(builder.resets)}
    with tempfile.TemporaryDirectory() as tmp:
        generator = ca.CodeGenerator("model.c", {"with_header": True, "casadi_int": "long long"})
        for key in FUNCTION_ORDER:
            generator.add(functions[key])
        generator.generate(tmp + os.sep)
        files = {name: (Path(tmp) / name).read_text() for name in ("model.c", "model.h")}
    files["dims.h"] = _dims_header(description["name"], functions, sizes)
    offset = 0
    params = []
    for channel in builder.params:
        params.append({**asdict(channel), "offset": offset})
        offset += channel.size
    meta = {
        "name": description["name"],
        "hash": model_hash(functions, tools),
        "source_fingerprint": source_fingerprint(description, tools),
        "description": description,
        "toolchain": tools,
        "sizes": sizes,
        "jacobian_nnz": functions["jac"].sparsity_out(0).nnz(),
        "jacobian_sparsity": dict(zip(("rows", "cols"), functions["jac"].sparsity_out(0).get_triplet())),
        "c_sha256": {name: hashlib.sha256(text.encode()).hexdigest() for name, text in files.items()},
        "states": [asdict(c) for c in builder.states],
        "inputs": [asdict(c) for c in builder.inputs],
        "params": params,
        "modes": builder.modes,
        "outputs": [asdict(c) for c in builder.outputs],
        "guards": [asdict(c) for c in builder.guards],
        "transitions": builder.transitions,
        "resets": builder.resets,
        "terminations": builder.terminations,
        "discontinuities": builder.discontinuities,
    }
    return files, meta


def generate_model(description: dict, directory: Path) -> dict:
    """Write the generated sources into directory (atomically); returns model.json's content."""
    files, meta = render_model(description)
    directory.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        _atomic_write(directory / name, text)
    return meta


def write_meta(directory: Path, meta: dict) -> None:
    """model.json last: it marks a complete build."""
    _atomic_write(directory / "model.json", json.dumps(meta, indent=1, sort_keys=False) + "\n")


def compile_model(directory: Path, meta: dict) -> Path:
    """Compile model.c with the C driver into the hash-named library; returns its path."""
    tools = toolchain()
    for name, expected in meta["c_sha256"].items():
        actual = hashlib.sha256((directory / name).read_bytes()).hexdigest()
        if actual != expected:
            raise BuildError(f"{directory / name} does not match model.json (edited by hand?): "
                             f"run 'cranesim generate' to regenerate it")
    target = directory / library_name(meta)
    with tempfile.TemporaryDirectory(dir=directory, prefix=".tmp-build-") as tmp:
        out = Path(tmp) / target.name
        command = [tools["compiler"], *tools["flags"], f"-I{directory}", f'-DCRANESIM_HASH="{meta["hash"]}"',
                   "-o", str(out), str(directory / "model.c"), str(SOURCE_DIR / "driver.c"), "-lm"]
        result = subprocess.run(command, capture_output=True, text=True, check=False)
        if result.returncode != 0:
            raise BuildError(f"compiling {meta['name']} failed ({' '.join(command)}):\n{result.stderr}")
        os.replace(out, target)
    for old in directory.glob(f"lib{meta['name']}-*.so"):
        if old != target:
            old.unlink(missing_ok=True)
    return target


def ensure_model(description: dict, root: Path) -> Path:
    """Generate (if stale) and compile (if unbuilt) the described model under root; model.json path."""
    directory = Path(root) / description["name"]
    with _locked(directory):
        status = model_status(description, directory)
        if status in ("missing", "stale"):
            meta = generate_model(description, directory)
            compile_model(directory, meta)
            write_meta(directory, meta)
        elif status == "unbuilt":
            compile_model(directory, json.loads((directory / "model.json").read_text()))
    return directory / "model.json"


def check_model(description: dict, directory: Path) -> list[str]:
    """Differences between what is on disk and a fresh generation (empty: up to date)."""
    files, meta = render_model(description)
    problems = []
    for name, text in files.items():
        path = directory / name
        if not path.exists():
            problems.append(f"{path}: missing")
        elif path.read_text() != text:
            problems.append(f"{path}: differs from a fresh generation")
    path = directory / "model.json"
    if not path.exists():
        problems.append(f"{path}: missing")
    else:
        old = json.loads(path.read_text())
        if old.get("hash") != meta["hash"]:
            problems.append(f"{path}: model hash {old.get('hash', '?')[:12]} != fresh {meta['hash'][:12]}")
    return problems
