"""Staleness key of a generated model, computable without CasADi.

Contract: source_fingerprint(description, toolchain) = sha256 over the canonical JSON of the
structural description, the bytes of every modelgen source file (the generator and the C
driver), the CasADi version (from package metadata), and the toolchain (compiler identity,
flags, platform). Equal fingerprints mean regeneration would give the same C and library; the
full model hash (over CasADi's serialised functions) is computed at generation time.
"""
from __future__ import annotations

import hashlib
import json
import platform
import shutil
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from . import MODELGEN_VERSION

SOURCE_DIR = Path(__file__).resolve().parent
GENERATED_FILES = ("model.c", "model.h", "dims.h")
CFLAGS = ("-O2", "-fPIC", "-shared", "-std=c99", "-fno-strict-aliasing")


class ToolchainError(RuntimeError):
    """No usable C compiler."""


@lru_cache(maxsize=4)
def toolchain(compiler: str = "cc") -> dict:
    """Compiler path and identity, flags and platform; raises ToolchainError if there is no compiler."""
    path = shutil.which(compiler)
    if path is None:
        raise ToolchainError(f"no C compiler '{compiler}' on PATH: install gcc (or set CC) to build models")
    version = subprocess.run([path, "--version"], capture_output=True, text=True, check=False).stdout
    return {"compiler": path, "compiler_version": version.splitlines()[0] if version else "unknown",
            "flags": list(CFLAGS), "platform": f"{platform.system()}-{platform.machine()}"}


def canonical_json(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def source_fingerprint(description: dict, tools: dict) -> str:
    digest = hashlib.sha256()
    digest.update(canonical_json(description).encode())
    digest.update(canonical_json(tools).encode())
    digest.update(f"casadi={metadata.version('casadi')};modelgen={MODELGEN_VERSION}".encode())
    for path in sorted(SOURCE_DIR.glob("*.py")) + sorted(SOURCE_DIR.glob("*.c")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def library_name(meta: dict) -> str:
    """The library's file name carries the model hash: a rebuilt model is a new file."""
    return f"lib{meta['name']}-{meta['hash'][:16]}.so"


def model_status(description: dict, directory: Path) -> str:
    """'ok', 'missing', 'stale' (sources out of date) or 'unbuilt' (library missing)."""
    path = directory / "model.json"
    if not path.exists():
        return "missing"
    meta = json.loads(path.read_text())
    if meta.get("source_fingerprint") != source_fingerprint(description, toolchain()):
        return "stale"
    if any(not (directory / name).exists() for name in GENERATED_FILES):
        return "stale"
    return "ok" if (directory / library_name(meta)).exists() else "unbuilt"
